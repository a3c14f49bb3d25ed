"""Where the test suite's CPU goes: the suite run once with every test's CPU (its own and
its reaped children's) and every Python process's own CPU at its exit summed, then the
files and the programs that cost most, and one JSON line.

    python benchmarks/suite_cpu.py [--top 15] -- <pytest arguments>

The suite is CPU-bound on two cores, so its wall time follows the CPU it needs: this says
which part to make cheaper. A process killed by SIGKILL writes no record (its CPU is still
in its parent test's children figure).
"""

from __future__ import annotations

import argparse
from collections import defaultdict
import json
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parents[1]
HOOKS = Path(__file__).resolve().parent / 'suite_cpu_hooks'


def _read(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()] \
        if path.exists() else []


def _program(argv: list[str]) -> str:
    """A process's kind: the program and its first words (`vsa-bringup hand sim`)."""
    if not argv:
        return '?'
    name = Path(argv[0]).name
    if name in ('-c', '__main__.py') or name.startswith('pytest'):
        return 'python ' + name + ' (pytest workers, spawned children)'
    words = [a for a in argv[1:4] if not a.startswith(('/', '{', '-'))]
    return ' '.join([name, *words])


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    ours, pytest_args = (argv[:argv.index('--')], argv[argv.index('--') + 1:]) \
        if '--' in argv else (argv, [])
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--top', type=int, default=15, help='rows of each table')
    args = parser.parse_args(ours)
    with tempfile.TemporaryDirectory(prefix='suite_cpu_') as folder:
        log = Path(folder)
        env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                   VSA_SUITE_CPU_DIR=str(log),
                   PYTHONPATH=os.pathsep.join(filter(None, [str(HOOKS),
                                                            os.environ.get('PYTHONPATH')])))
        start = time.monotonic()
        code = subprocess.call([sys.executable, '-m', 'pytest', '-q', '-p', 'suite_cpu_plugin',
                                *pytest_args], cwd=ROOT, env=env)
        wall_s = time.monotonic() - start
        tests, processes = _read(log / 'tests.jsonl'), _read(log / 'processes.jsonl')
    by_file: dict[str, list[float]] = defaultdict(lambda: [0.0, 0.0])
    for t in tests:
        row = by_file[t['nodeid'].split('::')[0]]
        row[0] += t['self_cpu_s'] + t['children_cpu_s']
        row[1] += t['wall_s']
    by_program: dict[str, list[float]] = defaultdict(lambda: [0.0, 0])
    for p in processes:
        row = by_program[_program(p['argv'])]
        row[0] += p['cpu_s']
        row[1] += 1
    total = sum(p['cpu_s'] for p in processes)
    print(f'\npytest exit {code}, {wall_s:.0f} s of wall; {len(tests)} tests, '
          f'{len(processes)} processes, {total:.0f} s of CPU')
    print('\nfiles: CPU [s] (the tests and their children), wall [s]')
    for name, (cpu, wall) in sorted(by_file.items(), key=lambda kv: -kv[1][0])[:args.top]:
        print(f'  {cpu:7.1f} {wall:7.1f}  {name}')
    print('\nprograms: CPU [s], share, processes')
    for name, (cpu, n) in sorted(by_program.items(), key=lambda kv: -kv[1][0])[:args.top]:
        print(f'  {cpu:7.1f} {100 * cpu / max(total, 1e-9):5.1f} %  {n:4d}  {name}')
    print(json.dumps({'suite_wall_s': round(wall_s, 1), 'suite_cpu_s': round(total, 1),
                      'suite_cores_busy': round(total / wall_s, 2), 'tests': len(tests),
                      'processes': len(processes), 'pytest_exit': code}))
    return code


if __name__ == '__main__':
    sys.exit(main())
