"""The MuJoCo hand generated from hand.yaml: MuJoCo's moment arms are the routing matrix R
of the model (one description, no second copy); the plant holds a solved request."""

import numpy as np
import pytest

from vsa_ros.description.mjcf import description_mjcf
from vsa_ros.sim.mujoco_plant import MujocoPlant

Q = np.tile([0.2, 0.4, 0.3], 3)
K = np.tile([0.6, 0.3, 0.2], 3)


@pytest.mark.parametrize('routing', ['serial_hand', 'axis_hand'])
def test_mujoco_moment_arms_are_the_routing_matrix(request, routing):
    hand = request.getfixturevalue(routing)
    plant = MujocoPlant(hand, with_object=False)
    rng = np.random.default_rng(1)
    for q in [np.zeros(9), *rng.uniform(-1.3, 1.3, (20, 9))]:
        plant.set_state(q, np.zeros(18))
        assert np.abs(plant.moment_arms() - hand.routing).max() < 1e-9


def test_the_model_has_what_the_description_says(serial_hand):
    import mujoco
    model = mujoco.MjModel.from_xml_string(description_mjcf(serial_hand.description))
    assert model.ntendon == 18 and model.nu == 18
    assert [model.tendon(i).name for i in range(18)] == serial_hand.cable_names
    assert model.njnt == 9 + 1                  # the hinges and the object's free joint
    assert model.body('object').mass[0] == pytest.approx(0.4)
    index_mcp = model.joint('index_mcp')
    assert model.jnt_range[index_mcp.id].tolist() == pytest.approx([-1.45, 1.45])


def test_the_plant_holds_a_solved_request_and_reads_its_levers(serial_hand):
    solved = serial_hand.solve(Q, K)
    plant = MujocoPlant(serial_hand, with_object=False)
    plant.set_state(Q, solved.motor_rad)
    for _ in range(300):
        plant.step(solved.motor_rad)
    out = plant.readout()
    assert np.abs(out.position_rad - Q).max() < 1e-4
    assert out.tension_n == pytest.approx(solved.tension_n, rel=1e-3)
    want = serial_hand.lever_angles(solved.deflection_m)
    assert out.lever_rad == pytest.approx(want, abs=1e-3)
    assert np.all(out.lever_rad > 0)


def test_a_stalled_motor_stays_where_it_was(serial_hand):
    solved = serial_hand.solve(Q, K)
    plant = MujocoPlant(serial_hand, with_object=False)
    plant.set_state(Q, solved.motor_rad)
    plant.motors.stalled[4] = True
    target = solved.motor_rad + 0.2
    for _ in range(200):
        plant.step(target)
    assert plant.motors.position_rad[4] == solved.motor_rad[4]
    assert plant.motors.position_rad[5] == pytest.approx(target[5])


def test_probing_the_sim_gives_the_models_stiffness_matrix(serial_hand):
    """What a tester measures (±torque on each joint, motors held) is K of the model,
    off-diagonals included."""
    solved = serial_hand.solve(Q, K)
    plant = MujocoPlant(serial_hand, with_object=False)
    plant.set_state(Q, solved.motor_rad)
    measured = plant.measure_stiffness(0.005)
    model = solved.stiffness_matrix_nm_per_rad
    assert np.diag(measured) == pytest.approx(K, rel=0.01)
    assert np.abs(measured - model).max() < 0.002
    assert measured[0, 1] > 0.2                  # the coupling is really there


@pytest.mark.parametrize('routing', ['serial_hand', 'axis_hand'])
def test_mujocos_restoring_torques_give_the_models_stiffness_matrix(request, routing):
    hand = request.getfixturevalue(routing)
    solved = hand.solve(Q, K)
    plant = MujocoPlant(hand, with_object=False)
    plant.set_state(Q, solved.motor_rad)
    measured = plant.restoring_stiffness(1e-3)
    assert np.abs(measured - solved.stiffness_matrix_nm_per_rad).max() < 1e-5
