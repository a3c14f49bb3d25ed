"""One stack over descriptions: `vsa-bringup finger sim` (a three-joint finger in MuJoCo)
in its own process, driven, watched and recorded with vsa-ctl; drive plans and
descriptions that do not fit refused before anything starts (test_joint_mujoco.py: the
single joint on the same nodes)."""

import subprocess

import pytest
from stack_cli import _rows, _start, _stop, _wait_running, ctl, PREFIX

from vsa_ros.paths import config_file
from vsa_ros.recording.mcap_check import check_bag

FINGER = ('--description', 'finger', '--namespace', 'fingertest')


@pytest.fixture(scope='module')
def finger(tmp_path_factory):
    bags = tmp_path_factory.mktemp('finger_bags')
    proc = _start('finger', 'sim', '--namespace', 'fingertest', '--record', '--bag-dir',
                  str(bags))
    _wait_running(*FINGER, proc=proc)
    yield bags
    _stop(proc)


def test_the_finger_follows_a_trajectory_csv_with_a_column_per_joint(finger, tmp_path):
    move = tmp_path / 'move.csv'
    move.write_text('time_s,finger_mcp.position_rad,finger_pip.position_rad,'
                    'finger_dip.stiffness_nm_per_rad\n1.0,0.2,0.1,0.4\n2.0,0.4,0.3,0.45\n')
    code, out, err = ctl(*FINGER, 'trajectory', str(move))
    assert code == 0 and 'succeeded' in out, out + err
    code, out, err = ctl(*FINGER, 'set', '--joint', 'finger_dip', '--position', '0.25')
    assert code == 0, out + err
    code, out, err = ctl(*FINGER, 'watch', '--count', '1')
    assert code == 0, out + err
    rows = _rows(out)
    assert set(rows) == {'finger_mcp', 'finger_pip', 'finger_dip'}, out
    assert float(rows['finger_mcp'][0]) == pytest.approx(0.4, abs=0.02), out
    assert float(rows['finger_pip'][0]) == pytest.approx(0.3, abs=0.02), out
    assert float(rows['finger_dip'][0]) == pytest.approx(0.25, abs=0.02), out
    assert float(rows['finger_dip'][1]) == pytest.approx(0.45, rel=0.05), out
    assert 'finger: running' in out


def test_the_finger_refuses_what_it_cannot_do(finger, tmp_path):
    code, _, err = ctl(*FINGER, 'set', '--position', '0.2')
    assert code == 2 and 'give --joint' in err and 'finger_mcp' in err
    code, _, err = ctl(*FINGER, 'set', '--joint', 'index_mcp', '--position', '0.2')
    assert code == 2 and 'not a joint of' in err
    code, _, err = ctl(*FINGER, 'set', '--joint', 'finger_pip', '--stiffness', 'nan')
    assert code == 1 and 'not a finite number' in err, err
    bad = tmp_path / 'bad.csv'
    bad.write_text('time_s,finger_tip.position_rad\n1.0,0.3\n')
    code, _, err = ctl(*FINGER, 'trajectory', str(bad))
    assert code == 2 and 'finger_tip.position_rad' in err


def test_status_and_clear_faults_reach_the_fingers_commander(finger):
    code, out, err = ctl(*FINGER, 'status')
    assert code == 0 and '/fingertest/hand_commander/finger' in out, out + err
    code, out, err = ctl(*FINGER, 'clear-faults')
    assert code == 0 and out.startswith('commander:'), out + err


def test_the_finger_is_recorded_with_its_own_topics(finger):
    code, out, err = ctl(*FINGER, 'record', 'split')
    assert code == 0, out + err
    bag = sorted(p for p in finger.iterdir() if p.is_dir())[0]
    channels, problems = check_bag(bag)
    assert not problems, problems
    topics = {c.topic for c in channels if c.messages}
    assert {'/fingertest/finger_mcp/stiffness_estimate', '/fingertest/joint_states',
            '/fingertest/motor_commands', '/fingertest/sim/ground_truth'} <= topics, topics


def test_a_plan_or_description_that_does_not_fit_is_refused_before_starting(tmp_path):
    hand_drives = config_file('presets/hand_drives.yaml')
    run = subprocess.run([str(PREFIX / 'bin/vsa-bringup'), 'finger', 'virtual_can',
                          '--hardware', str(hand_drives)],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 2, run.stdout + run.stderr
    assert str(hand_drives) in run.stderr and 'buses' in run.stderr
    assert 'finger_mcp_upper' in run.stderr
    run = subprocess.run([str(PREFIX / 'bin/vsa-bringup'), 'palm', 'sim'],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 2 and 'palm' in run.stderr
    bad = tmp_path / 'two.yaml'
    bad.write_text(config_file('finger.yaml').read_text().replace(
        'plant: mujoco', 'plant: analytic').replace(
        'lever_built: mechanism.yaml', f'lever_built: {config_file("mechanism.yaml")}'))
    run = subprocess.run([str(PREFIX / 'bin/vsa-bringup'), str(bad), 'sim'],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 2 and str(bad) in run.stderr and 'plant' in run.stderr
