"""Trajectories of joint position and stiffness: checked whole, planned, then sampled.

A request names `finger_joint` (position, rad) and/or `finger_joint_stiffness` (stiffness
in `positions`, N·m/rad: the stiffness as a second, virtual joint, as qbrobotics' VSA
controllers do); an omitted one is held at its current value. `plan_trajectory` checks the
whole request before anything moves (names, finite numbers, strictly increasing times,
positions in the joint range, stiffness reachable along the path, motor speeds within the
limit) and raises `TrajectoryRejected` naming point index, field and value. A plan starts
at the current desired state (no jump), interpolates both joints C² (quintic Hermite), and
samples them at the commander rate; every sample goes through the inverse model with the
torque the link dynamics need (inertia, damping, dry friction: the equilibrium moves with
the path instead of lagging it) and carries the motor velocities the path needs. No ROS.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from vsa_ros.control.interpolation import hermite_between, QuinticPath
from vsa_ros.model.antagonistic import AntagonisticJoint
from vsa_ros.model.errors import InfeasibleRequest, ModelError
from vsa_ros.model.solver import solve_setpoints

__all__ = ['POSITION_JOINT', 'STIFFNESS_JOINT', 'TrajectoryRequest', 'TrajectoryRejected',
           'DesiredState', 'MotionLimits', 'Plan', 'plan_trajectory', 'feedforward_torque',
           'check_request', 'trajectory_start']

POSITION_JOINT, STIFFNESS_JOINT = 'finger_joint', 'finger_joint_stiffness'
KNOWN_JOINTS = (POSITION_JOINT, STIFFNESS_JOINT)
#: Velocity scale of the smooth sign used for the dry-friction feed-forward [rad/s].
_COULOMB_SMOOTHING_RAD_S = 0.01


class TrajectoryRejected(ValueError):
    """A trajectory that will not run; names the point (or -1: the whole), field, value."""

    def __init__(self, index: int, field: str, value: object, reason: str) -> None:
        self.index, self.field, self.value, self.reason = index, field, value, reason
        where = f'point {index} ' if index >= 0 else ''
        super().__init__(f'{where}{field}={value!r}: {reason}')


@dataclasses.dataclass(frozen=True)
class TrajectoryRequest:
    """A trajectory as received (plain values of a trajectory_msgs/JointTrajectory).

    Attributes:
        names: joint names of the columns.
        times_s: time_from_start of each point [s].
        positions: per point, one value per name.
        velocities: per point, () or one value per name.
        accelerations: per point, () or one value per name (checked, not used).
        start_s: when to start on the commander's clock [s] (the header stamp); None =
            as soon as it is accepted (`trajectory_start`).
    """

    names: tuple[str, ...]
    times_s: tuple[float, ...]
    positions: tuple[tuple[float, ...], ...]
    velocities: tuple[tuple[float, ...], ...] = ()
    accelerations: tuple[tuple[float, ...], ...] = ()
    start_s: float | None = None


@dataclasses.dataclass(frozen=True)
class DesiredState:
    """What the joint is asked to be doing now (position rad, stiffness N·m/rad, rates)."""

    position_rad: float
    stiffness_nm_per_rad: float
    velocity_rad_s: float = 0.0
    stiffness_rate_nm_per_rad_s: float = 0.0


@dataclasses.dataclass(frozen=True)
class MotionLimits:
    """How a plan is sampled and fed forward (config/commander.yaml, `motion.*`)."""

    sample_dt_s: float = 0.01
    max_motor_speed_rad_s: float = 2.0
    inertia_kg_m2: float = 2.0e-5
    viscous_nm_s_per_rad: float = 1.0e-3
    coulomb_nm: float = 1.0e-4
    feedforward: bool = True


def feedforward_torque(limits: MotionLimits, velocity_rad_s: np.ndarray,
                       acceleration_rad_s2: np.ndarray) -> np.ndarray:
    """Torque the cables must add to move the link along the path [N·m] (0 when off):
    I·q̈ + b·q̇ + dry friction (a smoothed sign). Gravity is the solver's own term."""
    if not limits.feedforward:
        return np.zeros_like(np.asarray(velocity_rad_s, float))
    v = np.asarray(velocity_rad_s, float)
    return limits.inertia_kg_m2 * np.asarray(acceleration_rad_s2, float) + \
        limits.viscous_nm_s_per_rad * v + \
        limits.coulomb_nm * np.tanh(v / _COULOMB_SMOOTHING_RAD_S)


