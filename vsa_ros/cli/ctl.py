"""``vsa-ctl``: command and watch a joint from the venv, no ROS install needed.

    vsa-ctl set [--stiffness K] [--position Q]   both at once as one change
                [--joint NAME]                   a joint of the hand (--namespace hand)
    vsa-ctl trajectory FILE.csv                  time_s, position_rad, stiffness_nm_per_rad
                                                 (or <joint>.position_rad ... per joint)
    vsa-ctl watch [--count N]                    live table; Ctrl-C ends
    vsa-ctl status                               the /diagnostics summary
    vsa-ctl clear-faults                         commander (and drives, if there are)
    vsa-ctl record pause|resume|split            the recorder's services

``set`` sends a one-point ``joint_trajectory`` (the stiffness as the virtual joint
``finger_joint_stiffness``), so a new stiffness and position change together, never the
stiffness at the old position first; its duration is the shortest of 0.5, 1, 2, 4, 8 s
that the motors can follow (or ``--duration``). With ``--joint index_pip`` the columns are
that joint's (``index_pip``, ``index_pip_stiffness``): the hand's commander takes the same
trajectory, solves it coupled and answers on the same trajectory_status; ``status``,
``clear-faults`` and ``record`` need nothing else for the hand.

``--description joint|finger|hand|FILE`` (before the command) drives the nodes of that
description (``vsa-bringup DESCRIPTION ...``): its namespace is the default, ``--joint``
must be one of its joints (the default when it has one only), trajectory columns are per
joint (``finger_mcp.position_rad``), and ``watch`` shows every joint and finger.

Exit codes: 0 done; 1 rejected or failed (the node's reason is printed); 2 bad arguments
or file; 3 no answer (the joint or the service is not there). ``status``: 0 all OK,
1 a warning, 2 an error, 3 no diagnostics at all.
"""

from __future__ import annotations

import argparse
import os
import sys
import threading
import time

__all__ = ['main']

OK, REJECTED, USAGE, NO_ANSWER = 0, 1, 2, 3
DURATIONS_S = (0.5, 1.0, 2.0, 4.0, 8.0)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='vsa-ctl', description=__doc__.split('\n')[0])
    parser.add_argument('--namespace', help="the joint's (vsa), or the description's")
    parser.add_argument('--description', help='joint, finger, hand or a description file: '
                        "its nodes (vsa-bringup DESCRIPTION); default: the single joint's")
    parser.add_argument('--timeout', type=float, default=10.0,
                        help='how long to wait for the joint to answer [s]')
    sub = parser.add_subparsers(dest='command', required=True)
    st = sub.add_parser('set', help='stiffness and/or position, as one change')
    st.add_argument('--stiffness', type=float, help='N*m/rad')
    st.add_argument('--position', type=float, help='rad')
    st.add_argument('--duration', type=float, help='s (default: the shortest that fits)')
    st.add_argument('--joint', help="which joint (the hand's: index_mcp ...; default "
                    "finger_joint, or the description's only joint)")
    st.add_argument('--no-wait', action='store_true', help='return once accepted')
    tr = sub.add_parser('trajectory', help='run a trajectory from a CSV file')
    tr.add_argument('file')
    tr.add_argument('--no-wait', action='store_true', help='return once accepted')
    wa = sub.add_parser('watch', help='live table of the joint')
    wa.add_argument('--count', type=int, default=0, help='refreshes, then stop (0: until Ctrl-C)')
    wa.add_argument('--period', type=float, default=0.5, help='refresh period [s]')
    sub.add_parser('status', help='the /diagnostics summary')
    sub.add_parser('clear-faults', help="clear the commander's (and drives') faults")
    rec = sub.add_parser('record', help='pause, resume or split the recording')
    rec.add_argument('action', choices=('pause', 'resume', 'split'))
    return parser


