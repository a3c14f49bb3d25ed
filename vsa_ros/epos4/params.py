"""The epos4_driver's parameters (buses, drives, analog inputs) and the bus plan built
from them."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
import dataclasses

from vsa_ros.params import float_spec as _f
from vsa_ros.params import node_file_values, ParameterError, ParamSpec, Value

__all__ = ['EPOS4_DRIVER_PARAMS', 'ANALOG_WIRING', 'declare_epos4_driver', 'analog_wiring',
           'epos4_driver_values', 'build_bus_configs', 'check_bus_plan', 'realtime_settings']


def _drive_specs(joint: str, node_id: int) -> tuple[ParamSpec, ...]:
    return (
        ParamSpec(f'{joint}.node_id', node_id, f'{joint} CANopen node id', '', 1, 127),
        ParamSpec(f'{joint}.mode', 'csp', f'{joint} operating mode: csp (cyclic synchronous '
                  'position) or ppm (profile position)', choices=('csp', 'ppm')),
        ParamSpec(f'{joint}.encoder_pulses', 512, f'{joint} encoder lines per motor turn '
                  '(0x3010:01; the drive counts 4 per line)', '', 16, 2_500_000),
        _f(f'{joint}.gear_ratio', 150.0, f'{joint} motor turns per output turn', '', 1.0, 1e4),
        ParamSpec(f'{joint}.zero_offset_inc', 0, f'{joint} drive position of our 0 (cable just '
                  'taut); applied on our side', 'inc', -2 ** 31, 2 ** 31 - 1),
        _f(f'{joint}.min_rad', -0.5, f'{joint} lowest target (also 0x607D:01)', 'rad', -100, 100),
        _f(f'{joint}.max_rad', 8.0, f'{joint} highest target (also 0x607D:02)', 'rad', -100, 100),
        _f(f'{joint}.profile_velocity_rad_s', 3.0, f'{joint} PPM speed / CSP demand rate limit',
           'rad/s', 0.01, 100.0),
        _f(f'{joint}.profile_acceleration_rad_s2', 30.0, f'{joint} PPM acceleration',
           'rad/s^2', 0.1, 1e5),
        _f(f'{joint}.quick_stop_deceleration_rad_s2', 60.0, f'{joint} quick-stop deceleration',
           'rad/s^2', 0.1, 1e5),
        _f(f'{joint}.following_error_window_rad', 0.05, f'{joint} following error limit',
           'rad', 1e-4, 10.0),
        ParamSpec(f'{joint}.heartbeat_ms', 50, f'{joint} heartbeat producer period (0x1017)',
                  'ms', 10, 10000),
        ParamSpec(f'{joint}.master_heartbeat_timeout_ms', 300, f'{joint} watches the master '
                  'heartbeat with this timeout (0x1016)', 'ms', 10, 60000),
        _f(f'{joint}.pulley_radius_m', 0.011972, f'{joint} motor pulley radius (its cable '
           'tension from the motor current)', 'm', 1e-4, 1.0),
        _f(f'{joint}.gear_efficiency', 0.7, f'{joint} gearhead efficiency driving the load '
           '(tension from current; 1/efficiency^2 wide when back-driven)', '', 0.05, 1.0),
        _f(f'{joint}.jam_tension_n', 65.0, f'{joint} a cable tension above this, held, is a '
           'jammed cable (above what the springs give; 0 = not watched)', 'N', 0.0, 1e4),
    )


ANALOG_WIRING = {'lever_upper': 'motor_upper:1', 'finger_joint': 'motor_upper:2',
                 'lever_lower': 'motor_lower:1'}
DEFAULT_BUS, DEFAULT_DRIVES = 'can0', ['motor_upper', 'motor_lower']

EPOS4_DRIVER_PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec('buses', [DEFAULT_BUS], 'names of the CAN buses; each has bus.<name>.* '
              '(interface, channel, bitrate, cycle_hz, drives)'),
    ParamSpec('master_node_id', 127, 'node id of this master (its heartbeat)', '', 1, 127),
    ParamSpec('master_heartbeat_ms', 100, 'master heartbeat period', 'ms', 10, 10000),
    _f('bus_load_limit_pct', 70.0, 'refuse a bus whose worst-case load exceeds this', '%',
       1.0, 100.0),
    _f('publish_rate_hz', 100.0, 'motor_states and pot_raw rate', 'Hz', 1.0, 1000.0),
    _f('command_timeout_s', 0.5, 'motor_commands older than this: hold and report', 's',
       0.01, 60.0),
    ParamSpec('enable_on_start', True, 'enable the drives after boot (first target = where '
              'they are)'),
    ParamSpec('auto_reset_faults', False, 'try a bounded fault reset + enable by policy'),
    ParamSpec('ignore_other_motors', False, 'a driver of part of a hand: motor_commands names '
              'that are not its drives are ignored (otherwise the command is rejected)'),
    ParamSpec('analog_channels', list(ANALOG_WIRING), 'names of the pots wired to drive '
              'analog inputs (each has analog.<name>; published as pot_raw/<name>)'),
    ParamSpec('cycle_realtime_priority', 0, 'the cycle thread at this SCHED_FIFO priority '
              '(hardware; 0 = the default scheduling; refused at start where the system does '
              'not permit it)', '', 0, 99),
    ParamSpec('cycle_cpu_affinity', '', 'the CPUs the cycle thread may run on, e.g. "1" or '
              '"2,3" ("" = any; refused at start where the system has no such CPU)'),
)


def realtime_settings(values: Mapping[str, Value]):
    """The cycle thread's scheduling from the driver's parameters.

    Raises:
        ParameterError: a CPU list that is not comma-separated whole numbers >= 0.
    """
    from vsa_ros.epos4.cycle import RealtimeSettings
    text = str(values['cycle_cpu_affinity']).strip()
    try:
        cpus = tuple(int(part) for part in text.split(',')) if text else ()
    except ValueError:
        raise ParameterError('cycle_cpu_affinity', text, 'must be CPU numbers separated by '
                             'commas, e.g. "1" or "2,3"') from None
    if any(c < 0 for c in cpus):
        raise ParameterError('cycle_cpu_affinity', text, 'CPU numbers are >= 0')
    return RealtimeSettings(int(values['cycle_realtime_priority']), cpus)


def _analog_spec(channel: str) -> ParamSpec:
    return ParamSpec(f'analog.{channel}', ANALOG_WIRING.get(channel, ''),
                     f'which drive analog input reads the {channel} pot ("<drive>:<1|2>", '
                     '"" = not wired)')

#: Parameter groups a drive may not be named after.
_RESERVED_NAMES = {'bus', 'buses', 'analog', 'analog_channels', 'master_node_id',
                   'master_heartbeat_ms', 'bus_load_limit_pct', 'publish_rate_hz',
                   'command_timeout_s', 'enable_on_start', 'auto_reset_faults', 'use_sim_time',
                   'ignore_other_motors', 'cycle_realtime_priority', 'cycle_cpu_affinity'}


def _bus_specs(bus: str) -> tuple[ParamSpec, ...]:
    drives = list(DEFAULT_DRIVES) if bus == DEFAULT_BUS else ['']
    return (
        ParamSpec(f'bus.{bus}.interface', 'socketcan', f'{bus}: python-can interface '
                  '(socketcan, pcan, virtual...)'),
        ParamSpec(f'bus.{bus}.channel', bus, f'{bus}: python-can channel'),
        ParamSpec(f'bus.{bus}.bitrate', 1000000, f'{bus}: CAN bit rate', 'bit/s', 10000,
                  1000000),
        _f(f'bus.{bus}.cycle_hz', 500.0, f'{bus}: SYNC / RPDO cycle rate', 'Hz', 1.0, 2000.0),
        ParamSpec(f'bus.{bus}.drives', drives, f'{bus}: the drives on it, by name (the names '
                  'of motor_commands / motor_states)'),
    )


def _is_identifier(name: str) -> bool:
    """Letters, digits and underscores, not starting with a digit (a name in a topic or a
    parameter group)."""
    return name.replace('_', 'a').isalnum() and not name[0].isdigit()


def declare_epos4_driver(declare: Callable[[Sequence[ParamSpec]], dict[str, Value]]
                         ) -> dict[str, Value]:
    """Declare the driver's parameters in the steps their names need: the general ones
    (with the bus and analog channel names), each bus's (with its drive names), each
    drive's, each analog channel's wiring.

    `declare` takes specs and returns their values (a node's declare_parameters, or a
    look-up in a YAML file: `epos4_driver_values`).

    Raises:
        ParameterError: a bus without drives, or a drive name that is not usable.
    """
    values = dict(declare(EPOS4_DRIVER_PARAMS))
    buses = [b for b in values['buses'] if b]
    if not buses:
        raise ParameterError('buses', values['buses'], 'name at least one bus')
    for bus in buses:
        values.update(declare(_bus_specs(bus)))
    for bus in buses:
        drives = [d for d in values[f'bus.{bus}.drives'] if d]
        if not drives:
            raise ParameterError(f'bus.{bus}.drives', values[f'bus.{bus}.drives'],
                                 'name at least one drive')
        for i, drive in enumerate(drives):
            if drive in _RESERVED_NAMES or not _is_identifier(drive):
                raise ParameterError(f'bus.{bus}.drives', drive, 'a drive name must be a '
                                     'lower-case identifier and not a parameter group')
            values.update(declare(_drive_specs(drive, i + 1)))
    channels = [c for c in values['analog_channels'] if c]
    for channel in channels:
        if not _is_identifier(channel):
            raise ParameterError('analog_channels', channel, 'a channel name must be a '
                                 'lower-case identifier (it names the pot_raw/<name> topic)')
    if len(set(channels)) != len(channels):
        raise ParameterError('analog_channels', values['analog_channels'], 'a name twice')
    values.update(declare([_analog_spec(c) for c in channels]))
    return values


def analog_wiring(values: Mapping[str, Value]) -> dict[str, tuple[str, int]]:
    """{pot channel: (drive, analog input 1|2)} of the wired channels of declared driver
    values (build_bus_configs has checked them)."""
    out = {}
    for channel in (c for c in values['analog_channels'] if c):
        wiring = str(values[f'analog.{channel}'])
        if wiring:
            drive, _, number = wiring.partition(':')
            out[channel] = (drive, int(number))
    return out


def epos4_driver_values(path) -> dict[str, Value]:
    """The epos4_driver parameters of a ROS parameter file (config/hardware.yaml), with
    the defaults and checks the node applies: what bringup needs before the node exists."""
    flat = node_file_values(path, ('epos4_driver',))

    def lookup(specs: Sequence[ParamSpec]) -> dict[str, Value]:
        out = {}
        for spec in specs:
            value = flat.get(spec.name, spec.default)
            if isinstance(spec.default, float) and isinstance(value, int) and \
                    not isinstance(value, bool):
                value = float(value)
            spec.check(value)
            out[spec.name] = value
        return out
    return declare_epos4_driver(lookup)


def build_bus_configs(values: Mapping[str, Value]):
    """The BusConfigs (with their DriveConfigs) of declared driver values; raises
    `ParameterError` naming the parameter."""
    from vsa_ros.epos4.drive import DriveConfig
    from vsa_ros.epos4.network import BusConfig
    buses = []
    names = [f.name for f in dataclasses.fields(DriveConfig) if f.name != 'joint']
    for bus in (b for b in values['buses'] if b):
        drives = []
        for joint in (d for d in values[f'bus.{bus}.drives'] if d):
            try:
                drives.append(DriveConfig(joint=joint,
                                          **{n: values[f'{joint}.{n}'] for n in names}))
            except ValueError as exc:
                key = str(exc).split('=')[0]
                raise ParameterError(key, values.get(key), str(exc)) from exc
        try:
            buses.append(BusConfig(
                bus, tuple(drives), str(values[f'bus.{bus}.interface']),
                str(values[f'bus.{bus}.channel']), int(values[f'bus.{bus}.bitrate']),
                float(values[f'bus.{bus}.cycle_hz']), int(values['master_heartbeat_ms'])))
        except ValueError as exc:
            raise ParameterError(f'bus.{bus}.drives', values[f'bus.{bus}.drives'],
                                 str(exc)) from exc
    drive_names = [d.joint for b in buses for d in b.drives]
    used: dict[str, str] = {}
    for ch in (c for c in values['analog_channels'] if c):
        wiring = values[f'analog.{ch}']
        motor, _, channel = str(wiring).partition(':')
        if wiring and (motor not in drive_names or channel not in ('1', '2')):
            raise ParameterError(f'analog.{ch}', wiring, f'must be "<drive>:<1|2>" with a '
                                 f'drive of {drive_names}, or ""')
        if wiring and wiring in used:
            raise ParameterError(f'analog.{ch}', wiring, f'that input reads {used[wiring]} '
                                 'already')
        if wiring:
            used[str(wiring)] = ch
    return buses


def check_bus_plan(buses, values: Mapping[str, Value]) -> dict[str, float]:
    """Worst-case load per bus [%]; raises `ParameterError` naming the bus's cycle_hz
    (with its load and the fastest rate that fits) or the drive used twice."""
    from vsa_ros.epos4.network import BusCycleError, BusOverload, check_plan
    try:
        return check_plan(buses, float(values['bus_load_limit_pct']))
    except (BusOverload, BusCycleError) as exc:
        name = f'bus.{exc.bus.name}.cycle_hz'
        raise ParameterError(name, values[name], str(exc)) from exc
    except ValueError as exc:
        raise ParameterError('buses', values['buses'], str(exc)) from exc
