"""``vsa-demo hand``: the simulated hand grasps the cylinder, recorded and reported.

Starts ``vsa-bringup hand sim --record`` as its own process and drives it over DDS like a
user would:

1. open hand, compliant then firm: every joint's stiffness requested vs measured (the sim
   probes each joint with a small torque, `sim/measure_stiffness`), off-diagonals included;
2. the fingers close on the cylinder at low stiffness (one hand `joint_trajectory`): the
   contact is compliant, the object does not move;
3. a push on the object (`sim/object_force`) while compliant, then the stiffness rises
   (a trajectory in stiffness only) and the same push again: it moves less;
4. the hand opens and the object stays on its stand.

The report (`<out>/hand/hand_report.md`) has the tables, the contact forces over time and
offscreen MuJoCo pictures of each phase (EGL; where the machine cannot render it says so
and goes on without them). About a minute.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import numpy as np

PUSH_N = (0.0, 1.5, 0.0)      # on the object, toward the index/middle side [N]


class DemoFailed(RuntimeError):
    """A step of the demo did not happen as it must (a trajectory refused, aborted, or
    never answered): the demo stops and says which, instead of reporting a grasp that
    did not happen."""


def _follow(client, columns: dict[str, float], seconds: float) -> None:
    """One hand trajectory to `columns` in `seconds`, waited for until it has succeeded.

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
    out = {}
    for i, name in enumerate(hand.joint_names):
        if q is not None:
            out[name] = float(q[i])
        if k is not None:
            out[f'{name}_stiffness'] = float(k[i])
    return out


class Pictures:
    """Offscreen MuJoCo pictures of the hand in the states the demo reports (EGL)."""

    def __init__(self, hand, out: Path) -> None:
        self.out, self.files, self.reason = out, [], ''
        os.environ.setdefault('MUJOCO_GL', 'egl')
        try:
            import mujoco

            from vsa_ros.hand.mjcf import hand_mjcf
            self._mujoco = mujoco
            self.model = mujoco.MjModel.from_xml_string(hand_mjcf(hand.description))
            self.data = mujoco.MjData(self.model)
            self.renderer = mujoco.Renderer(self.model, 480, 640)
            self._joints = [self.model.joint(n).qposadr[0] for n in hand.joint_names]
            self._free = self.model.joint('object_free').qposadr[0]
        except Exception as exc:            # no EGL / no display: say so, go on
            self.renderer, self.reason = None, f'{type(exc).__name__}: {exc}'

    def take(self, name: str, q: np.ndarray, xyz: np.ndarray, quat: np.ndarray) -> None:
        if self.renderer is None:
            return
        import matplotlib
        matplotlib.use('Agg')
        import matplotlib.pyplot as plt
        self.data.qpos[self._joints] = q
        if np.isfinite(xyz).all():
            self.data.qpos[self._free:self._free + 3] = xyz
            self.data.qpos[self._free + 3:self._free + 7] = quat
        self._mujoco.mj_forward(self.model, self.data)
        views = []
        for camera in ('overview', 'top'):
            self.renderer.update_scene(self.data, camera=camera)
            views.append(self.renderer.render())
        path = self.out / f'hand_{name}.png'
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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='vsa-demo hand', description=__doc__.split('\n')[0])
    parser.add_argument('--out', type=Path, default=Path('demo_output'),
                        help='where the bag, report and pictures go (<out>/hand/)')
    parser.add_argument('--namespace', default='demo_hand')
    args = parser.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    out = args.out / 'hand'
    out.mkdir(parents=True, exist_ok=True)
    started = time.monotonic()
    from vsa_ros.hand import hand_from_file
    from vsa_ros.paths import config_file
    hand = hand_from_file(config_file('hand.yaml'))
    print(f'== the hand: vsa-bringup hand sim --record --namespace {args.namespace} ==',
          flush=True)
    bringup = subprocess.Popen(
        [sys.executable, '-m', 'vsa_ros.nodes.bringup', 'hand', 'sim', '--namespace',
         args.namespace, '--record', '--bag-dir', str(out / 'bags')],
        stdout=open(out / 'bringup.log', 'w'), stderr=subprocess.STDOUT)
    try:
        return _drive(args, out, hand, started)
    finally:                      # whatever happened: the hand's processes stop
        bringup.send_signal(signal.SIGINT)
        try:
            bringup.wait(timeout=30)
        except subprocess.TimeoutExpired:
            bringup.kill()


