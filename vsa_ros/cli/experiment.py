"""``vsa-experiment``: the thesis test protocols, scripted and recorded.

``vsa-experiment stiffness`` runs the antagonistic static loading test (Ch. 4.2): for each
lever angle and initial joint angle it sets the joint, hangs a mass at each load hole in
turn (in simulation: the hanging mass's torque on ``sim/external_torque``; with
``--operator``: it asks you to hang it and press Enter), waits for the joint to settle and
records the run as one bag (settings in the bag's metadata, each load step as a JSON
``experiment/step`` message in the bag). ``--description finger|hand|FILE --joint NAME``
runs it on one joint of a description in MuJoCo (its load on ``sim/joint_torque``), the
others held by their motors where the commander has them (``--hold-stiffness K`` sets them
first); a setting then stands for its own cables plus what the others add there, and each
bag keeps the joint's names and the stiffness a load should meet (the others give).
``vsa-experiment single-sided`` is the Figure 26/29 test of one mechanism.
``frequency-response``, ``step-load`` and ``track`` are the dynamic experiments
(cli/experiment_dynamic.py; the single joint's plant). Ctrl-C closes the bag of the run in
progress, which stays valid.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
import dataclasses
import math
import os
from pathlib import Path
import sys
import time

from vsa_ros.cli.experiment_session import (
    held_setpoints,
    mark_step,
    recording,
    run_with_session,
    STEP_TOPIC,
)

__all__ = ['main']

WINDOW_S = 0.5          # the measurement window after the joint has settled


def _float_list(text: str) -> tuple[float, ...]:
    return tuple(float(x) for x in text.split(',') if x.strip())


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='vsa-experiment', description=__doc__.split('\n')[0])
    sub = parser.add_subparsers(dest='command', required=True)
    st = sub.add_parser('stiffness', help='antagonistic static loading test (Ch. 4.2)')
    st.add_argument('--lever-angles', type=_float_list, default=(10, 20, 30, 40, 50),
                    help='lever (pretension) angles [deg], comma separated')
    st.add_argument('--joint-angles', type=_float_list, default=(0, 20, -20),
                    help='initial joint angles [deg]')
    st.add_argument('--arms', type=_float_list, default=(10, 20, 30, 40),
                    help='load holes [mm from the axis]')
    st.add_argument('--mass-g', type=float, default=0.0,
                    help='mass hung at each hole [g]; 0 = sized per run to the linear range')
    st.add_argument('--repeats', type=int, default=2, help='duplicate runs per setting')
    st.add_argument('--no-unload', action='store_true',
                    help='loading steps only (default: the load also comes off, in reverse '
                         'order, so that the friction band is measured)')
    st.add_argument('--load-ramp-s', type=float, default=1.0,
                    help='sim: put each load on over this time along an S-curve, as a careful '
                         'hand lowers a mass (the joint then comes to rest at the edge of its '
                         'friction band, which the calibration assumes)')
    st.add_argument('--short', action='store_true', help='the demo protocol (overrides above)')
    st.add_argument('--hold-stiffness', type=float, metavar='K',
                    help='a joint of a description: first set the other joints of its finger '
                         'to K [N*m/rad] where they are (default: as the commander holds them)')
    ss = sub.add_parser('single-sided', help='one mechanism: cable force vs deflection')
    ss.add_argument('--increment-g', type=float, default=50.0)
    ss.add_argument('--max-g', type=float, default=3000.0)
    ss.add_argument('--resolution-mm', type=float, default=0.5,
                    help='reading resolution of the deflection (thesis: meter stick, 0.5 mm)')
    for p in (st, ss):
        _common(p)
        p.add_argument('--operator', action='store_true',
                       help='hardware: ask the operator to hang each mass (implies --connect)')
    from vsa_ros.cli.experiment_dynamic import add_parsers
    add_parsers(sub, _common)
    return parser


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument('--out', type=Path, default=Path('bags'), help='bag directory (bags/)')
    p.add_argument('--namespace', help="the joint's namespace (default: the description's, "
                   'vsa for the joint)')
    p.add_argument('--description', default='joint',
                   help='joint (default), finger, hand or a description file: whose joint')
    p.add_argument('--joint', help='which joint of the description (default: its only one)')
    p.add_argument('--plant', choices=('analytic', 'mujoco'),
                   help="the description's plant unless given (the joint: analytic)")
    p.add_argument('--connect', action='store_true',
                   help='use a joint already running in --namespace (default: start '
                        'vsa-bringup sim)')
    p.add_argument('--no-progress', action='store_true')
    p.add_argument('--wall-clock', action='store_true',
                   help='the joint runs on the wall clock (vsa-bringup sim --wall-clock); '
                        'default: the /clock a simulated joint drives (the wall on hardware)')
    p.add_argument('--realtime-factor', type=float, default=1.0, metavar='X',
                   help='the sim joint it starts: X simulated seconds per wall second (as '
                        'far as the machine keeps up; everything follows its clock)')
    p.add_argument('--params', type=Path, action='append', default=[], metavar='FILE',
                   help='parameter file loaded after the defaults, by the sim joint it '
                        'starts and for the believed model (e.g. calibrated.yaml; a sim '
                        'truth file); repeatable')


def _protocol(args):
    from vsa_ros.experiment import Protocol, SHORT_PROTOCOL
    if args.short:
        return dataclasses.replace(SHORT_PROTOCOL, unload=not args.no_unload)
    return Protocol(lever_angles_deg=args.lever_angles, joint_angles_deg=args.joint_angles,
                    arms_mm=args.arms, mass_g=args.mass_g, repeats=args.repeats,
                    unload=not args.no_unload)


def _record_run(session, run, out: Path, settle: Callable[[], float], apply_load,
                expected: dict[str, float]) -> Path:
    """One run into one bag (`expected`: more metadata); the bag is closed whatever
    happens."""
    metadata = {**expected,
        'protocol': 'vsa-experiment stiffness', 'lever_angle_deg': run.lever_angle_deg,
        'joint_angle_deg': run.joint_angle_deg, 'repeat': run.repeat,
        'stiffness_cmd_nm_per_rad': run.stiffness_nm_per_rad,
        'linear_range_low_rad': run.linear_range_rad[0],
        'linear_range_high_rad': run.linear_range_rad[1],
        'mass_kg': max(s.mass_kg for s in run.steps),
        'arms_m': ','.join(f'{s.arm_m:g}' for s in run.steps[1:] if s.branch == 'loading'),
        'unload': any(s.branch == 'unloading' for s in run.steps),
    }
    with recording(session, run.name, metadata, out,
                   ('joint_states', session.load_topic, STEP_TOPIC)) as recorder:
        session.client.command(run.stiffness_nm_per_rad, run.position_rad)
        for step in run.steps:
            torque = apply_load(step)
            q = settle()
            start = session.client.now_ns()           # windows on the joint's clock
            session.client.sleep(WINDOW_S)
            mark_step(session, index=step.index, mass_kg=step.mass_kg, arm_m=step.arm_m,
                      branch=step.branch, torque_nm=torque, position_rad=q,
                      window_start_ns=start,
                      window_end_ns=session.client.now_ns())
        apply_load(None)
    return recorder.bag.path


def _stiffness(args) -> int:
    from tqdm import tqdm

    from vsa_ros.experiment import hanging_mass_torque, plan_runs
    from vsa_ros.experiment.loading import predicted_hanging_torque
    target = args.joint_target
    joint = believed_joint(args)
    plan_runs(joint, _protocol(args))                   # an infeasible setting: refused now

    def body(session, bags):
        client = session.client
        coupling = target.coupling(held_setpoints(session, args.hold_stiffness))
        runs = plan_runs(joint, _protocol(args), coupling)
        bar = tqdm(total=sum(len(r.steps) for r in runs), unit='step', desc='stiffness',
                   disable=args.no_progress, file=sys.stderr)

        def apply_load(step):
            if step is None or step.mass_kg == 0.0:
                if args.operator:
                    if step is not None:
                        input('Unload the link and press Enter ')
                else:
                    applied[0] = _ramp_torque(client, applied[0], 0.0, args.load_ramp_s)
                return 0.0
            if args.operator:
                if step.branch == 'unloading':
                    input(f'Move the {step.mass_kg * 1000:.0f} g mass back to '
                          f'{step.arm_m * 1000:.0f} mm, then press Enter ')
                else:
                    input(f'Hang {step.mass_kg * 1000:.0f} g at {step.arm_m * 1000:.0f} mm, '
                          'then press Enter ')
                return hanging_mass_torque(step.mass_kg, step.arm_m, client.settle())
            torque = predicted_hanging_torque(step.mass_kg, step.arm_m, client.position(),
                                              applied[0], met[0])
            applied[0] = _ramp_torque(client, applied[0], torque, args.load_ramp_s)
            return torque

        applied = [0.0]                # the torque on the link now (the ramp starts there)
        met = [math.inf]               # the stiffness this run's loads meet [N*m/rad]

        def settle():
            q = client.settle()
            bar.update(1)
            return q

        for run in runs:
            met[0] = run.stiffness_nm_per_rad if coupling is None else \
                coupling.met_nm_per_rad(run.stiffness_nm_per_rad, run.position_rad)
            expected = {'load_application': 'hand' if args.operator else 'creep'}
            if coupling is not None:
                expected['stiffness_expected_nm_per_rad'] = met[0]
            bags.append(_record_run(session, run, args.out, settle, apply_load, expected))
        bar.close()
    return run_with_session(args, body, sim=not args.operator)


def _ramp_torque(client, start_nm: float, target_nm: float, ramp_s: float) -> float:
    """Change the sim's load from `start_nm` to `target_nm` over `ramp_s` of the joint's
    clock, along `experiment.loading`'s S-curve; returns the torque now on the link."""
    from vsa_ros.experiment.loading import ramp_torque, RATE_HZ
    if ramp_s > 0.0 and target_nm != start_nm:
        # Where the curve is at the clock's time, not one update per sleep: a sleep ends
        # at a poll of the clock, and a slow poll must not stretch the ramp.
        start = client.now_ns()
        while (elapsed_s := (client.now_ns() - start) * 1e-9) < ramp_s:
            client.apply_torque(ramp_torque(start_nm, target_nm, elapsed_s, ramp_s))
            client.sleep(1.0 / RATE_HZ)
    client.apply_torque(target_nm)
    return target_nm


