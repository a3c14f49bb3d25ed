"""`vsa-zero finger` against `vsa-bringup finger virtual_can` (own processes): the driver
file puts one drive's 0 3000 inc away from the emulated drive's own; the finger's 9 pots,
read through the drives' analog inputs and hand_pots, say where every motor's 0 is."""

import re
import subprocess

from stack_cli import _start, _stop, _wait_running, ctl, PREFIX
import yaml

from vsa_ros.paths import config_file

WRONG = 'finger_pip_lower'
NS = 'fingerzero'


def test_zero_finds_a_wrong_offset_of_the_finger_over_canopen(tmp_path):
    data = yaml.safe_load(config_file('presets/finger_drives.yaml').read_text())
    data['/**/epos4_driver']['ros__parameters'][WRONG]['zero_offset_inc'] = 3000
    drives = tmp_path / 'finger_drives.yaml'
    drives.write_text(yaml.safe_dump(data))
    proc = _start('finger', 'virtual_can', '--namespace', NS, '--hardware', str(drives))
    try:
        _wait_running('--description', 'finger', '--namespace', NS)
        firm = tmp_path / 'firm.csv'
        firm.write_text('time_s,finger_mcp.stiffness_nm_per_rad,finger_pip.stiffness_nm_per_rad,'
                        'finger_dip.stiffness_nm_per_rad\n4.0,0.7,0.6,0.6\n')
        code, out, err = ctl('--description', 'finger', '--namespace', NS, 'trajectory',
                             str(firm))
        assert code == 0, out + err
        for _ in range(5):                       # until the levers are still
            run = subprocess.run([str(PREFIX / 'bin/vsa-zero'), 'finger', '--namespace', NS,
                                  '--hardware', str(drives)],
                                 capture_output=True, text=True, timeout=60)
            if run.returncode == 0:
                break
    finally:
        _stop(proc)
    assert run.returncode == 0, run.stdout + run.stderr
    offsets = {m: int(v) for m, v in re.findall(r'^(\w+): \{zero_offset_inc: (-?\d+)\}',
                                                run.stdout, re.M)}
    assert sorted(offsets) == sorted(f'finger_{j}_{s}' for j in ('mcp', 'pip', 'dip')
                                     for s in ('upper', 'lower')), run.stdout
    # Every true zero is 0 inc (the emulated drives' own): the 3000 inc error is found,
    # nothing is invented for the others (±300 inc: the pots' quantisation, as the hand's).
    assert all(abs(v) < 300 for v in offsets.values()), run.stdout
