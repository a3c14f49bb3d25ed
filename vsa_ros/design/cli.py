"""``vsa-design``: lever curves, the design objective, Chapter 2's optimisation, figures."""

from __future__ import annotations

import argparse
import contextlib
import json
import math
from pathlib import Path
import sys

from vsa_ros.design.optimize import BUILT_BOUNDS, optimize_lever, UNCONSTRAINED_BOUNDS
from vsa_ros.design.params_io import dump_geometry, load_geometry
from vsa_ros.model.antagonistic import AntagonisticJoint
from vsa_ros.model.build import joint_model
from vsa_ros.model.curve import MechanismCurve
from vsa_ros.model.errors import ModelError
from vsa_ros.model.lever import sweep_lever
from vsa_ros.model.objective import band_objective
from vsa_ros.model.scaling import PhysicalScale

__all__ = ['main']


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='vsa-design', description=__doc__)
    sub = parser.add_subparsers(dest='command', required=True)
    for name, text in (('curve', 'sweep the lever: angle, deflection, tension, stiffness'),
                       ('objective', 'L*: longest deflection run within ±0.05 of 2δ'),
                       ('plot', 'PNG figures of tension and stiffness vs deflection'),
                       ('report', 'objective and the joint stiffness range in SI'),
                       ('optimize', 'Chapter 2 optimisation starting from --params'),
                       ('compare', 'lever (Table 1) and slot (Table 2) curves against the ideal')):
        p = sub.add_parser(name, help=text, description=text)
        if name == 'compare':
            p.add_argument('--out', required=True, type=Path, help='output directory')
            continue
        p.add_argument('--params', required=True, type=Path,
                       help='geometry YAML (flat keys, or a ROS file with a mechanism: block)')
        p.add_argument('--n', type=int, default=1000, help='sweep points (default 1000)')
        p.add_argument('--mechanism', choices=('lever', 'slot'), default='lever',
                       help='lever (constant radius) or slot (variable-radius path)')
        p.add_argument('--path', type=Path, help='slot: path CSV to use instead of '
                       'generating one (radius,theta_deg,...)')
        p.add_argument('--no-collision-constraints', action='store_true',
                       help='slot: do not enforce the Appendix A pulley clearances on the '
                       'path points (to compare with unconstrained results)')
        if name in ('curve', 'objective', 'report'):
            p.add_argument('--json', action='store_true', help='print one JSON object')
        if name == 'plot':
            p.add_argument('--out', required=True, type=Path, help='output directory')
        if name == 'report':
            p.add_argument('--joint-radius-m', type=float, default=0.02)
            p.add_argument('--spring-rate-n-per-mm', type=float, default=1.892)
            p.add_argument('--unit-length-mm', type=float, default=50.0)
        if name == 'optimize':
            p.add_argument('--variant', choices=('built', 'unconstrained'), default='built',
                           help='built: R_M and R_G fixed (thesis prototype); '
                           'unconstrained: all eight parameters free')
            p.add_argument('--generations', type=int, default=40)
            p.add_argument('--seed', type=int, default=1)
            p.add_argument('--out', type=Path, help='also write the YAML here')
            p.add_argument('--no-progress', action='store_true')
    return parser


def _finite(values) -> list[float | None]:
    return [float(v) if math.isfinite(v) else None for v in values]


def _mechanism(args):
    """(sweep, objective, slot path or None) for --mechanism/--path."""
    geometry = load_geometry(args.params)
    if args.mechanism == 'lever':
        sweep = sweep_lever(geometry, args.n)
        return sweep, band_objective(sweep), None
    from vsa_ros.model.objective import BandObjective
    from vsa_ros.model.slot import as_sweep, generate_path, load_path_csv
    if args.path is not None:
        radius, theta = load_path_csv(args.path)
        path = None
    else:
        path = generate_path(geometry, constraints=not args.no_collision_constraints)
        radius, theta = path.radius, path.theta_deg
    sweep = as_sweep(geometry, radius, theta)
    length = float(sweep.deflection[-1])
    return sweep, BandObjective(length, 0.0, length), path


