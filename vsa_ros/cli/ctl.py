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
import dataclasses
import os
import sys
import time

__all__ = ['main']

OK, REJECTED, USAGE, NO_ANSWER = 0, 1, 2, 3
ESTIMATES = ('stiffness_estimate', 'torque_estimate')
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


@dataclasses.dataclass
class _Client:
    """What vsa-ctl talks through: the JointClient (spun by its Spinner) and the
    description, when one is given."""

    node: object
    description: object = None

    @property
    def namespace(self) -> str:
        return self.node.get_namespace()


def _send_trajectory(c: _Client, times, columns, velocities, timeout: float,
                     wait: bool) -> tuple[int, str]:
    """(exit code, message) of one trajectory: accepted/succeeded, or the node's reason."""
    node = c.node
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
    angles, diagnostics = c.node.seen()
    values: dict[str, object] = dict(angles)
    commander = diagnostics.get(f'{c.namespace}/commander')
    if commander is not None:
        kv = commander[2]
        values.update(mode=kv.get('mode', commander[1]),
                      stiffness_applied=kv.get('stiffness_applied_nm_per_rad'),
                      position_applied=kv.get('position_applied_rad'))
    values.update(stiffness_estimate=c.node.get('stiffness_estimate'),
                  torque_estimate=c.node.get('torque_estimate'),
                  trajectory=c.node.last_trajectory_message())
    return values


def _description_values(c: _Client) -> dict[str, object]:
    """Per joint (position, stiffness and torque estimates), per finger its mode."""
    d = c.description
    angles, _ = c.node.seen()
    values: dict[str, object] = dict(angles)
    values.update({f'{j}.{kind}': c.node.get(d.joint_topic(j, kind)) for j in d.joint_names
                   for kind in ESTIMATES})
    values.update({f'{finger}.mode': mode for finger, mode in _finger_modes(c).items()})
    values['trajectory'] = c.node.last_trajectory_message()
    return values


def _finger_modes(c: _Client) -> dict[str, str | None]:
    """Per finger of the description, its commander's status message (None: none yet)."""
    modes = {name.rsplit('/', 1)[-1]: message for name, (_, message, _) in
             c.node.seen()[1].items() if 'commander' in name}
    whole = modes.get('commander') or modes.get('hand_commander')   # a one-joint status
    return {f.name: modes.get(f.name, whole) for f in c.description.fingers}


def _watch(c: _Client, args) -> tuple[int, str]:
    """The live table (a description's: a row per joint) until --count or Ctrl-C."""
    from vsa_ros.client.table import description_table, watch_table
    d = c.description

    def ready() -> bool:                          # diagnostics come once a second
        angles, diagnostics = c.node.seen()
        if d is None:          # (the first table with every row's value, the measured too)
            return f'{c.namespace}/commander' in diagnostics and \
                c.node.get('stiffness_estimate') is not None and 'finger_joint' in angles
        # Every finger's mode: the fingers' statuses may come in arrays of their own.
        return all(mode is not None for mode in _finger_modes(c).values()) and \
            all(n in angles for n in d.joint_names) and \
            all(c.node.get(d.joint_topic(j, kind)) is not None for j in d.joint_names
                for kind in ESTIMATES)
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
    # The first status waits for discovery; a period of the 1 Hz diagnostics more lets the
    # graph learn every publisher (it learns them one by one); then every node that
    # publishes /diagnostics here is waited for, as one on a slow simulated clock speaks
    # seldom on the wall.
    if c.node.wait_until(lambda: c.node.seen()[1], args.timeout):
        c.node.wait_until(lambda: False, 1.2)
        c.node.wait_until(lambda: not c.node.silent_diagnosers(), args.timeout)
    items = [(name, level, message) for name, (level, message, _) in
             c.node.seen()[1].items()]
    if not items:
        return NO_ANSWER, f'no /diagnostics from {c.namespace}'
    lines, worst = status_lines(items)
    return min(worst, 2), '\n'.join(lines)


def _clear_faults(c: _Client, args) -> tuple[int, str]:
    answer = c.node.trigger('clear_faults', args.timeout)
    if answer is None:
        return NO_ANSWER, f'no {c.namespace}/clear_faults service (is the commander up?)'
    success, message = answer
    lines = [f'commander: {message}']
    code = OK if success or 'no fault' in message else REJECTED
    drives = c.node.trigger('drives/clear_faults', 1.0)
    if drives is not None:
        lines.append(f'drives: {drives[1]}')
        code = code if drives[0] else REJECTED
    return code, '\n'.join(lines)


def _record(c: _Client, args) -> tuple[int, str]:
    answer = c.node.trigger('recorder/split', args.timeout) if args.action == 'split' else \
        c.node.set_bool('recorder/pause', args.action == 'pause', args.timeout)
    if answer is None:
        return NO_ANSWER, f'no recorder in {c.namespace} (started with --record?)'
    return (OK if answer[0] else REJECTED), answer[1]


COMMANDS = {'set': _set, 'trajectory': _trajectory, 'watch': _watch, 'status': _status,
            'clear-faults': _clear_faults, 'record': _record}


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    description = None
    if args.description:
        from vsa_ros.description.description import description_path, load_description
        from vsa_ros.model.errors import ModelError
        try:
            description = load_description(description_path(args.description))
        except (FileNotFoundError, ModelError) as exc:
            print(f'vsa-ctl: --description: {exc}', file=sys.stderr)
            return USAGE
    error = _usage_error(args, description)
    if error:
        print(error, file=sys.stderr)
        return USAGE
    namespace = '/' + (args.namespace or (description.namespace if description else
                                          'vsa')).strip('/')
    from vsa_ros.nodes.joint_client import JointClient
    from vsa_ros.nodes.spinner import Spinner
    with Spinner(lambda context: JointClient(namespace, name=f'vsa_ctl_{os.getpid()}',
                                              context=context)) as node:
        if description is not None:
            node.watch_floats(description.joint_topic(j, kind)
                              for j in description.joint_names for kind in ESTIMATES)
        code, message = COMMANDS[args.command](_Client(node, description), args)
    if message:
        print(message, file=sys.stdout if code == OK else sys.stderr)
    return code
