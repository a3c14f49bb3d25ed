"""What the calibration fits to, as arrays: load steps of stiffness runs, single-sided points.

A stiffness run (`vsa_ros.analysis.bags.read_run`) gives, per load step, the known
external torque, the measured joint angle, the two lever angles (potentiometers) and the
two motor angles (encoders). A single-sided run (``vsa-experiment single-sided``, Fig.
26/29) gives cable force vs measured cable deflection. Pure numpy; no ROS.
"""

from __future__ import annotations

from collections.abc import Sequence
import csv
import dataclasses
from pathlib import Path

import numpy as np

from vsa_ros.analysis.bags import RunData

__all__ = ['StepObservations', 'SingleSided', 'steps_from_runs', 'read_single_sided',
           'CalibrationError', 'coverage_problems']


class CalibrationError(ValueError):
    """Data that cannot be calibrated from (says what is missing)."""


@dataclasses.dataclass(frozen=True)
class StepObservations:
    """One row per load step, all runs stacked.

    `direction` is the sign of the load change that led into the step (+1, −1; 0 for a
    run's first step, whose friction state is unknown): friction holds the joint one band
    short of the load's equilibrium in that direction.
    """

    run: np.ndarray                  # run index (for the bootstrap and the report)
    torque_nm: np.ndarray            # external torque, + toward +q
    position_rad: np.ndarray         # joint potentiometer
    lever_upper_rad: np.ndarray
    lever_lower_rad: np.ndarray
    motor_upper_rad: np.ndarray
    motor_lower_rad: np.ndarray
    direction: np.ndarray
    lever_angle_deg: np.ndarray      # the run's setting (for the report)
    joint_angle_deg: np.ndarray
    #: Known torque on the joint besides its own cables, its own link's weight and the
    #: load [N·m]: on a joint of a coupled finger, the cables crossing it and the weight of
    #: the links beyond (`calibration.coupled`); None: none (zeros).
    extra_torque_nm: np.ndarray | None = None
    #: Per step: the load went on along a slow creep (the sim's S-curve), so a joint that
    #: moved rests at the edge of its band. False (masses hung by hand): the link may ring
    #: and stop anywhere inside it, and the step only bounds the band. None: all True.
    creep: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.extra_torque_nm is None:
            object.__setattr__(self, 'extra_torque_nm', np.zeros_like(self.torque_nm))
        if self.creep is None:
            object.__setattr__(self, 'creep', np.ones(self.torque_nm.shape, dtype=bool))

    @classmethod
    def from_rows(cls, rows, creep: np.ndarray | None = None) -> StepObservations:
        """From rows of (run, torque, position, lever_upper, lever_lower, motor_upper,
        motor_lower, direction, lever_angle_deg, joint_angle_deg)."""
        data = np.asarray(rows, dtype=float).reshape(-1, 10)
        return cls(data[:, 0].astype(int), *(data[:, k] for k in range(1, 10)), creep=creep)

    def __len__(self) -> int:
        return int(self.torque_nm.size)

    def subset(self, mask: np.ndarray) -> StepObservations:
        return StepObservations(**{f.name: getattr(self, f.name)[mask]
                                   for f in dataclasses.fields(self)})

    @property
    def runs(self) -> np.ndarray:
        return np.unique(self.run)


@dataclasses.dataclass(frozen=True)
class SingleSided:
    """Cable force [N] vs measured deflection [m], and the reading resolution [m]."""

    force_n: np.ndarray
    deflection_m: np.ndarray
    resolution_m: float = 0.5e-3


def steps_from_runs(runs: Sequence[RunData]) -> StepObservations:
    """Stack the load steps of stiffness runs (steps without lever or motor angles are
    left out: they were recorded without those topics)."""
    rows = []
    for i, run in enumerate(runs):
        previous = None
        for step in run.steps:
            direction = 0.0 if previous is None else float(np.sign(step.torque_nm - previous))
            previous = step.torque_nm
            rows.append((i, step.torque_nm, step.position_rad, step.lever_upper_rad,
                         step.lever_lower_rad, step.motor_upper_rad, step.motor_lower_rad,
                         direction, _setting(run, 'lever_angle_deg'),
                         _setting(run, 'joint_angle_deg'), _crept(run)))
    data = np.array(rows, dtype=float).reshape(-1, 11)
    keep = np.all(np.isfinite(data[:, 1:7]), axis=1)
    data = data[keep]
    return StepObservations.from_rows(data[:, :10], creep=data[:, 10] > 0.5)


def _crept(run: RunData) -> float:
    """1: the run's loads went on along a creep ('load_application' creep, or a bag from
    before the setting, whose sim ramp the fit took for one); 0: hung by hand."""
    return 0.0 if str(run.settings.get('load_application', 'creep')) == 'hand' else 1.0


def _setting(run: RunData, key: str) -> float:
    try:
        return float(run.settings.get(key, 'nan'))
    except ValueError:
        return float('nan')


def read_single_sided(path: Path) -> SingleSided:
    """A ``single_sided_*.csv`` (force_n, deflection_measured_mm columns)."""
    with open(path, newline='', encoding='utf-8') as stream:
        reader = csv.DictReader(stream)
        missing = {'force_n', 'deflection_measured_mm'} - set(reader.fieldnames or ())
        if missing:
            raise CalibrationError(f'{path}: not a single-sided run (no {sorted(missing)})')
        rows = [(float(r['force_n']), float(r['deflection_measured_mm']) / 1000.0)
                for r in reader]
    if not rows:
        raise CalibrationError(f'{path}: no rows')
    data = np.array(rows)
    return SingleSided(data[:, 0], data[:, 1])


def coverage_problems(steps: StepObservations, single: Sequence[SingleSided]) -> list[str]:
    """What the data lacks to fit anything (empty: enough to try)."""
    problems = []
    loads = np.unique(np.round(steps.torque_nm, 6)) if len(steps) else np.array([])
    if len(steps) == 0 and not single:
        return ['no load steps with lever and motor angles, and no single-sided run']
    if len(steps) and loads.size < 3:
        problems.append(f'{loads.size} distinct load(s): hang at least two loads besides '
                        'none, so that a slope (stiffness) can be seen')
    settings = np.unique(np.round(steps.lever_upper_rad + steps.lever_lower_rad, 2)) \
        if len(steps) else np.array([])
    if len(steps) and settings.size < 2 and not single:
        problems.append('one lever setting: run at two lever angles at least (or add a '
                        'single-sided run), else the spring rate cannot be told from the '
                        'pretension')
    return problems
