"""Stiffness from torque-deflection data: line fits, R², repeatability. N/mm lives here only."""

from __future__ import annotations

from collections import defaultdict
import dataclasses

import numpy as np

from vsa_ros.analysis.bags import RunData

__all__ = ['LineFit', 'fit_line', 'RunResult', 'analyse_run', 'Repeatability',
           'repeatability', 'nm_per_rad_to_n_per_mm', 'LEVER_ARM_M']

#: Arm at which a joint stiffness is quoted in N/mm (the 50 mm link tip).
LEVER_ARM_M = 0.05


def nm_per_rad_to_n_per_mm(stiffness_nm_per_rad: float, arm_m: float = LEVER_ARM_M) -> float:
    """Force at `arm_m` per mm of travel there: k / arm² [N/m] / 1000."""
    return stiffness_nm_per_rad / arm_m ** 2 / 1000.0


@dataclasses.dataclass(frozen=True)
class LineFit:
    slope: float
    intercept: float
    r_squared: float
    points: int


def fit_line(x: np.ndarray, y: np.ndarray) -> LineFit:
    """Least-squares y = slope·x + intercept, with R² (needs ≥ 2 distinct x)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if x.size < 2 or np.ptp(x) == 0:
        raise ValueError(f'{x.size} points: a line needs at least 2 distinct x values')
    slope, intercept = np.polyfit(x, y, 1)
    residual = y - (slope * x + intercept)
    total = np.sum((y - y.mean()) ** 2)
    r2 = 1.0 - float(np.sum(residual ** 2) / total) if total > 0 else 1.0
    return LineFit(float(slope), float(intercept), r2, int(x.size))


@dataclasses.dataclass(frozen=True)
class RunResult:
    run: RunData
    fit: LineFit
    stiffness_cmd_nm_per_rad: float
    in_linear_range: int
    #: What the load should meet: the commanded stiffness, or for a joint of a coupled
    #: description (the others held by their motors, free to give) 1/C_ii of the model.
    stiffness_expected_nm_per_rad: float = float('nan')

    @property
    def stiffness_nm_per_rad(self) -> float:
        return self.fit.slope

    @property
    def expected_nm_per_rad(self) -> float:
        k = self.stiffness_expected_nm_per_rad
        return self.stiffness_cmd_nm_per_rad if np.isnan(k) else k

    @property
    def error_pct(self) -> float:
        """The fit against what was expected [%]."""
        return 100.0 * (self.fit.slope - self.expected_nm_per_rad) / self.expected_nm_per_rad

    @property
    def key(self) -> tuple[float, float]:
        return (self.run.setting('lever_angle_deg'), self.run.setting('joint_angle_deg'))


def analyse_run(run: RunData) -> RunResult:
    """Fit torque vs deflection over the steps inside the run's linear range."""
    q0 = run.steps[0].position_rad
    low = run.setting('linear_range_low_rad') - q0
    high = run.setting('linear_range_high_rad') - q0
    d, t = run.deflections_rad, run.torques_nm
    inside = (d >= low) & (d <= high)
    expected = run.setting('stiffness_expected_nm_per_rad') \
        if 'stiffness_expected_nm_per_rad' in run.settings else float('nan')
    return RunResult(run, fit_line(d[inside], t[inside]), run.setting('stiffness_cmd_nm_per_rad'),
                     int(inside.sum()), expected)


@dataclasses.dataclass(frozen=True)
class Repeatability:
    lever_angle_deg: float
    joint_angle_deg: float
    runs: int
    mean_nm_per_rad: float
    std_nm_per_rad: float

    @property
    def cv_pct(self) -> float:
        return 100.0 * self.std_nm_per_rad / self.mean_nm_per_rad


def repeatability(results: list[RunResult]) -> list[Repeatability]:
    """Duplicate runs of each (lever angle, joint angle) setting: mean, std of k."""
    groups: dict[tuple[float, float], list[float]] = defaultdict(list)
    for r in results:
        groups[r.key].append(r.stiffness_nm_per_rad)
    return [Repeatability(lever, joint, len(ks), float(np.mean(ks)),
                          float(np.std(ks, ddof=1)) if len(ks) > 1 else 0.0)
            for (lever, joint), ks in sorted(groups.items())]
