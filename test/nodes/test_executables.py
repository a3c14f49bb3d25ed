"""Installed layout for ros2cli, the node executables, and vsa-bringup as a real process."""

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import pytest

PREFIX = Path(sys.prefix)
NODES = ('commander', 'sim_plant', 'pot_sensor', 'recorder', 'epos4_driver', 'foxglove_bridge',
         'hand_sim', 'hand_commander', 'hand_pots')


def test_ament_index_layout_under_the_prefix():
    assert (PREFIX / 'share/ament_index/resource_index/packages/vsa_ros').is_file()
    assert (PREFIX / 'share/vsa_ros/package.xml').is_file()
    for name in ('mechanism.yaml', 'sim.yaml', 'commander.yaml', 'pot_sensor.yaml',
                 'hardware.yaml', 'recorder.yaml', 'foxglove_bridge.yaml',
                 'foxglove/vsa_joint.json', 'hand.yaml', 'hand_pots.yaml'):
        assert (PREFIX / 'share/vsa_ros/config' / name).is_file()
    for node in NODES:
        exe = PREFIX / 'lib/vsa_ros' / node
        assert exe.is_file() and os.access(exe, os.X_OK), exe


def test_every_executable_and_console_script_is_the_entrys():
    """One entry for all: each lib/vsa_ros/<node> is a node class in entry.NODES, each
    bin/vsa-<program> one of entry.PROGRAMS (through the entry's signal handling)."""
    import importlib

    from rclpy.node import Node

    from vsa_ros.nodes import entry
    assert sorted(p.name for p in (PREFIX / 'lib/vsa_ros').iterdir()) == sorted(entry.NODES)
    for target in entry.NODES.values():
        module, name = target.split(':')
        assert issubclass(getattr(importlib.import_module(f'vsa_ros.nodes.{module}'), name),
                          Node), target
    for name, (module, _) in entry.PROGRAMS.items():
        script = (PREFIX / f'bin/vsa-{name}').read_text()
        assert f'from vsa_ros.nodes.entry import {name}' in script, script
        assert getattr(entry, name).args == (module,)
        assert callable(importlib.import_module(module).main)


def test_ament_index_finds_the_package(monkeypatch):
    from ament_index_python.packages import get_package_prefix, get_package_share_directory
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(PREFIX))
    assert Path(get_package_prefix('vsa_ros')) == PREFIX
    assert Path(get_package_share_directory('vsa_ros')) == PREFIX / 'share/vsa_ros'


@pytest.mark.parametrize('node, param', [('commander', 'joint.radius_m:=-1.0'),
                                         ('sim_plant', 'step_s:=1.0'),
                                         ('pot_sensor', 'rate_hz:=0.0'),
                                         ('epos4_driver', 'motor_upper.node_id:=0'),
                                         ('foxglove_bridge', 'port:=70000'),
                                         ('sim_plant', 'truth_file:=/no/such/truth.yaml'),
                                         ('hand_sim', 'routing:=crossed'),
                                         ('hand_sim', 'fault.stall_motor:=index_pip_sideways'),
                                         ('hand_commander', 'hand_file:=/no/such/hand.yaml'),
                                         ('hand_pots', 'thumb_dip_lever_lower.max_v:=0.0')])
def test_node_executable_runs_and_rejects_bad_parameters(node, param):
    run = subprocess.run([str(PREFIX / 'lib/vsa_ros' / node), '--ros-args', '-p', param],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 1
    assert param.split(':=')[0] in run.stderr and 'cannot start' in run.stderr


def test_bringup_runs_the_joint_and_stops_cleanly_on_sigterm():
    exe = PREFIX / 'bin/vsa-bringup'
    proc = subprocess.Popen([str(exe), 'sim', '--namespace', 'bringup_test'],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines = []
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            line = proc.stdout.readline()
            lines.append(line)
            if 'sensors up: running' in line:
                break
        assert any('/bringup_test/stiffness_setpoint' in ln for ln in lines), lines
        assert any('sensors up: running' in ln for ln in lines), lines
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=20) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_hardware_bringup_without_a_can_adapter_fails_clearly(tmp_path):
    hardware = (PREFIX / 'share/vsa_ros/config/hardware.yaml').read_text()
    (tmp_path / 'hardware.yaml').write_text(hardware.replace('channel: can0',
                                                             'channel: vsa_no_such_can'))
    for name in ('mechanism.yaml', 'pot_sensor.yaml', 'commander.yaml'):
        (tmp_path / name).write_text((PREFIX / 'share/vsa_ros/config' / name).read_text())
    run = subprocess.run([str(PREFIX / 'bin/vsa-bringup'), 'hardware', '--config-dir',
                          str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert run.returncode == 1
    assert "bus.can0.channel='vsa_no_such_can'" in run.stderr and 'cannot start' in run.stderr


def test_virtual_can_bringup_runs_the_18_drive_plan_and_stops_cleanly():
    """presets/hand_drives.yaml: 18 VirtualEpos4 on 9 virtual buses at 1 kHz, the driver
    alone (--only drivers: no plant); up, enabled, then SIGTERM exits 0."""
    proc = subprocess.Popen(
        [str(PREFIX / 'bin/vsa-bringup'), 'hand', 'virtual_can', '--only', 'drivers',
         '--namespace', 'hand_can_test',
         '--hardware', str(PREFIX / 'share/vsa_ros/config/presets/hand_drives.yaml')],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines = []
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            line = proc.stdout.readline()
            lines.append(line)
            if 'drives up on' in line:
                break
        assert any('18 drives up on 9 bus(es)' in ln and 'enabled' in ln for ln in lines), lines
        assert any('the driver alone, 18 drives on 9 buses' in ln for ln in lines), lines
        time.sleep(2.0)                                   # running, all buses cycling
        proc.send_signal(signal.SIGTERM)
        out, _ = proc.communicate(timeout=30)
        assert proc.returncode == 0, out
        assert 'in fault' not in out and 'Traceback' not in out, out
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
