"""pot_raw/<channel>: the pots' volts of a plant or a driver, to the pot front end and to
anyone subscribed."""

from __future__ import annotations

from collections.abc import Mapping

from rclpy.node import Node
from std_msgs.msg import Float64

from vsa_ros.nodes._ros import publisher
from vsa_ros.sensing.feed import VoltsFeed

__all__ = ['PotOutlet']


class PotOutlet:
    """Each reading goes to the in-process feed (`vsa-bringup`'s pot front end, if any) and
    on pot_raw/<channel> to each channel that has a subscriber: a publication nobody takes
    is only CPU (27 of them a tick for the hand)."""

    def __init__(self, node: Node, channels: list[str], feed: VoltsFeed | None = None) -> None:
        self._pubs = {ch: publisher(node, Float64, f'pot_raw/{ch}') for ch in channels}
        self._feed = feed

    def put(self, volts: Mapping[str, float]) -> None:
        """One reading [V] of the channels read this time."""
        if self._feed is not None:
            self._feed.put(volts)
        for ch, value in volts.items():
            pub = self._pubs[ch]
            if pub.get_subscription_count():
                pub.publish(Float64(data=value))
