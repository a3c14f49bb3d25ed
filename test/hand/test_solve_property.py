"""A property of the one solve, drawn by hypothesis (derandomized: the same draws every
run): for a random truth of every joint (the calibration rehearsal's generator: spring
rate ±10 %, pretension up to +1 mm, joint radius ±5 %) of a random description (joint,
finger, hand), each setting, random ones and exactly both edges of a joint's band, either
solves (and the motors hold what was asked) or is refused naming the joint and why; and
the description calibrated to that truth starts with the commander's default parameters,
its initial setpoint strictly inside every band."""

import tempfile

from hypothesis import event, given, Phase, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from vsa_ros.calibration.coupled import joint_prior
from vsa_ros.calibration.rehearsal import random_truth
from vsa_ros.control.commander import Commander, CommanderConfig
from vsa_ros.description.variant import write_variant
from vsa_ros.model.build import model_from_file
from vsa_ros.model.coupled import JointInfeasible
from vsa_ros.paths import config_file

SHIPPED = {name: model_from_file(config_file(f'{name}.yaml'))
           for name in ('joint', 'finger', 'hand')}
CALIBRATED_KEYS = ('scale.spring_rate_n_per_mm', 'mechanism.pretension', 'joint.radius_m')


def _true_copy(name: str, seed: int, folder: str):
    """The description with every joint's mechanism drawn as a built one may differ."""
    believed, rng = SHIPPED[name], np.random.default_rng(seed)
    changes = {}
    for joint in believed.joint_names:
        truth = random_truth(joint_prior(believed, joint), rng)
        changes[joint] = {k: float(truth.mechanism[k]) for k in CALIBRATED_KEYS}
    return model_from_file(write_variant(f'{folder}/calibrated_{name}.yaml', name, changes))


def _holds(model, setpoint, q, k) -> None:
    f = model.forces(setpoint.motor_rad, q)
    np.testing.assert_allclose(f.cable_torque_nm + f.gravity_torque_nm, 0.0, atol=1e-9)
    np.testing.assert_allclose(np.diag(f.stiffness_nm_per_rad), k, rtol=1e-7)


@settings(max_examples=40, deadline=None, derandomize=True, database=None,
          phases=(Phase.explicit, Phase.reuse, Phase.generate))  # (no shrinking: slow)
@given(name=st.sampled_from(sorted(SHIPPED)), seed=st.integers(0, 2 ** 31 - 1),
       fraction=st.floats(-0.95, 0.95), stiffness=st.floats(0.005, 6.0),
       edge_joint=st.integers(0, 8))
def test_every_setting_solves_or_is_refused_and_the_calibrated_copy_starts(
        name, seed, fraction, stiffness, edge_joint):
    with tempfile.TemporaryDirectory() as folder:
        model = _true_copy(name, seed, folder)
    n = model.size
    q = fraction * model.limit_rad * np.linspace(1.0, 0.5, n)
    k = np.full(n, stiffness)
    try:
        _holds(model, model.solve(q, k), q, k)
    except JointInfeasible as exc:                          # refused: which joint, and why
        assert exc.joint in model.joint_names and exc.what in ('stiffness', 'position')
        assert 'outside the reachable' in exc.reason or 'cable tension' in exc.reason
    try:                                                    # a request every band holds
        reachable, clamps = model.solve_within_reach(q, k)
    except JointInfeasible as exc:                          # a position it cannot hold
        assert exc.what == 'position' and 'cable tension' in exc.reason
        event('a position no stiffness holds')
        return
    for clamp in clamps:
        assert clamp.clamped_nm_per_rad != clamp.requested_nm_per_rad
    k = reachable.stiffness_nm_per_rad.copy()
    joint = model.joint_names[edge_joint % n]
    low, high = model.stiffness_band(q, k, joint)
    for edge in (low, high):                                # exactly on each edge
        at_edge = k.copy()
        at_edge[edge_joint % n] = edge
        try:
            _holds(model, model.solve(q, at_edge), q, at_edge)
        except JointInfeasible as exc:
            if exc.joint == joint:              # a band that reaches 0: 0 is no stiffness
                assert edge == 0.0 and 'must be > 0' in exc.reason
            else:                               # a proximal joint's band moved with it
                assert exc.reachable is not None

    event(f'{name}: solved, both edges, started')
    core = Commander(model, CommanderConfig())              # the default parameters
    assert core.setpoint is not None
    start = core.setpoint
    for i, name_i in enumerate(model.joint_names):
        low, high = model.stiffness_band(start.position_rad, start.stiffness_nm_per_rad, name_i)
        assert low < start.stiffness_nm_per_rad[i] < high
    _holds(model, start, start.position_rad, start.stiffness_nm_per_rad)


def test_the_issues_calibrated_finger_starts_inside_its_band(tmp_path):
    """The finger of the report (spring rate -8/+7/-6 %, joint radius -4/+3/+4 %,
    pretension +0.3/+0.7/+0.1 mm): the default 0.3 N*m/rad is below the mcp's band; the
    commander starts, clamped strictly inside it, and says so."""
    from vsa_ros.sim.truth import write_truth_description
    path = write_truth_description(tmp_path, 'finger', {
        'finger_mcp': {'spring_rate_scale': 0.92, 'joint_radius_scale': 0.96,
                       'pretension_offset_mm': 0.3},
        'finger_pip': {'spring_rate_scale': 1.07, 'joint_radius_scale': 1.03,
                       'pretension_offset_mm': 0.7},
        'finger_dip': {'spring_rate_scale': 0.94, 'joint_radius_scale': 1.04,
                       'pretension_offset_mm': 0.1}})
    model = model_from_file(path)
    with pytest.raises(JointInfeasible) as caught:
        model.solve(np.zeros(3), np.full(3, 0.3))
    low, _ = caught.value.reachable
    assert caught.value.joint == 'finger_mcp' and low > 0.3
    core = Commander(model, CommanderConfig())
    assert low < core.setpoint.stiffness_nm_per_rad[0] < low * (1 + 1e-6)
    (warning,) = core.start_events
    assert warning.field == 'finger_mcp/stiffness_setpoint' and 'clamped to' in warning.message
    _holds(model, core.setpoint, np.zeros(3), core.setpoint.stiffness_nm_per_rad)
