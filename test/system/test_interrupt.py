"""SIGINT or SIGTERM at any moment of the start-up ends cleanly: exit 0, no traceback, no
rosout error lines, and every bag either complete (readable, metadata.yaml) or not there."""

from pathlib import Path
import signal
import subprocess
import sys
import time

import pytest
from rosbags.rosbag2 import Reader

from vsa_ros.recording.journal import JOURNAL_NAME, read_journal

PREFIX = Path(sys.prefix)
MOMENTS_S = (0.05, 0.2, 0.4, 0.6, 0.8, 1.0, 1.3, 1.7, 2.5)


def _signals_held(pid: int) -> bool:
    """Whether the process holds SIGINT (its entry point's first act, vsa_ros.nodes.entry)."""
    try:
        status = Path(f'/proc/{pid}/status').read_text()
    except OSError:
        return True                    # gone: nothing to wait for
    blocked = next(int(line.split()[1], 16) for line in status.splitlines()
                   if line.startswith('SigBlk:'))
    return bool(blocked & (1 << (signal.SIGINT - 1)))


def _interrupt(command, delay_s, sig, after=None):
    """Start `command`, send `sig` `delay_s` after the program took control (before that
    the interpreter itself is still starting: a stop there is Python's, not ours), and
    after `after()` (if given) came true."""
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    deadline = time.monotonic() + 30.0
    while not _signals_held(proc.pid) and time.monotonic() < deadline:
        time.sleep(0.002)
    deadline = time.monotonic() + 120.0
    while after is not None and not after() and proc.poll() is None and \
            time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(delay_s)
    proc.send_signal(sig)
    try:
        out, _ = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    return proc.returncode, out


def _check_bags(folder: Path):
    if not folder.exists():
        return 0
    bags = [p for p in folder.iterdir() if p.is_dir()]
    for bag in bags:
        assert (bag / 'metadata.yaml').is_file(), f'{bag}: {list(bag.iterdir())}'
        with Reader(bag) as reader:             # readable as it is, no repair needed
            assert reader.message_count >= 0
    return len(bags)


def _assert_clean(code, out):
    assert code == 0, out[-3000:]
    assert 'Traceback' not in out, out[-3000:]
    assert 'Failed to publish log message' not in out, out[-3000:]
    assert 'Warning' not in out and 'ERROR' not in out, out[-3000:]


@pytest.mark.parametrize('delay_s', MOMENTS_S)
def test_bringup_with_recorder_interrupted_at_any_moment(tmp_path, delay_s):
    bags = tmp_path / 'bags'
    code, out = _interrupt([str(PREFIX / 'bin/vsa-bringup'), 'sim', '--record', '--bag-dir',
                            str(bags), '--namespace', f'int{int(delay_s * 100)}'],
                           delay_s, signal.SIGINT)
    _assert_clean(code, out)
    _check_bags(bags)


@pytest.mark.parametrize('delay_s', (0.3, 0.7, 1.5))
def test_the_recorder_alone_interrupted_by_sigterm(tmp_path, delay_s):
    bags = tmp_path / 'bags'
    code, out = _interrupt([str(PREFIX / 'lib/vsa_ros/recorder'), '--ros-args', '-p',
                            f'output_dir:={bags}', '-r', '__ns:=/intrec'], delay_s,
                           signal.SIGTERM)
    _assert_clean(code, out)
    _check_bags(bags)


def _journalled(bags: Path) -> int:
    """Messages in the journal of the bag being recorded under `bags` (0: none yet)."""
    try:
        return sum(isinstance(r, tuple) for journal in bags.glob(f'*/{JOURNAL_NAME}')
                   for r in read_journal(journal))
    except OSError:                      # (closed between the glob and the read)
        return 0


def test_a_late_interrupt_leaves_a_complete_bag_with_messages(tmp_path):
    """Late: the recorder well under way (its journal holds 200 messages: a wait on the
    recording, not on the wall, which a loaded machine spends starting up)."""
    bags = tmp_path / 'bags'
    code, out = _interrupt([str(PREFIX / 'bin/vsa-bringup'), 'sim', '--record', '--bag-dir',
                            str(bags), '--namespace', 'intlate'], 0.5, signal.SIGINT,
                           after=lambda: _journalled(bags) >= 200)
    _assert_clean(code, out)
    assert _check_bags(bags) == 1
    (bag,) = list(bags.iterdir())
    with Reader(bag) as reader:
        assert reader.message_count > 100
