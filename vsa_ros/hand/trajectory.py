"""Hand trajectories: every joint's position and stiffness along one time line, checked
whole, solved coupled at every sample. No ROS.

A request (`vsa_ros.control.trajectory.TrajectoryRequest`, i.e. a JointTrajectory) names
columns `<joint>` (position, rad) and `<joint>_stiffness` (stiffness in `positions`,
N·m/rad), as the single joint's `finger_joint` / `finger_joint_stiffness`; a joint or a
stiffness it omits is held where it is. Each column is interpolated C² (quintic Hermite)
from the current desired state, the hand is solved at every sample (the coupled inverse:
a proximal joint's reachable stiffness depends on its distal joints' along the path) with
the torque the chain's dynamics need there as a known load (feed-forward: the links'
inverse dynamics, exact for the planar chains, plus joint damping and dry friction), and
the motors follow the samples with velocity feed-forward. The first problem found rejects
the whole request (`TrajectoryRejected`, as the single joint's), naming the point, the field
and the value.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from vsa_ros.control.interpolation import hermite_between, QuinticPath
from vsa_ros.control.trajectory import (
    feedforward_torque,
    MotionLimits,
    trajectory_start,
    TrajectoryRejected,
    TrajectoryRequest,
)
from vsa_ros.hand.coupled import CoupledHand, HandInfeasible
from vsa_ros.model.errors import ModelError

__all__ = ['HandPlan', 'plan_hand_trajectory', 'check_hand_request', 'hand_feedforward_torque',
           'STIFFNESS_SUFFIX']

STIFFNESS_SUFFIX = '_stiffness'


@dataclasses.dataclass(frozen=True)
class HandPlan:
    """A checked hand trajectory sampled from its start (relative times).

    Attributes:
        position_rad, stiffness_nm_per_rad, feedforward_torque_nm: (samples, joints).
        motor_rad, motor_rad_s: (samples, motors).
    """

    start_s: float
    times_s: np.ndarray
    position_rad: np.ndarray
    stiffness_nm_per_rad: np.ndarray
    motor_rad: np.ndarray
    motor_rad_s: np.ndarray
    feedforward_torque_nm: np.ndarray

    @property
    def duration_s(self) -> float:
        return float(self.times_s[-1])

    def _interp(self, t_rel: float) -> tuple[int, float, float]:
        t = min(max(t_rel, 0.0), self.duration_s)
        i = max(min(int(np.searchsorted(self.times_s, t, side='right')) - 1,
                    len(self.times_s) - 2), 0)
        h = float(self.times_s[i + 1] - self.times_s[i])
        return i, (t - float(self.times_s[i])) / h, h

    def desired(self, t_rel: float) -> tuple[np.ndarray, np.ndarray]:
        """(positions, stiffnesses) at `t_rel` s after the start (linear between samples)."""
        i, s, _ = self._interp(t_rel)
        q, k = self.position_rad, self.stiffness_nm_per_rad
        return q[i] + s * (q[i + 1] - q[i]), k[i] + s * (k[i + 1] - k[i])

    def rates(self, t_rel: float) -> tuple[np.ndarray, np.ndarray]:
        """(position, stiffness) rates at `t_rel` (of the segment between samples; 0 once
        the plan is done)."""
        if t_rel >= self.duration_s:
            zero = np.zeros(self.position_rad.shape[1])
            return zero, zero.copy()
        i, _, h = self._interp(t_rel)
        q, k = self.position_rad, self.stiffness_nm_per_rad
        return (q[i + 1] - q[i]) / h, (k[i + 1] - k[i]) / h

    def motors(self, t_rel: float) -> tuple[np.ndarray, np.ndarray]:
        """(angles [rad], velocities [rad/s]) of every motor: cubic Hermite between samples."""
        i, s, h = self._interp(t_rel)
        return hermite_between(self.motor_rad[i], self.motor_rad[i + 1], self.motor_rad_s[i],
                               self.motor_rad_s[i + 1], s, h)


def _columns(hand: CoupledHand, request: TrajectoryRequest) -> dict[str, int]:
    names = list(request.names)
    known = set(hand.joint_names) | {n + STIFFNESS_SUFFIX for n in hand.joint_names}
    if not names:
        raise TrajectoryRejected(-1, 'joint_names', names, 'name at least one joint '
                                     f'(e.g. {hand.joint_names[0]}, '
                                     f'{hand.joint_names[0]}{STIFFNESS_SUFFIX})')
    unknown = [n for n in names if n not in known]
    if unknown:
        raise TrajectoryRejected(-1, 'joint_names', names, f'{unknown} unknown: the '
                                     f'hand has {hand.joint_names} (and their '
                                     f'{STIFFNESS_SUFFIX})')
    if len(set(names)) != len(names):
        raise TrajectoryRejected(-1, 'joint_names', names, 'a name repeats')
    return {n: i for i, n in enumerate(names)}


def _check_points(hand: CoupledHand, request: TrajectoryRequest,
                  columns: dict[str, int]) -> None:
    if not request.times_s:
        raise TrajectoryRejected(-1, 'points', 0, 'no points')
    last = 0.0
    for i, (t, row) in enumerate(zip(request.times_s, request.positions, strict=True)):
        if not (math.isfinite(t) and t > last):
            raise TrajectoryRejected(i, 'time_from_start', t, 'times must rise strictly '
                                         f'from 0 (previous {last:g} s)')
        last = t
        if len(row) != len(columns):
            raise TrajectoryRejected(i, 'positions', len(row),
                                         f'{len(columns)} joint names: lengths differ')
        for name, c in columns.items():
            value = row[c]
            if not math.isfinite(value):
                raise TrajectoryRejected(i, f'positions[{name}]', value,
                                             'not a finite number')
            if name.endswith(STIFFNESS_SUFFIX):
                if value <= 0.0:
                    raise TrajectoryRejected(i, f'positions[{name}]', value,
                                                 'a stiffness must be > 0 N*m/rad')
            else:
                limit = hand.limit_rad[hand.joint_names.index(name)]
                if abs(value) > limit:
                    raise TrajectoryRejected(i, f'positions[{name}]', value, f'beyond '
                                                 f'the joint range +-{limit:.4g} rad')


def _samples(request: TrajectoryRequest, columns: dict[str, int], name: str,
             start: float, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(value, rate, second rate) of one column at the sample times."""
    if name not in columns:
        return np.full(times.size, start), np.zeros(times.size), np.zeros(times.size)
    knots = np.concatenate([[0.0], request.times_s])
    values = np.concatenate([[start], [row[columns[name]] for row in request.positions]])
    return QuinticPath.through(knots, values)(times)


