"""The experiments' session with the joint (shared by cli/experiment.py and
cli/experiment_dynamic.py): the joint client on the joint's clock, spun in a thread of its
own, the simulated joint it starts unless told to connect; one recorder per run; the
experiment/step records."""

from __future__ import annotations

from collections.abc import Callable
import contextlib
import json
import os
from pathlib import Path
import sys

__all__ = ['STEP_TOPIC', 'Session', 'recording', 'mark_step', 'run_with_session',
           'held_setpoints']

STEP_TOPIC = 'experiment/step'


class Session:
    """The joint client (spun by its `Spinner`) and (unless connecting) the sim joint:
    `args.joint_target` (an `ExperimentTarget`: the single joint, or a description's)."""

    def __init__(self, args) -> None:
        from vsa_ros.cli.bringup_child import BringupChild
        from vsa_ros.nodes.joint_client import JointClient
        from vsa_ros.nodes.spinner import Spinner
        self.namespace = '/' + args.namespace.strip('/')
        self.target = args.joint_target
        self.load_topic = self.target.load_topic
        self.bringup = None
        # The joint's clock: a simulated joint's /clock (vsa-bringup sim's default), the
        # wall on hardware, with --operator or --wall-clock.
        self.sim_time = not (getattr(args, 'operator', False) or getattr(args, 'hardware', False)
                             or args.wall_clock)
        if not (args.connect or getattr(args, 'operator', False)):
            self.bringup = BringupChild(
                [*self.target.bringup(), '--namespace', args.namespace,
                 *([] if self.sim_time else ['--wall-clock'])],
                open(args.out / f'bringup_{os.getpid()}.log', 'w'),
                [*args.params, *self._pace_file(args)])
        channels = self.target.channels
        self.spinner = Spinner(lambda context: JointClient(
            self.namespace, name='experiment', sim_time=self.sim_time, channels=channels,
            context=context))
        self.client = self.spinner.node
        self.publish_step = self.client.text_publisher(STEP_TOPIC)
        self.steps_marked = 0                   # experiment/step records published

    def _pace_file(self, args) -> list[Path]:
        """`pace_file` for `--realtime-factor`; removed at `close`."""
        from vsa_ros.cli.bringup_child import pace_file
        self._pace = pace_file(args.out, args.realtime_factor)
        return [self._pace] if self._pace else []

    def close(self) -> None:
        if getattr(self, '_pace', None) is not None:
            self._pace.unlink(missing_ok=True)
        self.spinner.close()
        if self.bringup is not None:
            self.bringup.stop(timeout_s=20.0)


@contextlib.contextmanager
def recording(session, name: str, metadata: dict[str, object], out: Path,
              wanted: tuple[str, ...] = ('joint_states', STEP_TOPIC)):
    """A recorder for one run's bag, subscribed to everything before the run starts; the
    bag is closed whatever happens. Yields the recorder (its `bag.path` is the bag)."""
    from vsa_ros.nodes.recorder import recorder_beside
    metadata = {**metadata, **session.target.settings()}
    with recorder_beside(session.spinner, {
            'output_dir': str(out), 'experiment': name,
            'topics': session.target.topics() + [STEP_TOPIC],
            'metadata': [f'{k}={v}' for k, v in metadata.items()],
            'discovery_period_s': 0.1, 'use_sim_time': session.sim_time}) as recorder:
        topics = {session.client.resolve_topic_name(t) for t in wanted}
        session.client.wait_until(lambda: topics <= set(recorder.bag.counts), 10.0)
        marked = session.steps_marked
        yield recorder
        # The run's last messages may still be on their way (a loaded machine): wait until
        # every stamped topic it needs has reached the joint's time now, and every step
        # record is in.
        end_ns = session.client.now_ns()
        stamped = topics & set(recorder.latest_stamp_ns)
        steps = session.client.resolve_topic_name(STEP_TOPIC)
        session.client.wait_until(
            lambda: all(recorder.latest_stamp_ns[t] >= end_ns for t in stamped) and
            recorder.bag.counts.get(steps, 0) >= session.steps_marked - marked, 5.0)


def mark_step(session, **record) -> None:
    """One experiment/step record (JSON) into the bag."""
    session.publish_step(json.dumps(record))
    session.steps_marked += 1


def run_with_session(args, body: Callable, *, sim: bool) -> int:
    """Start (or connect to) the joint, run `body(session, bags)`, and whatever happens
    (the joint not coming up, a rejected trajectory, Ctrl-C) close the session and print
    the bags written; the one in progress is closed by its `recording`. Exit code."""
    session = Session(args)
    bags: list[Path] = []
    try:
        if not session.client.wait_for_joint(30.0, sim=sim):
            print('vsa-experiment: error: the joint did not come up', file=sys.stderr)
            return 1
        body(session, bags)
    except RuntimeError as exc:
        print(f'vsa-experiment: error: {exc}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print('\nvsa-experiment: interrupted; the bags written so far are complete',
              file=sys.stderr)
        return 130
    finally:
        session.close()
        for bag in bags:
            print(bag)
    return 0


def held_setpoints(session, stiffness_nm_per_rad: float | None
                    ) -> dict[str, tuple[float, float]]:
    """Where the commander holds the other joints of the target's finger: joint -> (k, q0)
    from its diagnostics (one a second), after setting them to `stiffness_nm_per_rad`."""
    target, client = session.target, session.client
    others = [j for j in target.description.finger(target.finger).joint_names
              if j != target.channels.joint]
    if not others:
        return {}
    name = f'{session.namespace}/hand_commander/{target.finger}'

    def held() -> dict[str, tuple[float, float]] | None:
        status = client.seen()[1].get(name)
        if status is None:
            return None
        values = {j: (float(status[2][f'{j}.stiffness_applied_nm_per_rad']),
                      float(status[2][f'{j}.position_applied_rad'])) for j in others}
        requested = [float(status[2][f'{j}.stiffness_requested_nm_per_rad']) for j in others]
        if stiffness_nm_per_rad is not None and any(
                abs(k - stiffness_nm_per_rad) > 1e-9 for k in requested):
            return None         # (what it applies: the request, or clamped into reach)
        return values
    # A setpoint is idempotent: sent again until it is applied (the first message of a
    # new publisher may go before the commander has matched it).
    for _ in range(8):
        for joint in others if stiffness_nm_per_rad is not None else ():
            client.publish(target.description.joint_topic(joint, 'stiffness_setpoint'),
                           stiffness_nm_per_rad)
        if client.wait_until(lambda: held() is not None, 2.5):
            break
    values = held()
    if values is None:
        status = client.seen()[1].get(name)
        raise RuntimeError(f'/diagnostics {name}: ' + (
            'none came' if status is None else f'the other joints not set to '
            f'--hold-stiffness {stiffness_nm_per_rad}: {status[2].get("last_event", "")}'))
    for joint, (k, _) in values.items():
        if stiffness_nm_per_rad is not None and abs(k - stiffness_nm_per_rad) > 1e-9:
            print(f'vsa-experiment: {joint} held at {k:.4g} N*m/rad (--hold-stiffness '
                  f'{stiffness_nm_per_rad:g} is outside its reach there)', file=sys.stderr)
    return values
