"""``vsa-calibrate``: fit the mechanism model to recorded runs.

    vsa-calibrate BAG_OR_DIR... [--params config/mechanism.yaml] [--out calibrated.yaml]
                  [--pot-params config/pot_sensor.yaml] [--report DIR] [--json]

Takes stiffness-run bags (``vsa-experiment stiffness``; a directory is searched for them)
and single-sided runs (``single_sided_*.csv`` of ``vsa-experiment single-sided``), fits
(`vsa_ros.calibration.fit`) and writes the overlay (`overlay`). ``--json`` prints one
object: per fitted key ``{"value", "std"}``, ``rms_residual_before`` /
``rms_residual_after`` (torque, N·m) and ``unidentifiable``. Runs on joints of a
description (``vsa-experiment --description D --joint J``) fit each joint's
mechanism with the coupled model (`calibration.coupled`) and write a calibrated copy of
the description to ``--out`` (its mechanism files beside it; the commander takes it as
``hand_file``); ``--json`` then gives one such object per joint. Exit 0 done, 1 nothing
to fit (the message says what is missing), 2 bad arguments or files.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys

__all__ = ['main']


def _inputs(paths: list[Path]) -> tuple[list[Path], list[Path]]:
    """(stiffness bags, single-sided CSVs) under the given paths."""
    from vsa_ros.analysis.bags import protocol_of
    bags, csvs = [], []
    for path in paths:
        if path.is_file() and path.suffix == '.csv':
            csvs.append(path)
        elif (path / 'metadata.yaml').is_file():
            bags.append(path)
        elif path.is_dir():
            bags += sorted(p.parent for p in path.rglob('metadata.yaml')
                           if protocol_of(p.parent) == 'vsa-experiment stiffness')
            csvs += sorted(path.rglob('single_sided_*.csv'))
        else:
            raise FileNotFoundError(f'{path}: not a bag, a directory or a .csv')
    return bags, csvs


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='vsa-calibrate', description=__doc__.split('\n')[0])
    parser.add_argument('inputs', nargs='+', type=Path, metavar='BAG_OR_DIR')
    parser.add_argument('--params', type=Path, help='mechanism file (default: installed)')
    parser.add_argument('--pot-params', type=Path,
                        help='pot_sensor file the offsets correct (default: installed)')
    parser.add_argument('--out', type=Path, default=Path('calibrated.yaml'))
    parser.add_argument('--json', action='store_true', help='print one JSON object')
    parser.add_argument('--bootstrap', type=int, default=20, help='resamples over runs')
    parser.add_argument('--report', type=Path, metavar='DIR',
                        help='also write calibration.md and its figures into DIR')
    args = parser.parse_args(argv)

    from vsa_ros.analysis.bags import AnalysisError, read_run
    from vsa_ros.calibration import calibrate, CalibrationError, read_single_sided
    from vsa_ros.calibration.observations import steps_from_runs
    from vsa_ros.calibration.overlay import json_summary, write_overlay
    from vsa_ros.model.params import mechanism_values
    from vsa_ros.paths import config_file
    try:
        bags, csvs = _inputs(args.inputs)
        runs = [read_run(b) for b in bags]
        coupled = [r for r in runs if _per_joint(r.settings.get('description', 'joint'))]
        if coupled:
            if len(coupled) < len(runs) or csvs:
                raise ValueError('runs of the single joint (or single-sided runs) and of a '
                                 'description together: calibrate them apart')
            return _calibrate_description(coupled, args)
        single = [read_single_sided(c) for c in csvs]
        prior = mechanism_values(args.params or config_file('mechanism.yaml'))
        pots = args.pot_params or config_file('pot_sensor.yaml')
    except (FileNotFoundError, AnalysisError, CalibrationError, ValueError) as exc:
        print(f'vsa-calibrate: error: {exc}', file=sys.stderr)
        return 2
    try:
        steps = steps_from_runs(runs)
        cal = calibrate(prior, steps, single, bootstrap=args.bootstrap)
    except CalibrationError as exc:
        print(f'vsa-calibrate: {exc}', file=sys.stderr)
        return 1
    sources = f'{len(runs)} stiffness run(s), {len(single)} single-sided run(s)'
    write_overlay(cal, args.out, sources, pots)
    if args.report:
        from vsa_ros.calibration.report import write_report
        report = write_report(cal, steps, single, args.report, sources)
        if not args.json:
            print(f'report: {report}')
    if args.json:
        print(json.dumps(json_summary(cal)))
    else:
        _print_result(cal)
        print(f'RMS torque residual {cal.rms_before.get("torque", float("nan")):.3g} -> '
              f'{cal.rms_after.get("torque", float("nan")):.3g} N*m; wrote {args.out}')
    return 0


def _print_result(cal, prefix: str = '', width: int = 34) -> None:
    """A line per key: fitted (value +- σ), at a bound, or why not identifiable."""
    for key, (value, std) in cal.fitted.items():
        print(f'{prefix}{key:{width}s} {value:12.6g} +- {std:.3g}  (was {cal.prior[key]:.6g})')
    for key, value in cal.at_bound.items():
        print(f'{prefix}{key:{width}s} {value:12.6g} at bound  (was {cal.prior[key]:.6g})')
    for key, why in cal.unidentifiable.items():
        print(f'{prefix}{key:{width}s} not identifiable: {why}')


def _per_joint(description: str) -> bool:
    """Whether a description's joints have parameters of their own (under each one's topic
    folder), which a calibrated copy of it carries; the single joint's are its mechanism
    file's plain ones, which the overlay gives, on either plant."""
    from vsa_ros.description.description import description_path, load_description
    return load_description(description_path(description)).labelled


def _calibrate_description(runs, args) -> int:
    """Each joint of the description the runs name, distal first; the calibrated copy."""
    from vsa_ros.calibration import CalibrationError
    from vsa_ros.calibration.coupled import calibrate_joints, coupled_steps
    from vsa_ros.calibration.overlay import json_summary
    from vsa_ros.description.description import description_path
    from vsa_ros.description.variant import write_variant
    from vsa_ros.model.build import model_from_file
    names = {r.settings.get('description', '') for r in runs}
    if len(names) != 1:
        raise ValueError(f'runs of several descriptions {sorted(names)}: calibrate them apart')
    path = description_path(names.pop())
    hand = model_from_file(path)
    try:
        results, _ = calibrate_joints(hand, coupled_steps(runs, hand),
                                      bootstrap=args.bootstrap)
    except CalibrationError as exc:
        print(f'vsa-calibrate: {exc}', file=sys.stderr)
        return 1
    out = args.out if args.out.suffix == '.yaml' else args.out / f'calibrated_{path.stem}.yaml'
    write_variant(out, path, {j: c.estimates for j, c in results.items()})
    if args.json:
        print(json.dumps({j: json_summary(c) for j, c in results.items()}))
        return 0
    for joint, cal in results.items():
        _print_result(cal, f'{joint:14s} ', 30)
    print(f'wrote {out} (hand_file of the commander)')
    return 0