def believed_joint(args):
    """The joint the experiment plans with: the description's model of --joint, each
    --params file (a calibrated.yaml) on top, as its commander believes it."""
    return args.joint_target.model(tuple(args.params))


def true_joint(args):
    """The joint as the experiment's plant simulates it (its truth with --params)."""
    from vsa_ros.sim.plants import true_model
    target = args.joint_target
    truth = true_model(target.plant, target.finger_model().description, tuple(args.params))
    return truth.joints[truth.joint_names.index(target.channels.joint)]


def _single_sided(args) -> int:
    """Figure 26/29: hang masses on one cable, read its deflection, compare with the model.

    In simulation the cable end is the sim's true mechanism (no joint), read to the stated
    resolution; with --operator you type the deflection you read for each mass. The model
    column is the believed mechanism's.
    """
    import csv

    import numpy as np

    from vsa_ros.experiment.protocol import GRAVITY
    curve = believed_joint(args).curve
    # In simulation the cable end is the true mechanism (the plant's truth with the
    # --params files: sim.yaml's truth.*, or a truth_file).
    truth = curve if args.operator else true_joint(args).curve
    rows = []
    masses = np.arange(args.increment_g, args.max_g + 1e-9, args.increment_g) / 1000.0
    t_max = min(c.values(c.max_deflection_m)[0] for c in (curve, truth))
    for mass in masses:
        force = mass * GRAVITY
        if force > t_max:
            break
        model_mm = curve.deflection_at_tension(force) * 1000
        if args.operator:
            measured_mm = float(input(f'Hang {mass * 1000:.0f} g; deflection read [mm]: '))
        else:
            true_mm = truth.deflection_at_tension(force) * 1000
            measured_mm = round(true_mm / args.resolution_mm) * args.resolution_mm
        rows.append((mass * 1000, force, measured_mm, model_mm))
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / f'single_sided_{time.strftime("%Y%m%d-%H%M%S")}.csv'
    with open(path, 'w', newline='') as stream:
        writer = csv.writer(stream)
        writer.writerow(['mass_g', 'force_n', 'deflection_measured_mm', 'deflection_model_mm'])
        writer.writerows(rows)
    from vsa_ros.analysis.report import plot_single_sided
    figure = plot_single_sided(path)
    print(f'{path}\n{figure}')
    return 0


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    args.out.mkdir(parents=True, exist_ok=True)
    from vsa_ros.cli.experiment_dynamic import COMMANDS
    args.operator = getattr(args, 'operator', False)
    try:
        from vsa_ros.experiment.target import experiment_target
        args.joint_target = experiment_target(args.description, args.joint, args.plant)
        args.namespace = args.namespace or args.joint_target.namespace
        return {'stiffness': _stiffness, 'single-sided': _single_sided,
                **COMMANDS}[args.command](args)
    except (ValueError, RuntimeError, FileNotFoundError) as exc:
        print(f'vsa-experiment: error: {exc}', file=sys.stderr)
        return 2