def _drive(args: argparse.Namespace, out: Path, hand, started: float) -> int:
    """The demo proper, against the running hand: drives it, writes the report."""
    from vsa_ros.hand.demo import GRASP_POSITION_RAD, grasp_stiffness, move_duration_s
    from vsa_ros.hand.params import hand_motion_limits
    limits = hand_motion_limits()
    names = hand.joint_names
    fingers = len(hand.description.fingers)
    open_q, grasp_q = np.zeros(hand.size), np.tile(GRASP_POSITION_RAD, fingers)
    low, high = grasp_stiffness(hand, low=True), grasp_stiffness(hand, low=False)
    from vsa_ros.nodes.hand_client import HandClient
    from vsa_ros.nodes.joint_client import Spinner
    spinner = Spinner(lambda context: HandClient('/' + args.namespace, context=context))
    client = spinner.node
    pictures = Pictures(hand, out)
    report: dict[str, object] = {}
    marks: list[tuple[str, float]] = []

    def mark(label: str) -> None:
        marks.append((label, time.monotonic() - client._start))

    def snapshot(label: str) -> None:
        pictures.take(label, client.positions(names), *client.object_pose())

    try:
        deadline = time.monotonic() + 60
        while np.isnan(client.positions(names)).any() or np.isnan(client.object_pose()[0]).any():
            if time.monotonic() > deadline:
                print('vsa-demo hand: error: the hand did not come up (see bringup.log)',
                      file=sys.stderr)
                return 1
            time.sleep(0.2)
        client.sleep(2.0)
        rest = client.object_pose()[0]
        state = {'q': open_q, 'k': np.full(hand.size, 0.3)}

        def move(q, k, settle_s: float = 1.5) -> None:
            """One hand trajectory from the last request to (q, k), as slow as the
            commander's limits need (planned here first); waits until it has succeeded
            and the hand has settled."""
            seconds = move_duration_s(hand, state['q'], state['k'], q, k, limits)
            columns = _columns(hand, q, k)
            _follow(client, columns, seconds)
            state['q'], state['k'] = q, k
            client.sleep(settle_s)

        tables = {}
        for label, k in (('compliant', low), ('firm', high)):
            print(f'  open hand, {label}: requesting and probing each joint', flush=True)
            move(open_q, k)
            measured = client.measure_stiffness()
            tables[label] = _stiffness_table(hand, k, measured, hand.solve(open_q, k))
            report[f'stiffness_{label}'] = {'requested': k.tolist(),
                                            'measured': measured.round(6).tolist()}
        move(open_q, low)
        snapshot('open')
        print('  closing on the cylinder at low stiffness', flush=True)
        mark('close')
        move(grasp_q, low, 2.5)
        snapshot('grasp_compliant')
        grasped, contacts_low = client.object_pose()[0], client.contacts
        pushes = {}
        for label, k in (('compliant', None), ('firm', high)):
            if k is not None:
                print('  raising the stiffness', flush=True)
                mark('stiffen')
                move(grasp_q, k)
            before, contacts = client.object_pose()[0], client.contacts
            print(f'  pushing the object with {PUSH_N[1]} N ({label} grasp)', flush=True)
            mark(f'push ({label})')
            client.push(PUSH_N)
            client.sleep(1.5)
            pushed = client.object_pose()[0]
            snapshot(f'push_{label}')
            client.push((0.0, 0.0, 0.0))
            mark('release')
            client.sleep(1.5)
            pushes[label] = {'contact_forces_n': contacts,
                             'object_moved_mm': float(1e3 * np.linalg.norm(pushed - before))}
        snapshot('grasp_firm')
        print('  opening the hand', flush=True)
        mark('open')
        move(open_q, low, 2.0)
        snapshot('released')
        final = client.object_pose()[0]
        history = list(client.history)
    except DemoFailed as exc:
        print(f'vsa-demo hand: error: {exc}; no report (see {out}/bringup.log)',
              file=sys.stderr)
        return 1
    finally:
        spinner.close()
    report.update({
        'object_rest_xyz_m': rest.tolist(),
        'object_moved_by_the_grasp_mm': float(1e3 * np.linalg.norm(grasped - rest)),
        'contact_forces_compliant_n': contacts_low,
        'push_n': list(PUSH_N), 'pushes': pushes,
        'object_after_release_moved_mm': float(1e3 * np.linalg.norm(final - rest)),
        'trajectories_refused': client.refusals(),
        'pictures': [p.name for p in pictures.files],
        'pictures_missing_because': pictures.reason})
    _plot_contacts(history, marks, out / 'hand_contact_forces.png')
    text = _report_text(report, tables, pictures)
    (out / 'hand_report.md').write_text(text, encoding='utf-8')
    (out / 'hand_report.json').write_text(json.dumps(report, indent=1), encoding='utf-8')
    print('\n' + text)
    print(f'\n{time.monotonic() - started:.0f} s. Report: {out}/hand_report.md')
    for reason in report['trajectories_refused']:
        print(f'vsa-demo hand: a trajectory was refused: {reason}', file=sys.stderr)
    ok = report['object_moved_by_the_grasp_mm'] < 5.0 and all(
        v > 0 for v in contacts_low.values()) and not report['trajectories_refused']
    return 0 if ok else 1


def _report_text(report: dict, tables: dict[str, str], pictures: Pictures) -> str:
    pushes = report['pushes']
    lines = ['# vsa-demo hand: the simulated hand grasps the cylinder', '',
             'Three fingers of three cable-coupled antagonistic joints (config/hand.yaml, '
             'serial routing), in MuJoCo, commanded over DDS by hand_commander.', '',
             '## Joint stiffness, open hand: requested vs measured',
             'Measured in the sim as on a bench: each joint pushed with ±5 mN·m in turn, '
             'motors held, until it settles; K = C⁻¹ of the compliance the pushes show. The '
             "rows give the finger's part of K: the serial routing's coupling is real and as "
             'the model says.', '']
    for label, table in tables.items():
        lines += [f'### {label}', '', table, '']
    contacts = report['contact_forces_compliant_n']
    lines += ['## The grasp', '',
              f'- closing at low stiffness moved the object by '
              f'{report["object_moved_by_the_grasp_mm"]:.2f} mm; contact forces '
              + ', '.join(f'{f} {v:.2f} N' for f, v in contacts.items()) + '.',
              f'- a push of {report["push_n"][1]} N on the object moved it '
              f'{pushes["compliant"]["object_moved_mm"]:.2f} mm in the compliant grasp and '
              f'{pushes["firm"]["object_moved_mm"]:.2f} mm in the firm one (contact forces '
              + ', '.join(f'{f} {v:.2f} N' for f, v in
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


if __name__ == '__main__':
    sys.exit(main())
