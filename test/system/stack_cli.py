"""Helpers of the description system tests: start a bringup in its own process, run
vsa-ctl, read its watch table."""

from pathlib import Path
import signal
import subprocess
import sys

PREFIX = Path(sys.prefix)


def _start(*args):
    return subprocess.Popen([str(PREFIX / 'bin/vsa-bringup'), *args],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _stop(proc):
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=30)


def ctl(*args, timeout=90):
    run = subprocess.run([str(PREFIX / 'bin/vsa-ctl'), '--timeout', '30', *args],
                         capture_output=True, text=True, timeout=timeout)
    return run.returncode, run.stdout, run.stderr


def _rows(out: str) -> dict[str, list[str]]:
    """vsa-ctl watch's description table: joint -> its cells."""
    return {cells[0]: cells[1:] for cells in (line.split() for line in out.splitlines())
            if cells and cells[0].startswith(('finger_', 'index_'))}


def _wait_running(*description, fingers=1):
    """Until the watch table shows every finger running (the commander's diagnostics)."""
    for _ in range(10):
        code, out, _ = ctl(*description, 'watch', '--count', '1')
        if out.count(': running') == fingers:
            return
    raise AssertionError(f'not running: {out}')
