"""The emulator's reactor and python-can's ``vsa_socket`` interface: the driver's own
network (Epos4Bus) over unix seqpacket sockets against VirtualEpos4 drives served by one
reactor thread, and the faults of that transport (no emulator, an emulator that ends)."""

import os
import socket
import tempfile
import time

import can
import pytest

from vsa_ros.epos4 import DriveConfig, Epos4Bus
from vsa_ros.epos4.cia402 import State
from vsa_ros.epos4.emulator import BusSpec, Emulator
from vsa_ros.epos4.socket_bus import FRAME, pack_frame, SocketBus, unpack_frame


@pytest.fixture
def sockets():
    with tempfile.TemporaryDirectory(prefix='vsa_emu_', dir='/dev/shm') as d:
        yield lambda i: os.path.join(d, f'{i}.sock')


def _wait(predicate, timeout=5.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.005)
    return predicate()


@pytest.mark.parametrize('msg', [
    can.Message(arbitration_id=0x181, data=b'\x01\x02\x03', is_extended_id=False),
    can.Message(arbitration_id=0x1ABCDEF0, data=bytes(range(8)), is_extended_id=True),
    can.Message(arbitration_id=0x080, data=b'', is_extended_id=False),
])
def test_a_frame_packs_as_a_linux_can_frame_and_back(msg):
    packet = pack_frame(msg)
    assert len(packet) == FRAME.size == 16
    back = unpack_frame(packet)
    assert (back.arbitration_id, back.is_extended_id, bytes(back.data), back.dlc) == \
        (msg.arbitration_id, msg.is_extended_id, bytes(msg.data), msg.dlc)


def test_a_bus_no_emulator_serves_is_refused_naming_its_path(sockets):
    with pytest.raises(can.CanInitializationError, match=r'0\.sock: no emulator serves it'):
        can.Bus(interface='vsa_socket', channel=sockets(0))


def test_the_drivers_network_boots_and_moves_over_the_emulator(sockets):
    """Two buses in one reactor: SDO boot, PDO mapping, CSP cycle, a PPM move."""
    specs = [BusSpec('a', sockets(0), ((1, 512), (2, 512))),
             BusSpec('b', sockets(1), ((1, 1024),))]
    emulator = Emulator(specs)
    emulator.start()
    buses, networks = [], []
    try:
        for spec, configs in ((specs[0], [DriveConfig(1, 'm1', mode='csp'),
                                          DriveConfig(2, 'm2', mode='ppm')]),
                              (specs[1], [DriveConfig(1, 'm3', mode='csp',
                                                      encoder_pulses=1024)])):
            bus = can.Bus(interface='vsa_socket', channel=spec.path)
            assert isinstance(bus, SocketBus)
            buses.append(bus)
            networks.append(Epos4Bus(bus, configs, cycle_hz=500.0))
        for net in networks:
            assert set(net.start().values()) == {0.0}
            for d in net.drives.values():
                d.enable()
        drives = emulator.buses
        assert all(v.state is State.OPERATION_ENABLED
                   for bus in drives.values() for v in bus.values())
        networks[0].drives['m2'].set_target(0.5)
        for i in range(1, 26):
            networks[0].drives['m1'].set_target(i * 0.02)
            networks[1].drives['m3'].set_target(-i * 0.02)
            time.sleep(0.01)
        assert _wait(lambda: abs(networks[0].drives['m1'].status().position_rad - 0.5) < 1e-4)
        assert _wait(lambda: abs(networks[1].drives['m3'].status().position_rad + 0.5) < 1e-4)
        assert _wait(lambda: abs(networks[0].drives['m2'].status().position_rad - 0.5) < 1e-4)
        assert emulator.frames_in > 100 and emulator.bad_packets == 0
    finally:
        for net in networks:
            net.close()
        for bus in buses:
            bus.shutdown()
        emulator.stop()


def test_a_frame_one_client_sends_reaches_the_others_and_a_bad_packet_no_drive(sockets):
    emulator = Emulator([BusSpec('a', sockets(0), ((5, 512),))])
    emulator.start()
    master = can.Bus(interface='vsa_socket', channel=sockets(0))
    listener = can.Bus(interface='vsa_socket', channel=sockets(0))
    raw = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    raw.connect(sockets(0))
    try:
        assert _wait(lambda: emulator.clients('a') == 3)
        raw.send(b'not a frame')
        master.send(can.Message(arbitration_id=0x000, data=b'\x82\x05', is_extended_id=False))
        seen = [listener.recv(2.0) for _ in range(2)]       # the NMT, then the boot-up
        assert [m.arbitration_id for m in seen] == [0x000, 0x705]
        assert master.recv(2.0).arbitration_id == 0x705     # not its own frame back
        assert _wait(lambda: emulator.bad_packets == 1)
    finally:
        raw.close()
        master.shutdown()
        listener.shutdown()
        emulator.stop()


