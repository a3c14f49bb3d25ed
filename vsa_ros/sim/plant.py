"""Simulated joint: two position-servoed motors, two lever mechanisms, the link, the pots.

Pure and deterministic: `step` advances a `PlantState` by one fixed step given the motor
targets and the external torque; `PotAdc` turns true angles into ADC volts (seeded noise,
quantisation, a freeze fault). The joint uses linearly implicit Euler (the cable
stiffness is taken implicitly), so it stays stable at 1 kHz even with the levers pushed
past the cable-taut end, where the cables alone carry the load.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from vsa_ros.model.antagonistic import AntagonisticJoint

__all__ = ['MotorParams', 'JointDynamics', 'PotChannel', 'PotParams', 'PlantParams',
           'PlantState', 'PlantReadout', 'Faults', 'step', 'step_link', 'readout',
           'quantise_encoder',
           'PotAdc', 'POT_CHANNELS', 'MOTORS']

POT_CHANNELS = ('lever_upper', 'lever_lower', 'finger_joint')
MOTORS = ('motor_upper', 'motor_lower')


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


@dataclasses.dataclass(frozen=True)
class JointDynamics:
    """The link about its axis.

    Attributes:
        inertia_kg_m2: link and joint pulley inertia [kg·m²].
        viscous_nm_s_per_rad: viscous friction [N·m·s/rad].
        coulomb_nm: dry friction torque [N·m].
        hard_limit_rad: mechanical stop |q| [rad] (inelastic).
    """

    inertia_kg_m2: float = 2.0e-5
    viscous_nm_s_per_rad: float = 1.0e-3
    coulomb_nm: float = 1.0e-4
    hard_limit_rad: float = 1.45


@dataclasses.dataclass(frozen=True)
class PotChannel:
    """One potentiometer: volts = offset_v + volts_per_rad · angle."""

    volts_per_rad: float = 5.0 / math.radians(300.0)
    offset_v: float = 0.5


@dataclasses.dataclass(frozen=True)
class PotParams:
    """The three potentiometers and their ADC."""

    lever_upper: PotChannel = PotChannel()
    lever_lower: PotChannel = PotChannel()
    finger_joint: PotChannel = PotChannel(offset_v=2.5)
    noise_std_v: float = 0.001
    adc_bits: int = 12
    adc_range_v: float = 5.0


@dataclasses.dataclass(frozen=True)
class Faults:
    """Fault switches (all off by default).

    Attributes:
        freeze_pot: channel whose ADC value stops changing ('' = none).
        drop_motor_feedback: motor_states are no longer published.
        stall_motor: motor that stops following its target ('' = none).
    """

    freeze_pot: str = ''
    drop_motor_feedback: bool = False
    stall_motor: str = ''


@dataclasses.dataclass(frozen=True)
class PlantParams:
    joint: AntagonisticJoint
    dynamics: JointDynamics = JointDynamics()
    motors: MotorParams = MotorParams()
    pots: PotParams = PotParams()
    step_s: float = 0.001
    #: Roller friction of the spring pulleys as a fraction of the cable tension; acts as
    #: dry friction at the joint (r_j · μ · (T_u + T_l)): 0 for the lever.
    slot_friction: float = 0.0


@dataclasses.dataclass(frozen=True)
class PlantState:
    """Everything that evolves. Motor angles at the gearhead output [rad], rates [rad/s]."""

    time_s: float = 0.0
    position_rad: float = 0.0
    velocity_rad_s: float = 0.0
    motor_upper_rad: float = 0.0
    motor_lower_rad: float = 0.0
    motor_upper_rad_s: float = 0.0
    motor_lower_rad_s: float = 0.0


@dataclasses.dataclass(frozen=True)
class PlantReadout:
    """True values derived from a state (for sensors and ground truth)."""

    lever_upper_rad: float
    lever_lower_rad: float
    tension_upper_n: float
    tension_lower_n: float
    stiffness_nm_per_rad: float


def _profile(position: float, velocity: float, target: float, m: MotorParams,
             dt: float) -> tuple[float, float]:
    """One step of a trapezoidal move toward `target` that lands on it without overshoot."""
    error = target - position
    if error == 0.0 and velocity == 0.0:
        return position, 0.0
    a = m.profile_acceleration_rad_s2
    wanted = math.copysign(min(m.profile_velocity_rad_s, math.sqrt(2.0 * a * abs(error)),
                               abs(error) / dt), error)
    velocity += min(max(wanted - velocity, -a * dt), a * dt)
    return position + velocity * dt, velocity


#: Weight of the new state in the link integration (1 = implicit Euler, ½ = trapezoid).
LINK_THETA = 0.6
#: Position-loop time constant of a motor in cyclic synchronous position [s].
CSP_SERVO_TIME_S = 0.002
#: How long a streamed command's velocity is extrapolated before the motor holds [s].
MAX_EXTRAPOLATION_S = 0.05


def _track(position: float, velocity: float, demand: float, demand_velocity: float,
           m: MotorParams, dt: float) -> tuple[float, float]:
    """One step of a motor following a streamed (position, velocity) demand, as an EPOS4
    does in CSP with velocity feed-forward: the demand's velocity plus a stiff position
    loop, within the profile speed."""
    del velocity
    wanted = demand_velocity + (demand - position) / max(CSP_SERVO_TIME_S, dt)
    limit = m.profile_velocity_rad_s
    speed = min(max(wanted, -limit), limit)
    return position + speed * dt, speed


def _cable(joint: AntagonisticJoint, deflection_m: float) -> tuple[float, float]:
    """(T [N], T' [N/m]) with slack below 0 and the lever at its stop beyond the travel."""
    if deflection_m <= 0.0:
        return 0.0, 0.0
    curve = joint.curve
    if deflection_m <= curve.max_deflection_m:
        t, k, _ = curve.values(deflection_m)
        return t, k
    t, k, _ = curve.values(curve.max_deflection_m)
    return t + k * (deflection_m - curve.max_deflection_m), k


def step(params: PlantParams, state: PlantState, target_upper_rad: float,
         target_lower_rad: float, external_torque_nm: float = 0.0,
         faults: Faults = Faults(), *,
         target_velocities_rad_s: tuple[float, float] | None = None,
         command_age_s: float = 0.0) -> PlantState:
    """Advance the plant by `params.step_s`.

    Args:
        params: the plant.
        state: state at the start of the step.
        target_upper_rad, target_lower_rad: motor position targets [rad at the output].
        external_torque_nm: torque applied to the link, positive toward +q [N·m].
        faults: fault switches (a stalled motor keeps its position).
        target_velocities_rad_s: with a streamed command, the motor velocities it carries:
            the motors then follow position + velocity · age (CSP with velocity
            feed-forward) instead of a profile move to the position.
        command_age_s: time from that command to the start of this step [s]
            (extrapolated at most MAX_EXTRAPOLATION_S).
    """
    dt = params.step_s
    if target_velocities_rad_s is None:
        phi_u, w_u = _profile(state.motor_upper_rad, state.motor_upper_rad_s,
                              target_upper_rad, params.motors, dt)
        phi_l, w_l = _profile(state.motor_lower_rad, state.motor_lower_rad_s,
                              target_lower_rad, params.motors, dt)
    else:
        age = min(max(command_age_s, 0.0), MAX_EXTRAPOLATION_S)
        v_u, v_l = target_velocities_rad_s if command_age_s <= MAX_EXTRAPOLATION_S \
            else (0.0, 0.0)
        phi_u, w_u = _track(state.motor_upper_rad, state.motor_upper_rad_s,
                            target_upper_rad + v_u * age, v_u, params.motors, dt)
        phi_l, w_l = _track(state.motor_lower_rad, state.motor_lower_rad_s,
                            target_lower_rad + v_l * age, v_l, params.motors, dt)
    if faults.stall_motor == 'motor_upper':
        phi_u, w_u = state.motor_upper_rad, 0.0
    elif faults.stall_motor == 'motor_lower':
        phi_l, w_l = state.motor_lower_rad, 0.0

    q, v = step_link(params, state.position_rad, state.velocity_rad_s, phi_u, phi_l,
                     external_torque_nm)
    return PlantState(state.time_s + dt, q, v, phi_u, phi_l, w_u, w_l)


def step_link(params: PlantParams, q: float, v: float, phi_u: float, phi_l: float,
              external_torque_nm: float = 0.0) -> tuple[float, float]:
    """Advance the link alone by one step, the motors at (φ_u, φ_l): (q, q̇) after it."""
    dt, joint, dyn, r = params.step_s, params.joint, params.dynamics, params.joint.joint_radius_m
    t_u, k_u = _cable(joint, joint.motor_radius_m * phi_u - r * q)
    t_l, k_l = _cable(joint, joint.motor_radius_m * phi_l + r * q)

    weight = joint.link.mass_kg * joint.link.gravity_m_per_s2 * joint.link.com_m
    torque = r * (t_u - t_l) - weight * math.cos(q) + external_torque_nm
    stiffness = max(r * r * (k_u + k_l) - weight * math.sin(q), 0.0)
    # Linearly implicit θ-method (θ = LINK_THETA): the spring and damper are taken at
    # θ·new + (1 − θ)·old, so (I + θ dt b + θ² dt² k) v⁺ = I v + dt τ − (1 − θ)(dt b +
    # θ dt² k) v, with Coulomb stick-slip. θ = 1 (implicit Euler) damps the ~36 Hz link
    # mode numerically and moves it 3 % at 1 kHz; θ a little above ½ keeps it within a
    # fraction of a per cent and still damps the very stiff cable-at-its-stop mode.
    theta, inertia, b = LINK_THETA, dyn.inertia_kg_m2, dyn.viscous_nm_s_per_rad
    effective = inertia + theta * dt * b + theta * theta * dt * dt * stiffness
    explicit = (1.0 - theta) * (dt * b + theta * dt * dt * stiffness)
    impulse = inertia * v + dt * torque - explicit * v
    # Dry friction: the joint's own, plus the spring-pulley rollers', which grows with the
    # cable tensions (reflected to the joint through r_j).
    friction = dt * (dyn.coulomb_nm + params.slot_friction * r * (t_u + t_l))
    if abs(impulse) <= friction:
        v_new = 0.0
        q += dt * (1.0 - theta) * v if v else 0.0
    else:
        v_new = (impulse - math.copysign(friction, impulse)) / effective
        q += dt * ((1.0 - theta) * v + theta * v_new)
    v = v_new
    if abs(q) > dyn.hard_limit_rad:
        q, v = math.copysign(dyn.hard_limit_rad, q), 0.0
    return q, v


def readout(params: PlantParams, state: PlantState) -> PlantReadout:
    """Lever angles, tensions and joint stiffness of a state."""
    joint, r = params.joint, params.joint.joint_radius_m
    d_u, d_l = joint.cable_deflections(state.motor_upper_rad, state.motor_lower_rad,
                                       state.position_rad)
    curve = joint.curve
    angles = curve.lever_angle(np.array([d_u, d_l]), extrapolate=True)
    t_u, k_u = _cable(joint, float(d_u))
    t_l, k_l = _cable(joint, float(d_l))
    stiffness = r * r * (k_u + k_l) + float(joint.link.stiffness(state.position_rad))
    return PlantReadout(float(angles[0]), float(angles[1]), t_u, t_l, stiffness)


def quantise_encoder(position_rad: float, motors: MotorParams) -> float:
    """The position an incremental encoder on the motor shaft reports [rad at the output]."""
    counts_per_rad = motors.encoder_counts_per_rev * motors.gear_ratio / (2 * math.pi)
    return round(position_rad * counts_per_rad) / counts_per_rad


class PotAdc:
    """Potentiometers into an ADC: gain and offset, Gaussian noise, quantisation, rails.

    Args:
        params: pots and ADC.
        seed: noise seed (runs are reproducible).
    """

    def __init__(self, params: PotParams, seed: int = 0) -> None:
        self._params = params
        self._rng = np.random.default_rng(seed)
        self._lsb = params.adc_range_v / (2 ** params.adc_bits - 1)
        self._last: dict[str, float] = {}

    def sample(self, angles_rad: dict[str, float], freeze: str = '') -> dict[str, float]:
        """Volts per channel for true angles; a frozen channel repeats its last value."""
        p = self._params
        noise = self._rng.normal(0.0, p.noise_std_v, len(POT_CHANNELS)) \
            if p.noise_std_v > 0 else np.zeros(len(POT_CHANNELS))
        out = {}
        for i, name in enumerate(POT_CHANNELS):
            if name == freeze and name in self._last:
                out[name] = self._last[name]
                continue
            channel: PotChannel = getattr(p, name)
            volts = channel.offset_v + channel.volts_per_rad * angles_rad[name] + noise[i]
            volts = min(max(volts, 0.0), p.adc_range_v)
            out[name] = round(volts / self._lsb) * self._lsb
        self._last = out
        return out
