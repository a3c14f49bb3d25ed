"""The driver on the wire: a whole scenario recorded by a passive listener and audited
against CiA 301 / 402 ordering rules (wire_audit.py), plus the strict emulator's refusals."""

import itertools
import struct
import time

import can
import pytest
from wire_audit import audit, Frame, Trace

from vsa_ros.epos4 import DriveConfig, DriveFault, Epos4Bus, VirtualEpos4
from vsa_ros.epos4 import frames as f
from vsa_ros.epos4.cia402 import State
from vsa_ros.epos4.master import CanopenMaster
from vsa_ros.epos4.objects import OBJECTS

_n = itertools.count()
CSP = DriveConfig(1, 'motor_upper', mode='csp')
PPM = DriveConfig(2, 'motor_lower', mode='ppm')


def _wait(predicate, timeout=3.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.005)
    return predicate()


@pytest.fixture
def wire():
    channel = f'wire_{next(_n)}_{time.monotonic_ns()}'
    buses = [can.Bus(interface='virtual', channel=channel) for _ in range(2)]
    emulators = [VirtualEpos4(buses[0], 1), VirtualEpos4(buses[1], 2)]
    trace = Trace(channel)
    for e in emulators:
        e.start()
    opened = []

    def driver():
        bus = can.Bus(interface='virtual', channel=channel)
        opened.append(bus)
        return Epos4Bus(bus, [CSP, PPM], cycle_hz=500.0)
    yield driver, emulators, trace
    trace.stop()
    for e in emulators:
        e.stop()
    for b in buses + opened:
        b.shutdown()


def _enable_all(drives):
    for d in drives.drives.values():
        d.enable()


def test_a_whole_scenario_keeps_the_wire_rules_and_restarts_cleanly(wire):
    driver, (v1, v2), trace = wire
    drives = driver()
    drives.start()
    _enable_all(drives)
    csp, ppm = drives.drives['motor_upper'], drives.drives['motor_lower']
    # PPM moves, the first straight after enabling (the move a real drive would lose)
    ppm.set_target(1.0)
    assert _wait(lambda: abs(ppm.status().position_rad - 1.0) < 1e-4)
    ppm.set_target(0.3)
    for i in range(1, 26):                                # a CSP stream meanwhile
        csp.set_target(0.02 * i)
        time.sleep(0.01)
    assert _wait(lambda: abs(ppm.status().position_rad - 0.3) < 1e-4)
    assert _wait(lambda: abs(csp.status().position_rad - 0.5) < 1e-4)
    # an injected overvoltage, reset by request
    v1.inject_fault(0x3210, 0x04)
    assert _wait(lambda: csp.state is State.FAULT)
    csp.clear_fault()
    csp.enable()
    # the master falls silent: both drives fault 0x8130; recovery re-boots them
    drives.master.stop_heartbeat()
    assert _wait(lambda: csp.state is State.FAULT and ppm.state is State.FAULT)
    drives.master.start_heartbeat(0.1)
    for d in (csp, ppm):
        d.clear_fault()
        d.enable()
    ppm.set_target(0.8)
    assert _wait(lambda: abs(ppm.status().position_rad - 0.8) < 1e-4)
    # a drive's own heartbeat stops: reported, then recovered by a re-boot
    v2.send_heartbeat = False
    assert _wait(lambda: not ppm.status().alive)
    v2.send_heartbeat = True
    ppm.clear_fault()
    ppm.enable()
    drives.close()
    time.sleep(0.6)                                       # twice the drives' 300 ms watch
    assert v1.state is State.SWITCH_ON_DISABLED and v2.state is State.SWITCH_ON_DISABLED
    emcy_after_close = [c for n in (1, 2) for c in trace.emcy_codes(n) if c == 0x8130]
    assert len(emcy_after_close) == 2                     # the two of the silent master only
    # restart against the same drives: it enables cleanly, the first PPM move is taken
    again = driver()
    again.start()
    _enable_all(again)
    again.drives['motor_lower'].set_target(0.1)
    assert _wait(lambda: abs(again.drives['motor_lower'].status().position_rad - 0.1) < 1e-4)
    again.close()
    violations = audit(trace.stop(), ppm_nodes={2})
    assert violations == [], '\n'.join(violations)
    assert v2.ignored_setpoints == 0        # every PPM move of the scenario was taken


def test_a_drive_found_faulted_at_boot_is_named_not_crashed(wire):
    driver, (v1, _), _trace = wire
    v1.inject_fault(0x3210, 0x04)                         # faulted before we start
    drives = driver()
    try:
        drives.start()
        csp = drives.drives['motor_upper']
        assert csp.found_faulted
        assert 'overvoltage' in csp.status().last_emcy and 'found in fault' in \
            csp.status().last_emcy
        with pytest.raises(DriveFault, match='node 1: drive fault 0x3210'):
            csp.enable()
        csp.clear_fault()
        csp.enable()
        assert v1.state is State.OPERATION_ENABLED
    finally:
        drives.close()


# -- the audit itself: each rule catches the defect it is for ------------------------------
def _frames(*items):
    return [Frame(0.001 * i, cob, bytes(data)) for i, (cob, data) in enumerate(items)]


def _rpdo(node, cw, target=0):
    return 0x200 + node, struct.pack('<Hi', cw, target)


