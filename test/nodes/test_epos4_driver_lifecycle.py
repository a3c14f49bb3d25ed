"""epos4_driver over real DDS: restart against the same drives, drives found faulted at
start, a plan of several buses, and the bus-load check that refuses a plan."""

import itertools
import time

from can_joint import VirtualCanJoint
from diagnostic_msgs.msg import DiagnosticArray
import pytest
import rclpy
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from spin_thread import SpinThread
from std_srvs.srv import Trigger
import yaml

from vsa_ros.epos4.cia402 import State
from vsa_ros.epos4.params import epos4_driver_values
from vsa_ros.model import AntagonisticJoint, BUILT_LEVER, MechanismCurve
from vsa_ros.nodes._ros import events_executor
from vsa_ros.nodes.epos4_driver import Epos4DriverNode
from vsa_ros.params import ParameterError
from vsa_ros.paths import config_file
from vsa_ros.sim.plant import PlantParams

_n = itertools.count()


def _wait(predicate, timeout=5.0, each=None):
    """Until `predicate`; `each` called every 20 ms meanwhile (a command streamed: the
    driver holds a motor whose commands stop for command_timeout_s)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        if each is not None:
            each()
        time.sleep(0.02)
    return predicate()


def _plant():
    return PlantParams(AntagonisticJoint(MechanismCurve.from_geometry(BUILT_LEVER)))


class Rig:
    """One rclpy context with a probe; drivers are built and spun on demand."""

    def __init__(self, overrides):
        self.overrides = overrides
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx)
        self.probe = rclpy.create_node('probe', namespace='/life', context=self.ctx)
        self.diag = []
        self.states = []
        self.probe.create_subscription(DiagnosticArray, '/diagnostics',
                                       lambda m: self.diag.extend(m.status), 50)
        self.probe.create_subscription(JointState, 'motor_states', self.states.append, 50)
        self.commands = self.probe.create_publisher(JointState, 'motor_commands', 10)
        self.node = None
        self.executor = None

    def start(self):
        self.node = Epos4DriverNode(context=self.ctx, namespace='/life',
                                    parameter_overrides=self.overrides)
        self.executor = events_executor(self.ctx)
        self.executor.add_node(self.node)
        self.executor.add_node(self.probe)
        self.spinner = SpinThread(self.executor)
        return self.node

    def stop(self):
        if self.node is None:
            return
        self.spinner.stop()
        self.node.shutdown()
        self.node.destroy_node()
        self.node = None

    def call(self, service):
        client = self.probe.create_client(Trigger, service)
        assert client.wait_for_service(timeout_sec=5.0)
        future = client.call_async(Trigger.Request())
        assert _wait(future.done)
        return future.result()

    def close(self):
        self.stop()
        self.probe.destroy_node()
        rclpy.shutdown(context=self.ctx)


@pytest.fixture
def one_bus():
    channel = f'life_{next(_n)}_{time.monotonic_ns()}'
    joint = VirtualCanJoint(channel, _plant())
    joint.start()
    rig = Rig([Parameter('bus.can0.interface', value='virtual'),
               Parameter('bus.can0.channel', value=channel)])
    yield rig, joint
    rig.close()
    joint.stop()


def test_stop_then_start_again_enables_cleanly(one_bus):
    rig, joint = one_bus
    rig.start()
    assert joint.upper.state is State.OPERATION_ENABLED
    rig.stop()
    time.sleep(0.6)                          # twice the drives' watch of the master (300 ms)
    assert joint.upper.state is State.SWITCH_ON_DISABLED      # safe state, not Fault
    assert joint.lower.state is State.SWITCH_ON_DISABLED
    node = rig.start()                                         # the second start
    assert joint.upper.state is State.OPERATION_ENABLED
    assert joint.lower.state is State.OPERATION_ENABLED
    assert not any(d.found_faulted for d in node.drives.values())


def test_a_drive_faulted_before_start_is_named_and_cleared_on_request(one_bus):
    rig, joint = one_bus
    joint.upper.inject_fault(0x3210, 0x04)
    node = rig.start()                                         # no crash
    assert joint.upper.state is State.FAULT                    # not reset by itself
    assert joint.lower.state is State.OPERATION_ENABLED
    assert _wait(lambda: any('node 1' in s.message and '0x3210 overvoltage' in s.message
                             for s in rig.diag))
    result = rig.call('/life/drives/clear_faults')
    assert result.success, result.message
    assert node.drives['motor_upper'].state is State.OPERATION_ENABLED


def test_a_drive_left_faulted_by_an_absent_master_is_reset_at_start(one_bus):
    rig, joint = one_bus
    joint.lower.inject_fault(0x8130, 0x10)        # what a killed master leaves behind
    rig.start()
    assert joint.lower.state is State.OPERATION_ENABLED
    assert joint.upper.state is State.OPERATION_ENABLED


def test_a_command_is_applied_whole_or_not_at_all(one_bus, capfd):
    rig, joint = one_bus
    rig.start()
    assert _wait(lambda: rig.commands.get_subscription_count() > 0)
    rig.commands.publish(JointState(name=['motor_upper', 'motor_lower'], position=[0.4, 9.0]))
    rig.commands.publish(JointState(name=['motor_upper', 'ghost'], position=[0.4, 0.1]))
    time.sleep(0.4)
    err = capfd.readouterr().err
    assert 'motor_lower target 9.0000 rad outside' in err and "['ghost']: not a drive" in err
    assert joint.upper.position_rad(150.0) == pytest.approx(0.0, abs=1e-3)   # nothing moved
    subset = JointState(name=['motor_lower'], position=[0.3])               # a subset is fine
    assert _wait(lambda: abs(joint.lower.position_rad(150.0) - 0.3) < 1e-3,
                 each=lambda: rig.commands.publish(subset))


def test_two_buses_one_drive_each():
    upper, lower = (f'life_{name}_{next(_n)}_{time.monotonic_ns()}' for name in 'ab')
    joint = VirtualCanJoint(upper, _plant(), lower_channel=lower)
    joint.start()
    rig = Rig([Parameter('buses', value=['a', 'b']),
               Parameter('bus.a.interface', value='virtual'),
               Parameter('bus.a.channel', value=upper),
               Parameter('bus.a.drives', value=['motor_upper']),
               Parameter('bus.b.interface', value='virtual'),
               Parameter('bus.b.channel', value=lower),
               Parameter('bus.b.drives', value=['motor_lower']),
               Parameter('motor_lower.node_id', value=2)])
    try:
        node = rig.start()
        assert set(node.network.buses) == {'a', 'b'}
        assert _wait(lambda: rig.commands.get_subscription_count() > 0)
        for i in range(1, 21):
            rig.commands.publish(JointState(name=['motor_upper', 'motor_lower'],
                                            position=[0.03 * i, 0.02 * i]))
            time.sleep(0.01)
        assert _wait(lambda: abs(joint.upper.position_rad(150.0) - 0.6) < 1e-3)
        assert _wait(lambda: abs(joint.lower.position_rad(150.0) - 0.4) < 1e-3)
        assert _wait(lambda: rig.states and list(rig.states[-1].name) ==
                     ['motor_upper', 'motor_lower'])
    finally:
        rig.close()
        joint.stop()


def _hardware_with(tmp_path, **bus_changes):
    data = yaml.safe_load(config_file('hardware.yaml').read_text())
    data['/**/epos4_driver']['ros__parameters']['bus']['can0'].update(bus_changes)
    path = tmp_path / 'hardware.yaml'
    path.write_text(yaml.safe_dump(data))
    return path


def test_an_overloaded_bus_is_refused_naming_bus_load_and_fastest_rate(tmp_path):
    values = epos4_driver_values(_hardware_with(tmp_path, cycle_hz=1000.0, bitrate=500000))
    from vsa_ros.epos4.params import build_bus_configs, check_bus_plan
    with pytest.raises(ParameterError) as info:
        check_bus_plan(build_bus_configs(values), values)
    text = str(info.value)
    assert 'bus.can0.cycle_hz=1000' in text and '112.9 % of 500000 bit/s' in text
    assert 'fastest rate that fits is 618 Hz' in text


def test_the_node_refuses_an_overloaded_bus_before_opening_it():
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        with pytest.raises(ParameterError, match='bus.can0.cycle_hz=2000.*limit'):
            Epos4DriverNode(context=ctx, parameter_overrides=[
                Parameter('bus.can0.interface', value='virtual'),
                Parameter('bus.can0.channel', value='never_opened'),
                Parameter('bus.can0.cycle_hz', value=2000.0)])
    finally:
        rclpy.shutdown(context=ctx)


@pytest.mark.parametrize('key, value, text', [
    ('drives', ['motor_upper', 'motor_upper'], 'must differ on one bus'),
    ('drives', [''], 'name at least one drive'),
    ('drives', ['bus'], 'lower-case identifier'),
])
def test_bad_bus_plans_name_the_parameter(tmp_path, key, value, text):
    from vsa_ros.epos4.params import build_bus_configs
    with pytest.raises(ParameterError, match=text) as info:
        build_bus_configs(epos4_driver_values(_hardware_with(tmp_path, **{key: value})))
    assert 'bus.can0.drives' in str(info.value)


def test_the_hands_27_pots_are_wired_to_its_drives_analog_inputs():
    from vsa_ros.epos4.params import analog_wiring, build_bus_configs
    from vsa_ros.paths import config_file
    values = epos4_driver_values(config_file('presets/hand_drives.yaml'))
    build_bus_configs(values)
    wiring = analog_wiring(values)
    assert len(wiring) == 27 and len(set(wiring.values())) == 27
    assert wiring['index_pip'] == ('index_pip_upper', 2)
    assert wiring['thumb_dip_lever_lower'] == ('thumb_dip_lower', 1)


@pytest.mark.parametrize('changes, text', [
    ({'analog_channels': ['lever_upper', 'lever_upper']}, 'analog_channels=.*a name twice'),
    ({'analog_channels': ['9lives']}, 'analog_channels=.9lives.*identifier'),
    ({'analog': {'lever_upper': 'motor_upper:3'}}, 'analog.lever_upper=.motor_upper:3'),
    ({'analog': {'lever_upper': 'motor_middle:1'}}, 'analog.lever_upper=.motor_middle:1'),
    ({'analog': {'lever_lower': 'motor_upper:1'}},
     'analog.lever_lower=.motor_upper:1.: that input reads lever_upper already'),
])
def test_bad_analog_wiring_names_the_parameter(tmp_path, changes, text):
    from vsa_ros.epos4.params import build_bus_configs
    data = yaml.safe_load(config_file('hardware.yaml').read_text())
    params = data['/**/epos4_driver']['ros__parameters']
    for key, value in changes.items():
        if isinstance(value, dict):
            params[key].update(value)
        else:
            params[key] = value
    path = tmp_path / 'hardware.yaml'
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ParameterError, match=text):
        build_bus_configs(epos4_driver_values(path))
