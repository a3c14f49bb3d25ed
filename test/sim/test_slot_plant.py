"""The sim with `mechanism.kind: slot`: the joint works on the slot curve; roller friction
shows as hysteresis (the prototype's binding)."""

import dataclasses

from joint_solve import solve_joint
import pytest
import rclpy
from rclpy.parameter import Parameter

from vsa_ros.model.params import build_joint, MECHANISM_PARAMS
from vsa_ros.params import ParameterError
from vsa_ros.sim.plant import PlantParams, PlantState, step


def _values(**changes):
    values = {s.name: s.default for s in MECHANISM_PARAMS}
    values.update({'mechanism.kind': 'slot', 'mechanism.motor_radius': 0.2394,
                   'mechanism.spring_radius': 0.1371, 'mechanism.guide_radius': 0.2321,
                   'mechanism.lever_length': 0.5291, 'mechanism.spring_length': 0.7537,
                   'mechanism.theta_i_deg': 62.64, 'mechanism.spring_constant': 3.5121,
                   'mechanism.pretension': 0.0221, 'mechanism.cable_constant': 45000.0,
                   'scale.spring_rate_n_per_mm': 3.012, 'joint.max_lever_angle_deg': 60.0})
    values.update(changes)
    return values


@pytest.fixture(scope='module')
def slot_joint():
    return build_joint(_values())


def _settle(params, targets, seconds, torque=0.0, state=None):
    state = state or PlantState()
    for _ in range(int(seconds / params.step_s)):
        state = step(params, state, *targets, torque)
    return state


def test_the_joint_holds_its_setpoint_on_the_slot_curve(slot_joint):
    sp = solve_joint(slot_joint, 0.4, 0.1)
    s = _settle(PlantParams(slot_joint), (sp.motor_upper_rad, sp.motor_lower_rad), 3.0)
    assert s.position_rad == pytest.approx(0.1, abs=2e-3)


def test_roller_friction_leaves_the_joint_where_the_load_pushed_it(slot_joint):
    sp = solve_joint(slot_joint, 0.4, 0.0)
    targets = (sp.motor_upper_rad, sp.motor_lower_rad)
    offsets = []
    for friction in (0.0, 0.1):
        params = dataclasses.replace(PlantParams(slot_joint), slot_friction=friction)
        s = _settle(params, targets, 2.0)
        q0 = s.position_rad
        s = _settle(params, targets, 1.0, torque=-0.06, state=s)
        s = _settle(params, targets, 2.0, state=s)               # load removed
        offsets.append(abs(s.position_rad - q0))
    assert offsets[0] < 2e-3 < offsets[1]                        # hysteresis with friction


def test_slot_travel_limits_the_lever_angle_parameter():
    with pytest.raises(ParameterError, match='joint.max_lever_angle_deg'):
        build_joint(_values(**{'joint.max_lever_angle_deg': 80.0}))


def test_sim_node_runs_a_slot_from_a_path_file(tmp_path):
    from vsa_ros.model.slot import generate_path, save_path_csv
    from vsa_ros.nodes.plant import SimPlantNode
    geometry = build_joint(_values()).curve.geometry
    save_path_csv(generate_path(geometry), tmp_path / 'path.csv')
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        node = SimPlantNode(context=ctx, namespace='/slot', parameter_overrides=[
            Parameter(k, value=v) for k, v in _values(**{
                'mechanism.path_file': str(tmp_path / 'path.csv'),
                'dynamics.slot_friction': 0.1}).items()])
        assert node.plant.params.slot_friction == 0.1
        assert node.plant.params.joint.curve.max_lever_angle_rad == pytest.approx(1.19, abs=0.02)
        node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)
