"""ruff with the ROS (ament_flake8) settings over package, tests and benchmarks."""

from pathlib import Path
import subprocess
import sys

REPO = Path(__file__).resolve().parents[1]


def test_ruff_clean():
    run = subprocess.run([sys.executable, '-m', 'ruff', 'check', 'vsa_ros', 'test', 'benchmarks'],
                         cwd=REPO, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