class _Client:
    """A JointClient spinning in a thread, plus what vsa-ctl looks at."""

    def __init__(self, namespace: str, description=None) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64

        from vsa_ros.cli.joint_client import JointClient
        from vsa_ros.nodes._convert import joint_positions, MalformedMessage
        self.rclpy = rclpy
        rclpy.init()
        self.namespace = '/' + namespace.strip('/')
        self.node = JointClient(self.namespace, name=f'vsa_ctl_{os.getpid()}')
        self.lock = threading.Lock()
        self.diagnostics: dict[str, tuple[int, str, dict]] = {}
        self.angles: dict[str, float] = {}

        def keep_angles(msg, names):
            try:
                values = joint_positions(msg, names)
            except MalformedMessage:
                return
            with self.lock:
                self.angles.update(values)
        self.description = description
        pots = description.pot_channels if description else \
            ('lever_upper', 'lever_lower', 'finger_joint')
        motors = description.cable_names if description else ('motor_upper', 'motor_lower')
        self.node.create_subscription(JointState, 'joint_states',
                                      lambda m: keep_angles(m, pots), 10)
        self.node.create_subscription(JointState, 'motor_states',
                                      lambda m: keep_angles(m, motors), 10)
        self.estimates: dict[tuple[str, str], float] = {}
        for joint in description.joint_names if description else ():
            for kind in ('stiffness_estimate', 'torque_estimate'):
                self.node.create_subscription(
                    Float64, description.joint_topic(joint, kind),
                    lambda m, key=(joint, kind): self.estimates.__setitem__(key, m.data), 10)
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics, 50)
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self._closing = False
        self._spin = threading.Thread(target=self._spin_until_shutdown, daemon=True)
        self._spin.start()

    def _spin_until_shutdown(self) -> None:
        from rclpy.executors import ExternalShutdownException
        try:
            self.executor.spin()
        except (ExternalShutdownException, KeyboardInterrupt):
            pass
        except AttributeError:
            # rclpy 7.1's Executor.shutdown() drops its guard condition under a callback in
            # flight ('NoneType' object has no attribute 'trigger'): harmless when closing.
            if not self._closing:
                raise

    def _on_diagnostics(self, msg) -> None:
        with self.lock:
            for s in msg.status:
                if s.name.startswith(self.namespace + '/') or s.name == self.namespace:
                    self.diagnostics[s.name] = (s.level[0] if isinstance(s.level, bytes)
                                                else int(s.level), s.message,
                                                {kv.key: kv.value for kv in s.values})

    def call(self, service_type, name: str, request, timeout: float):
        client = self.node.create_client(service_type, name)
        if not client.wait_for_service(timeout_sec=timeout):
            return None
        future = client.call_async(request)
        deadline = time.monotonic() + timeout
        while not future.done() and time.monotonic() < deadline:
            time.sleep(0.01)
        return future.result() if future.done() else None

    def close(self) -> None:
        """Stop spinning and wait for it, then tear down (a spin thread still inside rcl at
        interpreter exit aborts the process)."""
        self._closing = True
        self.executor.shutdown()
        self._spin.join(timeout=5.0)
        self.node.destroy_node()
        self.rclpy.try_shutdown()


def _send_trajectory(c: _Client, times, columns, velocities, timeout: float,
                     wait: bool) -> tuple[int, str]:
    """(exit code, message) of one trajectory: accepted/succeeded, or the node's reason."""
    node = c.node
    if not node.wait_until(lambda: node.trajectories.get_subscription_count() > 0, timeout):
        return NO_ANSWER, f'no commander is listening on {c.namespace}/joint_trajectory'
    final = frozenset({'succeeded', 'rejected', 'aborted', 'preempted'} if wait else
                      {'accepted', 'rejected'})
    tid, states, message = node.run_trajectory(times, columns, velocities,
                                               timeout_s=timeout, until=final)
    if tid is None:
        return NO_ANSWER, message
    if 'rejected' in states or 'aborted' in states or 'preempted' in states:
        return REJECTED, message
    if not final & set(states):
        return NO_ANSWER, f'trajectory {tid}: no end seen ({states})'
    return OK, message


def _usage_error(args, description) -> str:
    """What is wrong with the arguments of `set` / `trajectory`, before any ROS is started
    ('' for nothing); sets ``args.joint`` and ``args.trajectory`` for them."""
    from vsa_ros.client.trajectory_csv import read_trajectory_csv, TrajectoryFileError
    names = description.joint_names if description else None
    only = names[0] if names and len(names) == 1 else 'finger_joint'
    if args.command == 'set':
        if args.stiffness is None and args.position is None:
            return 'give --stiffness and/or --position'
        args.joint = args.joint or (only if names is None or len(names) == 1 else '')
        if not args.joint:
            return f'give --joint, one of {names}'
        if names is not None and args.joint not in names:
            return f'--joint {args.joint}: not a joint of {description.source} ({names})'
    if args.command == 'trajectory':
        try:
            args.trajectory = read_trajectory_csv(args.file, names, only)
        except TrajectoryFileError as exc:
            return str(exc)
    return ''


def _set(c: _Client, args) -> tuple[int, str]:
    columns = {}
    if args.position is not None:
        columns[args.joint] = [args.position]
    if args.stiffness is not None:
        columns[f'{args.joint}_stiffness'] = [args.stiffness]
    durations = (args.duration,) if args.duration else DURATIONS_S
    code, message = NO_ANSWER, ''
    for duration in durations:
        code, message = _send_trajectory(c, [duration], columns, None, args.timeout,
                                         not args.no_wait)
        if code != REJECTED or 'too fast' not in message:
            break
    return code, message


def _trajectory(c: _Client, args) -> tuple[int, str]:
    traj = args.trajectory
    return _send_trajectory(c, traj.times_s, traj.positions, traj.velocities, args.timeout,
                            not args.no_wait)


def _values(c: _Client) -> dict[str, object]:
    node = c.node
    with c.lock:
        values: dict[str, object] = dict(c.angles)
        commander = c.diagnostics.get(f'{c.namespace}/commander')
    if commander is not None:
        kv = commander[2]
        values.update(mode=kv.get('mode', commander[1]),
                      stiffness_applied=kv.get('stiffness_applied_nm_per_rad'),
                      position_applied=kv.get('position_applied_rad'))
    values.update(stiffness_estimate=node.get('stiffness_estimate'),
                  torque_estimate=node.get('torque_estimate'))
    with node.lock:
        last = max(node.status) if node.status else None
        values['trajectory'] = node.status[last][-1][1] if last else '—'
    return values


