"""``vsa-analyze BAG...``: stiffness per setting from recorded runs, from the bags alone."""

from __future__ import annotations

import argparse
from pathlib import Path
import sys

from vsa_ros.analysis.bags import AnalysisError, read_run
from vsa_ros.analysis.report import write_report
from vsa_ros.analysis.stiffness import analyse_run, repeatability


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='vsa-analyze', description=__doc__)
    parser.add_argument('bags', nargs='+', type=Path, help='bag directories (or their parent)')
    parser.add_argument('--out', type=Path, help='report directory (default: beside the bags)')
    args = parser.parse_args(argv)
    paths = []
    for p in args.bags:
        paths += sorted(q for q in p.iterdir() if (q / 'metadata.yaml').is_file()) \
            if p.is_dir() and not (p / 'metadata.yaml').is_file() else [p]
    try:
        results = [analyse_run(read_run(p)) for p in paths]
    except (AnalysisError, ValueError, OSError) as exc:
        print(f'vsa-analyze: error: {exc}', file=sys.stderr)
        return 2
    if not results:
        print('vsa-analyze: error: no bags found', file=sys.stderr)
        return 2
    out = args.out or paths[0].parent
    report = write_report(results, repeatability(results), out)
    print(report.read_text(encoding='utf-8').split('\n## Repeatability')[0])
    print(f'report: {report}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
