"""Analysis from bags alone: a bag written here with known steps gives the known stiffness."""

import json

import numpy as np
import pytest
from rosbags.typesys import get_typestore, Stores

from vsa_ros.analysis import analyse_run, AnalysisError, fit_line, nm_per_rad_to_n_per_mm, read_run
from vsa_ros.analysis.cli import main as analyze
from vsa_ros.analysis.stiffness import repeatability
from vsa_ros.recording import BagRecorder

TYPES = get_typestore(Stores.ROS2_JAZZY)
JointState = TYPES.types['sensor_msgs/msg/JointState']
Header = TYPES.types['std_msgs/msg/Header']
Time = TYPES.types['builtin_interfaces/msg/Time']
String = TYPES.types['std_msgs/msg/String']


def _joint_state(q, names=('lever_upper', 'lever_lower', 'finger_joint')):
    return TYPES.serialize_cdr(JointState(
        header=Header(stamp=Time(sec=0, nanosec=0), frame_id=''),
        name=list(names), position=np.array([0.3, 0.3, q] + [9.0] * (len(names) - 3)),
        velocity=np.zeros(len(names)), effort=np.zeros(0)), 'sensor_msgs/msg/JointState')


def write_run(path, k, q0=0.0, noise=0.0, repeat=1, lever=30.0, seed=0, bad_step=None,
              channels=None, extra=None):
    rng = np.random.default_rng(seed)
    names = ('lever_upper', 'lever_lower', 'finger_joint') if channels is None else \
        (channels.lever_upper, channels.lever_lower, channels.joint, 'finger_joint')
    bag = BagRecorder(path, custom_data={
        'lever_angle_deg': lever, 'joint_angle_deg': 0.0, 'repeat': repeat,
        'stiffness_cmd_nm_per_rad': k, 'linear_range_low_rad': q0 - 0.5,
        'linear_range_high_rad': q0 + 0.5,
        **({} if channels is None else channels.settings()), **(extra or {})})
    bag.add_topic('/vsa/joint_states', 'sensor_msgs/msg/JointState')
    bag.add_topic('/vsa/experiment/step', 'std_msgs/msg/String')
    t = 0
    torques = [0.0, -0.01, -0.02, -0.03, -0.04, -0.4]      # the last one is beyond range
    for i, tau in enumerate(torques):
        q = q0 + tau / k
        start = t + 1          # windows must not reach into the previous step
        for _ in range(20):
            t += 10_000_000
            bag.write('/vsa/joint_states', t, _joint_state(q + rng.normal(0, noise), names))
        record = {'index': i, 'mass_kg': 0.1, 'arm_m': 0.01 * i, 'torque_nm': tau,
                  'position_rad': q, 'window_start_ns': start,
                  'window_end_ns': t if i != bad_step else start}
        bag.write('/vsa/experiment/step', t,
                  TYPES.serialize_cdr(String(data=json.dumps(record)), 'std_msgs/msg/String'))
    bag.close()
    return path


def test_fit_line_and_r_squared():
    x = np.linspace(-1, 0, 6)
    fit = fit_line(x, 0.4 * x + 0.01)
    assert (fit.slope, fit.intercept, fit.r_squared) == pytest.approx((0.4, 0.01, 1.0))
    with pytest.raises(ValueError, match='2 distinct'):
        fit_line([1.0], [2.0])


def test_a_recorded_run_gives_its_stiffness_inside_the_linear_range(tmp_path):
    run = read_run(write_run(tmp_path / 'run', k=0.3, noise=1e-4))
    assert len(run.steps) == 6 and run.steps[2].samples == 20
    result = analyse_run(run)
    assert result.in_linear_range == 5                  # the 0.4 N*m step is left out
    assert result.stiffness_nm_per_rad == pytest.approx(0.3, rel=0.02)
    assert result.fit.r_squared > 0.999


def test_repeatability_and_report(tmp_path, capsys):
    for i, k in enumerate((0.30, 0.31)):
        write_run(tmp_path / 'bags' / f'run{i}', k=k, repeat=i + 1, seed=i)
    assert analyze([str(tmp_path / 'bags'), '--out', str(tmp_path / 'report')]) == 0
    out = capsys.readouterr().out
    assert '| 30 | +0 | 1 |' in out and '| 30 | +0 | 2 |' in out
    results = [analyse_run(read_run(p)) for p in sorted((tmp_path / 'bags').iterdir())]
    (group,) = repeatability(results)
    assert group.runs == 2 and group.mean_nm_per_rad == pytest.approx(0.305, rel=1e-3)
    for name in ('stiffness_report.md', 'stiffness_results.csv', 'stiffness_vs_lever_angle.png',
                 'stiffness_duplicates.png'):
        assert (tmp_path / 'report' / name).stat().st_size > 0
    csv = (tmp_path / 'report' / 'stiffness_results.csv').read_text()
    assert 'stiffness_fit_n_per_mm_at_50mm' in csv


def test_n_per_mm_conversion_states_its_arm():
    assert nm_per_rad_to_n_per_mm(2.5) == pytest.approx(1.0)          # 2.5 / 0.05² / 1000
    assert nm_per_rad_to_n_per_mm(2.5, arm_m=0.1) == pytest.approx(0.25)


def test_bags_that_cannot_be_analysed(tmp_path, capsys):
    with pytest.raises(AnalysisError, match='metadata.yaml'):
        read_run(tmp_path)
    write_run(tmp_path / 'gap', k=0.3, bad_step=2)
    with pytest.raises(AnalysisError, match='step 2'):
        read_run(tmp_path / 'gap')
    assert analyze([str(tmp_path / 'gap')]) == 2
    assert 'step 2' in capsys.readouterr().err


def test_a_joint_of_a_description_is_read_by_the_names_its_bag_keeps(tmp_path):
    from vsa_ros.description.description import description_path, load_description
    channels = load_description(description_path('hand')).channels('index_pip')
    bag = write_run(tmp_path / 'hand_run', 0.4, channels=channels,
                    extra={'stiffness_expected_nm_per_rad': 0.25})
    run = read_run(bag)          # a 'finger_joint' at 9 rad in the same message: not it
    assert run.steps[1].position_rad == pytest.approx(-0.01 / 0.4)
    assert run.steps[1].lever_upper_rad == pytest.approx(0.3)
    result = analyse_run(run)
    assert result.stiffness_nm_per_rad == pytest.approx(0.4)
    assert result.expected_nm_per_rad == 0.25
    assert result.error_pct == pytest.approx(60.0)      # against what the load should meet
    assert analyse_run(read_run(write_run(tmp_path / 'joint', 0.4))).error_pct == \
        pytest.approx(0.0, abs=1e-9)                    # the single joint: against k cmd
