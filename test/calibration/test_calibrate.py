"""Calibration recovers a perturbed "true" mechanism from load steps the sim's physics
produced (stick-slip friction included), and the commander then hits its stiffness."""

import json

from joint_solve import solve_joint
import numpy as np
import pytest
from synthetic import believed_values, CONFIG, perturbed_truth, run_protocol, SHORT
import yaml

from vsa_ros.calibration import calibrate, CalibrationError, joint_for
from vsa_ros.calibration.overlay import json_summary, overlay_text
from vsa_ros.experiment.protocol import plan_runs, Protocol
from vsa_ros.model.params import mechanism_values

FRICTION = {'coulomb_nm': 5e-4, 'tension_ratio': 0.002}
OFFSETS = (0.01, -0.008, 0.0)
#: Stated tolerances of the recovery (besides 2 sigma).
TOLERANCE = {'scale.spring_rate_n_per_mm': 0.01, 'mechanism.pretension': 0.05 / 50.0,
             'joint.radius_m': 0.005, 'mechanism.cable_constant': 0.1,
             'pot.lever_upper_offset_rad': 1e-3, 'pot.lever_lower_offset_rad': 1e-3,
             'pot.finger_joint_offset_rad': 1e-3}
RELATIVE = {'scale.spring_rate_n_per_mm', 'joint.radius_m', 'mechanism.cable_constant'}


def _truth_of(truth):
    return {**truth, 'friction.coulomb_nm': FRICTION['coulomb_nm'],
            'friction.tension_ratio': FRICTION['tension_ratio'],
            **{f'pot.{ch}_offset_rad': o for ch, o in
               zip(('lever_upper', 'lever_lower', 'finger_joint'), OFFSETS, strict=True)}}


@pytest.fixture(scope='module', params=[(1.08, 1.0, 0.95), (0.92, 1.0, 1.05)],
            ids=['spring+8%_radius-5%', 'spring-8%_radius+5%'])
def case(request):
    spring, pretension_mm, radius = request.param
    believed = believed_values()
    truth = perturbed_truth(spring, pretension_mm, radius)
    steps = run_protocol(truth, believed, SHORT, offsets=OFFSETS, **FRICTION)
    return believed, truth, steps, calibrate(believed, steps)


def test_every_identifiable_parameter_is_recovered(case):
    _, truth, _, cal = case
    true = _truth_of(truth)
    for key in TOLERANCE:
        assert key in cal.fitted, (key, cal.unidentifiable)
        value, std = cal.fitted[key]
        spread = max(std, cal.bootstrap_std[key])
        error = value - true[key]
        assert abs(error) <= 2 * spread + 1e-12 or abs(error) <= 1e-4 * abs(true[key]), \
            (key, value, true[key], std, cal.bootstrap_std[key])
        limit = TOLERANCE[key] * (abs(true[key]) if key in RELATIVE else 1.0)
        assert abs(error) <= limit, (key, value, true[key])
    assert cal.rms_after['torque'] < 0.05 * cal.rms_before['torque']


def test_friction_is_found_and_viscous_is_named_unidentifiable(case):
    _, _, _, cal = case
    # The loads crept on (experiment.loading): the joint rests at its band's edge, and the
    # fit reads the band within 2 sigma and 10 %.
    for key, true in (('friction.coulomb_nm', FRICTION['coulomb_nm']),
                      ('friction.tension_ratio', FRICTION['tension_ratio'])):
        value = cal.fitted[key][0]
        assert value == pytest.approx(true, rel=0.1), key
        assert abs(value - true) <= 2 * cal.sigma[key], (key, value, cal.sigma[key])
    assert 'friction.viscous_nm_s_per_rad' in cal.unidentifiable
    assert 'do not depend' in cal.unidentifiable['friction.viscous_nm_s_per_rad']


def _worst_stiffness_error_pct(commander_values, truth_values) -> float:
    commander, plant = joint_for(commander_values), joint_for(truth_values)
    worst = 0.0
    for run in plan_runs(commander, SHORT):
        sp = solve_joint(commander, run.stiffness_nm_per_rad, run.position_rad)
        q = plant.equilibrium(sp.motor_upper_rad, sp.motor_lower_rad)
        k = float(plant.forces(sp.motor_upper_rad, sp.motor_lower_rad, q)
                  .stiffness_nm_per_rad)
        worst = max(worst, abs(k - run.stiffness_nm_per_rad) / run.stiffness_nm_per_rad)
    return 100.0 * worst


