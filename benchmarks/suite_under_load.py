"""The test suite run again and again while two CPU hogs keep both cores busy
(``make test-loaded``): each run's result and wall time, then one JSON line.

    python benchmarks/suite_under_load.py [--runs 3] [--hogs 2] -- <pytest arguments>

Exit 0 only when every run passed. Not a ``bench_*`` (``make bench`` would take half an
hour): it is the issue's "passes loaded three times in a row" check, as a command.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import subprocess
import sys
import time

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    ours, pytest_args = (argv[:argv.index('--')], argv[argv.index('--') + 1:]) \
        if '--' in argv else (argv, [])
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--runs', type=int, default=3)
    parser.add_argument('--hogs', type=int, default=2, help='busy-looping processes')
    args = parser.parse_args(ours)
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    hogs = [subprocess.Popen([sys.executable, '-c', 'while 1: pass']) for _ in range(args.hogs)]
    results = []
    try:
        for run in range(args.runs):
            start = time.monotonic()
            code = subprocess.call([sys.executable, '-m', 'pytest', '-q', *pytest_args],
                                   cwd=ROOT, env=env)
            seconds = time.monotonic() - start
            results.append({'run': run + 1, 'passed': code == 0, 'seconds': round(seconds, 1)})
            print(f'loaded run {run + 1}/{args.runs}: {"passed" if code == 0 else "FAILED"} '
                  f'in {seconds:.0f} s ({args.hogs} hogs)', flush=True)
    finally:
        for hog in hogs:
            hog.kill()
    print(json.dumps({'suite_s_loaded': [r['seconds'] for r in results],
                      'runs_passed': sum(r['passed'] for r in results), 'runs': args.runs}))
    return 0 if all(r['passed'] for r in results) else 1


if __name__ == '__main__':
    sys.exit(main())