def hand_feedforward_torque(hand: CoupledHand, limits: MotionLimits, position_rad: np.ndarray,
                            velocity_rad_s: np.ndarray, acceleration_rad_s2: np.ndarray
                            ) -> np.ndarray:
    """Torque the cables must add per joint to move the fingers along the path [N·m]
    ((samples, joints); 0 when off): the chains' inverse dynamics (links from hand.yaml)
    plus joint damping and dry friction (limits'). Gravity is the solver's own term."""
    if not limits.feedforward:
        return np.zeros_like(np.asarray(position_rad, float))
    friction = feedforward_torque(dataclasses.replace(limits, inertia_kg_m2=0.0),
                                  velocity_rad_s, acceleration_rad_s2)
    return hand.chain.inverse_dynamics(position_rad, velocity_rad_s,
                                       acceleration_rad_s2) + friction


def check_hand_request(hand: CoupledHand, request: TrajectoryRequest) -> None:
    """What can be checked without planning: names, numbers, time order, the joint ranges
    at the points (fast: done as the message arrives).

    Raises:
        TrajectoryRejected: the first problem, with point index, field and value.
    """
    _check_points(hand, request, _columns(hand, request))


def _solvable(hand: CoupledHand, position_rad: np.ndarray, stiffness: np.ndarray) -> bool:
    """Whether the hand can hold this still (a motion it cannot follow is too fast)."""
    try:
        hand.solve(position_rad, stiffness)
    except (HandInfeasible, ModelError):
        return False
    return True


