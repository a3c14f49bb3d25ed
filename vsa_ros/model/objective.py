"""The lever design objective L* (thesis §2.2.2): longest deflection run near the ideal line."""

from __future__ import annotations

import dataclasses

import numpy as np

from vsa_ros.model.lever import LeverSweep

__all__ = ['BandObjective', 'band_objective', 'BAND_TOLERANCE']

#: Half-width of the acceptance band around the ideal stiffness line dT/dδ = 2δ.
BAND_TOLERANCE = 0.05


@dataclasses.dataclass(frozen=True)
class BandObjective:
    """Longest deflection run whose stiffness stays within the band.

    Attributes:
        objective: L*, the run's length in deflection [units]; 0 when nothing is in band.
        band_start: deflection where the run starts [units] (NaN when empty).
        band_end: deflection where it ends [units] (NaN when empty).
    """

    objective: float
    band_start: float
    band_end: float


def band_objective(sweep: LeverSweep, tolerance: float = BAND_TOLERANCE) -> BandObjective:
    """L* of a sweep: forward-difference stiffness within ±`tolerance` of 2δ.

    Like the thesis, segment i (between sweep points i and i+1) is in band when
    |dT/dδ_i - 2 δ_i| < tolerance, and a run of segments i..j-1 measures δ_j - δ_i.
    Unlike the thesis code, runs touching either end of the sweep count too, and runs are
    ranked by deflection rather than by number of points (the two agree on Table 1).
    """
    deflection = sweep.deflection
    in_band = np.abs(sweep.forward_stiffness() - 2.0 * deflection[:-1]) < tolerance
    edges = np.flatnonzero(np.diff(np.concatenate([[0], in_band.astype(np.int8), [0]])))
    starts, ends = edges[0::2], edges[1::2]
    if starts.size == 0:
        return BandObjective(0.0, float('nan'), float('nan'))
    lengths = deflection[ends] - deflection[starts]
    best = int(np.argmax(lengths))
    return BandObjective(float(lengths[best]), float(deflection[starts[best]]),
                         float(deflection[ends[best]]))
