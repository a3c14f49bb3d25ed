"""recorder: the topics it is given -> one rosbag2 bag under bags/, CDR bytes unchanged.

Subscribes with raw=True, so what lands in the bag is byte for byte what went over DDS.
Topics that do not exist yet are looked for every `discovery_period_s`. The bag is closed
in `shutdown()` (SIGINT/SIGTERM); after a SIGKILL, ``vsa-bag repair`` rebuilds it from its
journal. A failing write (disk full, directory gone) stops the recording with an ERROR
naming the bag; the node stays up and says so on /diagnostics.
"""

from __future__ import annotations

import importlib
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node

from vsa_ros.nodes._ros import (
    declare_parameters,
    diagnostic_array,
    main_for,
    publisher,
    subscription,
)
from vsa_ros.params import RECORDER_PARAMS
from vsa_ros.recording.bag import BagError, BagRecorder, new_bag_path

#: Subscription history: bursts are absorbed here while the bag is being written.
RECORDER_QUEUE_DEPTH = 1000


def message_class(type_name: str):
    """``sensor_msgs/msg/JointState`` -> the generated Python class."""
    package, kind, name = type_name.split('/')
    return getattr(importlib.import_module(f'{package}.{kind}'), name)


class RecorderNode(Node):
    def __init__(self, **kwargs) -> None:
        super().__init__('recorder', **kwargs)
        v = declare_parameters(self, RECORDER_PARAMS)
        self._wanted = {self.resolve_topic_name(t) for t in v['topics']}
        path = new_bag_path(Path(str(v['output_dir'])), str(v['experiment']))
        custom = dict(item.split('=', 1) for item in v['metadata'] if '=' in item)
        self.bag = BagRecorder(path, str(v['storage']), {
            'experiment': str(v['experiment']), 'namespace': self.get_namespace(),
            'topics': ','.join(sorted(self._wanted)), **custom})
        self._subscriptions_by_topic = {}
        self._error = ''
        self._diagnostics = publisher(self, DiagnosticArray, '/diagnostics')
        self._discover()
        self._discovery = self.create_timer(float(v['discovery_period_s']), self._discover)
        self.create_timer(1.0, self._publish_diagnostics)
        self.get_logger().info(f'recording {len(self._wanted)} topics into {path}')

    def _discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self._wanted and topic not in self._subscriptions_by_topic and types:
                self.bag.add_topic(topic, types[0])
                self._subscriptions_by_topic[topic] = subscription(
                    self, message_class(types[0]), topic,
                    lambda data, t=topic: self._write(t, data), RECORDER_QUEUE_DEPTH, raw=True)
                self.get_logger().info(f'recording {topic} [{types[0]}]')

    def _write(self, topic: str, data: bytes) -> None:
        if self._error:
            return
        try:
            self.bag.write(topic, self.get_clock().now().nanoseconds, data)
        except BagError as exc:
            self._stop(f'recording stopped: {exc}')

    def _stop(self, reason: str) -> None:
        self._error = reason
        self.get_logger().error(reason)
        for sub in self._subscriptions_by_topic.values():
            self.destroy_subscription(sub)
        self._discovery.cancel()
        self._publish_diagnostics()

    def _publish_diagnostics(self) -> None:
        counts = dict(self.bag.counts)
        self._diagnostics.publish(diagnostic_array(self, [(
            f'{self.get_namespace().rstrip("/")}/recorder', 2 if self._error else 0,
            self._error or f'recording into {self.bag.path}',
            {'bag': self.bag.path, 'messages': sum(counts.values()), **counts})]))

    def shutdown(self) -> None:
        """Close the bag: every message received is in it."""
        try:
            self.bag.close()
            self.get_logger().info(f'bag closed: {self.bag.path} ({sum(self.bag.counts.values())} '
                                   'messages)')
        except BagError as exc:
            self.get_logger().error(str(exc))


def main() -> None:
    main_for(RecorderNode)


if __name__ == '__main__':
    main()
