"""The simulated EPOS4s' motors at the gearhead output, for every plant and the emulated
drives alike: a profile-position move (trapezoid toward a target that lands on it without
overshoot) or cyclic synchronous position (a streamed demand followed through a stiff
position loop with velocity feed-forward), within the profile speed; encoders quantised.
Vectorised over motors (floats work too, as one motor). No ROS.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

__all__ = ['MotorParams', 'Motors', 'profile_step', 'csp_step', 'quantise_encoder',
           'CSP_SERVO_TIME_S', 'MAX_EXTRAPOLATION_S']

#: Position-loop time constant of a motor in cyclic synchronous position [s].
CSP_SERVO_TIME_S = 0.002
#: How long a streamed command's velocity is extrapolated before the motor holds [s].
MAX_EXTRAPOLATION_S = 0.05


@dataclasses.dataclass(frozen=True)
class MotorParams:
    """EPOS4 profile-position behaviour at the gearhead output.

    Attributes:
        profile_velocity_rad_s: cruise speed of a move [rad/s at the output].
        profile_acceleration_rad_s2: acceleration and deceleration [rad/s²].
        gear_ratio: motor turns per output turn (150:1 planetary).
        encoder_counts_per_rev: quadrature counts per motor turn (4 × lines).
    """

    profile_velocity_rad_s: float = 3.0
    profile_acceleration_rad_s2: float = 30.0
    gear_ratio: float = 150.0
    encoder_counts_per_rev: int = 2048


def profile_step(position, velocity, target, max_speed, acceleration, dt: float):
    """One step of trapezoidal moves toward `target` landing without overshoot (same units
    throughout: rad or encoder increments): (position, velocity) after it."""
    if type(position) is float and type(velocity) is float and type(target) is float:
        return _profile_step_one(position, velocity, target, max_speed, acceleration, dt)
    error = np.subtract(target, position)
    wanted = np.sign(error) * np.minimum(np.minimum(max_speed, np.sqrt(2.0 * acceleration
                                                                       * np.abs(error))),
                                         np.abs(error) / dt)
    velocity = velocity + np.clip(wanted - velocity, -acceleration * dt, acceleration * dt)
    still = (error == 0.0) & (velocity == 0.0)
    return np.where(still, position, position + velocity * dt), np.where(still, 0.0, velocity)


def _profile_step_one(position: float, velocity: float, target: float, max_speed: float,
                      acceleration: float, dt: float) -> tuple[float, float]:
    """`profile_step` of one motor in floats (a joint's motor or one emulated drive: numpy
    costs more than the arithmetic)."""
    error = target - position
    if error == 0.0 and velocity == 0.0:
        return position, 0.0
    wanted = math.copysign(min(max_speed, math.sqrt(2.0 * acceleration * abs(error)),
                               abs(error) / dt), error)
    velocity += min(max(wanted - velocity, -acceleration * dt), acceleration * dt)
    return position + velocity * dt, velocity


def csp_step(position, demand, demand_velocity, max_speed, servo_time_s: float, dt: float):
    """One step of a streamed demand followed as an EPOS4 does in CSP: the demand's velocity
    plus a position loop of time constant `servo_time_s` (dt: dead-beat), within
    `max_speed`: (position, velocity) after it."""
    if type(position) is float and type(demand) is float:   # one emulated drive: no numpy
        wanted = demand_velocity + (demand - position) / max(servo_time_s, dt)
        speed = min(max(wanted, -max_speed), max_speed)
        return position + speed * dt, speed
    wanted = demand_velocity + (np.subtract(demand, position)) / max(servo_time_s, dt)
    speed = np.minimum(np.maximum(wanted, -max_speed), max_speed)   # (np.clip: slower)
    return position + speed * dt, speed


def quantise_encoder(position_rad, motors: MotorParams):
    """The position an incremental encoder on the motor shaft reports [rad at the output]."""
    counts_per_rad = motors.encoder_counts_per_rev * motors.gear_ratio / (2 * math.pi)
    return np.round(np.multiply(position_rad, counts_per_rad)) / counts_per_rad


class Motors:
    """A plant's motors: angles and rates [rad, rad/s at the output], stalled ones held.

    Args:
        count: how many.
        params: their profile and encoders.
    """

    def __init__(self, count: int, params: MotorParams = MotorParams()) -> None:
        self.params = params
        self.position_rad = np.zeros(count)
        self.velocity_rad_s = np.zeros(count)
        self.stalled = np.zeros(count, bool)

    def step(self, target_rad: np.ndarray, dt: float, *,
             target_velocity_rad_s: np.ndarray | None = None,
             command_age_s: np.ndarray | float = 0.0) -> None:
        """Advance by `dt`: a profile move to `target_rad`, or where `target_velocity_rad_s`
        has a velocity (a streamed CSP command `command_age_s` old; NaN: a position-only
        one) its demand extrapolated by it for at most MAX_EXTRAPOLATION_S, then held."""
        p, m = self.params, self
        target = np.asarray(target_rad, float)
        streamed = np.zeros(target.shape, bool) if target_velocity_rad_s is None else \
            ~np.isnan(target_velocity_rad_s)
        if not streamed.any() and not m.velocity_rad_s.any() and \
                np.array_equal(target, m.position_rad):
            return                                           # holding: nothing moves
        if not streamed.all():
            position, velocity = profile_step(m.position_rad, m.velocity_rad_s, target,
                                              p.profile_velocity_rad_s,
                                              p.profile_acceleration_rad_s2, dt)
        if streamed.any():
            age = np.asarray(command_age_s, float)
            demand_velocity = np.where(streamed & (age <= MAX_EXTRAPOLATION_S),
                                       target_velocity_rad_s, 0.0)
            demand = target + demand_velocity * np.minimum(np.maximum(age, 0.0),
                                                           MAX_EXTRAPOLATION_S)
            tracked = csp_step(m.position_rad, demand, demand_velocity,
                               p.profile_velocity_rad_s, CSP_SERVO_TIME_S, dt)
            position, velocity = tracked if streamed.all() else (
                np.where(streamed, tracked[0], position), np.where(streamed, tracked[1],
                                                                   velocity))
        if m.stalled.any():
            position = np.where(m.stalled, m.position_rad, position)
            velocity = np.where(m.stalled, 0.0, velocity)
        m.position_rad, m.velocity_rad_s = position, velocity

    def place(self, position_rad: np.ndarray) -> None:
        """Put the motors at rest at these angles (the emulated drives moved them)."""
        self.position_rad = np.array(position_rad, float)
        self.velocity_rad_s = np.zeros_like(self.position_rad)