def _solve_sample(hand: CoupledHand, q: np.ndarray, k: np.ndarray, tau: np.ndarray,
                  held: np.ndarray) -> np.ndarray:
    """One sample the batch left, solved alone: a stiffness the request does not name
    (`held`) is kept inside the band the motion leaves it (as a setpoint is clamped), so
    a joint held at the edge of its band does not make the motion infeasible. `k` is
    changed in place. Raises HandInfeasible / ModelError for what the request asks."""
    for _ in range(2 * hand.size + 1):
        try:
            return hand.solve(q, k, external_torque_nm=-tau).motor_rad
        except HandInfeasible as exc:
            j = hand.joint_names.index(exc.joint)
            if exc.what != 'stiffness' or exc.reachable is None or not held[j]:
                raise
            low, high = exc.reachable      # onto the edge itself: the column stays continuous
            k[j] = min(max(k[j], low * (1 + 1e-9)), high * (1 - 1e-9))
    return hand.solve(q, k, external_torque_nm=-tau).motor_rad


def _rejection(hand: CoupledHand, request: TrajectoryRequest, exc: ModelError, sample: int,
               times: np.ndarray, segment: np.ndarray, q: np.ndarray, k: np.ndarray,
               tau: np.ndarray) -> TrajectoryRejected:
    """Why sample `sample` has no answer, naming the point, field and value."""
    names = hand.joint_names
    s, point = sample, int(segment[sample])
    if not isinstance(exc, HandInfeasible):
        return TrajectoryRejected(point, exc.field, exc.value,
                                  f'at t={times[s]:.3f} s: {exc.reason}')
    j = names.index(exc.joint)
    if tau[s].any() and _solvable(hand, q[s], k[s]):
        return TrajectoryRejected(
            point, 'time_from_start', request.times_s[point],
            f"too fast: at t={times[s]:.3f} s the fingers' dynamics need "
            f'{tau[s, j]:.3g} N*m at {exc.joint}, more than its cables can add '
            f'there ({exc.reason})')
    field = exc.joint + (STIFFNESS_SUFFIX if exc.what == 'stiffness' else '')
    value = k[s, j] if exc.what == 'stiffness' else q[s, j]
    return TrajectoryRejected(point, f'positions[{field}]', round(float(value), 6),
                              f'at t={times[s]:.3f} s on the way: {exc.reason}')


def plan_hand_trajectory(hand: CoupledHand, request: TrajectoryRequest,
                         start_position_rad: np.ndarray, start_stiffness_nm_per_rad: np.ndarray,
                         limits: MotionLimits, now_s: float) -> HandPlan:
    """Check `request` whole and sample it from the current desired state.

    Every sample is solved in one vectorised pass (`CoupledHand.solve_samples`); the few
    it leaves are solved alone, where a stiffness the request does not name is kept in its
    band and anything else is a rejection.

    Raises:
        TrajectoryRejected: names, numbers, times, ranges, a stiffness the coupled hand
            cannot give on the way, or a motor speed above the limit.
    """
    columns = _columns(hand, request)
    _check_points(hand, request, columns)
    duration = float(request.times_s[-1])
    count = max(int(math.ceil(duration / limits.sample_dt_s - 1e-9)), 1)
    times = np.linspace(0.0, duration, count + 1)
    names = hand.joint_names
    q, qd, qdd = (np.column_stack(c) for c in zip(*(
        _samples(request, columns, n, start_position_rad[j], times)
        for j, n in enumerate(names)), strict=True))
    k = np.column_stack([_samples(request, columns, n + STIFFNESS_SUFFIX,
                                  start_stiffness_nm_per_rad[j], times)[0]
                         for j, n in enumerate(names)])
    held = np.array([n + STIFFNESS_SUFFIX not in columns for n in names])
    tau = hand_feedforward_torque(hand, limits, q, qd, qdd)
    segment = np.minimum(np.searchsorted(np.asarray(request.times_s), times, side='left'),
                         len(request.times_s) - 1)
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
                                     f'too fast: needs a motor speed of {speed[s]:.3g} rad/s '
                                     f'at t={times[s]:.3f} s, above the '
                                     f'{limits.max_motor_speed_rad_s:g} rad/s limit')
    return HandPlan(trajectory_start(request, duration, now_s), times, q, k, motors, rates,
                    tau)
