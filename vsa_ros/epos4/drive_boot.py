"""Bringing one EPOS4 from power-on to a configured node in Pre-operational, by SDO: reset,
identity and modes checked, units checked, heartbeats, limits and profile written, the
PDO set mapped (`pdo.LAYOUT`), the mode set and read back, a fault found at boot kept.
No ROS.
"""

from __future__ import annotations

import dataclasses

from vsa_ros.epos4.busload import interpolation_period_ms
from vsa_ros.epos4.drive_link import DriveLink
from vsa_ros.epos4.errors import Epos4Error
from vsa_ros.epos4.master import CanopenMaster
from vsa_ros.epos4.objects import DEVICE_TYPE_402, mapping_entry, Mode, OBJECTS, VELOCITY_UNIT_RPM
from vsa_ros.epos4.pdo import LAYOUT

__all__ = ['BootResult', 'DriveBoot', 'MODES']

OD = OBJECTS
MODES = {'ppm': Mode.PROFILE_POSITION, 'csp': Mode.CYCLIC_SYNC_POSITION}


@dataclasses.dataclass(frozen=True)
class BootResult:
    """What boot read that the driver needs: the motor's torque constant (0x3001:05)
    [N·m/A] and the output current limit (0x3001:02) [A]."""

    torque_constant_nm_per_a: float
    current_limit_a: float


class DriveBoot:
    """The configurator of one drive.

    Args:
        master: the bus's master.
        config: the drive's `DriveConfig`.
        link: its state cache (what a fault found at boot goes into).
        cycle_hz: the bus's SYNC rate (CSP interpolates over its period).
        slow_tpdo_every: the slow TPDOs' transmission type (every that many SYNCs).
    """

    def __init__(self, master: CanopenMaster, config, link: DriveLink, *, cycle_hz: float,
                 slow_tpdo_every: int) -> None:
        self.master, self.config, self.link = master, config, link
        self._cycle_hz, self._slow_every = cycle_hz, slow_tpdo_every

    def run(self) -> BootResult:
        """Reset communication and configure, ending in Pre-operational (not started).

        Raises:
            CommunicationTimeout: no boot-up or SDO answer.
            SdoAbort: the drive refused a setting (names object and abort code).
            Epos4Error: not a CiA 402 drive, mode unsupported, encoder mismatch.
        """
        c, n, m = self.config, self.config.node_id, self.master
        with m.process_data_lock:
            self.link.forget()
        m.reset_and_wait_bootup(n)
        device = m.read(n, OD['device_type'])
        if device & 0xFFFF != DEVICE_TYPE_402:
            raise Epos4Error(n, f'device type 0x{device:08X} is not a CiA 402 drive')
        mode = MODES[c.mode]
        if not m.read(n, OD['supported_drive_modes']) >> Mode.SUPPORTED_BIT[mode] & 1:
            raise Epos4Error(n, f'{c.joint}.mode={c.mode!r} not supported by the drive (0x6502)')
        self._check_units(m.read(n, OD['encoder_pulses']), m.read(n, OD['main_sensor_resolution']),
                          m.read(n, OD['velocity_unit']))
        result = BootResult(m.read(n, OD['torque_constant']) * 1e-6,
                            m.read(n, OD['output_current_limit']) / 1000.0)
        for name, value in (
                ('producer_heartbeat_time', c.heartbeat_ms),
                ('consumer_heartbeat_time', (m.master_id << 16) | c.master_heartbeat_timeout_ms),
                *((obj, value) for _, obj, value, _, _ in c.drive_settings())):
            m.write(n, OD[name], value)
        self._map_pdos()
        if c.mode == 'csp':       # the drive interpolates over one SYNC period
            m.write(n, OD['interpolation_period'], interpolation_period_ms(self._cycle_hz))
            m.write(n, OD['interpolation_index'], -3)
        m.write(n, OD['modes_of_operation'], mode)
        if m.read(n, OD['modes_display']) != mode:
            raise Epos4Error(n, f'{c.joint}: mode {c.mode} did not take (0x6061)')
        # A drive found in Fault (after a power cut, a crash) keeps its code and says so:
        # the EMCY that announced it went out before we listened; 0x6041 and 0x603F
        # survive a reset communication, so they tell.
        self.link.found_in_fault(m.read(n, OD['statusword']), m.read(n, OD['error_code']))
        return result

    def _check_units(self, pulses: int, resolution: int, velocity_unit: int) -> None:
        """The drive's encoder and units as our conversions assume: our lines (0x3010:01)
        counted four times (0x3000:05) and speeds in rpm (0x60A9).

        Raises:
            Epos4Error: any of them otherwise (the parameter and the drive's value).
        """
        c, n = self.config, self.config.node_id
        if pulses != c.encoder_pulses:
            raise Epos4Error(n, f'{c.joint}.encoder_pulses={c.encoder_pulses} but the drive is '
                                f'configured for {pulses} (0x3010:01)')
        if resolution != 4 * pulses:
            raise Epos4Error(n, f'{c.joint}: main sensor resolution (0x3000:05) = {resolution} '
                                f'inc/rev, not 4 x {pulses} lines: the drive counts its '
                                'encoder otherwise than the driver converts it')
        if velocity_unit != VELOCITY_UNIT_RPM:
            raise Epos4Error(n, f'{c.joint}: velocity unit (0x60A9) = 0x{velocity_unit:08X}, '
                                f'not rpm (0x{VELOCITY_UNIT_RPM:08X}): the driver writes and '
                                'reads its speeds in rpm')

    def _map_pdos(self) -> None:
        n, m = self.config.node_id, self.master
        for pdo in LAYOUT:
            if pdo.receive:
                transmission = 1 if self.config.mode == 'csp' else 255    # PPM: on change
            else:
                transmission = self._slow_every if pdo.slow else 1
            m.write(n, OD[f'{pdo.name}_cob_id'], 0x80000000 | (pdo.cob + n))      # disable
            m.write(n, OD[f'{pdo.name}_transmission'], transmission)
            m.write(n, OD[f'{pdo.name}_count'], 0)
            for i, entry in enumerate(pdo.entries, 1):
                m.write(n, OD[f'{pdo.name}_entry{i}'], mapping_entry(entry))
            m.write(n, OD[f'{pdo.name}_count'], len(pdo.entries))
            m.write(n, OD[f'{pdo.name}_cob_id'], pdo.cob + n)                     # enable

    def release_master_watch(self) -> None:
        """Switch off the drive's watch of the master heartbeat (0x1016:01 = 0), so that a
        master going away on purpose leaves it in its safe state, not in Fault 0x8130."""
        self.master.write(self.config.node_id, OD['consumer_heartbeat_time'], 0)
