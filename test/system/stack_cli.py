"""Helpers of the description system tests: start a bringup in its own process, run
vsa-ctl, read its watch table."""

from pathlib import Path
import signal
import subprocess
import sys
import tempfile
import time

PREFIX = Path(sys.prefix)
#: How long a bringup may take to show every finger running (well inside the test timeout).
START_S = 120.0


def _start(*args):
    """The bringup in its own process, its output kept (`log_of`)."""
    log = tempfile.NamedTemporaryFile('w+', prefix='bringup_', suffix='.log', delete=False)
    proc = subprocess.Popen([str(PREFIX / 'bin/vsa-bringup'), *args], stdout=log,
                            stderr=subprocess.STDOUT)
    proc.log_path = log.name
    return proc


#: A loaded 2-core machine starves the one process that emulates 18 drives beside MuJoCo
#: and the nodes for half a second at times (seen: motor_commands 0.5 s old, pots
#: "frozen": a still pot's reading, repeated by a drive whose plant ticks seldom; motors
#: lagging their targets by 0.3 rad for a second while the firm grasp winds them in): the
#: fingers then hold (and a tracking fault latches). Tests about
#: something else (the zeroing, the CANopen chain) give it a starved emulation's timeouts.
_STARVED_POTS = {'freeze_timeout_s': 10.0, 'sample_timeout_s': 1.0}
_STARVED_COMMANDER = {'joint_state_timeout_s': 2.0, 'motor_state_timeout_s': 2.0,
                      'tracking_timeout_s': 5.0}
#: (the single joint's description runs pot_sensor and commander on their own files: CI
#: saw the joint over CAN fault "a motor is not following" on the default 1 s)
STARVED_TIMEOUTS = {'hand_pots.yaml': _STARVED_POTS, 'pot_sensor.yaml': _STARVED_POTS,
                    'hand_commander.yaml': _STARVED_COMMANDER,
                    'commander.yaml': _STARVED_COMMANDER}


def starved_config(tmp_path, timeouts: dict[str, dict] | None = None) -> Path:
    """The installed config folder with `timeouts` (file -> parameter values; by default
    `STARVED_TIMEOUTS`) in its node files."""
    import shutil

    import yaml

    from vsa_ros.paths import config_file
    folder = tmp_path / 'config'
    shutil.copytree(config_file('hand.yaml').parent, folder)
    for name, values in (STARVED_TIMEOUTS if timeouts is None else timeouts).items():
        data = yaml.safe_load((folder / name).read_text())
        next(iter(data.values()))['ros__parameters'].update(values)
        (folder / name).write_text(yaml.safe_dump(data))
    return folder


def starved_drive_plan(tmp_path, plan: str, **drive_values) -> Path:
    """The installed drive plan `plan` (under config/) with every drive's watchdogs set
    for an emulation starved of CPU: the one process that emulates 18 drives beside MuJoCo
    and the nodes on a loaded 2-core machine stalls for a few tenths of a second at times
    (seen: the master's heartbeat missed, 0x8130; a drive's 50 ms heartbeat 0.16 s late).
    `drive_values` go on top, per drive."""
    import yaml

    from vsa_ros.paths import config_file
    data = yaml.safe_load(config_file(plan).read_text())
    params = data['/**/epos4_driver']['ros__parameters']
    for drive in (v for v in params.values() if isinstance(v, dict) and 'node_id' in v):
        drive.update({'master_heartbeat_timeout_ms': 1500, 'heartbeat_ms': 200})
    for name, values in drive_values.items():
        params[name].update(values)
    path = Path(tmp_path) / Path(plan).name
    path.write_text(yaml.safe_dump(data))
    return path


def log_of(proc, lines: int = 40) -> str:
    return ''.join(Path(proc.log_path).read_text().splitlines(True)[-lines:])


def _stop(proc):
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=30)
    Path(proc.log_path).unlink(missing_ok=True)


def ctl(*args, timeout=90):
    run = subprocess.run([str(PREFIX / 'bin/vsa-ctl'), '--timeout', '30', *args],
                         capture_output=True, text=True, timeout=timeout)
    return run.returncode, run.stdout, run.stderr


def _rows(out: str) -> dict[str, list[str]]:
    """vsa-ctl watch's description table: joint -> its cells."""
    return {cells[0]: cells[1:] for cells in (line.split() for line in out.splitlines())
            if cells and cells[0].startswith(('finger_', 'index_'))}


def _wait_running(*description, fingers=1, proc=None):
    """Until the watch table shows every finger running (the commander's diagnostics);
    failing with the bringup's log when it stopped or did not come up in START_S."""
    deadline, out = time.monotonic() + START_S, ''
    while time.monotonic() < deadline:
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f'the bringup exited ({proc.returncode}):\n{log_of(proc)}')
        try:
            _, out, _ = ctl(*description, 'watch', '--count', '1',
                            timeout=max(deadline - time.monotonic(), 5.0) + 40.0)
        except subprocess.TimeoutExpired:
            out = 'vsa-ctl watch did not end'
            continue
        if out.count(': running') == fingers:
            return
    raise AssertionError(f'not running after {START_S:g} s: {out}\n'
                         + (log_of(proc) if proc is not None else ''))
