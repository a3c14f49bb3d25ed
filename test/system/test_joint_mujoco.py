"""`vsa-bringup joint sim|virtual_can --plant mujoco`: the single joint (config/joint.yaml)
on the description's nodes in MuJoCo (over CANopen to emulated drives and their analog
inputs in virtual_can), in its own process, keeps the single joint's names: vsa-ctl
without a description drives it as it drives the analytic joint. (A module of its own:
two sims in one ROS domain would both drive /clock.)"""

import pytest
from stack_cli import (
    _rows,
    _start,
    _stop,
    _wait_running,
    ctl,
    log_of,
    starved_config,
    starved_drive_plan,
)


@pytest.mark.parametrize('mode', ['sim', 'virtual_can'])
def test_the_joint_in_mujoco_keeps_the_single_joints_names(mode, tmp_path):
    ns = f'jointmj_{mode}'
    # (a starved emulation's sensor timeouts: CI saw the joint holding, sensor data stale,
    # when vsa-ctl's trajectory came; this test is about the names)
    # (and over CAN, the drives' watchdogs of a starved emulation: CI saw the joint stop,
    # "a motor is not following", as the other virtual_can tests once did)
    drives = ('--hardware', str(starved_drive_plan(tmp_path, 'hardware.yaml'))) \
        if mode == 'virtual_can' else ()
    proc = _start('joint', mode, '--plant', 'mujoco', '--namespace', ns, '--config-dir',
                  str(starved_config(tmp_path)), *drives)
    try:
        _wait_running('--namespace', ns, '--description', 'joint', proc=proc)
        # No description given: vsa-ctl speaks the single joint's topics and names.
        code, out, err = ctl('--namespace', ns, 'set', '--stiffness', '0.5',
                             '--position', '0.2')
        assert code == 0 and 'succeeded' in out, out + err + log_of(proc)
        # (--timeout: a new participant on a loaded machine may wait long for every value)
        code, out, err = ctl('--namespace', ns, '--description', 'joint', '--timeout', '30',
                             'watch', '--count', '1')
        assert code == 0, out + err
        (row,) = _rows(out).values()
        assert float(row[0]) == pytest.approx(0.2, abs=0.01), out + log_of(proc)
        assert float(row[1]) == pytest.approx(0.5, rel=0.05), out       # stiffness_estimate
        assert row[3] != 'nan' and row[5] != 'nan', out      # lever_upper, lever_lower read
    finally:
        _stop(proc)
