"""Commissioning's motion checks over CANopen, for any description: each motor wound in by
a small travel at low speed and back while every other holds, the analog inputs of its
joint's drives averaged before and at the end of the travel; the wiring diagnosed per joint
(`hand.wiring`); then the zero offsets from the pots as found. No ROS.

Safe by construction: the drives run in CSP with their demand slewed at `speed_rad_s`, a
move never goes beyond `travel_rad` (at most MAX_TRAVEL_RAD) from where the motor stood,
and any fault, lost heartbeat or move that does not arrive stops every motion (`Stopped`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
import dataclasses
import time

import numpy as np

from vsa_ros.commissioning.wiring import JointDiagnosis, JointPlan
from vsa_ros.commissioning.zeroing import motor_zero
from vsa_ros.epos4.cia402 import State
from vsa_ros.epos4.network import BusConfig, Epos4Network
from vsa_ros.model.coupled import CoupledModel
from vsa_ros.sensing.potentiometer import Calibration

__all__ = ['Motion', 'Stopped', 'MAX_TRAVEL_RAD', 'MAX_SPEED_RAD_S', 'joint_plans',
           'slow_buses', 'wind_each', 'zero_offsets']

MAX_TRAVEL_RAD, MAX_SPEED_RAD_S = 0.5, 1.0
#: The zeroing's averaging [s] (vsa-zero's default).
ZERO_AVERAGE_S = 1.0


class Stopped(RuntimeError):
    """Motion stopped: a fault, a lost drive, a move that did not arrive (names it)."""


@dataclasses.dataclass(frozen=True)
class Motion:
    """How far [rad at the output], how fast [rad/s], how long to settle and to average
    [s], and the change that counts as a response [V]."""

    travel_rad: float = 0.15
    speed_rad_s: float = 0.5
    settle_s: float = 0.3
    average_s: float = 0.3
    threshold_v: float = 0.005

    def __post_init__(self) -> None:
        if not 0 < self.travel_rad <= MAX_TRAVEL_RAD:
            raise ValueError(f'travel_rad={self.travel_rad}: must be in (0, {MAX_TRAVEL_RAD}]')
        if not 0 < self.speed_rad_s <= MAX_SPEED_RAD_S:
            raise ValueError(f'speed_rad_s={self.speed_rad_s}: must be in (0, '
                             f'{MAX_SPEED_RAD_S}]')


def joint_plans(hand: CoupledModel, wiring: Mapping[str, tuple[str, int]]) -> list[JointPlan]:
    """Per joint of the description: its motors, pots, their planned inputs, and the inputs
    (AI1, AI2) of its two drives."""
    d = hand.description
    plans = []
    for k, joint in enumerate(d.joint_names):
        upper, lower = d.cable_names[2 * k], d.cable_names[2 * k + 1]
        pots = (d.lever_names[2 * k], d.lever_names[2 * k + 1], joint)
        planned = {p: f'{wiring[p][0]}:{wiring[p][1]}' for p in pots if p in wiring}
        plans.append(JointPlan(joint, (upper, lower), pots, planned,
                               tuple(f'{m}:{n}' for m in (upper, lower) for n in (1, 2))))
    return plans


#: The software limits while commissioning [rad]: before the zeroing the plan's limits say
#: nothing of where a cable is (a reversed motor even counts the other way); the bound is
#: the travel from where each motor stood.
UNZEROED_LIMIT_RAD = 50.0


def slow_buses(buses: Sequence[BusConfig], motion: Motion) -> list[BusConfig]:
    """The plan's buses with every drive in CSP at the commissioning speed, its software
    limits off (UNZEROED_LIMIT_RAD)."""
    return [dataclasses.replace(b, drives=tuple(dataclasses.replace(
        d, mode='csp', profile_velocity_rad_s=motion.speed_rad_s,
        min_rad=-UNZEROED_LIMIT_RAD, max_rad=UNZEROED_LIMIT_RAD) for d in b.drives))
        for b in buses]


def _check(network: Epos4Network) -> None:
    errors = network.pop_errors()
    if errors:
        raise Stopped(f'{errors[0]}')
    for name, drive in network.drives.items():
        if drive.state is not State.OPERATION_ENABLED:
            s = drive.status()
            raise Stopped(f'{name} (node {s.node_id}) left operation enabled: '
                          f'{s.state.value if s.state else "no state"} {s.last_emcy}'.strip())


def _average(network: Epos4Network, inputs: Sequence[str], seconds: float) -> np.ndarray:
    """Every input's mean reading [V] over `seconds` (10 ms apart)."""
    rows, deadline = [], time.monotonic() + seconds
    while True:
        row = []
        for place in inputs:
            drive, number = place.split(':')
            row.append(network.drives[drive].status().analog_v[int(number) - 1])
        rows.append(row)
        if time.monotonic() >= deadline:
            return np.nanmean(np.array(rows), axis=0)
        _check(network)
        time.sleep(0.01)