@dataclasses.dataclass(frozen=True)
class Plan:
    """A checked trajectory sampled every `sample_dt_s` from its start (relative times)."""

    start_s: float
    times_s: np.ndarray
    position_rad: np.ndarray
    velocity_rad_s: np.ndarray
    stiffness_nm_per_rad: np.ndarray
    stiffness_rate: np.ndarray
    feedforward_torque_nm: np.ndarray
    motor_rad: np.ndarray          # (samples, 2): upper, lower
    motor_rad_s: np.ndarray        # (samples, 2)

    @property
    def duration_s(self) -> float:
        return float(self.times_s[-1])

    def _interp(self, t_rel: float) -> tuple[int, float]:
        t = min(max(t_rel, 0.0), self.duration_s)
        i = min(int(np.searchsorted(self.times_s, t, side='right')) - 1, len(self.times_s) - 2)
        i = max(i, 0)
        h = float(self.times_s[i + 1] - self.times_s[i]) if len(self.times_s) > 1 else 1.0
        return i, (t - float(self.times_s[i])) / h

    def desired(self, t_rel: float) -> DesiredState:
        """The desired state at `t_rel` s after the start (linear between samples)."""
        if len(self.times_s) == 1:
            return DesiredState(float(self.position_rad[0]), float(self.stiffness_nm_per_rad[0]))
        i, s = self._interp(t_rel)

        def at(a: np.ndarray) -> float:
            return float(a[i] + s * (a[i + 1] - a[i]))
        return DesiredState(at(self.position_rad), at(self.stiffness_nm_per_rad),
                            at(self.velocity_rad_s), at(self.stiffness_rate))

    def motors(self, t_rel: float) -> tuple[tuple[float, float], tuple[float, float]]:
        """((φ_u, φ_l) [rad], (ω_u, ω_l) [rad/s]) at `t_rel`: cubic Hermite between samples,
        so commands between samples stay on the path."""
        if len(self.times_s) == 1:
            return tuple(self.motor_rad[0]), (0.0, 0.0)
        i, s = self._interp(t_rel)
        h = float(self.times_s[i + 1] - self.times_s[i])
        pos, vel = hermite_between(self.motor_rad[i], self.motor_rad[i + 1],
                                   self.motor_rad_s[i], self.motor_rad_s[i + 1], s, h)
        return (float(pos[0]), float(pos[1])), (float(vel[0]), float(vel[1]))


def trajectory_start(request: TrajectoryRequest, duration_s: float, now_s: float) -> float:
    """When an accepted trajectory starts on the commander's clock [s], as
    JointTrajectoryController has it: a zero stamp (None) now, when it is accepted (after
    its check and plan, so nothing of it is cut); a stamp in the future then; one in the
    past is sampled from now on, the points already due passed over.

    Raises:
        TrajectoryRejected: field ``header.stamp``, a stamp so old that the whole
            trajectory would be over by now.
    """
    if request.start_s is None:
        return now_s
    if request.start_s + duration_s < now_s:
        raise TrajectoryRejected(-1, 'header.stamp', round(request.start_s, 6),
                                 f'the whole trajectory ({duration_s:.3g} s) would be over by '
                                 f"now ({now_s:.3f} s on the commander's clock)")
    return request.start_s


def check_request(joint: AntagonisticJoint, request: TrajectoryRequest) -> None:
    """What can be checked without planning: names, numbers, time order, the joint range
    at the points (fast: done as the message arrives).

    Raises:
        TrajectoryRejected: the first problem, with point index, field and value.
    """
    _check_points(joint, request, _columns(request))


def _columns(request: TrajectoryRequest) -> dict[str, int]:
    names = list(request.names)
    if not names:
        raise TrajectoryRejected(-1, 'joint_names', names, f'name at least one of '
                                 f'{list(KNOWN_JOINTS)}')
    unknown = [n for n in names if n not in KNOWN_JOINTS]
    if unknown:
        raise TrajectoryRejected(-1, 'joint_names', names, f'{unknown} unknown: this joint '
                                 f'takes {list(KNOWN_JOINTS)}')
    if len(set(names)) != len(names):
        raise TrajectoryRejected(-1, 'joint_names', names, 'a name appears twice')
    return {n: names.index(n) for n in names}


def _check_points(joint: AntagonisticJoint, request: TrajectoryRequest,
                  columns: dict[str, int]) -> None:
    n, times = len(request.names), request.times_s
    if not times:
        raise TrajectoryRejected(-1, 'points', [], 'no points')
    previous = 0.0
    for i, t in enumerate(times):
        if len(request.positions[i]) != n:
            raise TrajectoryRejected(i, 'positions', list(request.positions[i]),
                                     f'{len(request.positions[i])} values for {n} joint names')
        for field, rows in (('velocities', request.velocities),
                            ('accelerations', request.accelerations)):
            if rows and len(rows[i]) not in (0, n):
                raise TrajectoryRejected(i, field, list(rows[i]),
                                         f'{len(rows[i])} values for {n} joint names')
        if not math.isfinite(t):
            raise TrajectoryRejected(i, 'time_from_start', t, 'not a finite number')
        if t <= previous:
            raise TrajectoryRejected(i, 'time_from_start', t, f'must be later than '
                                     f'{previous:g} s (strictly increasing, first > 0)')
        previous = t
        for field, rows in (('positions', request.positions),
                            ('velocities', request.velocities),
                            ('accelerations', request.accelerations)):
            row = rows[i] if rows else ()
            for name, col in columns.items():
                if row and not math.isfinite(row[col]):
                    raise TrajectoryRejected(i, f'{field}[{name}]', row[col],
                                             'not a finite number')
        row = request.positions[i]
        if POSITION_JOINT in columns:
            q = row[columns[POSITION_JOINT]]
            if abs(q) > joint.joint_limit_rad:
                raise TrajectoryRejected(i, f'positions[{POSITION_JOINT}]', q, f'beyond the '
                                         f'joint range +-{joint.joint_limit_rad:.4g} rad')
        if STIFFNESS_JOINT in columns:
            k = row[columns[STIFFNESS_JOINT]]
            if k <= 0.0:
                raise TrajectoryRejected(i, f'positions[{STIFFNESS_JOINT}]', k,
                                         'must be > 0 N*m/rad')


