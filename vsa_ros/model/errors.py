"""Errors of the mechanism model: one small family, every message names the culprit."""

from __future__ import annotations

import math

__all__ = ['ModelError', 'InfeasibleRequest']


class ModelError(ValueError):
    """The model cannot be evaluated for these parameters or inputs.

    Args:
        field: name of the offending parameter or input (YAML key where there is one).
        value: the value found.
        reason: what is wrong with it, in words.
    """

    def __init__(self, field: str, value: object, reason: str) -> None:
        self.field = field
        self.value = value
        self.reason = reason
        super().__init__(f'{field}={_fmt(value)}: {reason}')


class InfeasibleRequest(ModelError):
    """A setpoint the joint cannot reach (negative, too stiff, out of range...)."""


def _fmt(value: object) -> str:
    if isinstance(value, float) and math.isfinite(value):
        return f'{value:.6g}'
    return repr(value)
