"""hand_pots over real DDS: 27 pot_raw/<channel> volts -> joint_states, bad channels per finger."""

import itertools
import math
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
import pytest
import rclpy
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from vsa_ros.nodes._ros import events_executor
from vsa_ros.nodes.pot_sensor import HandPotsNode
from vsa_ros.params import ParameterError
from vsa_ros.sensing.params import JOINT_POT_OFFSET_V, LEVER_POT_OFFSET_V, POT_VOLTS_PER_RAD

JOINTS = [f'{f}_{j}' for f in ('index', 'middle', 'thumb') for j in ('mcp', 'pip', 'dip')]
LEVERS = [f'{j}_lever_{s}' for j in JOINTS for s in ('upper', 'lower')]
CHANNELS = JOINTS + LEVERS
ANGLES = dict(zip(CHANNELS, np.linspace(0.05, 0.9, len(CHANNELS)), strict=True))
#: The default calibration reads a lever's 0 rad at 0.5 V, a joint's at 2.5 V (the sims').
OFFSET_V = {ch: JOINT_POT_OFFSET_V if ch in JOINTS else LEVER_POT_OFFSET_V for ch in CHANNELS}
_n = itertools.count()


@pytest.fixture
def pots():
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    ns = f'/pots{next(_n)}'
    node = HandPotsNode(context=ctx, namespace=ns, parameter_overrides=[
        Parameter('sample_timeout_s', value=0.3), Parameter('freeze_timeout_s', value=0.0)])
    probe = rclpy.create_node('probe', namespace=ns, context=ctx)
    got = {'states': [], 'diag': {}}
    probe.create_subscription(JointState, 'joint_states', got['states'].append, 50)
    probe.create_subscription(DiagnosticArray, '/diagnostics', lambda m: got['diag'].update(
        {s.name.rsplit('/', 1)[-1]: s for s in m.status if '/hand_pots/' in s.name}), 50)
    raw = {ch: probe.create_publisher(Float64, f'pot_raw/{ch}', 10) for ch in CHANNELS}
    executor = events_executor(ctx)
    executor.add_node(node)
    executor.add_node(probe)
    # Spun in turns, stopped and joined before the executor goes: rclpy's shutdown of an
    # executor that another thread spins races its guard condition ("destruction was
    # requested").
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            executor.spin_once(timeout_sec=0.05)
    spinner = threading.Thread(target=spin, daemon=True)
    spinner.start()
    yield node, raw, got
    stop.set()
    spinner.join(timeout=10.0)
    executor.shutdown()
    node.destroy_node()
    probe.destroy_node()
    rclpy.shutdown(context=ctx)


def _feed(raw, seconds, skip=(), override=None):
    """Publish every channel's volts at ~100 Hz for `seconds` (tiny noise: not frozen)."""
    override = override or {}
    end = time.monotonic() + seconds
    k = 0
    while time.monotonic() < end:
        for ch, pub in raw.items():
            if ch in skip:
                continue
            volts = override.get(ch, OFFSET_V[ch] + POT_VOLTS_PER_RAD * ANGLES[ch]
                                 + 0.0005 * (k % 2))
            pub.publish(Float64(data=volts))
        k += 1
        time.sleep(0.01)


def _wait_for_pubs(node, raw):
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline:
        if all(p.get_subscription_count() > 0 for p in raw.values()):
            return
        time.sleep(0.02)
    raise AssertionError('hand_pots did not subscribe to every pot_raw channel')


def test_volts_of_every_channel_become_joint_states(pots):
    node, raw, got = pots
    _wait_for_pubs(node, raw)
    _feed(raw, 1.0)
    last = got['states'][-1]
    assert sorted(last.name) == sorted(CHANNELS)
    for name, position, velocity in zip(last.name, last.position, last.velocity, strict=True):
        assert position == pytest.approx(ANGLES[name], abs=2e-3), name
        assert abs(velocity) < 0.5, name
    assert got['diag']['index'].level == b'\x00' and got['diag']['thumb'].message == 'ok'