def test_a_client_of_an_emulator_that_ends_is_told_so_naming_the_bus(sockets):
    emulator = Emulator([BusSpec('a', sockets(0), ((1, 512),))])
    emulator.start()
    bus = can.Bus(interface='vsa_socket', channel=sockets(0))
    try:
        assert _wait(lambda: emulator.clients('a') == 1)
        emulator.stop()
        with pytest.raises(can.CanOperationError, match=r'0\.sock: the emulator closed'):
            bus.recv(2.0)
        with pytest.raises(can.CanOperationError, match=r'0\.sock: the emulator is gone'):
            bus.send(can.Message(arbitration_id=0x080, is_extended_id=False))
    finally:
        bus.shutdown()


def test_a_late_emulator_does_not_fault_a_drive_on_heartbeats_it_has_not_read(sockets):
    """The reactor stalled longer than the master's heartbeat timeout while the heartbeats
    queued (a starved machine): no 0x8130, as a real drive would have heard them."""
    emulator = Emulator([BusSpec('a', sockets(0), ((1, 512),))])
    emulator.start()
    bus = can.Bus(interface='vsa_socket', channel=sockets(0))
    net = Epos4Bus(bus, [DriveConfig(1, 'm1', mode='csp')], cycle_hz=100.0)
    try:
        net.start()
        net.drives['m1'].enable()
        virtual = emulator.buses['a'][1]
        with virtual._lock:                  # the reactor stuck in a drive, 0.6 s
            time.sleep(0.6)
        time.sleep(0.1)
        assert virtual.state is State.OPERATION_ENABLED
        net.master.stop_heartbeat()          # and a master that really stops is seen
        assert _wait(lambda: virtual.state is State.FAULT, timeout=3.0)
        assert virtual._val('error_code') == 0x8130
    finally:
        net.close()
        bus.shutdown()
        emulator.stop()


def test_a_restarted_emulator_process_is_found_again_and_its_drives_taken_back():
    """The emulator process killed under a running network and started again: the bus's
    socket connects again by itself, the drives boot where their motors were, the lost
    heartbeat is named, and a fault reset takes each drive back (as drives/clear_faults)."""
    import psutil

    from vsa_ros.epos4 import Epos4Network
    from vsa_ros.epos4.params import build_bus_configs, epos4_driver_values
    from vsa_ros.paths import config_file
    from vsa_ros.sim.virtual_buses import VirtualBuses
    plan = build_bus_configs(epos4_driver_values(config_file('hardware.yaml')))[:1]
    virtual = VirtualBuses(plan, f'restart_{os.getpid()}')
    virtual.start()
    bus = can.Bus(interface=virtual.interface, channel=virtual.channels[plan[0].name])
    network = Epos4Network([(bus, plan[0])])
    try:
        network.start()
        drives = list(network.drives.values())
        for drive in drives:
            drive.enable()
            drive.set_target(0.3)
        assert _wait(lambda: all(abs(d.status().position_rad - 0.3) < 1e-3 for d in drives))
        first = virtual.pid
        psutil.Process(first).kill()
        assert _wait(lambda: all(not d.status().alive for d in drives), 10.0)
        assert _wait(lambda: len(network.disconnected) == 1, 10.0)
        virtual.start()                                    # as vsa-bringup does
        assert virtual.pid != first
        # the same socket, connected again (the new drives send no heartbeat until booted)
        assert _wait(lambda: network.disconnected == [], 10.0)
        for drive in drives:
            drive.clear_fault()
            drive.enable()
            assert drive.state is State.OPERATION_ENABLED
            assert abs(drive.status().position_rad - 0.3) < 1e-3    # where the motor was
        drives[0].set_target(0.1)
        assert _wait(lambda: abs(drives[0].status().position_rad - 0.1) < 1e-3)
        assert any('heartbeat' in str(e) for e in network.pop_errors())
    finally:
        network.close()
        bus.shutdown()
        virtual.stop()
