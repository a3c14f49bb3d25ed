"""Brent's root finder for one scalar equation, in Python. No scipy.

scipy.optimize was imported by the model only for `brentq`, and its import took half a
second of CPU at the start of every process that builds a model. This is the same
algorithm, step for step, as scipy's C `brentq` (Brent 1973, with Chandrupatla's
bracketing; inverse quadratic or secant steps, bisection when they would not shrink the
bracket enough), so it returns the same root for the same function and tolerances.
"""

from __future__ import annotations

from collections.abc import Callable
import math

__all__ = ['brentq', 'RootNotBracketed', 'DEFAULT_RTOL']

#: The smallest relative tolerance that makes sense in double precision (scipy's floor).
DEFAULT_RTOL = 4.0 * 2.220446049250313e-16


class RootNotBracketed(ValueError):
    """f(a) and f(b) have the same sign, or the iterations ran out."""


def brentq(f: Callable[[float], float], a: float, b: float, *, xtol: float = 2e-12,
           rtol: float = DEFAULT_RTOL, maxiter: int = 100) -> float:
    """A root of `f` in [a, b], where f(a) and f(b) differ in sign, to within
    xtol + rtol·|x|.

    Raises:
        RootNotBracketed: f(a) and f(b) have the same sign, or no convergence in `maxiter`.
        ValueError: xtol not positive or rtol below DEFAULT_RTOL.
    """
    if xtol <= 0.0:
        raise ValueError(f'xtol={xtol}: must be positive')
    if rtol < DEFAULT_RTOL:
        raise ValueError(f'rtol={rtol}: below {DEFAULT_RTOL}')
    xpre, xcur = float(a), float(b)
    fpre, fcur = float(f(xpre)), float(f(xcur))
    if fpre == 0.0:
        return xpre
    if fcur == 0.0:
        return xcur
    if math.copysign(1.0, fpre) == math.copysign(1.0, fcur):
        raise RootNotBracketed(f'f({a})={fpre} and f({b})={fcur} have the same sign')
    xblk = fblk = spre = scur = 0.0
    for _ in range(maxiter):
        if fpre != 0.0 and fcur != 0.0 and \
                math.copysign(1.0, fpre) != math.copysign(1.0, fcur):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2.0
        sbis = (xblk - xcur) / 2.0
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:                                    # secant
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:                                               # inverse quadratic
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2.0 * abs(stry) < min(abs(spre), 3.0 * abs(sbis) - delta):
                spre, scur = scur, stry                         # a good short step
            else:
                spre = scur = sbis
        else:
            spre = scur = sbis
        xpre, fpre = xcur, fcur
        xcur += scur if abs(scur) > delta else (delta if sbis > 0 else -delta)
        fcur = float(f(xcur))
    raise RootNotBracketed(f'no convergence in {maxiter} iterations (last x={xcur})')
