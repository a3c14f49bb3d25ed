"""``vsa-demo DESCRIPTION``: any description in MuJoCo (``vsa-demo finger``, ``vsa-demo
hand``, ``vsa-demo joint --plant mujoco``), commanded, recorded and reported.

Starts ``vsa-bringup DESCRIPTION sim --record`` as its own process and drives it over DDS
like a user would:

1. open, compliant then firm: every joint's stiffness requested vs measured (the sim
   probes each joint with a small torque, `sim/measure_stiffness`), off-diagonals included;
2. one trajectory of every joint to a bend at low stiffness: positions commanded vs
   reached, and the stiffness measured there (gravity's share included);
3. a description with an object (the hand): the fingers close on the cylinder at low
   stiffness, a push on the object (`sim/object_force`) while compliant, then the stiffness
   rises (a trajectory in stiffness only) and the same push again: it moves less;
4. back open (the object stays on its stand).

The report (`<out>/<description>/<description>_report.md`) has the tables, the contact
forces over time and offscreen MuJoCo pictures of each phase (EGL; where the machine
cannot render it says so and goes on without them). `--quick`: the compliant table and
the bend only. About a minute for the hand.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import sys
import time

import numpy as np

PUSH_N = (0.0, 1.5, 0.0)      # on the object, toward the index/middle side [N]


class DemoFailed(RuntimeError):
    """A step of the demo did not happen as it must (a trajectory refused, aborted, or
    never answered): the demo stops and says which, instead of reporting a grasp that
    did not happen."""


def _follow(client, columns: dict[str, float], seconds: float) -> None:
    """One trajectory to `columns` in `seconds`, waited for until it has succeeded.

    Raises:
        DemoFailed: it was rejected, aborted or preempted (with the commander's reason),
            or not answered.
    """
    # Answered and ended within 20x its duration + 35 s: room for a loaded machine.
    tid, states, message = client.run_trajectory(
        [seconds], {n: [v] for n, v in columns.items()}, timeout_s=30.0 + 15.0 * seconds)
    if tid is None or 'succeeded' not in states:
        raise DemoFailed(f'trajectory {message}' if tid is not None and states else
                         f'a {seconds:.3g} s trajectory did not succeed ({message or states})')


def _columns(hand, q, k) -> dict[str, float]:
    """A trajectory's columns: every joint's position and stiffness."""
    names = hand.joint_names
    return {**{n: float(v) for n, v in zip(names, q, strict=True)},
            **{f'{n}_stiffness': float(v) for n, v in zip(names, k, strict=True)}}


class Pictures:
    """Offscreen MuJoCo pictures of the description in the states the demo reports (EGL)."""

    def __init__(self, hand, out: Path, label: str) -> None:
        self.out, self.label, self.files, self.reason = out, label, [], ''
        os.environ.setdefault('MUJOCO_GL', 'egl')
        try:
            import mujoco

            from vsa_ros.description.mjcf import description_mjcf
            self._mujoco = mujoco
            self.model = mujoco.MjModel.from_xml_string(description_mjcf(hand.description))
            self.data = mujoco.MjData(self.model)
            self.renderer = mujoco.Renderer(self.model, 480, 640)
            self._joints = [self.model.joint(n).qposadr[0] for n in hand.joint_names]
            self._free = self.model.joint('object_free').qposadr[0] \
                if hand.description.sim.object is not None else None
        except Exception as exc:            # no EGL / no display: say so, go on
            self.renderer, self.reason = None, f'{type(exc).__name__}: {exc}'

    def take(self, name: str, q: np.ndarray, xyz: np.ndarray, quat: np.ndarray) -> None:
        if self.renderer is None:
            return
        import matplotlib
        matplotlib.use('Agg')
        import matplotlib.pyplot as plt
        self.data.qpos[self._joints] = q
        if self._free is not None and np.isfinite(xyz).all():
            self.data.qpos[self._free:self._free + 3] = xyz
            self.data.qpos[self._free + 3:self._free + 7] = quat
        self._mujoco.mj_forward(self.model, self.data)
        views = []
        for camera in ('overview', 'top'):
            self.renderer.update_scene(self.data, camera=camera)
            views.append(self.renderer.render())
        path = self.out / f'{self.label}_{name}.png'
        plt.imsave(path, np.concatenate(views, axis=1))
        self.files.append(path)


def _stiffness_table(hand, requested: np.ndarray, measured: np.ndarray, solved) -> str:
    lines = ['| joint | requested [N·m/rad] | measured | error % | model K row (off-diagonal'
             ' within the finger) | measured row |', '|---|---|---|---|---|---|']
    model = solved.stiffness_matrix_nm_per_rad
    for i, name in enumerate(hand.joint_names):
        f = hand.finger_of_joint == hand.finger_of_joint[i]
        lines.append(f'| {name} | {requested[i]:.3f} | {measured[i, i]:.4f} | '
                     f'{100 * (measured[i, i] / requested[i] - 1):+.2f} | '
                     f'{np.round(model[i, f], 4).tolist()} | '
                     f'{np.round(measured[i, f], 4).tolist()} |')
    return '\n'.join(lines)


def _plot_contacts(history, marks, path: Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    if not history:
        return
    times = np.array([t for t, _ in history])
    fig, ax = plt.subplots(figsize=(8, 3.5))
    for finger in history[-1][1]:
        ax.plot(times - times[0], [c.get(finger, 0.0) for _, c in history], label=finger)
    for label, t in marks:
        ax.axvline(t - times[0], color='0.6', lw=0.8)
        ax.text(t - times[0], ax.get_ylim()[1] * 0.95, label, fontsize=7, rotation=90,
                va='top')
    ax.set_xlabel('time [s]')
    ax.set_ylabel('normal force on the object [N]')
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(name: str, argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog=f'vsa-demo {name}', description=__doc__.split('\n')[0])
    parser.add_argument('--plant', choices=('mujoco',), default='mujoco',
                        help='MuJoCo (the analytic joint is plain vsa-demo)')
    parser.add_argument('--out', type=Path, default=Path('demo_output'),
                        help='where the bag, report and pictures go (<out>/<description>/)')
    parser.add_argument('--namespace', help='namespace of the nodes (demo_<description>)')
    parser.add_argument('--quick', action='store_true',
                        help='the compliant table and the bend only (no object, no firm)')
    parser.add_argument('--realtime-factor', type=float, default=1.0,
                        help='the sim this many times faster than the wall (all on its clock)')
    args = parser.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    from vsa_ros.description.description import description_path
    from vsa_ros.model.build import model_from_file
    from vsa_ros.model.errors import ModelError
    try:
        path = description_path(name)
        hand = model_from_file(path)
    except (FileNotFoundError, ValueError, ModelError) as exc:
        print(f'vsa-demo {name}: error: {exc}', file=sys.stderr)
        return 2
    label = path.stem + ('_mujoco' if hand.description.plant != 'mujoco' else '')
    args.namespace = args.namespace or f'demo_{label}'
    out = args.out / label
    out.mkdir(parents=True, exist_ok=True)
    started = time.monotonic()
    command = [name, 'sim', '--plant', 'mujoco', '--namespace', args.namespace, '--record',
               '--bag-dir', str(out / 'bags')]
    from vsa_ros.cli.bringup_child import BringupChild, pace_file
    pace = pace_file(out, args.realtime_factor)
    print(f'== {label}: vsa-bringup {" ".join(command)} ==', flush=True)
    bringup = BringupChild(command, open(out / 'bringup.log', 'w'), [pace] if pace else [])
    try:
        return _drive(args, out, label, hand, started)
    finally:                      # whatever happened: the description's processes stop
        if pace is not None:
            pace.unlink(missing_ok=True)
        bringup.stop()


def _drive(args: argparse.Namespace, out: Path, label: str, hand, started: float) -> int:
    """The demo proper, against the running description: drives it, writes the report."""
    from vsa_ros.cli.demo_postures import bend_position, grasp_stiffness, move_duration_s
    from vsa_ros.control.params import motion_limits_of_file
    limits = motion_limits_of_file()
    names = hand.joint_names
    grasp = hand.description.sim.object is not None
    open_q, bent_q = np.zeros(hand.size), bend_position(hand)
    low, high = grasp_stiffness(hand, low=True), grasp_stiffness(hand, low=False)
    from vsa_ros.nodes.hand_client import HandClient
    from vsa_ros.nodes.spinner import Spinner
    spinner = Spinner(lambda context: HandClient('/' + args.namespace, context=context))
    client = spinner.node
    pictures = Pictures(hand, out, label)
    report: dict[str, object] = {'description': label, 'joints': names}
    marks: list[tuple[str, float]] = []

    def mark(text: str) -> None:
        marks.append((text, time.monotonic() - client._start))

    def snapshot(text: str) -> None:
        pictures.take(text, client.positions(names), *client.object_pose())

    def object_up() -> bool:
        return not grasp or not np.isnan(client.object_pose()[0]).any()

    try:
        deadline = time.monotonic() + 60
        while np.isnan(client.positions(names)).any() or not object_up() or \
                client.get('desired') is None:
            if time.monotonic() > deadline:
                print(f'vsa-demo {label}: error: it did not come up (see bringup.log)',
                      file=sys.stderr)
                return 1
            time.sleep(0.2)
        client.sleep(2.0)
        rest = client.object_pose()[0]
        state = _held(client.get('desired'), names)     # where the commander starts

        def move(q, k, settle_s: float = 1.5) -> None:
            """One trajectory from the last request to (q, k), as slow as the commander's
            limits need (planned here first); waits until it has succeeded and the
            joints have settled."""
            seconds = move_duration_s(hand, state['q'], state['k'], q, k, limits)
            _follow(client, _columns(hand, q, k), seconds)
            state['q'], state['k'] = q, k
            client.sleep(settle_s)

        def probe(title: str, q, k) -> None:
            measured = client.measure_stiffness()
            tables[title] = _stiffness_table(hand, k, measured, hand.solve(q, k))
            report[f'stiffness_{title.replace(", ", "_")}'] = {
                'requested': k.tolist(), 'measured': measured.round(6).tolist()}

        tables: dict[str, str] = {}
        for title, k in (('open, compliant', low), ('open, firm', high))[:1 if args.quick
                                                                         else 2]:
            print(f'  {title}: requesting and probing each joint', flush=True)
            move(open_q, k)
            probe(title, open_q, k)
        if state['k'] is not low:
            move(open_q, low)
        snapshot('open')
        print('  closing on the cylinder at low stiffness' if grasp else
              '  one trajectory of every joint to the bend, at low stiffness', flush=True)
        mark('close' if grasp else 'bend')
        move(bent_q, low, 2.5)
        snapshot('grasp_compliant' if grasp else 'bent')
        if grasp:
            _grasp(client, hand, report, move, mark, snapshot, rest, bent_q, high)
        else:
            reached = client.positions(names)
            report['bend'] = {'commanded_rad': bent_q.tolist(), 'reached_rad': reached.tolist()}
            tables['bend'] = _position_table(names, bent_q, reached)
            probe('bent, compliant', bent_q, low)
        print('  opening the hand' if grasp else '  back open', flush=True)
        mark('open')
        move(open_q, low, 2.0)
        snapshot('released' if grasp else 'open_again')
        final = client.object_pose()[0]
        history = list(client.history)
    except DemoFailed as exc:
        print(f'vsa-demo {label}: error: {exc}; no report (see {out}/bringup.log)',
              file=sys.stderr)
        return 1
    finally:
        spinner.close()
    report.update({'trajectories_refused': client.refusals(),
                   'pictures': [p.name for p in pictures.files],
                   'pictures_missing_because': pictures.reason})
    if grasp:
        report['object_after_release_moved_mm'] = float(1e3 * np.linalg.norm(final - rest))
        _plot_contacts(history, marks, out / 'hand_contact_forces.png')
    text = _report_text(report, tables, pictures, grasp)
    (out / f'{label}_report.md').write_text(text, encoding='utf-8')
    (out / f'{label}_report.json').write_text(json.dumps(report, indent=1), encoding='utf-8')
    print('\n' + text)
    print(f'\n{time.monotonic() - started:.0f} s. Report: {out}/{label}_report.md')
    for reason in report['trajectories_refused']:
        print(f'vsa-demo {label}: a trajectory was refused: {reason}', file=sys.stderr)
    if report['trajectories_refused']:
        return 1
    if grasp:
        return 0 if report['object_moved_by_the_grasp_mm'] < 5.0 and all(
            v > 0 for v in report['contact_forces_compliant_n'].values()) else 1
    return 0 if np.isfinite(report['bend']['reached_rad']).all() else 1


def _grasp(client, hand, report, move, mark, snapshot, rest, grasp_q, high) -> None:
    """The object's part: the grasp as it closed, a push compliant and firm."""
    grasped, contacts_low = client.object_pose()[0], client.contacts
    pushes = {}
    for title, k in (('compliant', None), ('firm', high)):
        if k is not None:
            print('  raising the stiffness', flush=True)
            mark('stiffen')
            move(grasp_q, k)
        before, contacts = client.object_pose()[0], client.contacts
        print(f'  pushing the object with {PUSH_N[1]} N ({title} grasp)', flush=True)
        mark(f'push ({title})')
        client.push(PUSH_N)
        client.sleep(1.5)
        pushed = client.object_pose()[0]
        snapshot(f'push_{title}')
        client.push((0.0, 0.0, 0.0))
        mark('release')
        client.sleep(1.5)
        pushes[title] = {'contact_forces_n': contacts,
                         'object_moved_mm': float(1e3 * np.linalg.norm(pushed - before))}
    snapshot('grasp_firm')
    report.update({
        'object_rest_xyz_m': rest.tolist(),
        'object_moved_by_the_grasp_mm': float(1e3 * np.linalg.norm(grasped - rest)),
        'contact_forces_compliant_n': contacts_low, 'push_n': list(PUSH_N), 'pushes': pushes})


def _held(desired, names: list[str]) -> dict[str, np.ndarray]:
    """(q, k) the commander's trajectory_desired holds (its initial stiffness, clamped
    where the coupling needs it): the first move's start."""
    values = dict(zip(desired.name, desired.position, strict=True))
    return {'q': np.array([values[n] for n in names]),
            'k': np.array([values[f'{n}_stiffness'] for n in names])}


def _position_table(names, commanded: np.ndarray, reached: np.ndarray) -> str:
    lines = ['| joint | commanded [rad] | reached (sim truth) [rad] | error [mrad] |',
             '|---|---|---|---|']
    lines += [f'| {n} | {c:+.4f} | {r:+.4f} | {1e3 * (r - c):+.2f} |'
              for n, c, r in zip(names, commanded, reached, strict=True)]
    return '\n'.join(lines)


def _report_text(report: dict, tables: dict[str, str], pictures: Pictures, grasp: bool
                 ) -> str:
    label = report['description']
    lines = [f'# vsa-demo {label}: ' + ('the simulated hand grasps the cylinder' if grasp else
                                        'the simulated description, commanded and measured'),
             '', f'{len(report["joints"])} cable-coupled antagonistic joint'
             f'{"s" * (len(report["joints"]) > 1)} ({", ".join(report["joints"])}) in '
             'MuJoCo, commanded over DDS by the commander.', '',
             '## Joint stiffness: requested vs measured',
             'Measured in the sim as on a bench: each joint pushed with ±5 mN·m in turn, '
             'motors held, until it settles; K = C⁻¹ of the compliance the pushes show. The '
             "rows give the finger's part of K: the routing's coupling is real and as the "
             'model says.', '']
    for title, table in tables.items():
        if title != 'bend':
            lines += [f'### {title}', '', table, '']
    if 'bend' in tables:
        lines += ['## The bend: positions commanded vs reached', '', tables['bend'], '']
    if grasp:
        pushes, contacts = report['pushes'], report['contact_forces_compliant_n']
        lines += ['## The grasp', '',
                  f'- closing at low stiffness moved the object by '
                  f'{report["object_moved_by_the_grasp_mm"]:.2f} mm; contact forces '
                  + ', '.join(f'{f} {v:.2f} N' for f, v in contacts.items()) + '.',
                  f'- a push of {report["push_n"][1]} N on the object moved it '
                  f'{pushes["compliant"]["object_moved_mm"]:.2f} mm in the compliant grasp '
                  f'and {pushes["firm"]["object_moved_mm"]:.2f} mm in the firm one (contact '
                  'forces ' + ', '.join(f'{f} {v:.2f} N' for f, v in
                                        pushes['firm']['contact_forces_n'].items()) + ').',
                  f'- after the hand opened the object was '
                  f'{report["object_after_release_moved_mm"]:.2f} mm from where it stood.', '',
                  '![contact forces](hand_contact_forces.png)', '']
    if pictures.files:
        lines += ['## Pictures (MuJoCo, offscreen)', '']
        lines += [f'![{p.stem}]({p.name})' for p in pictures.files]
    else:
        lines += [f'No pictures: this machine cannot render offscreen ({pictures.reason}).']
    return '\n'.join(lines) + '\n'