def test_a_bad_channel_is_nan_named_and_reported_for_its_finger_only(pots, capfd):
    node, raw, got = pots
    _wait_for_pubs(node, raw)
    _feed(raw, 0.5)
    _feed(raw, 0.5, override={'middle_pip': math.nan, 'thumb_dip_lever_lower': 4.99})
    last = dict(zip(got['states'][-1].name, got['states'][-1].position, strict=True))
    assert math.isnan(last['middle_pip']) and math.isnan(last['thumb_dip_lever_lower'])
    assert last['index_mcp'] == pytest.approx(ANGLES['index_mcp'], abs=2e-3)
    assert last['middle_mcp'] == pytest.approx(ANGLES['middle_mcp'], abs=2e-3)
    err = capfd.readouterr().err
    assert 'middle: channel invalid: middle_pip: reading nan V is not a number' in err
    assert 'thumb_dip_lever_lower: 4.9900 V outside 0.05 ... 4.95 V' in err
    _feed(raw, 1.1, override={'middle_pip': math.nan, 'thumb_dip_lever_lower': 4.99})
    diag = got['diag']
    assert diag['middle'].level == b'\x02' and 'middle_pip' in diag['middle'].message
    assert diag['thumb'].level == b'\x02' and diag['index'].level == b'\x00'
    assert {kv.key: kv.value for kv in diag['middle'].values}['invalid_channels'] == '1'
    _feed(raw, 0.5)                                       # good readings return
    last = dict(zip(got['states'][-1].name, got['states'][-1].position, strict=True))
    assert last['middle_pip'] == pytest.approx(ANGLES['middle_pip'], abs=2e-3)
    assert 'middle: all channels valid' in capfd.readouterr().err


def test_a_silent_finger_is_left_out_and_a_stopped_channel_goes_nan(pots, capfd):
    node, raw, got = pots
    _wait_for_pubs(node, raw)
    thumb = [ch for ch in CHANNELS if ch.startswith('thumb')]
    _feed(raw, 0.6, skip=thumb)                           # the thumb's pots never heard
    last = got['states'][-1]
    assert sorted(last.name) == sorted(ch for ch in CHANNELS if ch not in thumb)
    _feed(raw, 0.8, skip=['index_dip'])                   # one channel stops
    last = dict(zip(got['states'][-1].name, got['states'][-1].position, strict=True))
    assert math.isnan(last['index_dip']) and not math.isnan(last['index_pip'])
    assert 'thumb_mcp' in last
    err = capfd.readouterr().err
    assert 'index: channel invalid: index_dip: no sample for' in err
    assert err.count('index_dip: no sample for') == 1, err   # logged once, not every tick


def test_a_bad_calibration_is_named_at_start():
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        with pytest.raises(ParameterError, match='index_pip.volts_b=2.5'):
            HandPotsNode(context=ctx, parameter_overrides=[
                Parameter('index_pip.volts_b', value=2.5)])
    finally:
        rclpy.shutdown(context=ctx)


def test_one_clock_reading_gives_one_joint_states_even_when_ticks_bunch():
    """On sim time two ticks can see one clock (two /clock messages taken before the timer
    ran); the second is not a new reading: one joint_states per stamp (a reader matching
    /tf to joint_states by stamp found the other). The volts come in process here, as
    vsa-bringup hands them over."""
    from rosgraph_msgs.msg import Clock

    from vsa_ros.sensing.feed import VoltsFeed
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    ns = f'/pots{next(_n)}'
    feed = VoltsFeed(CHANNELS)
    node = HandPotsNode(volts_feed=feed, context=ctx, namespace=ns, parameter_overrides=[
        Parameter('use_sim_time', value=True)])
    probe = rclpy.create_node('probe', namespace=ns, context=ctx)
    stamps: list[int] = []
    probe.create_subscription(JointState, 'joint_states', lambda m: stamps.append(
        m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec), 50)
    clock = probe.create_publisher(Clock, '/clock', 10)
    executor = events_executor(ctx)
    executor.add_node(node)
    executor.add_node(probe)
    try:
        deadline = time.monotonic() + 10
        while node.count_subscribers('joint_states') < 1 or clock.get_subscription_count() < 1:
            assert time.monotonic() < deadline, 'no match'
            executor.spin_once(timeout_sec=0.05)
        for ns_now in (1_000_000_000, 1_020_000_000):          # two periods at once
            msg = Clock()
            msg.clock.sec, msg.clock.nanosec = divmod(ns_now, 1_000_000_000)
            clock.publish(msg)
        while node.get_clock().now().nanoseconds < 1_020_000_000:
            assert time.monotonic() < deadline, 'the clock did not reach 1.02 s'
            executor.spin_once(timeout_sec=0.05)
        feed.put({ch: OFFSET_V[ch] + POT_VOLTS_PER_RAD * ANGLES[ch] for ch in CHANNELS})
        node._on_timer()                       # as the timer would, twice at 1.02 s
        node._on_timer()
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
    finally:
        executor.shutdown()
        node.destroy_node()
        probe.destroy_node()
        rclpy.shutdown(context=ctx)
    assert 1_020_000_000 in stamps, stamps
    assert len(stamps) == len(set(stamps)), stamps
