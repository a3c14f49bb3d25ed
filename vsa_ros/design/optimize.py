"""Chapter 2's lever optimisation: maximise L* subject to Eq. 8-10 and the thesis bounds.

The objective is a step function of the parameters (the band test is pass/fail per
sweep point), so instead of the thesis' single-start fmincon this uses scipy's
differential evolution, seeded with the starting geometry, without gradient polishing.
"""

from __future__ import annotations

from collections.abc import Callable
import dataclasses
import math

import numpy as np
from scipy.optimize import differential_evolution, NonlinearConstraint

from vsa_ros.model.errors import ModelError
from vsa_ros.model.geometry import GEOMETRY_KEYS, LeverGeometry
from vsa_ros.model.lever import sweep_lever
from vsa_ros.model.objective import band_objective, BandObjective

__all__ = ['Bounds', 'BUILT_BOUNDS', 'UNCONSTRAINED_BOUNDS', 'SLOT_BOUNDS', 'SLOT_START',
           'constraint_values',
           'objective', 'optimize_lever', 'optimize_slot', 'slot_objective',
           'OptimizationResult']

Bounds = dict[str, tuple[float, float]]

#: Bounds of the thesis script (Appendix B); R_M and R_G are fixed at the caller's values.
BUILT_BOUNDS: Bounds = {
    'spring_radius': (0.05, 0.15), 'lever_length': (0.2, 0.8), 'spring_length': (0.2, 1.0),
    'theta_i_deg': (30.0, 120.0), 'spring_constant': (0.01, 100.0), 'pretension': (0.0, 0.0),
    'cable_constant': (10.0, 10000.0),
}
#: The thesis does not print the unconstrained bounds; these widen the built ones so that
#: Table 1's unconstrained optimum lies inside them.
UNCONSTRAINED_BOUNDS: Bounds = {
    'motor_radius': (0.05, 0.45), 'spring_radius': (0.05, 0.2), 'guide_radius': (0.05, 0.3),
    'lever_length': (0.2, 0.8), 'spring_length': (0.2, 1.6), 'theta_i_deg': (30.0, 120.0),
    'spring_constant': (0.01, 100.0), 'pretension': (0.0, 0.0),
    'cable_constant': (10.0, 10000.0),
}


def constraint_values(g: LeverGeometry) -> np.ndarray:
    """Left-hand sides of Eq. 8-10; feasible when all are ≤ 0."""
    return np.array([
        g.motor_radius + g.spring_radius - g.lever_length + 0.1,
        g.spring_radius + g.guide_radius
        + g.lever_length * math.cos(math.radians(g.theta_i_deg)) - 0.95,
        10.0 * g.spring_constant - g.cable_constant,
    ])


def objective(g: LeverGeometry, n: int = 1000) -> BandObjective:
    """L* of a geometry; 0 for geometry the model rejects."""
    try:
        return band_objective(sweep_lever(g, n))
    except ModelError:
        return BandObjective(0.0, float('nan'), float('nan'))


class _Problem:
    """A search over the free parameters of `bounds`: geometry building, cost (−score,
    counted), the Eq. 8-10 constraints and the differential-evolution callback."""

    def __init__(self, start: LeverGeometry, bounds: Bounds,
                 score: Callable[[LeverGeometry], float],
                 progress: Callable[[int, float], None] | None) -> None:
        self.free = [k for k in GEOMETRY_KEYS if k in bounds and bounds[k][0] < bounds[k][1]]
        self.fixed = {k: (bounds[k][0] if k in bounds else getattr(start, k))
                      for k in GEOMETRY_KEYS if k not in self.free}
        self.bounds = [bounds[k] for k in self.free]
        self.x0 = np.array([min(max(getattr(start, k), bounds[k][0]), bounds[k][1])
                            for k in self.free])
        self._score, self._progress = score, progress
        self.evaluations = self.generation = 0

    def build(self, x: np.ndarray) -> LeverGeometry | None:
        try:
            return LeverGeometry(**self.fixed,
                                 **dict(zip(self.free, map(float, x), strict=True)))
        except ModelError:
            return None

    def cost(self, x: np.ndarray) -> float:
        self.evaluations += 1
        g = self.build(x)
        return 0.0 if g is None else -self._score(g)

    def constraints(self, x: np.ndarray) -> np.ndarray:
        g = self.build(x)
        return np.full(3, 1.0) if g is None else constraint_values(g)

    def callback(self, intermediate_result) -> None:
        self.generation += 1
        if self._progress is not None:
            self._progress(self.generation, -float(intermediate_result.fun))


@dataclasses.dataclass(frozen=True)
class OptimizationResult:
    geometry: LeverGeometry
    objective: BandObjective
    evaluations: int
    start_objective: float


