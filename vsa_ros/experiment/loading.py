"""How a load goes on in simulation, so that the joint comes to rest at the edge of its
friction band.

A load put on as a step, or as a linear ramp that stops short, leaves the lightly damped
link ringing; dry friction then catches it anywhere inside its band (at the stiffer lever
settings a 20-step staircase left it at 0.06–0.11 of the band, and the calibration read
the friction 61–70 % low). The load here follows an S-curve instead, whose rate falls
smoothly to zero: while the load still grows the joint slides with it, held back by the
whole band, and when the load stops it is barely moving, so it sticks at the band's edge.
Sent as a staircase, the curve's last increments are what the joint feels as steps; at
`RATE_HZ` they are a small fraction of the smallest band we calibrate (0.1 mN·m).

The torque of a hung mass depends on where the link comes to rest; it is predicted from
the stiffness the load meets before the load goes on, so that no correction (a second
step, in either direction) follows it. Pure: no ROS, no time.
"""

from __future__ import annotations

import math

import numpy as np

from vsa_ros.experiment.protocol import hanging_mass_torque

__all__ = ['RATE_HZ', 'ramp_fraction', 'ramp_torque', 'ramp_torques', 'predicted_hanging_torque']

#: Load updates per second of a ramp (sim time).
RATE_HZ = 100.0


def ramp_fraction(s: np.ndarray | float) -> np.ndarray:
    """The S-curve's fraction of the way at `s` of its time (0…1, clipped): the quintic
    10s³ − 15s⁴ + 6s⁵, whose rate and its change both start and end at zero (a half
    cosine ends decelerating, and the link's inertia then leaves it up to 7 % short of the
    edge of a 0.1 mN·m band)."""
    s = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    return s ** 3 * (10.0 - 15.0 * s + 6.0 * s * s)


def ramp_torque(start_nm: float, target_nm: float, elapsed_s: float, ramp_s: float) -> float:
    """The load [N·m] `elapsed_s` into a ramp from `start_nm` to `target_nm` over `ramp_s`."""
    if ramp_s <= 0.0:
        return target_nm
    return start_nm + (target_nm - start_nm) * float(ramp_fraction(elapsed_s / ramp_s))


def ramp_torques(start_nm: float, target_nm: float, ramp_s: float,
                 rate_hz: float = RATE_HZ) -> np.ndarray:
    """The torques to send, one per 1/`rate_hz` s, to move the load from `start_nm` to
    `target_nm` over `ramp_s` [N·m] (the last is the target); `ramp_s` 0: the target."""
    count = max(1, round(ramp_s * rate_hz))
    return start_nm + (target_nm - start_nm) * ramp_fraction(np.arange(1, count + 1) / count)


def predicted_hanging_torque(mass_kg: float, arm_m: float, position_rad: float,
                             applied_nm: float, stiffness_nm_per_rad: float) -> float:
    """The torque [N·m] of `mass_kg` at `arm_m` where the link will rest once it is on:
    from `position_rad` under `applied_nm`, the change of torque deflects the joint by
    change / `stiffness_nm_per_rad` (the stiffness the load meets)."""
    torque = hanging_mass_torque(mass_kg, arm_m, position_rad)
    if stiffness_nm_per_rad > 0.0 and math.isfinite(stiffness_nm_per_rad):
        for _ in range(3):             # a fixed point: cos q hardly changes with q
            rest = position_rad + (torque - applied_nm) / stiffness_nm_per_rad
            torque = hanging_mass_torque(mass_kg, arm_m, rest)
    return torque
