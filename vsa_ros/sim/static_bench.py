"""A description's hardware on its drive plan, quasi-static, and wired as a bench may be
(miswired on purpose): what `vsa-commission` is tested against. No ROS.

Every drive of the plan is a VirtualEpos4 on a python-can virtual channel per bus (with the
node id, product code and presence the bench has, not the plan's); every 10 ms the joints
settle to their static equilibrium under the motors' angles (Newton on the coupled model's
torques: Rᵀ T(δ) + τ_g = 0), and each pot's volts go to the analog input the bench wires it
to, through its calibration (negated for a pot mounted the other way), with a little noise.
A reversed motor turns its cable the other way than its encoder counts.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
import dataclasses
import threading

import can
import numpy as np

from vsa_ros.epos4.network import BusConfig
from vsa_ros.epos4.virtual_drive import VirtualEpos4, VirtualEpos4Rack
from vsa_ros.model.coupled import CoupledModel
from vsa_ros.sensing.potentiometer import Calibration

__all__ = ['Bench', 'StaticBench', 'settle']

#: How often the joints settle and the pots are read [s].
PERIOD_S = 0.01


@dataclasses.dataclass(frozen=True)
class Bench:
    """How the bench differs from its plan (empty: wired as planned).

    Attributes:
        analog: pot channel -> the input it is really on ('<drive>:<1|2>', '' = unplugged).
        reversed_motors, reversed_pots: motors / pots mounted the other way.
        node_ids: drive -> the node id it really has.
        missing: drives not powered.
        product_codes: drive -> its 0x1018:02.
        zero_offset_inc: drive -> where its cable is really just taut [inc] (others 0).
    """

    analog: Mapping[str, str] = dataclasses.field(default_factory=dict)
    reversed_motors: frozenset[str] = frozenset()
    reversed_pots: frozenset[str] = frozenset()
    node_ids: Mapping[str, int] = dataclasses.field(default_factory=dict)
    missing: frozenset[str] = frozenset()
    product_codes: Mapping[str, int] = dataclasses.field(default_factory=dict)
    zero_offset_inc: Mapping[str, int] = dataclasses.field(default_factory=dict)


def settle(hand: CoupledModel, motor_rad: np.ndarray, position_rad: np.ndarray,
           iterations: int = 6) -> np.ndarray:
    """The joint angles at which the cables' and gravity's torques balance [rad]."""
    q = np.array(position_rad, float)
    for _ in range(iterations):
        f = hand.forces(motor_rad, q)
        q = q + np.linalg.solve(f.stiffness_nm_per_rad, f.cable_torque_nm + f.gravity_torque_nm)
    return q


class StaticBench:
    """Args: the hand (the truth), the plan's buses (their channels used as they are), the
    plan's pot wiring {channel: (drive, input)}, the pots' calibrations, how the bench
    differs (`Bench`), the posture it starts in (every joint's angle and stiffness)."""

    def __init__(self, hand: CoupledModel, buses: Sequence[BusConfig],
                 wiring: Mapping[str, tuple[str, int]], calibrations: Mapping[str, Calibration],
                 bench: Bench = Bench(), *, position_rad: float = 0.1,
                 stiffness_nm_per_rad: float | Sequence[float] = 0.3, noise_v: float = 0.001,
                 seed: int = 0
                 ) -> None:
        self.hand, self.bench = hand, bench
        self._buses: list[can.BusABC] = []
        self.racks: list[VirtualEpos4Rack] = []
        self.drives: dict[str, VirtualEpos4] = {}
        configs = {d.joint: d for b in buses for d in b.drives}
        for b in buses:
            present = [d for d in b.drives if d.joint not in bench.missing]
            ids = [bench.node_ids.get(d.joint, d.node_id) for d in present]
            if not present:
                continue
            self._buses.append(can.Bus(interface='virtual', channel=b.channel))
            rack = VirtualEpos4Rack(self._buses[-1], ids, encoder_pulses={
                i: d.encoder_pulses for i, d in zip(ids, present, strict=True)})
            for i, d in zip(ids, present, strict=True):
                if d.joint in bench.product_codes:
                    rack.drives[i].configure('product_code', bench.product_codes[d.joint])
                self.drives[d.joint] = rack.drives[i]
            self.racks.append(rack)
        n = len(hand.description.joint_names)
        start = hand.solve(np.full(n, position_rad),
                           np.broadcast_to(np.asarray(stiffness_nm_per_rad, float), (n,)))
        self._cables = hand.cable_names
        self._sign = np.array([-1.0 if c in bench.reversed_motors else 1.0 for c in self._cables])
        self._inc_per_rad = np.array([configs[c].units.inc_per_rad for c in self._cables])
        self._zero = np.array([float(bench.zero_offset_inc.get(c, 0)) for c in self._cables])
        for c, phi, sign, per_rad, zero in zip(self._cables, start.motor_rad, self._sign,
                                               self._inc_per_rad, self._zero, strict=True):
            if c in self.drives:
                self.drives[c].position = zero + sign * phi * per_rad
        self._motor0 = start.motor_rad.copy()
        self.position_rad = start.position_rad.copy()
        self._inputs: dict[str, tuple[str, int]] = {}     # pot -> the input it is on
        for ch, (drive, number) in wiring.items():
            if ch in bench.analog:
                drive, _, where = str(bench.analog[ch]).partition(':')
                number = int(where) if where else 0
            if drive in self.drives and number:
                self._inputs[ch] = (drive, number)
        self._calibrations = calibrations
        self._rng = np.random.default_rng(seed)
        self._noise_v = noise_v
        self._running = False
        self._thread: threading.Thread | None = None

    def motor_rad(self) -> np.ndarray:
        """Where the cables are wound to [rad at the output], from the drives' encoders."""
        raw = np.array([self.drives[c].position if c in self.drives else np.nan
                        for c in self._cables])
        phi = self._sign * (raw - self._zero) / self._inc_per_rad
        return np.where(np.isfinite(phi), phi, self._motor0)

    def _tick(self) -> None:
        phi = self.motor_rad()
        self.position_rad = settle(self.hand, phi, self.position_rad)
        levers = self.hand.lever_angles(self.hand.deflections(phi, self.position_rad))
        angles = dict(zip(self.hand.description.lever_names, levers, strict=True))
        angles.update(zip(self.hand.description.joint_names, self.position_rad, strict=True))
        for ch, (drive, number) in self._inputs.items():
            cal = self._calibrations[ch]
            angle = -angles[ch] if ch in self.bench.reversed_pots else angles[ch]
            volts = cal.volts_a + (angle - cal.angle_a_rad) / cal.rad_per_volt
            self.drives[drive].set_analog_input(
                number, volts + self._noise_v * self._rng.standard_normal())

    def _run(self) -> None:
        stop = threading.Event()
        while self._running:
            self._tick()
            stop.wait(PERIOD_S)

    def start(self) -> None:
        self._tick()                  # the inputs read the pots from power-on
        for rack in self.racks:
            rack.start()
        self._running = True
        self._thread = threading.Thread(target=self._run, name='static-bench', daemon=True)
        self._thread.start()

    def stop(self) -> None:
        self._running = False
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        for rack in self.racks:
            rack.stop()
        for bus in self._buses:
            bus.shutdown()
