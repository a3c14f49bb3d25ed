"""Every drive of a bus plan emulated on python-can virtual channels (one per bus), one
rack (one thread) per bus: what `vsa-bringup virtual_can` runs, the plant node closing the
loop on the drives' motors. No ROS.
"""

from __future__ import annotations

from collections.abc import Sequence

import can

from vsa_ros.epos4.network import BusConfig
from vsa_ros.epos4.virtual_drive import VirtualEpos4Rack

__all__ = ['VirtualBuses']


class VirtualBuses:
    """Args: the bus plan, a prefix for the channel names."""

    def __init__(self, buses: Sequence[BusConfig], prefix: str) -> None:
        self.channels = {b.name: f'{prefix}_{b.name}' for b in buses}
        self._buses: list[can.BusABC] = []
        self.racks: dict[str, VirtualEpos4Rack] = {}
        self._where = {d.joint: (b.name, d) for b in buses for d in b.drives}
        for b in buses:
            self._buses.append(can.Bus(interface='virtual', channel=self.channels[b.name]))
            self.racks[b.name] = VirtualEpos4Rack(self._buses[-1], [d.node_id for d in b.drives],
                                                  encoder_pulses={d.node_id: d.encoder_pulses
                                                                  for d in b.drives})

    def drive(self, name: str):
        """The emulated drive of a drive name.

        Raises:
            KeyError: no drive of that name.
        """
        bus, drive = self._where[name]
        return self.racks[bus].drives[drive.node_id]

    def gear_ratio(self, name: str) -> float:
        """The gearhead ratio the plan gives a drive."""
        return self._where[name][1].gear_ratio

    @property
    def drive_count(self) -> int:
        return sum(len(r.drives) for r in self.racks.values())

    def start(self) -> None:
        for rack in self.racks.values():
            rack.start()

    def stop(self) -> None:
        for rack in self.racks.values():
            rack.stop()
        for bus in self._buses:
            bus.shutdown()
