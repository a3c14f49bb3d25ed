"""Faster than real time: sim_plant drives /clock, the others run on use_sim_time."""

import time

from harness import JointHarness
import pytest


@pytest.fixture
def fast_joint():
    harness = JointHarness({'sim_plant': {'publish_clock': True, 'realtime_factor': 3.0},
                            'commander': {'use_sim_time': True},
                            'pot_sensor': {'use_sim_time': True}})
    yield harness
    harness.close()


def test_sim_time_runs_faster_than_the_wall_and_the_joint_follows(fast_joint):
    commander = fast_joint.nodes['commander']
    assert commander.get_clock().ros_time_is_active
    sim0, wall0 = commander.get_clock().now().nanoseconds * 1e-9, time.monotonic()
    time.sleep(2.0)
    sim1, wall1 = commander.get_clock().now().nanoseconds * 1e-9, time.monotonic()
    # functional check, not a timing figure: sim time is driven by the sim, faster than wall
    assert 1.5 < (sim1 - sim0) / (wall1 - wall0) < 4.0
    # the sim's stamps are sim time too
    stamp = fast_joint.probe.get('truth').header.stamp
    assert abs(stamp.sec + stamp.nanosec * 1e-9 - sim1) < 1.0
    assert fast_joint.command_setpoint(0.5, 0.3) == pytest.approx(0.3, abs=0.01)
