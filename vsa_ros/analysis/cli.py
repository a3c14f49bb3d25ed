"""``vsa-analyze BAG...``: results of recorded runs, from the bags alone.

Static stiffness runs (``vsa-experiment stiffness``) give fits, R², repeatability; the
dynamic ones (frequency-response, step-load, track) give a Bode plot with the identified
natural frequency and damping, step metrics and tracking errors. Bags of both kinds may be
mixed; each gets its report in the output directory.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys

from vsa_ros.analysis.bags import (
    AnalysisError,
    DYNAMIC_PROTOCOLS,
    protocol_of,
    read_dynamic_run,
    read_run,
)
from vsa_ros.analysis.report import write_report
from vsa_ros.analysis.stiffness import analyse_run, repeatability


def _dynamic_report(paths: list[Path], out: Path) -> Path:
    from vsa_ros.analysis.dynamic_report import (
        analyse_frequency,
        analyse_step,
        analyse_track,
        write_dynamic_report,
    )
    frequency, steps, tracks = [], [], []
    for path in paths:
        run = read_dynamic_run(path)
        kind = run.settings['protocol']
        if kind.endswith('frequency-response'):
            frequency.append(analyse_frequency(run))
        elif kind.endswith('step-load'):
            steps.append((run, analyse_step(run)))
        else:
            tracks.append(analyse_track(run))
    return write_dynamic_report(frequency, steps, tracks, out)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='vsa-analyze', description=__doc__.split('\n')[0])
    parser.add_argument('bags', nargs='+', type=Path, help='bag directories (or their parent)')
    parser.add_argument('--out', type=Path, help='report directory (default: beside the bags)')
    args = parser.parse_args(argv)
    paths = []
    for p in args.bags:
        paths += sorted(q for q in p.iterdir() if (q / 'metadata.yaml').is_file()) \
            if p.is_dir() and not (p / 'metadata.yaml').is_file() else [p]
    if not paths:
        print('vsa-analyze: error: no bags found', file=sys.stderr)
        return 2
    dynamic = [p for p in paths if protocol_of(p) in DYNAMIC_PROTOCOLS]
    static = [p for p in paths if p not in dynamic]
    out = args.out or paths[0].parent
    try:
        if static:
            results = [analyse_run(read_run(p)) for p in static]
            report = write_report(results, repeatability(results), out)
            print(report.read_text(encoding='utf-8').split('\n## Repeatability')[0])
            print(f'report: {report}')
        if dynamic:
            report = _dynamic_report(dynamic, out)
            print(report.read_text(encoding='utf-8'))
            print(f'report: {report}')
    except (AnalysisError, ValueError, OSError) as exc:
        print(f'vsa-analyze: error: {exc}', file=sys.stderr)
        return 2
    return 0
