"""What the commander says: an event names the field and the value (the node logs it and
publishes it on /diagnostics), worded for the joint or finger it is about."""

from __future__ import annotations

import dataclasses
import enum

__all__ = ['Level', 'Event', 'Wording']


class Level(enum.IntEnum):
    """Severity, with diagnostic_msgs/DiagnosticStatus values."""

    OK = 0
    WARN = 1
    ERROR = 2


@dataclasses.dataclass(frozen=True)
class Event:
    level: Level
    field: str
    value: object
    message: str


@dataclasses.dataclass(frozen=True)
class Wording:
    """Whether events name their joint or finger: not where the description's joints have
    the namespace's own topics (the single joint's `stiffness_setpoint`)."""

    labelled: bool

    def field(self, owner: str, field: str) -> str:
        """An event's field, under its joint or finger where the description labels them."""
        return f'{owner}/{field}' if self.labelled else field

    def who(self, owner: str) -> str:
        """A message's opening: whom it is about, where the description labels them."""
        return f'{owner}: ' if self.labelled else ''
