"""vsa-demo on the descriptions the joint's own demo does not cover: the finger, and the
joint in MuJoCo (`--quick`, the sim twice as fast on its clock). Each starts its own
vsa-bringup, drives it over DDS, records a bag and writes a report whose figures say what
the sim measured: every joint's stiffness as requested and the bend reached."""

import json
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest
import yaml

PREFIX = Path(sys.prefix)


@pytest.mark.parametrize('argv, label, joints', [
    (['finger'], 'finger', ['finger_mcp', 'finger_pip', 'finger_dip']),
    (['joint', '--plant', 'mujoco'], 'joint_mujoco', ['finger_joint']),
])
def test_the_demo_commands_measures_and_records_the_description(tmp_path, argv, label,
                                                                 joints):
    run = subprocess.run([str(PREFIX / 'bin/vsa-demo'), *argv, '--quick', '--realtime-factor',
                          '2', '--out', str(tmp_path)], capture_output=True, text=True,
                         timeout=240)
    out = tmp_path / label
    assert run.returncode == 0, run.stdout + run.stderr + (out / 'bringup.log').read_text()
    report = json.loads((out / f'{label}_report.json').read_text())
    assert report['joints'] == joints and report['trajectories_refused'] == []
    for key in ('stiffness_open_compliant', 'stiffness_bent_compliant'):
        requested = np.array(report[key]['requested'])
        measured = np.diag(np.array(report[key]['measured']))
        assert measured == pytest.approx(requested, rel=0.03), key
    bend = report['bend']
    assert bend['reached_rad'] == pytest.approx(bend['commanded_rad'], abs=0.005)
    assert max(bend['commanded_rad']) > 0.3            # it did bend
    text = (out / f'{label}_report.md').read_text()
    assert '## The bend' in text and joints[-1] in text
    assert report['pictures'] or report['pictures_missing_because']
    bags = list((out / 'bags').glob('*/metadata.yaml'))
    assert len(bags) == 1
    info = yaml.safe_load(bags[0].read_text())['rosbag2_bagfile_information']
    topics = {t['topic_metadata']['name']: t['message_count']
              for t in info['topics_with_message_count']}
    assert topics[f'/demo_{label}/joint_states'] > 100, topics
    assert not list(out.glob('realtime*.yaml'))


def test_an_unknown_description_is_named(tmp_path):
    run = subprocess.run([str(PREFIX / 'bin/vsa-demo'), 'no_such_hand', '--out', str(tmp_path)],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 2 and 'no_such_hand' in run.stderr and 'neither a description' \
        in run.stderr, run.stderr
