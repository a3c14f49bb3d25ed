"""The commander's side of trajectories in messages: a JointTrajectory into the plain
request the core plans, a status into `trajectory_status` (kept apart from `_convert`, whose
light helpers the clients import without the planner and scipy)."""

from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from trajectory_msgs.msg import JointTrajectory

from vsa_ros.control.trajectory import TrajectoryRequest
from vsa_ros.control.trajectory_runner import TrajectoryState, TrajectoryStatus
from vsa_ros.nodes._convert import stamp_s

__all__ = ['STATUS_LEVEL', 'trajectory_request', 'trajectory_status_message']


def trajectory_request(msg: JointTrajectory) -> TrajectoryRequest:
    """The plain values of a JointTrajectory; a zero header stamp means "on receipt"."""
    stamp = stamp_s(msg.header.stamp)
    return TrajectoryRequest(
        tuple(msg.joint_names),
        tuple(stamp_s(p.time_from_start) for p in msg.points),
        tuple(tuple(p.positions) for p in msg.points),
        tuple(tuple(p.velocities) for p in msg.points),
        tuple(tuple(p.accelerations) for p in msg.points),
        start_s=stamp if stamp > 0.0 else None)


#: trajectory_status levels: rejected WARN, aborted ERROR, the rest OK.
STATUS_LEVEL = {TrajectoryState.REJECTED: 1, TrajectoryState.ABORTED: 2}


def trajectory_status_message(update: TrajectoryStatus, hardware_id: str,
                              stamp_s: float | None = None) -> DiagnosticStatus:
    """One trajectory_status message (msg_docs/joint_trajectory.md): `<id> <state>: <reason>`,
    values id, state, stamp_s (the commander's clock when it changed: sim time on a
    simulated joint) and, for a rejection, point, field, value."""
    values = {'id': update.trajectory_id, 'state': update.state.value}
    if stamp_s is not None:
        values['stamp_s'] = f'{stamp_s:.6f}'
    if update.state is TrajectoryState.REJECTED and update.field:
        values.update(point=update.index, field=update.field, value=update.value)
    return DiagnosticStatus(
        level=bytes([STATUS_LEVEL.get(update.state, 0)]), name='joint_trajectory',
        message=f'{update.trajectory_id} {update.state.value}'
        + (f': {update.reason}' if update.reason else ''), hardware_id=hardware_id,
        values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