def test_the_calibrated_commander_reaches_its_stiffness(case):
    believed, truth, _, cal = case
    before = _worst_stiffness_error_pct(believed, truth)
    after = _worst_stiffness_error_pct(cal.values, truth)
    assert before > 3.0 and after <= 3.0, (before, after)


def test_overlay_loads_after_mechanism_yaml(case, tmp_path):
    _, _, _, cal = case
    path = tmp_path / 'calibrated.yaml'
    path.write_text(overlay_text(cal, 'test runs', CONFIG / 'pot_sensor.yaml'))
    values = mechanism_values(CONFIG / 'mechanism.yaml', path)
    for key in ('scale.spring_rate_n_per_mm', 'mechanism.pretension', 'joint.radius_m'):
        assert values[key] == pytest.approx(cal.fitted[key][0], rel=1e-5)
    text = path.read_text()
    assert '+- ' in text and 'friction.viscous_nm_s_per_rad' in text   # named, not set
    pots = yaml.safe_load(text)['/**/pot_sensor']['ros__parameters']
    offset = cal.fitted['pot.lever_upper_offset_rad'][0]
    assert pots['lever_upper']['angle_a_rad'] == pytest.approx(-offset, abs=1e-6)
    summary = json.loads(json.dumps(json_summary(cal)))
    assert summary['scale.spring_rate_n_per_mm']['std'] > 0
    assert summary['rms_residual_after'] < summary['rms_residual_before']
    assert 'friction.viscous_nm_s_per_rad' in summary['unidentifiable']
    assert 'friction.viscous_nm_s_per_rad' not in summary


def test_one_mass_at_one_angle_says_what_is_missing():
    believed = believed_values()
    truth = perturbed_truth()
    one = Protocol(lever_angles_deg=(30.0,), joint_angles_deg=(0.0,), arms_mm=(40.0,),
                   repeats=1, unload=False)
    steps = run_protocol(truth, believed, one)
    with pytest.raises(CalibrationError, match='nothing to fit') as info:
        calibrate(believed, steps)
    assert 'two loads' in str(info.value) and 'two lever angles' in str(info.value)


def test_no_data_at_all():
    steps = run_protocol(perturbed_truth(), believed_values(), SHORT)
    with pytest.raises(CalibrationError, match='no load steps'):
        calibrate(believed_values(), steps.subset(np.zeros(len(steps), dtype=bool)))


def test_single_sided_runs_alone_fit_the_mechanism_and_name_the_joint_unidentifiable(tmp_path):
    from vsa_ros.calibration import read_single_sided
    from vsa_ros.calibration.observations import StepObservations
    believed, truth = believed_values(), perturbed_truth()
    curve = joint_for(truth).curve
    rows = ['mass_g,force_n,deflection_measured_mm,deflection_model_mm']
    for grams in range(50, 3001, 50):
        force = grams / 1000 * 9.81
        measured = round(curve.deflection_at_tension(force) * 1000 / 0.5) * 0.5
        rows.append(f'{grams},{force},{measured},0')
    path = tmp_path / 'single_sided_1.csv'
    path.write_text('\n'.join(rows) + '\n')
    empty = StepObservations(*(np.array([]) for _ in range(10)))
    cal = calibrate(believed, empty, [read_single_sided(path)], bootstrap=0)
    assert cal.fitted['scale.spring_rate_n_per_mm'][0] == pytest.approx(
        truth['scale.spring_rate_n_per_mm'], rel=0.03)
    for key in ('joint.radius_m', 'friction.coulomb_nm', 'friction.viscous_nm_s_per_rad'):
        assert key in cal.unidentifiable, key
    assert not any(k.startswith('pot.') for k in cal.fitted)


def test_a_friction_the_data_want_at_zero_is_reported_at_its_bound():
    """No tension friction in the truth: its estimate sits on the bound 0, where the
    residuals do depend on it (trf gives it a zero Jacobian column all the same)."""
    believed = believed_values()
    truth = perturbed_truth(1.0, 0.0, 1.0)
    steps = run_protocol(truth, believed, SHORT, coulomb_nm=3e-4, tension_ratio=0.0)
    cal = calibrate(believed, steps, bootstrap=0)
    key = 'friction.tension_ratio'
    assert key not in cal.unidentifiable, cal.unidentifiable
    assert key in cal.at_bound and cal.at_bound[key] == pytest.approx(0.0, abs=1e-9)
    assert cal.values[key] == cal.at_bound[key]
    assert 'friction.viscous_nm_s_per_rad' in cal.unidentifiable     # that one truly not
    assert json_summary(cal)['at_bound'] == {key: cal.at_bound[key]}
    assert 'tension_ratio: 0.0  # at the bound' in overlay_text(cal, 'test')