def _go(network: Epos4Network, motor: str, target: float, motion: Motion) -> None:
    drive = network.drives[motor]
    try:
        drive.set_target(target)
    except ValueError as exc:
        raise Stopped(str(exc)) from exc
    deadline = time.monotonic() + 3 * motion.travel_rad / motion.speed_rad_s + 2.0
    while abs(drive.status().position_rad - target) > 1e-3:
        _check(network)
        if time.monotonic() > deadline:
            raise Stopped(f'{motor} did not reach {target:.4f} rad (at '
                          f'{drive.status().position_rad:.4f}): blocked?')
        time.sleep(0.01)
    time.sleep(motion.settle_s)


def wind_each(network: Epos4Network, plans: Sequence[JointPlan], motion: Motion,
              say: Callable[[str], None] = lambda _: None
              ) -> dict[str, dict[str, tuple[float, float]]]:
    """Per joint: every input's (AI1, AI2 of every drive) change [V] when its upper, then
    its lower motor winds in by `travel_rad` (and back), the others holding."""
    for drive in network.drives.values():
        drive.enable()
    _check(network)
    every = [f'{name}:{n}' for name in network.drives for n in (1, 2)]
    out = {}
    for plan in plans:
        changes = []
        for motor in plan.motors:
            start = network.drives[motor].status().position_rad
            before = _average(network, every, motion.average_s)
            _go(network, motor, start + motion.travel_rad, motion)
            change = _average(network, every, motion.average_s) - before
            _go(network, motor, start, motion)
            changes.append(change)
            say(f'  {motor}: +{motion.travel_rad:g} rad and back, ' + ', '.join(
                f'{p} {1000 * change[every.index(p)]:+.0f} mV' for p in plan.inputs))
        out[plan.joint] = {p: (float(u), float(lo)) for p, u, lo in
                           zip(every, *changes, strict=True)}
    return out


def zero_offsets(network: Epos4Network, hand: CoupledModel,
                 diagnoses: Sequence[JointDiagnosis],
                 calibrations: Mapping[str, Calibration], motion: Motion) -> dict[str, int]:
    """Every drive's zero_offset_inc from the pots on the inputs the diagnosis found them
    on, as vsa-zero computes them (only for a diagnosis with every motor and pot the right
    way round and every pot found: raises ValueError otherwise; ModelError: a slack
    cable)."""
    d = hand.description
    unsure = [x.plan.joint for x in diagnoses
              if x.reversed_motors or x.reversed_pots or None in x.found.values()]
    if unsure:
        raise ValueError(f'{unsure}: a reversed motor or pot, or a pot not found: zero '
                         'after fixing them')
    found = {pot: where for x in diagnoses for pot, where in x.found.items()}
    pots = (*d.lever_names, *d.joint_names)
    volts = _average(network, [found[p] for p in pots], ZERO_AVERAGE_S)
    angles = {p: calibrations[p].angle(float(v)) for p, v in zip(pots, volts, strict=True)}
    motors = [network.drives[c] for c in d.cable_names]
    zero = motor_zero(hand, [m.status().position_rad for m in motors],
                           [angles[n] for n in d.lever_names],
                           [angles[j] for j in d.joint_names])
    return {c: m.units.zero_offset_inc + round(z * m.units.inc_per_rad)
            for c, m, z in zip(d.cable_names, motors, zero, strict=True)}
