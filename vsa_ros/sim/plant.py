"""The analytic plant: the single joint's own physics (N = 1), two motors of the shared
motor model (`sim.motors`), two lever mechanisms, the link.

Pure and deterministic: `step` advances a `PlantState` by one fixed step given the motor
targets and the external torque. The joint uses a linearly implicit θ-method (the cable
stiffness taken implicitly), so it stays stable at 1 kHz even with the levers pushed past
the cable-taut end, where the cables alone carry the load. `AnalyticPlant` is the same
physics behind the plant interface every plant node drives (`sim.plants`).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from vsa_ros.model.antagonistic import AntagonisticJoint
from vsa_ros.sim.motors import (
    CSP_SERVO_TIME_S,
    csp_step,
    MAX_EXTRAPOLATION_S,
    MotorParams,
    Motors,
    profile_step,
)
from vsa_ros.sim.plant_interface import Readout

__all__ = ['JointDynamics', 'PlantParams', 'PlantState', 'PlantReadout', 'Faults', 'step',
           'step_link', 'readout', 'AnalyticPlant']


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


#: Weight of the new state in the link integration (1 = implicit Euler, ½ = trapezoid).
LINK_THETA = 0.6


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
    dt, m = params.step_s, params.motors
    # The two motors one at a time in floats: the shared motor model's scalar form (an
    # array of two costs a 1 kHz joint more in numpy calls than its whole link step).
    target_u, target_l = float(target_upper_rad), float(target_lower_rad)
    phi_u, phi_l, w_u, w_l = float(state.motor_upper_rad), float(state.motor_lower_rad), \
        float(state.motor_upper_rad_s), float(state.motor_lower_rad_s)
    if target_velocities_rad_s is not None:
        age = min(max(command_age_s, 0.0), MAX_EXTRAPOLATION_S)
        v_u, v_l = (float(v) for v in target_velocities_rad_s) \
            if command_age_s <= MAX_EXTRAPOLATION_S else (0.0, 0.0)
        phi_u, w_u = csp_step(phi_u, target_u + v_u * age, v_u, m.profile_velocity_rad_s,
                              CSP_SERVO_TIME_S, dt)
        phi_l, w_l = csp_step(phi_l, target_l + v_l * age, v_l, m.profile_velocity_rad_s,
                              CSP_SERVO_TIME_S, dt)
    elif (phi_u, phi_l) != (target_u, target_l) or w_u or w_l:   # (holding: nothing moves)
        phi_u, w_u = profile_step(phi_u, w_u, target_u, m.profile_velocity_rad_s,
                                  m.profile_acceleration_rad_s2, dt)
        phi_l, w_l = profile_step(phi_l, w_l, target_l, m.profile_velocity_rad_s,
                                  m.profile_acceleration_rad_s2, dt)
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


class AnalyticPlant:
    """`step` and `readout` of one joint behind the plant interface (`sim.plants.Plant`):
    the description's one joint, its motors the shared motor model's.

    Args:
        params: the true joint, its dynamics and motors.
        model: the one-joint description model of `params.joint` (its names, its forward
            model for the readout and the stiffness probes).
    """

    def __init__(self, params: PlantParams, model) -> None:
        self.params, self.truth = params, model
        self.dt = params.step_s
        self.motors = Motors(2, params.motors)
        self._q, self._v, self._time = 0.0, 0.0, 0.0

    @property
    def time_s(self) -> float:
        return self._time

    def set_state(self, position_rad: np.ndarray, motor_rad: np.ndarray) -> None:
        """Place the joint and motors (at rest)."""
        self._q, self._v = float(np.asarray(position_rad).ravel()[0]), 0.0
        self.motors.place(motor_rad)

    def step(self, target_rad: np.ndarray, *, target_velocity_rad_s=None,
             command_age_s: float = 0.0, joint_torque_nm=None, object_force_n=None) -> None:
        """Advance by `dt` (`object_force_n`: no object here)."""
        self.motors.step(np.asarray(target_rad, float), self.dt,
                         target_velocity_rad_s=target_velocity_rad_s,
                         command_age_s=command_age_s)
        torque = 0.0 if joint_torque_nm is None else float(np.ravel(joint_torque_nm)[0])
        self._q, self._v = step_link(self.params, self._q, self._v,
                                     *self.motors.position_rad.tolist(), torque)
        self._time += self.dt

    def readout(self) -> Readout:
        phi, rate = self.motors.position_rad, self.motors.velocity_rad_s
        state = PlantState(self._time, self._q, self._v, *phi.tolist(), *rate.tolist())
        out = readout(self.params, state)
        deflection = self.truth.deflections(phi, [self._q])
        return Readout(self._time, np.array([self._q]), np.array([self._v]), phi.copy(),
                       rate.copy(), deflection, np.array([out.tension_upper_n,
                                                          out.tension_lower_n]),
                       np.array([out.lever_upper_rad, out.lever_lower_rad]), np.zeros(0),
                       np.zeros(1), np.array([out.stiffness_nm_per_rad]))

    def restoring_stiffness(self, displacement_rad: float = 1e-3) -> np.ndarray:
        """K [N·m/rad] at the current state, the motors held: −Δτ/Δq of the true joint's
        cables and weight over ±`displacement_rad`."""
        joint, phi = self.params.joint, self.motors.position_rad
        torque = [float(joint.net_torque(*phi, self._q + side * displacement_rad))
                  for side in (1.0, -1.0)]
        return np.array([[-(torque[0] - torque[1]) / (2.0 * displacement_rad)]])

    def stiffness_probe(self, probe_nm: float = 0.005, max_settle_steps: int = 3000,
                        slice_steps: int = 200):
        """K as a bench measures it, motors held: the static angles under ±`probe_nm`
        (no friction), K = 2·probe / Δq (a generator, as MuJoCo's; one slice here)."""
        joint, phi = self.params.joint, self.motors.position_rad
        ends = [joint.equilibrium(*phi, side * probe_nm) for side in (1.0, -1.0)]
        yield 0
        return np.array([[2.0 * probe_nm / (ends[0] - ends[1])]])

    def object_pose(self):
        return None
