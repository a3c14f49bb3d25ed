"""Calibrating the joints of a coupled finger (serial routing: the distal cables cross the
proximal joints): synthetic load steps from a perturbed true finger, solved offline, then
each joint fitted with the crossing cables known, the distal joint first."""

import numpy as np
import pytest
from scipy.optimize import root

from vsa_ros.calibration.coupled import (
    calibrate_joints,
    calibration_order,
    CoupledSteps,
    joint_prior,
    own_view,
)
from vsa_ros.calibration.fit import joint_for
from vsa_ros.calibration.observations import StepObservations
from vsa_ros.model.build import model_from_file
from vsa_ros.paths import config_file
from vsa_ros.sim.truth import write_truth_description

CHANGES = {'finger_dip': {'spring_rate_scale': 1.08, 'pretension_offset_mm': 0.5},
           'finger_pip': {'joint_radius_scale': 0.95, 'spring_rate_scale': 0.94}}
#: Loads, in units of the setting's stiffness times 1 rad (on, then off again).
LOADS = (0.0, -0.04, -0.08, -0.12, -0.08, -0.04, 0.0)
#: Where the other joints are held [N*m/rad], and each joint's two settings.
HELD = {'finger_mcp': 1.6, 'finger_pip': 1.2, 'finger_dip': 0.3}
SETTINGS = {'finger_dip': (0.15, 0.3), 'finger_pip': (0.8, 1.2)}


def _runs(believed, truth, joint):
    """Load steps on `joint` at two stiffness settings, the others held by the motors the
    believed model commands; each step the true finger's equilibrium."""
    names = believed.joint_names
    i = names.index(joint)
    channels = believed.description.channels(joint)
    u, lo = (believed.cable_names.index(c) for c in (channels.motor_upper,
                                                      channels.motor_lower))
    rows, states, motors = [], [], []
    for r, k in enumerate(SETTINGS[joint]):
        k_all = [k if n == joint else HELD[n] for n in names]
        m = believed.solve(np.zeros(len(names)), k_all).motor_rad
        q = np.zeros(len(names))
        previous = None
        for load in np.array(LOADS) * k:
            tau = np.zeros(len(names))
            tau[i] = load

            def balance(x, tau=tau, m=m):
                f = truth.forces(m, x)
                return f.cable_torque_nm + f.gravity_torque_nm + tau
            solved = root(balance, q, tol=1e-12)
            assert np.abs(balance(solved.x)).max() < 1e-10, solved.message
            q = solved.x
            levers = truth.lever_angles(truth.forces(m, q).deflection_m)
            direction = 0.0 if previous is None else float(np.sign(load - previous))
            previous = load
            rows.append((r, load, q[i], levers[u], levers[lo], m[u], m[lo], direction, k, 0.0))
            states.append(q.copy())
            motors.append(m.copy())
    data = np.array(rows)
    steps = StepObservations(data[:, 0].astype(int), *(data[:, c] for c in range(1, 10)))
    return CoupledSteps(steps, np.array(states), np.array(motors))


@pytest.fixture(scope='module')
def finger(tmp_path_factory):
    believed = model_from_file(config_file('finger.yaml'))
    truth = model_from_file(write_truth_description(tmp_path_factory.mktemp('truth'),
                                                   'finger', CHANGES))
    return believed, truth


def test_the_crossing_cables_are_what_the_joint_alone_misses(finger):
    believed, _ = finger
    m = believed.solve([0.1, 0.2, 0.0], [1.2, 1.2, 0.3]).motor_rad
    q = np.array([[0.1, 0.2, 0.0]])
    *_, dip = own_view(believed, 'finger_dip', q, m[None])
    upper, lower, pip = own_view(believed, 'finger_pip', q, m[None])
    # On the dip (the last joint) nothing but its own link's weight, seen at its absolute
    # angle instead of its joint angle; the dip's cables cross the pip.
    assert abs(dip[0]) < 1e-4 and abs(pip[0]) > 1e-3
    alone = believed.joints[1].forces(upper[0], lower[0], 0.2)
    total = believed.forces(m, q[0])
    assert alone.cable_torque_nm + pip[0] + alone.gravity_torque_nm == pytest.approx(
        total.cable_torque_nm[1] + total.gravity_torque_nm[1], abs=1e-12)
    prior = joint_prior(believed, 'finger_pip')
    assert joint_for(prior).joint_radius_m == believed.joints[1].joint_radius_m
    assert calibration_order(believed, ['finger_mcp', 'finger_dip', 'finger_pip']) == \
        ['finger_dip', 'finger_pip', 'finger_mcp']


def test_each_joint_of_the_coupled_finger_is_fitted_to_its_truth(finger):
    believed, truth = finger
    runs = {j: _runs(believed, truth, j) for j in ('finger_pip', 'finger_dip')}
    results, calibrated = calibrate_joints(believed, runs)
    for joint in runs:
        i = believed.joint_names.index(joint)
        true_prior = joint_prior(truth, joint)
        fitted = results[joint].values
        for key in ('scale.spring_rate_n_per_mm', 'joint.radius_m'):
            assert fitted[key] == pytest.approx(true_prior[key], rel=0.01), (joint, key)
        assert abs(fitted['mechanism.pretension'] - true_prior['mechanism.pretension']) \
            * 50.0 < 0.1                                                     # mm
        assert calibrated.joints[i].joint_radius_m == pytest.approx(
            truth.joints[i].joint_radius_m, rel=0.01)
    # Ignoring the crossing cables, the pip's fit would be off.
    naive = dict(runs['finger_pip'].steps.__dict__)
    from vsa_ros.calibration.fit import calibrate
    alone = calibrate(joint_prior(believed, 'finger_pip'), StepObservations(**naive),
                      keys=('scale.spring_rate_n_per_mm', 'mechanism.pretension',
                            'mechanism.cable_constant', 'joint.radius_m'), bootstrap=0)
    true_rate = joint_prior(truth, 'finger_pip')['scale.spring_rate_n_per_mm']
    assert abs(alone.values['scale.spring_rate_n_per_mm'] / true_rate - 1) > 0.02


def test_a_run_on_a_joint_the_description_lacks_is_refused_naming_it(finger):
    from pathlib import Path

    from vsa_ros.analysis.bags import RunData
    from vsa_ros.calibration.coupled import coupled_steps
    believed, _ = finger
    with pytest.raises(ValueError, match="run7: a run on 'index_pip', not a joint of"):
        coupled_steps([RunData(Path('bags/run7'), {'channel.joint': 'index_pip'}, ())],
                      believed)