def _curve(args) -> str:
    sweep, _, _ = _mechanism(args)
    data = {'lever_angle_deg': _finite(sweep.lever_angle_deg),
            'deflection': _finite(sweep.deflection), 'tension': _finite(sweep.tension),
            'stiffness': _finite(sweep.stiffness)}
    if args.json:
        return json.dumps(data)
    rows = ['lever_angle_deg  deflection  tension  stiffness']
    step = max(1, args.n // 20)
    for i in range(0, args.n, step):
        rows.append(f'{sweep.lever_angle_deg[i]:15.3f} {sweep.deflection[i]:11.5f} '
                    f'{sweep.tension[i]:8.5f} {sweep.stiffness[i]:10.5f}')
    return '\n'.join(rows)


def _objective(args) -> str:
    _, result, path = _mechanism(args)
    data = {'objective': result.objective, 'band_start': result.band_start,
            'band_end': result.band_end}
    if args.json:
        data = {k: (v if math.isfinite(v) else None) for k, v in data.items()}
        if path is not None:
            data['ended_by'] = path.ended_by
        return json.dumps(data)
    return (f'L* = {result.objective:.4f} (band {result.band_start:.4f} -> '
            f'{result.band_end:.4f} units of deflection)' +
            (f'; the path ended by {path.ended_by}' if path is not None else ''))


def _report(args) -> str:
    geometry = load_geometry(args.params)
    result = band_objective(sweep_lever(geometry, args.n))
    scale = PhysicalScale(args.unit_length_mm, args.spring_rate_n_per_mm)
    joint = AntagonisticJoint(MechanismCurve.from_geometry(geometry, scale),
                              joint_radius_m=args.joint_radius_m)
    low, high = joint_model(joint).stiffness_band([0.0], [1.0], 'finger_joint')
    data = {'objective': result.objective, 'band_start': result.band_start,
            'band_end': result.band_end, 'force_unit_n': scale.force_unit_n(geometry),
            'cable_stiffness_n_per_mm': scale.cable_stiffness_n_per_mm(geometry),
            'stiffness_min_nm_per_rad': low, 'stiffness_max_nm_per_rad': high,
            'joint_radius_m': args.joint_radius_m,
            'max_lever_angle_deg': math.degrees(joint.max_lever_angle_rad)}
    if args.json:
        return json.dumps(data)
    return '\n'.join(f'{k:28s} {v:.5g}' for k, v in data.items())


def _plot(args) -> str:
    sweep, objective, path = _mechanism(args)
    paths = plot_design_lazy(sweep, objective, args.out, args.params.stem)
    if path is not None:
        from vsa_ros.model.slot import save_path_csv
        csv = args.out / f'{args.params.stem}_path.csv'
        save_path_csv(path, csv)
        paths.append(csv)
    return '\n'.join(str(p) for p in paths)


def _compare(args) -> str:
    from vsa_ros.design.plots import plot_comparison
    from vsa_ros.model.geometry import BUILT_LEVER, UNCONSTRAINED_LEVER
    from vsa_ros.model.slot import as_sweep, generate_path
    from vsa_ros.paths import config_file
    slot = load_geometry(config_file('presets/slot_table2.yaml'))
    path = generate_path(slot)
    curves = {'lever, Table 1 built': sweep_lever(BUILT_LEVER),
              'lever, Table 1 unconstrained': sweep_lever(UNCONSTRAINED_LEVER),
              'slot, Table 2': as_sweep(slot, path.radius, path.theta_deg)}
    return str(plot_comparison(curves, args.out))


def plot_design_lazy(*args, **kwargs):
    from vsa_ros.design.plots import plot_design  # matplotlib only when plotting
    return plot_design(*args, **kwargs)


def _optimize(args) -> str:
    start = load_geometry(args.params)
    if args.mechanism == 'slot':
        return _optimize_slot(args, start)
    bounds = dict(BUILT_BOUNDS) if args.variant == 'built' else dict(UNCONSTRAINED_BOUNDS)
    if args.variant == 'built':
        bounds['motor_radius'] = (start.motor_radius, start.motor_radius)
        bounds['guide_radius'] = (start.guide_radius, start.guide_radius)
    with _progress_bar(args, 'optimize') as progress:
        result = optimize_lever(start, bounds, seed=args.seed, max_generations=args.generations,
                                progress=progress)
    o = result.objective
    text = dump_geometry(result.geometry, (
        f'vsa-design optimize --variant {args.variant} (seed {args.seed})\n'
        f'objective L* = {o.objective:.5f} (start {result.start_objective:.5f}), '
        f'band {o.band_start:.4f} -> {o.band_end:.4f}, {result.evaluations} evaluations'))
    if args.out is not None:
        args.out.write_text(text, encoding='utf-8')
    return text.rstrip()


@contextlib.contextmanager
def _progress_bar(args, description: str):
    """A per-generation tqdm bar on stderr (none with --no-progress); yields the callback."""
    bar = None
    if not args.no_progress:
        from tqdm import tqdm
        bar = tqdm(total=args.generations, desc=description, unit='gen', file=sys.stderr)

    def progress(generation: int, best: float) -> None:
        if bar is not None:
            bar.set_postfix(L=f'{best:.4f}')
            bar.update(1)
    try:
        yield progress
    finally:
        if bar is not None:
            bar.close()


def _optimize_slot(args, start) -> str:
    from vsa_ros.design.optimize import optimize_slot
    with _progress_bar(args, 'optimize slot') as progress:
        best, objective, evaluations = optimize_slot(
            start, seed=args.seed, max_generations=args.generations,
            constraints=not args.no_collision_constraints, progress=progress)
    free = ', no collision constraints' if args.no_collision_constraints else ''
    text = dump_geometry(best, f'vsa-design optimize --mechanism slot (seed {args.seed}{free})\n'
                               f'objective L* = {objective:.5f}, {evaluations} path generations')
    if args.out is not None:
        args.out.write_text(text, encoding='utf-8')
    return text.rstrip()


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the process exit code (2 for a bad geometry or file)."""
    args = _parser().parse_args(argv)
    handler = {'curve': _curve, 'objective': _objective, 'plot': _plot, 'report': _report,
               'optimize': _optimize, 'compare': _compare}[args.command]
    try:
        print(handler(args))
    except (ModelError, OSError, ValueError) as exc:
        print(f'vsa-design: error: {exc}', file=sys.stderr)
        return 2
    return 0
