"""vsa-experiment --operator: it asks for each mass; here the 'operator' hangs it on the sim."""

import builtins
import math
import re
import threading
import time

from harness import JointHarness

from vsa_ros.analysis import analyse_run, read_run
from vsa_ros.cli.experiment import main as experiment


def test_operator_mode_asks_for_each_mass_and_records_the_run(tmp_path, monkeypatch):
    joint = JointHarness()
    prompts, hung, running = [], [0.0, 0.0], [True]

    def gravity():          # a hung mass pulls with m g a cos(q) wherever the link is
        while running[0]:
            joint.publish('sim/external_torque',
                          -hung[0] * 9.81 * hung[1] * math.cos(joint.position()))
            time.sleep(0.01)

    def operator(prompt=''):
        prompts.append(prompt)
        hang = re.match(r'(?:Hang|Move the) (\d+) g (?:mass back to|at) (\d+) mm', prompt)
        hung[:] = [float(hang.group(1)) / 1000, float(hang.group(2)) / 1000] if hang \
            else [0.0, 0.0]
        return ''
    monkeypatch.setattr(builtins, 'input', operator)
    threading.Thread(target=gravity, daemon=True).start()
    try:
        code = experiment(['stiffness', '--operator', '--namespace', joint.namespace,
                           '--lever-angles', '30', '--joint-angles', '0', '--repeats', '1',
                           '--arms', '20,40', '--out', str(tmp_path), '--no-progress'])
    finally:
        running[0] = False
        joint.close()
    assert code == 0
    hangs = [p for p in prompts if p.startswith('Hang')]
    assert len(hangs) == 2 and 'at 20 mm' in hangs[0] and 'at 40 mm' in hangs[1]
    assert prompts[0].startswith('Unload')             # the unloaded reference step first
    moves = [p for p in prompts if p.startswith('Move the')]
    assert len(moves) == 1 and 'back to 20 mm' in moves[0]   # then off in reverse order
    assert prompts[-1].startswith('Unload')
    (bag,) = [p for p in tmp_path.iterdir() if (p / 'metadata.yaml').is_file()]
    result = analyse_run(read_run(bag))
    assert result.in_linear_range == 5
    assert math.isfinite(result.stiffness_nm_per_rad)
    assert abs(result.error_pct) < 5.0
