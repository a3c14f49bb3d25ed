"""vsa-experiment --operator: it asks for each mass; here the 'operator' hangs it on the sim."""

import builtins
import math
import re

from harness import JointHarness

from vsa_ros.analysis import analyse_run, read_run
from vsa_ros.nodes.experiment import main as experiment


def test_operator_mode_asks_for_each_mass_and_records_the_run(tmp_path, monkeypatch):
    joint = JointHarness()
    prompts = []

    def operator(prompt=''):
        prompts.append(prompt)
        hang = re.match(r'Hang (\d+) g at (\d+) mm', prompt)
        torque = 0.0
        if hang:        # hang the mass: its torque at the joint's present angle
            mass, arm = float(hang.group(1)) / 1000, float(hang.group(2)) / 1000
            torque = -mass * 9.81 * arm * math.cos(joint.position())
        joint.publish('sim/external_torque', torque)
        return ''
    monkeypatch.setattr(builtins, 'input', operator)
    try:
        code = experiment(['stiffness', '--operator', '--namespace', joint.namespace,
                           '--lever-angles', '30', '--joint-angles', '0', '--repeats', '1',
                           '--arms', '20,40', '--out', str(tmp_path), '--no-progress'])
    finally:
        joint.close()
    assert code == 0
    hangs = [p for p in prompts if p.startswith('Hang')]
    assert len(hangs) == 2 and 'at 20 mm' in hangs[0] and 'at 40 mm' in hangs[1]
    assert prompts[0].startswith('Unload')             # the unloaded reference step first
    (bag,) = [p for p in tmp_path.iterdir() if (p / 'metadata.yaml').is_file()]
    result = analyse_run(read_run(bag))
    assert result.in_linear_range == 3
    assert math.isfinite(result.stiffness_nm_per_rad)
    assert abs(result.error_pct) < 5.0