def _description_values(c: _Client) -> dict[str, object]:
    """Per joint (position, stiffness and torque estimates), per finger its mode."""
    d = c.description
    with c.lock:
        values: dict[str, object] = dict(c.angles)
        modes = {name.rsplit('/', 1)[-1]: message for name, (_, message, _) in
                 c.diagnostics.items() if 'commander' in name}
    values.update({f'{j}.{kind}': c.estimates.get((j, kind)) for j in d.joint_names
                   for kind in ('stiffness_estimate', 'torque_estimate')})
    values.update({f'{f.name}.mode': modes.get(f.name, modes.get('commander'))
                   for f in d.fingers})
    with c.node.lock:
        last = max(c.node.status) if c.node.status else None
        values['trajectory'] = c.node.status[last][-1][1] if last else '—'
    return values


def _watch(c: _Client, args) -> tuple[int, str]:
    """The live table (a description's: a row per joint) until --count or Ctrl-C."""
    from vsa_ros.client.table import description_table, watch_table
    d = c.description

    def ready() -> bool:                          # diagnostics come once a second
        with c.lock:
            if d is None:
                return f'{c.namespace}/commander' in c.diagnostics and \
                    c.node.get('stiffness_estimate') is not None
            commander = any('commander' in name for name in c.diagnostics)
            return commander and all(n in c.angles for n in d.joint_names)
    c.node.wait_until(ready, args.timeout)
    tty = sys.stdout.isatty()
    shown = 0
    try:
        while args.count <= 0 or shown < args.count:
            text = watch_table(c.namespace, _values(c)) if d is None else \
                description_table(c.namespace, d, _description_values(c))
            print(('\x1b[H\x1b[J' if tty else '') + text + ('' if tty else '\n'), flush=True)
            shown += 1
            time.sleep(args.period)
    except KeyboardInterrupt:
        pass
    return OK, ''


def _status(c: _Client, args) -> tuple[int, str]:
    from vsa_ros.client.table import status_lines
    # The first status may take a while (a new participant is discovered first); after
    # it, one more period of the 1 Hz diagnostics brings every node's.
    def any_status() -> bool:
        with c.lock:
            return bool(c.diagnostics)
    if c.node.wait_until(any_status, args.timeout):
        c.node.wait_until(lambda: False, 1.2)
    with c.lock:
        items = [(name, level, message) for name, (level, message, _) in
                 c.diagnostics.items()]
    if not items:
        return NO_ANSWER, f'no /diagnostics from {c.namespace}'
    lines, worst = status_lines(items)
    return min(worst, 2), '\n'.join(lines)


def _clear_faults(c: _Client, args) -> tuple[int, str]:
    from std_srvs.srv import Trigger
    answer = c.call(Trigger, 'clear_faults', Trigger.Request(), args.timeout)
    if answer is None:
        return NO_ANSWER, f'no {c.namespace}/clear_faults service (is the commander up?)'
    lines = [f'commander: {answer.message}']
    code = OK if answer.success or 'no fault' in answer.message else REJECTED
    drives = c.call(Trigger, 'drives/clear_faults', Trigger.Request(), 1.0)
    if drives is not None:
        lines.append(f'drives: {drives.message}')
        code = code if drives.success else REJECTED
    return code, '\n'.join(lines)


def _record(c: _Client, args) -> tuple[int, str]:
    from std_srvs.srv import SetBool, Trigger
    if args.action == 'split':
        answer = c.call(Trigger, 'recorder/split', Trigger.Request(), args.timeout)
    else:
        answer = c.call(SetBool, 'recorder/pause',
                        SetBool.Request(data=args.action == 'pause'), args.timeout)
    if answer is None:
        return NO_ANSWER, f'no recorder in {c.namespace} (started with --record?)'
    return (OK if answer.success else REJECTED), answer.message


COMMANDS = {'set': _set, 'trajectory': _trajectory, 'watch': _watch, 'status': _status,
            'clear-faults': _clear_faults, 'record': _record}


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    description = None
    if args.description:
        from vsa_ros.hand.description import description_path, load_hand
        from vsa_ros.model.errors import ModelError
        try:
            description = load_hand(description_path(args.description))
        except (FileNotFoundError, ModelError) as exc:
            print(f'vsa-ctl: --description: {exc}', file=sys.stderr)
            return USAGE
    error = _usage_error(args, description)
    if error:
        print(error, file=sys.stderr)
        return USAGE
    namespace = args.namespace or (description.namespace if description else 'vsa')
    client = _Client(namespace, description)
    try:
        code, message = COMMANDS[args.command](client, args)
    finally:
        client.close()
    if message:
        print(message, file=sys.stdout if code == OK else sys.stderr)
    return code


if __name__ == '__main__':
    sys.exit(main())
