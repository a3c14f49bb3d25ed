"""vsa-calibrate on bags: synthetic load steps written as the experiment writes them
(experiment/step records, joint_states, motor_states), then the console script."""

import json
from pathlib import Path
import subprocess
import sys

from synthetic import believed_values, perturbed_truth, run_protocol, SHORT

from vsa_ros.experiment.protocol import Protocol
from vsa_ros.live.schemas import cdr_from_json
from vsa_ros.recording.bag import BagRecorder

PREFIX = Path(sys.prefix)


def _write_bags(directory: Path, protocol: Protocol, **settings) -> None:
    steps = run_protocol(perturbed_truth(), believed_values(), protocol)
    for r in steps.runs:
        rows = steps.subset(steps.run == r)
        bag = BagRecorder(directory / f'run{r}', custom_data={
            'protocol': 'vsa-experiment stiffness', 'lever_angle_deg': rows.lever_angle_deg[0],
            'joint_angle_deg': rows.joint_angle_deg[0], **settings})
        for topic, msgtype in (('/vsa/experiment/step', 'std_msgs/msg/String'),
                               ('/vsa/joint_states', 'sensor_msgs/msg/JointState'),
                               ('/vsa/motor_states', 'sensor_msgs/msg/JointState')):
            bag.add_topic(topic, msgtype)
        for i in range(len(rows)):
            t0 = (i + 1) * 1_000_000_000
            for k in range(5):                       # samples inside the step's window
                stamp = t0 + k * 10_000_000
                bag.write('/vsa/joint_states', stamp, cdr_from_json(
                    'sensor_msgs/msg/JointState', {
                        'name': ['lever_upper', 'lever_lower', 'finger_joint'],
                        'position': [rows.lever_upper_rad[i], rows.lever_lower_rad[i],
                                     rows.position_rad[i]]}))
                bag.write('/vsa/motor_states', stamp, cdr_from_json(
                    'sensor_msgs/msg/JointState', {
                        'name': ['motor_upper', 'motor_lower'],
                        'position': [rows.motor_upper_rad[i], rows.motor_lower_rad[i]]}))
            bag.write('/vsa/experiment/step', t0 + 50_000_000, cdr_from_json(
                'std_msgs/msg/String', {'data': json.dumps({
                    'index': i, 'mass_kg': 0.0, 'arm_m': 0.0, 'torque_nm': rows.torque_nm[i],
                    'position_rad': rows.position_rad[i], 'window_start_ns': t0,
                    'window_end_ns': t0 + 45_000_000})}))
        bag.close()


def _calibrate(*args):
    return subprocess.run([str(PREFIX / 'bin/vsa-calibrate'), *map(str, args)],
                          capture_output=True, text=True, timeout=120)


def test_bags_in_calibrated_yaml_out(tmp_path):
    _write_bags(tmp_path / 'bags', SHORT)
    out = tmp_path / 'calibrated.yaml'
    run = _calibrate(tmp_path / 'bags', '--out', out, '--json', '--bootstrap', '5',
                     '--report', tmp_path / 'report')
    assert run.returncode == 0, run.stderr
    summary = json.loads(run.stdout.strip().splitlines()[-1])
    truth = perturbed_truth()
    spring = summary['scale.spring_rate_n_per_mm']
    assert abs(spring['value'] - truth['scale.spring_rate_n_per_mm']) < 0.02
    assert summary['rms_residual_after'] < summary['rms_residual_before']
    assert 'friction.viscous_nm_s_per_rad' in summary['unidentifiable']
    assert 'spring_rate_n_per_mm' in out.read_text()
    report = (tmp_path / 'report' / 'calibration.md').read_text()
    assert '| `scale.spring_rate_n_per_mm` | 1.892 |' in report
    assert 'friction.viscous_nm_s_per_rad' in report.split('Not identifiable')[1]
    for png in ('calibration_curve.png', 'calibration_runs.png', 'calibration_residuals.png'):
        assert (tmp_path / 'report' / png).stat().st_size > 10_000, png


def test_one_mass_one_angle_exits_1_saying_what_is_missing(tmp_path):
    _write_bags(tmp_path / 'bags', Protocol(lever_angles_deg=(30.0,), joint_angles_deg=(0.0,),
                                            arms_mm=(40.0,), repeats=1, unload=False))
    run = _calibrate(tmp_path / 'bags', '--out', tmp_path / 'c.yaml')
    assert run.returncode == 1
    assert 'nothing to fit' in run.stderr and 'two lever angles' in run.stderr
    assert not (tmp_path / 'c.yaml').exists()
    assert _calibrate(tmp_path / 'nope').returncode == 2


def test_description_runs_naming_no_joint_of_it_are_refused_naming_the_run(tmp_path):
    _write_bags(tmp_path / 'bags', SHORT, plant='mujoco', description='hand',
                **{'channel.joint': 'index_knuckle'})
    out = tmp_path / 'calibrated.yaml'
    run = _calibrate(tmp_path / 'bags', '--out', out)
    assert run.returncode == 2 and 'run0: no joint_states messages of index_knuckle' in \
        run.stderr, run.stderr
    assert not out.exists()