def _tpdo(node, sw, pos=0):
    return 0x180 + node, struct.pack('<Hi', sw, pos)


def test_audit_catches_a_set_point_raised_with_enable_operation():
    trace = _frames((0x700 + 2, [0]), (0, [1, 2]), _tpdo(2, 0x0033), _rpdo(2, 0x000F),
                    _rpdo(2, 0x003F))
    assert any(v.startswith('R2') for v in audit(trace, ppm_nodes={2}))


def test_audit_catches_a_set_point_dropped_before_acknowledge():
    trace = _frames((0x700 + 2, [0]), (0, [1, 2]), _tpdo(2, 0x0037), _rpdo(2, 0x000F),
                    _rpdo(2, 0x003F), _tpdo(2, 0x0037), _rpdo(2, 0x000F))
    assert any('before acknowledge' in v for v in audit(trace, ppm_nodes={2}))


def test_audit_catches_process_data_during_a_reboot():
    trace = _frames((0x700 + 1, [0]), (0, [1, 1]), _tpdo(1, 0x0037), _rpdo(1, 0x000F),
                    (0, [0x82, 1]), _rpdo(1, 0x000F), (0x700 + 1, [0]), _rpdo(1, 0x000F))
    violations = [v for v in audit(trace) if v.startswith('R1')]
    assert [v[:11] for v in violations] == ['R1 frame 5:', 'R1 frame 7:']


def test_audit_catches_process_data_the_node_said_twice_it_does_not_take():
    started = [(0x700 + 1, [0]), (0, [1, 1]), _tpdo(1, 0x0037), _rpdo(1, 0x000F)]
    stale = _frames(*started, (0x700 + 1, [0x7F]), _rpdo(1, 0x000F), (0x700 + 1, [0x05]),
                    _rpdo(1, 0x000F), (0x700 + 1, [0x7F]), _rpdo(1, 0x000F))
    left = _frames(*started, (0x700 + 1, [0x7F]), _rpdo(1, 0x000F), (0x700 + 1, [0x7F]),
                   _rpdo(1, 0x000F))
    r1 = [v for v in audit(stale) if v.startswith('R1')]
    assert r1 == []                       # one at a time, each ended by an Operational one
    assert [v for v in audit(left) if v.startswith('R1')] == [
        'R1 frame 7: RPDO to node 1, which reported a non-Operational state in heartbeats 4 '
        'and 6']


def test_audit_catches_enable_from_switch_on_disabled():
    trace = _frames((0x700 + 1, [0]), (0, [1, 1]), _tpdo(1, 0x0040), _rpdo(1, 0x000F))
    assert any(v.startswith('R3') for v in audit(trace))


def test_audit_catches_a_master_heartbeat_stopped_first():
    release = (0x601, [0x23, 0x16, 0x10, 0x01, 0, 0, 0, 0])
    hb, sync = (0x77F, [5]), (0x080, [])
    start = [hb, (0x701, [0]), hb, (0, [1, 1]), hb]
    good = _frames(*start, release, (0, [0x80, 0]))
    bad = _frames(*start, sync, sync, sync, sync, release, (0, [0x80, 0]))
    assert audit(good) == []
    assert len([v for v in audit(bad) if v.startswith('R4')]) == 2


# -- the strict emulator ------------------------------------------------------------------
@pytest.fixture
def raw():
    channel = f'strict_{next(_n)}_{time.monotonic_ns()}'
    dev_bus, master_bus = (can.Bus(interface='virtual', channel=channel) for _ in range(2))
    emulator = VirtualEpos4(dev_bus, 3)
    emulator.start()
    master = CanopenMaster(master_bus)
    yield emulator, master
    master.close()
    emulator.stop()
    dev_bus.shutdown()
    master_bus.shutdown()


def test_emulator_ignores_a_set_point_outside_operation_enabled(raw):
    emulator, master = raw
    cw = OBJECTS['controlword']
    for word in (0x06, 0x07):
        master.write(3, cw, word)
    assert emulator.state is State.SWITCHED_ON
    master.write(3, OBJECTS['target_position'], 5000)
    master.write(3, cw, 0x3F)                            # enable + new set-point at once
    assert emulator.state is State.OPERATION_ENABLED
    assert emulator.ignored_setpoints == 1
    assert not master.read(3, OBJECTS['statusword']) & (1 << 12)
    time.sleep(0.1)
    assert emulator.position == 0.0                      # the move was lost
    master.write(3, cw, 0x0F)
    master.write(3, cw, 0x3F)                            # now in Operation enabled: taken
    assert master.read(3, OBJECTS['statusword']) & (1 << 12)
    assert _wait(lambda: emulator.position > 100)


def test_emulator_ignores_process_data_outside_operational(raw):
    emulator, master = raw
    master.send((0x200 + 3, struct.pack('<H', 0x06)))   # factory RPDO1: controlword only
    assert _wait(lambda: emulator.ignored_rpdos == 1)
    assert emulator.state is State.SWITCH_ON_DISABLED
    master.nmt(f.NMT_START, 3)
    assert _wait(lambda: emulator.nmt_state == 0x05)
    master.send((0x200 + 3, struct.pack('<H', 0x06)))
    assert _wait(lambda: emulator.state is State.READY_TO_SWITCH_ON)
    assert emulator.ignored_rpdos == 1
