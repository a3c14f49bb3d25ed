"""Sim time: sim_plant drives /clock, the others run on use_sim_time (as vsa-bringup sim
runs them by default), at whatever pace the plant manages."""

import time

from harness import JointHarness
import pytest


@pytest.fixture
def fast_joint():
    harness = JointHarness({'sim_plant': {'realtime_factor': 3.0}})
    yield harness
    harness.close()


def test_the_nodes_follow_the_clock_the_plant_drives(fast_joint):
    commander, plant = fast_joint.nodes['commander'], fast_joint.nodes['sim_plant']
    assert commander.get_clock().ros_time_is_active
    sim0 = commander.get_clock().now().nanoseconds * 1e-9
    wall0 = time.monotonic()
    assert fast_joint.wait_until(lambda: commander.get_clock().now().nanoseconds * 1e-9
                                 > sim0 + 1.0, 30.0)
    wall = time.monotonic() - wall0
    sim1 = commander.get_clock().now().nanoseconds * 1e-9
    # The commander's time is the plant's physics time (a tick of 10 ms apart at most,
    # plus delivery), not the wall's: the two differ by seconds after a second of run.
    assert -0.011 < plant.plant.time_s - sim1 < 1.0      # a starved delivery lags, never leads
    assert sim1 - sim0 <= 3.0 * wall + 0.1          # never ahead of realtime_factor
    stamp = fast_joint.probe.get('truth').header.stamp
    assert abs(stamp.sec + stamp.nanosec * 1e-9 - sim1) < 1.0
    assert fast_joint.command_setpoint(0.5, 0.3) == pytest.approx(0.3, abs=0.01)


def test_on_the_wall_clock_the_nodes_keep_the_wall():
    harness = JointHarness(sim_time=False)
    try:
        commander = harness.nodes['commander']
        assert not commander.get_clock().ros_time_is_active
        assert abs(commander.get_clock().now().nanoseconds * 1e-9 - time.time()) < 1.0
    finally:
        harness.close()