def optimize_lever(start: LeverGeometry, bounds: Bounds, *, seed: int = 1,
                   max_generations: int = 60, population: int = 12,
                   progress: Callable[[int, float], None] | None = None) -> OptimizationResult:
    """Maximise L* over the parameters named in `bounds` (others stay at `start`).

    Args:
        start: initial geometry; also a member of the first population.
        bounds: (low, high) per parameter; low == high fixes it.
        seed: random seed (results are reproducible for a given seed).
        max_generations: differential-evolution generations.
        population: population size multiplier (scipy's ``popsize``).
        progress: called after each generation with (generation, best L*).
    """
    problem = _Problem(start, bounds, lambda g: objective(g).objective, progress)
    result = differential_evolution(
        problem.cost, problem.bounds, x0=problem.x0, seed=seed, maxiter=max_generations,
        popsize=population, tol=0.0, atol=0.0, polish=False, init='sobol', mutation=(0.5, 1.0),
        recombination=0.7, callback=problem.callback,
        constraints=NonlinearConstraint(problem.constraints, -np.inf, 0.0))
    x_best, f_best = _compass_search(problem.cost, np.asarray(result.x), float(result.fun),
                                     problem.bounds, problem.constraints)
    best = problem.build(x_best)
    start_value = objective(start).objective
    if best is None or -f_best < start_value:   # never hand back worse than the start
        best = start
    return OptimizationResult(best, objective(best), problem.evaluations, start_value)


def _compass_search(cost: Callable[[np.ndarray], float], x: np.ndarray, fx: float,
                    bounds: list[tuple[float, float]],
                    constraints: Callable[[np.ndarray], np.ndarray],
                    *, first_step: float = 0.02, last_step: float = 2e-4) -> tuple[np.ndarray,
                                                                                float]:
    """Local polish for a step-function objective: try ±step on each axis, keep what
    improves, halve the step when nothing does (step as a fraction of each range)."""
    low, high = np.array(bounds).T
    step = first_step
    while step >= last_step:
        improved = False
        for axis in range(x.size):
            for sign in (1.0, -1.0):
                trial = x.copy()
                trial[axis] = np.clip(trial[axis] + sign * step * (high[axis] - low[axis]),
                                      low[axis], high[axis])
                if np.any(constraints(trial) > 0.0):
                    continue
                f_trial = cost(trial)
                if f_trial < fx:
                    x, fx, improved = trial, f_trial, True
                    break
        if not improved:
            step *= 0.5
    return x, fx


#: Appendix A bounds of the slot optimisation (R_M, R_S, R_G, R_i, L_0, θ_i, K_s, L_i, K_c).
SLOT_BOUNDS: Bounds = {
    'motor_radius': (0.1, 0.4), 'spring_radius': (0.1, 0.4), 'guide_radius': (0.1, 0.4),
    'lever_length': (0.1, 0.9), 'spring_length': (0.1, 1.5), 'theta_i_deg': (45.0, 120.0),
    'spring_constant': (0.01, 100.0), 'pretension': (0.001, 0.1),
    'cable_constant': (1.0, 100000.0),
}


#: The Appendix A script's start (MechanismGeometryOptimization: x0); its pretension 0 is
#: below the script's own lower bound 0.001 and starts there.
SLOT_START = LeverGeometry(motor_radius=0.20, spring_radius=0.10, guide_radius=0.10,
                           lever_length=0.50, spring_length=0.75, theta_i_deg=68.5,
                           spring_constant=4.0, pretension=0.001, cable_constant=45000.0)


def slot_objective(g: LeverGeometry, *, first_step: float = 1e-3,
                   min_step: float = 1e-6, constraints: bool = True) -> float:
    """L* of the slot path generated for `g`, with the collision constraints on every
    path point unless switched off. The steps are the fine path's (coarser ones let the
    path step over where tracking is lost, and the optimiser finds those artefacts: 1.50
    coarse for a geometry whose fine path is 0.73); only the last halvings are cut."""
    from vsa_ros.model.slot import generate_path
    try:
        return generate_path(g, first_step=first_step, min_step=min_step,
                             constraints=constraints).objective
    except ModelError:
        return 0.0


def optimize_slot(start: LeverGeometry, bounds: Bounds = SLOT_BOUNDS, *, seed: int = 1,
                  max_generations: int = 40, population: int = 15, constraints: bool = True,
                  fix_cable_constant: bool = True,
                  progress: Callable[[int, float], None] | None = None
                  ) -> tuple[LeverGeometry, float, int]:
    """The outer loop of Appendix A: maximise the slot L* over the eight parameters.

    Differential evolution (`population` × parameters members, `max_generations`
    generations, the start in the first population) under the Appendix A constraints
    (Eq. 8-10 on the geometry, the collision limits on every path point), then a compass
    polish; the cable constant stays at the start's unless `fix_cable_constant` is off
    (Table 2 gives none; L* hardly depends on it at high values). Never returns worse than
    the start. Returns (geometry, L* with the default fine steps, evaluations).
    """
    from vsa_ros.model.slot import generate_path
    if fix_cable_constant:
        bounds = {**bounds, 'cable_constant': (start.cable_constant, start.cable_constant)}
    problem = _Problem(start, bounds, lambda g: slot_objective(g, constraints=constraints),
                       progress)
    result = differential_evolution(
        problem.cost, problem.bounds, x0=problem.x0, seed=seed, maxiter=max_generations,
        popsize=population, tol=0.0, atol=0.0, polish=False, init='sobol',
        mutation=(0.5, 1.0), recombination=0.7, callback=problem.callback,
        constraints=NonlinearConstraint(problem.constraints, -np.inf, 0.0))
    x_best, _ = _compass_search(problem.cost, np.asarray(result.x), float(result.fun),
                                problem.bounds, problem.constraints)
    best = problem.build(x_best) or start

    def fine(g: LeverGeometry) -> float:
        try:
            return generate_path(g, constraints=constraints).objective
        except ModelError:
            return 0.0
    if fine(best) < fine(start):
        best = start
    return best, fine(best), problem.evaluations
