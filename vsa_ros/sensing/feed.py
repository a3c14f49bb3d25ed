"""The pots' volts handed from the node that reads them to the pot front end in the same
process, without a topic in between.

`vsa-bringup` runs the plant (or the driver's analog inputs) and `pot_sensor`/`hand_pots`
in one process. Over pot_raw/<channel> each tick of the hand cost 27 publications and 27
subscription callbacks through DDS: the hand over virtual CAN's main process took 86 % of
a core with them and 52 % without. The feed carries the same readings, one call per tick;
the pot_raw topics are still published to anyone else who subscribes (a recorder,
Foxglove, a test).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

__all__ = ['VoltsFeed']

#: What a pot front end is handed: each channel's volts [V] of one reading.
VoltsSink = Callable[[Mapping[str, float]], None]


class VoltsFeed:
    """One source's channels, to every sink connected (in the order connected).

    Args:
        channels: the channels the source reads; a sink may take any subset of them.
    """

    def __init__(self, channels: list[str]) -> None:
        self.channels = list(channels)
        self._known = frozenset(channels)
        self._sinks: list[VoltsSink] = []

    @property
    def connected(self) -> bool:
        return bool(self._sinks)

    def connect(self, sink: VoltsSink) -> None:
        self._sinks.append(sink)

    def put(self, volts: Mapping[str, float]) -> None:
        """One reading of the channels read this time (a silent channel is left out: its
        sink sees the silence as it would on the topic)."""
        unknown = volts.keys() - self._known
        if unknown:
            raise KeyError(f'{sorted(unknown)}: not a channel of this feed ({self.channels})')
        for sink in self._sinks:
            sink(volts)
