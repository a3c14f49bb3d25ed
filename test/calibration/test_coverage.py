"""Friction read right and σ that covers the truth (issue 20), on truths the sim's own
physics answers offline (`calibration.rehearsal`): where the joint rests in its band is
read from ground truth, and random perturbed joints are calibrated and compared."""

import dataclasses

import numpy as np
import pytest
from synthetic import believed_values, perturbed_truth, SHORT

from vsa_ros.calibration import calibrate
from vsa_ros.calibration.rehearsal import calibrate_random_truths, rehearse, Truth
from vsa_ros.experiment.protocol import Protocol

SETTINGS = Protocol(lever_angles_deg=(10.0, 30.0, 50.0, 70.0), joint_angles_deg=(0.0, 20.0),
                    repeats=1)
FRICTIONS = [(1e-4, 0.0), (3e-4, 0.0), (1e-3, 0.0), (1e-4, 0.005), (1e-3, 0.005)]


@pytest.mark.parametrize('coulomb_nm, tension_ratio', FRICTIONS)
def test_a_crept_load_leaves_the_joint_at_the_edge_of_its_band(coulomb_nm, tension_ratio):
    truth = Truth(perturbed_truth(0.93, 0.6, 0.97), coulomb_nm, tension_ratio)
    run = rehearse(truth, believed_values(), SETTINGS, noise_rad=0.0)
    fractions = run.band_fraction[run.moved]
    levers = run.steps.lever_angle_deg[run.moved]
    assert set(levers) == set(SETTINGS.lever_angles_deg)     # every setting moved
    assert fractions.min() >= 0.98 and fractions.max() <= 1.0 + 1e-9, \
        {lever: fractions[levers == lever].min() for lever in set(levers)}


def test_a_load_put_on_at_once_leaves_it_anywhere():
    """What the fit used to assume about a 20-step ramp: here with a step, the ringing
    link stops deep inside its band (so the check above can fail)."""
    truth = Truth(perturbed_truth(0.93, 0.6, 0.97), 3e-4, 0.0)
    run = rehearse(truth, believed_values(), SETTINGS, ramp_s=0.0, noise_rad=0.0)
    assert np.median(run.band_fraction[run.moved]) < 0.5


def test_a_held_load_skips_only_steps_that_change_nothing():
    """The rehearsal skips the rest of a constant load once the joint sticks: what it
    ends on is what stepping every one of them gives, ringing and all."""
    from vsa_ros.calibration.fit import joint_for
    from vsa_ros.calibration.rehearsal import _held
    from vsa_ros.model.build import joint_model
    from vsa_ros.sim.plant import JointDynamics, PlantParams, PlantState, step
    joint = joint_for(perturbed_truth(0.93, 0.6, 0.97))
    params = PlantParams(joint, JointDynamics(coulomb_nm=3e-4), slot_friction=0.002)
    motors = tuple(joint_model(joint).solve([0.1], [0.5]).motor_rad)
    start = PlantState(position_rad=0.1, motor_upper_rad=motors[0], motor_lower_rad=motors[1])
    for torque in (0.0, 0.004, -0.01):                  # rests at once, rings, then sticks
        state = start
        for _ in range(600):
            state = step(params, state, *motors, torque)
        held = _held(params, start, motors, torque, 600)
        assert (held.position_rad, held.velocity_rad_s) == (state.position_rad,
                                                           state.velocity_rad_s), torque
        assert held.time_s == pytest.approx(state.time_s, abs=1e-9)
    assert state.position_rad < start.position_rad - 1e-3     # the last one moved it


TRUTHS = 10


@pytest.fixture(scope='module')
def coverage():
    return [(truth.values(), cal) for truth, cal in
            calibrate_random_truths(believed_values(), SHORT, TRUTHS, seed=20)]


def test_every_identified_key_is_within_2_sigma_in_90_pct_and_3_sigma_in_all(coverage):
    z = {}
    for true, cal in coverage:
        for key, (value, _) in cal.fitted.items():
            z.setdefault(key, []).append(abs(value - true[key]) / cal.sigma[key])
    assert {'friction.coulomb_nm', 'friction.tension_ratio', 'joint.radius_m',
            'scale.spring_rate_n_per_mm', 'pot.finger_joint_offset_rad'} <= set(z)
    for key, values in z.items():
        values = np.array(values)
        assert np.mean(values <= 2.0) >= 0.9 and values.max() <= 3.0, (key, values.round(2))


def test_dry_friction_is_read_within_20_pct(coverage):
    for true, cal in coverage:
        value, _ = cal.fitted['friction.coulomb_nm']
        assert abs(value - true['friction.coulomb_nm']) <= 0.2 * true['friction.coulomb_nm']


def test_a_key_on_its_bound_is_reported_there_not_unidentifiable(coverage):
    """The believed pretension is 0, so about half the truths have none: its estimate then
    sits on the bound 0 and says so."""
    on_bound = [(true, cal) for true, cal in coverage
                if 'mechanism.pretension' in cal.at_bound]
    assert on_bound
    for true, cal in on_bound:
        assert cal.at_bound['mechanism.pretension'] == 0.0
        assert true['mechanism.pretension'] == pytest.approx(0.0, abs=2e-3)
    for _, cal in coverage:
        assert not set(cal.unidentifiable) - {'friction.viscous_nm_s_per_rad'}, \
            cal.unidentifiable


def test_masses_hung_by_hand_name_the_friction_unidentifiable_and_fit_the_rest():
    believed = believed_values()
    truth = Truth(perturbed_truth(0.93, 0.6, 0.97), 3e-4, 0.002, (0.01, -0.01, 0.0))
    run = rehearse(truth, believed, SHORT, ramp_s=0.0)          # rings, stops anywhere
    hung = dataclasses.replace(run.steps, creep=np.zeros(len(run.steps), dtype=bool))
    cal = calibrate(believed, hung, bootstrap=0)
    for key in ('friction.coulomb_nm', 'friction.tension_ratio'):
        assert 'hung by hand' in cal.unidentifiable[key]
    spring, sd = cal.fitted['scale.spring_rate_n_per_mm']
    assert abs(spring - truth.mechanism['scale.spring_rate_n_per_mm']) <= 3 * sd
    # Taken as crept, the same steps read the friction far too low.
    crept = calibrate(believed, run.steps, bootstrap=0)
    assert crept.estimates['friction.coulomb_nm'] < 0.5 * truth.coulomb_nm
