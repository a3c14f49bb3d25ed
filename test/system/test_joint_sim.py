"""The simulated joint end to end over DDS: setpoints, loads, estimates."""

import math

from harness import JointHarness
import pytest

# (stiffness N*m/rad, position rad) across the reachable range (0.038 ... 3.48 at q0 = 0)
SETPOINTS = [(0.06, 0.0), (0.3, 0.2), (1.0, -0.4), (2.5, 0.6), (0.15, -0.9)]


@pytest.fixture(scope='module')
def joint():
    harness = JointHarness()
    yield harness
    harness.close()


@pytest.mark.parametrize('stiffness, position', SETPOINTS)
def test_settles_at_the_commanded_position(joint, stiffness, position):
    q = joint.command_setpoint(stiffness, position)
    assert q == pytest.approx(position, abs=0.01)
    assert joint.probe.get('sim/stiffness') == pytest.approx(stiffness, rel=0.02)


@pytest.mark.parametrize('stiffness, position, deflection', [
    (0.3, 0.0, 0.15), (1.0, 0.3, 0.1), (0.1, -0.3, 0.1)])
def test_load_step_deflects_by_tau_over_k_and_estimates_agree(joint, stiffness, position,
                                                              deflection):
    q0 = joint.command_setpoint(stiffness, position)
    tau = stiffness * deflection          # inside the linear range
    joint.publish('sim/external_torque', tau)
    q1 = joint.settle()
    try:
        assert (q1 - q0) == pytest.approx(tau / stiffness, rel=0.05)
        assert joint.probe.get('torque_estimate') == pytest.approx(tau, rel=0.05)
        assert joint.probe.get('stiffness_estimate') == pytest.approx(
            joint.probe.get('sim/stiffness'), rel=0.05)
    finally:
        joint.publish('sim/external_torque', 0.0)
        joint.settle()


def test_unloaded_torque_estimate_is_near_zero(joint):
    joint.command_setpoint(0.5, 0.1)
    assert abs(joint.probe.get('torque_estimate')) < 0.05 * 0.5 * 0.1


def test_motor_commands_never_jump(joint):
    joint.publish('stiffness_setpoint', 2.0)
    joint.publish('position_setpoint', -0.5)
    joint.settle()
    with joint.probe.lock:
        commands = list(joint.probe.commands[-400:])
    steps = [max(abs(a - b) for a, b in zip(c1[1], c0[1], strict=True))
             for c0, c1 in zip(commands, commands[1:], strict=False)]
    # 6 rad/s (test override) over at most a few 10 ms ticks
    assert max(steps) < 6.0 * 0.06
    assert not any(math.isnan(v) for _, c in commands for v in c)