def _path(request: TrajectoryRequest, columns: dict[str, int], name: str, start: float,
          start_rate: float) -> QuinticPath:
    times = np.concatenate([[0.0], request.times_s])
    if name not in columns:
        return QuinticPath.through([0.0, times[-1]], [start, start], [0.0, 0.0])
    col = columns[name]
    values = np.concatenate([[start], [row[col] for row in request.positions]])
    rows = request.velocities
    given = rows and all(len(r) for r in rows)
    velocities = np.concatenate([[start_rate], [r[col] for r in rows]]) if given else None
    return QuinticPath.through(times, values, velocities, start_velocity=start_rate)


def _segment(request: TrajectoryRequest, t_rel: float) -> int:
    """The point a sample at `t_rel` travels toward (index of the segment's end)."""
    return min(int(np.searchsorted(np.asarray(request.times_s), t_rel, side='left')),
               len(request.times_s) - 1)


def plan_trajectory(joint: AntagonisticJoint, request: TrajectoryRequest,
                    start: DesiredState, limits: MotionLimits, now_s: float) -> Plan:
    """Check `request` whole and sample it from `start`.

    Raises:
        TrajectoryRejected: names, numbers, times, range, reachable stiffness or motor
            speed (the first problem found, with point index, field and value).
    """
    columns = _columns(request)
    _check_points(joint, request, columns)
    q_path = _path(request, columns, POSITION_JOINT, start.position_rad, start.velocity_rad_s)
    k_path = _path(request, columns, STIFFNESS_JOINT, start.stiffness_nm_per_rad,
                   start.stiffness_rate_nm_per_rad_s)
    duration = float(request.times_s[-1])
    count = max(int(math.ceil(duration / limits.sample_dt_s - 1e-9)), 1)
    times = np.linspace(0.0, duration, count + 1)
    q, qd, qdd = q_path(times)
    k, kd, _ = k_path(times)
    _check_range(joint, request, times, q)
    tau = feedforward_torque(limits, qd, qdd)
    # The solve is the reachability check: a sample outside the stiffness band (which
    # depends on q and on the torque the path needs) has no answer, and says so.
    try:
        solved = solve_setpoints(joint, k, q, external_torque_nm=-tau)
    except (InfeasibleRequest, ModelError) as exc:
        bad = getattr(exc, 'index', 0)
        raise TrajectoryRejected(_segment(request, times[bad]), f'positions[{STIFFNESS_JOINT}]',
                                 round(float(k[bad]), 6), f'at t={times[bad]:.3f} s on the '
                                 f'way (q={q[bad]:.4f} rad): {exc.reason}') from exc
    motors = np.column_stack([solved.motor_upper_rad, solved.motor_lower_rad])
    rates = np.gradient(motors, times, axis=0) if len(times) > 1 else np.zeros_like(motors)
    speed = np.abs(rates).max(axis=1)
    if speed.max() > limits.max_motor_speed_rad_s:
        i = int(speed.argmax())
        raise TrajectoryRejected(_segment(request, times[i]), 'time_from_start',
                                 request.times_s[_segment(request, times[i])],
                                 f'too fast: needs a motor speed of {speed[i]:.3g} rad/s at '
                                 f't={times[i]:.3f} s, above the '
                                 f'{limits.max_motor_speed_rad_s:g} rad/s limit')
    return Plan(trajectory_start(request, duration, now_s), times, q, qd, k, kd, tau, motors,
                rates)


def _check_range(joint: AntagonisticJoint, request: TrajectoryRequest, times: np.ndarray,
                 q: np.ndarray) -> None:
    """Between points: the interpolation may overshoot the joint range."""
    outside = np.flatnonzero(np.abs(q) > joint.joint_limit_rad)
    if outside.size:
        i = int(outside[0])
        raise TrajectoryRejected(_segment(request, times[i]), f'positions[{POSITION_JOINT}]',
                                 round(float(q[i]), 6), f'the path passes the joint range '
                                 f'+-{joint.joint_limit_rad:.4g} rad at t={times[i]:.3f} s')
