"""Every drive of a bus plan emulated on python-can virtual channels (one per bus).

When the plan has the single joint's motors (`motor_upper`, `motor_lower`), the joint's
plant closes the loop on them (VirtualCanJoint); every other drive is a bare VirtualEpos4,
one rack (one thread) per bus. What `vsa-bringup virtual_can` runs. No ROS.
"""

from __future__ import annotations

from collections.abc import Sequence

import can

from vsa_ros.epos4.network import BusConfig
from vsa_ros.epos4.virtual_drive import VirtualEpos4Rack
from vsa_ros.sim.can_joint import VirtualCanJoint
from vsa_ros.sim.plant import MOTORS, PlantParams

__all__ = ['VirtualBuses']


class VirtualBuses:
    """Args: the bus plan, a prefix for the channel names, the joint's plant (or None)."""

    def __init__(self, buses: Sequence[BusConfig], prefix: str,
                 plant: PlantParams | None = None) -> None:
        self.channels = {b.name: f'{prefix}_{b.name}' for b in buses}
        where = {d.joint: (b, d) for b in buses for d in b.drives}
        self.joint: VirtualCanJoint | None = None
        if plant is not None and all(m in where for m in MOTORS):
            (ub, upper), (lb, lower) = where['motor_upper'], where['motor_lower']
            self.joint = VirtualCanJoint(
                self.channels[ub.name], plant, upper_node=upper.node_id,
                lower_node=lower.node_id, encoder_pulses=upper.encoder_pulses,
                gear_ratio=upper.gear_ratio, lower_channel=self.channels[lb.name])
        self._buses: list[can.BusABC] = []
        self.racks: dict[str, VirtualEpos4Rack] = {}
        self._where = {d.joint: (b.name, d) for b in buses for d in b.drives}
        for b in buses:
            bare = [d for d in b.drives if self.joint is None or d.joint not in MOTORS]
            if not bare:
                continue
            self._buses.append(can.Bus(interface='virtual', channel=self.channels[b.name]))
            self.racks[b.name] = VirtualEpos4Rack(self._buses[-1], [d.node_id for d in bare],
                                                  encoder_pulses={d.node_id: d.encoder_pulses
                                                                  for d in bare})

    def drive(self, name: str):
        """The emulated drive of a bare drive name (one of the racks').

        Raises:
            KeyError: no bare drive of that name.
        """
        bus, drive = self._where[name]
        return self.racks[bus].drives[drive.node_id]

    def gear_ratio(self, name: str) -> float:
        """The gearhead ratio the plan gives a drive."""
        return self._where[name][1].gear_ratio

    @property
    def drive_count(self) -> int:
        return 2 * (self.joint is not None) + sum(len(r.drives) for r in self.racks.values())

    def start(self) -> None:
        if self.joint is not None:
            self.joint.start()
        for rack in self.racks.values():
            rack.start()

    def stop(self) -> None:
        for rack in self.racks.values():
            rack.stop()
        if self.joint is not None:
            self.joint.stop()
        for bus in self._buses:
            bus.shutdown()
