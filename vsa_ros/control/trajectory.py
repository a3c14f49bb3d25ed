"""Trajectories of joint position and stiffness, for any description (the single joint is
one joint): checked whole, solved coupled at every sample, then sampled. No ROS.

A request (a JointTrajectory's plain values) names columns `<joint>` (position, rad) and
`<joint>_stiffness` (stiffness in `positions`, N·m/rad: the stiffness as a second, virtual
joint, as qbrobotics' VSA controllers do; the single joint's `finger_joint` and
`finger_joint_stiffness`); a joint or a stiffness it omits is held where it is.
`plan_trajectory` checks the whole request before anything moves (names, finite numbers,
strictly increasing times, positions in the joint ranges, stiffness reachable along the
path, motor speeds within the limit) and raises `TrajectoryRejected` naming point index,
field and value. A plan starts at the current desired state (no jump, its rates carried
on), interpolates every column C² (quintic Hermite, through the given velocities when
every point has them), and solves the hand at every sample (`CoupledModel.solve_samples`:
a proximal joint's reachable stiffness depends on its distal joints' along the path)
with the torque the chains' dynamics need there as a known load (feed-forward: the
links' inverse dynamics plus joint damping and dry friction, so that the equilibrium
moves with the path instead of lagging it); the motors follow with velocity feed-forward.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from vsa_ros.control.interpolation import hermite_between, QuinticPath
from vsa_ros.model.coupled import CoupledModel, JointInfeasible
from vsa_ros.model.errors import ModelError

__all__ = ['STIFFNESS_SUFFIX', 'TrajectoryRequest', 'TrajectoryRejected', 'DesiredState',
           'MotionLimits', 'Plan', 'plan_trajectory', 'path_torque',
           'check_request', 'trajectory_start']

#: A joint's stiffness column is its name with this suffix.
STIFFNESS_SUFFIX = '_stiffness'
#: Velocity scale of the smooth sign used for the dry-friction feed-forward [rad/s].
_COULOMB_SMOOTHING_RAD_S = 0.01


class TrajectoryRejected(ValueError):
    """A trajectory that will not run; names the point (or -1: the whole), field, value."""

    def __init__(self, index: int, field: str, value: object, reason: str) -> None:
        self.index, self.field, self.value, self.reason = index, field, value, reason
        where = f'point {index} ' if index >= 0 else ''
        super().__init__(f'{where}{field}={value!r}: {reason}')

    def __reduce__(self):               # pickles (from a planner's child process)
        return type(self), (self.index, self.field, self.value, self.reason)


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
    """What the joints are asked to be doing now, per joint: position [rad], stiffness
    [N·m/rad] and their rates (0 without a trajectory)."""

    position_rad: np.ndarray
    stiffness_nm_per_rad: np.ndarray
    velocity_rad_s: np.ndarray | None = None
    stiffness_rate_nm_per_rad_s: np.ndarray | None = None

    def __post_init__(self) -> None:
        q = np.atleast_1d(np.asarray(self.position_rad, float))
        set_ = object.__setattr__
        set_(self, 'position_rad', q)
        set_(self, 'stiffness_nm_per_rad', np.atleast_1d(np.asarray(self.stiffness_nm_per_rad,
                                                                    float)))
        for name in ('velocity_rad_s', 'stiffness_rate_nm_per_rad_s'):
            value = getattr(self, name)
            set_(self, name, np.zeros_like(q) if value is None
                 else np.atleast_1d(np.asarray(value, float)))


@dataclasses.dataclass(frozen=True)
class MotionLimits:
    """How a plan is sampled and fed forward (config/commander.yaml, `motion.*`; the links'
    inertias are the model's: each joint's `motion.inertia_kg_m2`)."""

    sample_dt_s: float = 0.01
    max_motor_speed_rad_s: float = 2.0
    viscous_nm_s_per_rad: float = 1.0e-3
    coulomb_nm: float = 1.0e-4
    feedforward: bool = True


def path_torque(hand: CoupledModel, limits: MotionLimits, position_rad: np.ndarray,
                velocity_rad_s: np.ndarray, acceleration_rad_s2: np.ndarray) -> np.ndarray:
    """Torque the cables must add per joint to move the fingers along the path [N·m]
    ((samples, joints); 0 when off): the chains' inverse dynamics (the description's links)
    plus joint damping and dry friction (limits'). Gravity is the solver's own term."""
    if not limits.feedforward:
        return np.zeros_like(np.asarray(position_rad, float))
    v = np.asarray(velocity_rad_s, float)
    friction = limits.viscous_nm_s_per_rad * v + \
        limits.coulomb_nm * np.tanh(v / _COULOMB_SMOOTHING_RAD_S)
    return hand.chain.inverse_dynamics(position_rad, velocity_rad_s,
                                       acceleration_rad_s2) + friction


@dataclasses.dataclass(frozen=True)
class Plan:
    """A checked trajectory sampled every `sample_dt_s` from its start (relative times).

    Attributes:
        position_rad, velocity_rad_s, stiffness_nm_per_rad, stiffness_rate,
            feedforward_torque_nm: (samples, joints).
        motor_rad, motor_rad_s: (samples, motors), in the hand's cable order.
    """

    start_s: float
    times_s: np.ndarray
    position_rad: np.ndarray
    velocity_rad_s: np.ndarray
    stiffness_nm_per_rad: np.ndarray
    stiffness_rate: np.ndarray
    feedforward_torque_nm: np.ndarray
    motor_rad: np.ndarray
    motor_rad_s: np.ndarray

    @property
    def duration_s(self) -> float:
        return float(self.times_s[-1])

    def _interp(self, t_rel: float) -> tuple[int, float, float]:
        t = min(max(t_rel, 0.0), self.duration_s)
        i = max(min(int(np.searchsorted(self.times_s, t, side='right')) - 1,
                    len(self.times_s) - 2), 0)
        h = float(self.times_s[i + 1] - self.times_s[i])
        return i, (t - float(self.times_s[i])) / h, h

    def desired(self, t_rel: float) -> DesiredState:
        """The desired state at `t_rel` s after the start (linear between samples)."""
        i, s, _ = self._interp(t_rel)

        def at(a: np.ndarray) -> np.ndarray:
            return a[i] + s * (a[i + 1] - a[i])
        return DesiredState(at(self.position_rad), at(self.stiffness_nm_per_rad),
                            at(self.velocity_rad_s), at(self.stiffness_rate))

    def motors(self, t_rel: float) -> tuple[np.ndarray, np.ndarray]:
        """(angles [rad], velocities [rad/s]) of every motor at `t_rel`: cubic Hermite
        between samples, so commands between samples stay on the path."""
        i, s, h = self._interp(t_rel)
        return hermite_between(self.motor_rad[i], self.motor_rad[i + 1], self.motor_rad_s[i],
                               self.motor_rad_s[i + 1], s, h)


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


def check_request(hand: CoupledModel, request: TrajectoryRequest) -> None:
    """What can be checked without planning: names, numbers, time order, the joint ranges
    at the points (fast: done as the message arrives).

    Raises:
        TrajectoryRejected: the first problem, with point index, field and value.
    """
    _check_points(hand, request, _columns(hand, request))


def _columns(hand: CoupledModel, request: TrajectoryRequest) -> dict[str, int]:
    names, joints = list(request.names), hand.joint_names
    known = [*joints, *(n + STIFFNESS_SUFFIX for n in joints)]
    if not names:
        raise TrajectoryRejected(-1, 'joint_names', names, f'name at least one joint '
                                 f'(e.g. {joints[0]}, {joints[0]}{STIFFNESS_SUFFIX})')
    unknown = [n for n in names if n not in known]
    if unknown:
        raise TrajectoryRejected(-1, 'joint_names', names, f'{unknown} unknown: this '
                                 f'description takes {known}')
    if len(set(names)) != len(names):
        raise TrajectoryRejected(-1, 'joint_names', names, 'a name appears twice')
    return {n: i for i, n in enumerate(names)}


def _check_points(hand: CoupledModel, request: TrajectoryRequest,
                  columns: dict[str, int]) -> None:
    n, times = len(columns), request.times_s
    if not times:
        raise TrajectoryRejected(-1, 'points', [], 'no points')
    previous = 0.0
    for i, t in enumerate(times):
        rows = {'positions': request.positions[i],
                'velocities': request.velocities[i] if request.velocities else (),
                'accelerations': request.accelerations[i] if request.accelerations else ()}
        for field, row in rows.items():
            if len(row) != n and (field == 'positions' or row):
                raise TrajectoryRejected(i, field, list(row),
                                         f'{len(row)} values for {n} joint names')
        if not (math.isfinite(t) and t > previous):
            raise TrajectoryRejected(i, 'time_from_start', t, f'must be later than '
                                     f'{previous:g} s (strictly increasing, first > 0)')
        previous = t
        for field, row in rows.items():
            for name, col in columns.items():
                if row and not math.isfinite(row[col]):
                    raise TrajectoryRejected(i, f'{field}[{name}]', row[col],
                                             'not a finite number')
        for name, col in columns.items():
            value = rows['positions'][col]
            if name.endswith(STIFFNESS_SUFFIX) and name not in hand.joint_names:
                if value <= 0.0:
                    raise TrajectoryRejected(i, f'positions[{name}]', value,
                                             'must be > 0 N*m/rad')
                continue
            limit = hand.limit_rad[hand.joint_names.index(name)]
            if abs(value) > limit:
                raise TrajectoryRejected(i, f'positions[{name}]', value,
                                         f'beyond the joint range +-{limit:.4g} rad')


def _samples(request: TrajectoryRequest, columns: dict[str, int], names: list[str],
             start: np.ndarray, start_rate: np.ndarray, times: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(value, rate, second rate) of the columns `names` at the sample times, samples ×
    names, all paths interpolated at once; a column the request omits is held."""
    shape = (times.size, len(names))
    values, rates, second = np.tile(start, (times.size, 1)), np.zeros(shape), np.zeros(shape)
    given = [j for j, n in enumerate(names) if n in columns]
    if not given:
        return values, rates, second
    cols = [columns[names[j]] for j in given]
    knots = np.concatenate([[0.0], request.times_s])
    points = np.vstack([start[given], np.asarray(request.positions, float)[:, cols]])
    rows = request.velocities
    velocities = np.vstack([start_rate[given], np.asarray(rows, float)[:, cols]]) \
        if rows and all(len(r) for r in rows) else None
    path = QuinticPath.through(knots, points, velocities, start_velocity=start_rate[given])
    values[:, given], rates[:, given], second[:, given] = path(times)
    return values, rates, second


def _solvable(hand: CoupledModel, position_rad: np.ndarray, stiffness: np.ndarray) -> bool:
    """Whether the hand can hold this still (a motion it cannot follow is too fast)."""
    try:
        hand.solve(position_rad, stiffness)
    except ModelError:
        return False
    return True


def _solve_sample(hand: CoupledModel, q: np.ndarray, k: np.ndarray, tau: np.ndarray,
                  held: np.ndarray) -> np.ndarray:
    """One sample the batch left, solved alone: a stiffness the request does not name
    (`held`) is kept inside the band the motion leaves it (as a setpoint is clamped), so
    a joint held at the edge of its band does not make the motion infeasible. `k` is
    changed in place. Raises JointInfeasible / ModelError for what the request asks."""
    setpoint, _ = hand.solve_within_reach(q, k, -tau, clampable=held)
    k[:] = setpoint.stiffness_nm_per_rad
    return setpoint.motor_rad


def _rejection(hand: CoupledModel, request: TrajectoryRequest, exc: ModelError, sample: int,
               times: np.ndarray, segment: np.ndarray, q: np.ndarray, k: np.ndarray,
               tau: np.ndarray) -> TrajectoryRejected:
    """Why sample `sample` has no answer, naming the point, field and value."""
    s, point = sample, int(segment[sample])
    if not isinstance(exc, JointInfeasible):
        return TrajectoryRejected(point, exc.field, exc.value,
                                  f'at t={times[s]:.3f} s: {exc.reason}')
    j = hand.joint_names.index(exc.joint)
    if tau[s].any() and _solvable(hand, q[s], k[s]):
        return TrajectoryRejected(
            point, 'time_from_start', request.times_s[point],
            f"too fast: at t={times[s]:.3f} s the links' dynamics need "
            f'{tau[s, j]:.3g} N*m at {exc.joint}, more than its cables can add '
            f'there ({exc.reason})')
    field = exc.joint + (STIFFNESS_SUFFIX if exc.what == 'stiffness' else '')
    value = k[s, j] if exc.what == 'stiffness' else q[s, j]
    return TrajectoryRejected(point, f'positions[{field}]', round(float(value), 6),
                              f'at t={times[s]:.3f} s on the way (q={q[s, j]:.4f} rad): '
                              f'{exc.reason}')


def plan_trajectory(hand: CoupledModel, request: TrajectoryRequest, start: DesiredState,
                    limits: MotionLimits, now_s: float) -> Plan:
    """Check `request` whole and sample it from the current desired state `start`.

    Every sample is solved in one vectorised pass (`CoupledModel.solve_samples`); the few
    it leaves are solved alone, where a stiffness the request does not name is kept in its
    band and anything else is a rejection.

    Raises:
        TrajectoryRejected: names, numbers, times, ranges, a stiffness the hand cannot
            give on the way, or a motor speed above the limit (the first problem found,
            with point index, field and value).
    """
    columns = _columns(hand, request)
    _check_points(hand, request, columns)
    duration = float(request.times_s[-1])
    count = max(int(math.ceil(duration / limits.sample_dt_s - 1e-9)), 1)
    times = np.linspace(0.0, duration, count + 1)
    names = hand.joint_names
    q, qd, qdd = _samples(request, columns, list(names), start.position_rad,
                          start.velocity_rad_s, times)
    k, kd, _ = _samples(request, columns, [n + STIFFNESS_SUFFIX for n in names],
                        start.stiffness_nm_per_rad, start.stiffness_rate_nm_per_rad_s, times)
    segment = np.minimum(np.searchsorted(np.asarray(request.times_s), times, side='left'),
                         len(request.times_s) - 1)
    outside = np.argwhere(np.abs(q) > hand.limit_rad)       # between points: an overshoot
    if outside.size:
        s, j = (int(x) for x in outside[0])
        raise TrajectoryRejected(int(segment[s]), f'positions[{names[j]}]', round(q[s, j], 6),
                                 f'the path passes the joint range +-{hand.limit_rad[j]:.4g} '
                                 f'rad at t={times[s]:.3f} s')
    held = np.array([n + STIFFNESS_SUFFIX not in columns for n in names])
    tau = path_torque(hand, limits, q, qd, qdd)
    motors = hand.solve_samples(q, k, -tau)
    for s in np.flatnonzero(np.isnan(motors).any(axis=1)):
        try:
            motors[s] = _solve_sample(hand, q[s], k[s], tau[s], held)
        except ModelError as exc:
            raise _rejection(hand, request, exc, int(s), times, segment, q, k, tau) from exc
    rates = np.gradient(motors, times, axis=0)
    speed = np.abs(rates).max(axis=1)
    if speed.max() > limits.max_motor_speed_rad_s:
        s = int(speed.argmax())
        raise TrajectoryRejected(int(segment[s]), 'time_from_start',
                                 request.times_s[int(segment[s])],
                                 f'too fast: needs a motor speed of {speed[s]:.3g} rad/s at '
                                 f't={times[s]:.3f} s, above the '
                                 f'{limits.max_motor_speed_rad_s:g} rad/s limit')
    return Plan(trajectory_start(request, duration, now_s), times, q, qd, k, kd, tau, motors,
                rates)
