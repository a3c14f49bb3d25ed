"""What a drive's motor current says about its cable: the tension it implies, and a stall or
a jammed cable named from it.

The EPOS4 measures the motor current (0x30D1:01, averaged); with the motor's torque
constant (0x3001:05, as EPOS Studio configured it), the gearhead and the motor pulley:

    tension = current · k_t · gear_ratio · η / R_pulley

η is the gearhead's efficiency when it drives the load (motor winding the cable in). When
the spring drives the motor back (cable paying out), the same current holds a tension up
to 1/η² times higher: that band, and the current's own resolution, is the stated
accuracy (`MotorLoad.band_n`). Static friction in the gearhead widens it further when the
motor stands still.
"""

from __future__ import annotations

import dataclasses
import math

__all__ = ['MotorLoad', 'LoadWatch', 'STALL_CURRENT_FRACTION', 'STALL_TIME_S',
           'STALL_LAG_RAD', 'JAM_TIME_S', 'CURRENT_RESOLUTION_A']

#: A motor at this share of the drive's output current limit (0x3001:02) ...
STALL_CURRENT_FRACTION = 0.9
#: ... this far behind its demand [rad at the output] ...
STALL_LAG_RAD = 0.005
#: ... for this long is stalled [s].
STALL_TIME_S = 0.2
#: A tension above the jam limit for this long is a jammed cable [s] (not a transient).
JAM_TIME_S = 0.1
#: 0x30D1:01 counts in mA.
CURRENT_RESOLUTION_A = 0.001


@dataclasses.dataclass(frozen=True)
class MotorLoad:
    """One drive's motor, gearhead and pulley: current <-> cable tension."""

    torque_constant_nm_per_a: float     # k_t; 0 = unknown (the drive's motor data unset)
    gear_ratio: float
    gear_efficiency: float              # η, 0 < η <= 1
    pulley_radius_m: float

    @property
    def known(self) -> bool:
        return self.torque_constant_nm_per_a > 0

    @property
    def newton_per_amp(self) -> float:
        return self.torque_constant_nm_per_a * self.gear_ratio * self.gear_efficiency / \
            self.pulley_radius_m

    def tension_n(self, current_a: float) -> float:
        """The cable tension a motor current implies [N] (NaN without k_t)."""
        return current_a * self.newton_per_amp if self.known else math.nan

    def pulley_torque_nm(self, current_a: float) -> float:
        """The torque the cable puts on the pulley a motor current implies [N·m at the
        output] (motor_states effort; NaN without k_t)."""
        return self.tension_n(current_a) * self.pulley_radius_m

    def current_a(self, tension_n: float) -> float:
        """The motor current that holds `tension_n` while winding (what an emulated drive
        measures) [A]."""
        return tension_n / self.newton_per_amp

    def shaft_torque_nm(self, tension_n: float) -> float:
        """The load `tension_n` puts on the motor shaft through pulley and gearhead while
        winding [N·m] (what an emulated drive's plant sets; needs no k_t)."""
        return tension_n * self.pulley_radius_m / (self.gear_ratio * self.gear_efficiency)

    def band_n(self, current_a: float) -> tuple[float, float]:
        """(lowest, highest) tension consistent with `current_a` [N]: winding in (η) up
        to paying out (1/η), widened by the current's resolution."""
        if not self.known:
            return math.nan, math.nan
        low = (abs(current_a) - CURRENT_RESOLUTION_A) * self.newton_per_amp
        high = (abs(current_a) + CURRENT_RESOLUTION_A) * self.newton_per_amp / \
            self.gear_efficiency ** 2
        return max(low, 0.0), high


class LoadWatch:
    """Names a stall (the motor at its current limit, not reaching its demand) or a
    jammed cable (a tension the springs cannot give, held) from a drive's readings.

    Args:
        motor: the drive's name (for the messages).
        current_limit_a: the drive's output current limit (0x3001:02).
        jam_tension_n: a tension above this is more than the mechanism makes (0: not
            watched).
    """

    def __init__(self, motor: str, current_limit_a: float, jam_tension_n: float) -> None:
        self.motor, self.current_limit_a, self.jam_tension_n = motor, current_limit_a, \
            jam_tension_n
        self._stall, self._jam = _Episode(STALL_TIME_S), _Episode(JAM_TIME_S)

    def update(self, now_s: float, current_a: float, tension_n: float, lag_rad: float
               ) -> str | None:
        """One reading: the current [A], the tension it implies [N] and how far the motor
        is behind its demand [rad]. Returns what is wrong once it has lasted, once per
        episode (None meanwhile and otherwise)."""
        stalling = self.current_limit_a > 0 and \
            abs(current_a) >= STALL_CURRENT_FRACTION * self.current_limit_a and \
            abs(lag_rad) > STALL_LAG_RAD
        lasted = self._stall.update(stalling, now_s)
        if lasted is not None:
            return (f'{self.motor} stalled: {abs(current_a):.2f} A, at '
                    f'{100 * abs(current_a) / self.current_limit_a:.0f} % of its '
                    f'{self.current_limit_a:.2f} A limit, {abs(lag_rad):.3f} rad short of its '
                    f'target for {lasted:.2f} s: held where it is')
        # A motor held back at its limit is a stall, whatever tension that implies.
        jammed = self.jam_tension_n > 0 and math.isfinite(tension_n) and \
            tension_n > self.jam_tension_n and not stalling
        lasted = self._jam.update(jammed, now_s)
        if lasted is not None:
            return (f'{self.motor}: cable tension {tension_n:.1f} N (from {current_a:.3f} A) '
                    f'above the {self.jam_tension_n:g} N the springs can give, for '
                    f'{lasted:.2f} s: cable jammed? held where it is')
        return None


class _Episode:
    """A condition that counts once it has lasted `after_s`, and is said once per episode."""

    def __init__(self, after_s: float) -> None:
        self.after_s = after_s
        self._since: float | None = None
        self._said = False

    def update(self, active: bool, now_s: float) -> float | None:
        """How long it has lasted, the first time that is `after_s` or more; else None."""
        if not active:
            self._since, self._said = None, False
            return None
        self._since = now_s if self._since is None else self._since
        if self._said or now_s - self._since < self.after_s:
            return None
        self._said = True
        return now_s - self._since
