"""recorder: the topics it is given -> one rosbag2 bag under bags/, CDR bytes unchanged.

Subscribes with raw=True, so what lands in the bag is byte for byte what went over DDS.
Topics that do not exist yet are looked for every `discovery_period_s`. The bag is closed
in `shutdown()` (SIGINT/SIGTERM); after a SIGKILL, ``vsa-bag repair`` rebuilds it from its
journal. A failing write (disk full, directory gone) stops the recording with an ERROR
naming the bag; the node stays up and says so on /diagnostics. Interrupted while it is
being built, it leaves its bag complete (empty) or none at all.

Services (std_srvs): ``recorder/pause`` (SetBool: true pauses, false resumes; messages
that arrive while paused are counted, not written) and ``recorder/split`` (Trigger: the
bag is closed complete and the next one, ``<name>_part<N>``, takes the following message;
none is lost, as the executor runs the split between two messages).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
import contextlib
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_srvs.srv import SetBool, Trigger

from vsa_ros.nodes._ros import (
    declare_parameters,
    diagnostic_array,
    publisher,
    quiet_logger,
    ros_class,
    subscription,
)
from vsa_ros.recording.bag import BagError, BagRecorder, new_bag_path
from vsa_ros.recording.params import RECORDER_PARAMS
from vsa_ros.recording.stamps import has_header, header_stamp_ns

#: Subscription history: bursts are absorbed here while the bag is being written.
RECORDER_QUEUE_DEPTH = 1000


class RecorderNode(Node):
    def __init__(self, **kwargs) -> None:
        super().__init__('recorder', **kwargs)
        v = declare_parameters(self, RECORDER_PARAMS)
        self._wanted = {self.resolve_topic_name(t) for t in v['topics']}
        self._dir, self._experiment = Path(str(v['output_dir'])), str(v['experiment'])
        self._storage = str(v['storage'])
        custom = dict(item.split('=', 1) for item in v['metadata'] if '=' in item)
        self._custom = {'experiment': self._experiment, 'namespace': self.get_namespace(),
                        'topics': ','.join(sorted(self._wanted)), **custom}
        self.bag = BagRecorder(new_bag_path(self._dir, self._experiment), self._storage,
                               self._custom)
        try:
            self._set_up(float(v['discovery_period_s']))
        except BaseException:
            self.bag.close()        # interrupted while starting: the bag stays readable
            raise

    def _set_up(self, discovery_period_s: float) -> None:
        self._subscriptions_by_topic = {}
        self._types: dict[str, str] = {}
        #: topic (of a type with a header) -> the latest header stamp written [ns]
        self.latest_stamp_ns: dict[str, int] = {}
        self._error = ''
        self.paused = False
        self.skipped_while_paused = 0
        self.parts: list[Path] = [self.bag.path]
        self._diagnostics = publisher(self, DiagnosticArray, '/diagnostics')
        self.create_service(SetBool, 'recorder/pause', self._on_pause)
        self.create_service(Trigger, 'recorder/split', self._on_split)
        # Now, only topics with a publisher; the guess from subscribers' types once the
        # executor turns: the nodes built after this one in the same process (vsa-bringup
        # --record) have their publishers by then (a client's Float64 subscription to
        # MuJoCo's Float64MultiArray sim/stiffness, taken for its type, made hand_sim's
        # publisher fail).
        self._discover(guess=False)
        self._first_look = self.create_timer(0.0, self._look_first)
        self._discovery = self.create_timer(discovery_period_s, self._discover)
        self.create_timer(1.0, self._publish_diagnostics)
        self.get_logger().info(f'recording {len(self._wanted)} topics into {self.bag.path}')

    def _look_first(self) -> None:
        self._first_look.cancel()
        self._discover()

    def _discover(self, guess: bool = True) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self._wanted and topic not in self._subscriptions_by_topic and types:
                msgtype = self._type_of(topic, types, guess)
                if not msgtype:
                    continue
                try:
                    subscribed = subscription(
                        self, ros_class(msgtype), topic,
                        lambda data, t=topic: self._write(t, data), RECORDER_QUEUE_DEPTH,
                        raw=True)
                except Exception as exc:      # noqa: BLE001 (rclpy raises RCLError)
                    self.get_logger().error(f'cannot record {topic} [{msgtype}]: {exc}')
                    self._subscriptions_by_topic[topic] = None
                    continue
                self.bag.add_topic(topic, msgtype)
                self._types[topic] = msgtype
                if has_header(msgtype):
                    self.latest_stamp_ns[topic] = -1
                self._subscriptions_by_topic[topic] = subscribed
                self.get_logger().info(f'recording {topic} [{msgtype}]')

    def _type_of(self, topic: str, types: list[str], guess: bool = True) -> str:
        """The type its publishers use (a client may subscribe with another one: a
        watcher's guess); with no publisher yet and `guess`, the graph's only type ('' when
        it has several, or not `guess`: wait for a publisher)."""
        published = sorted({info.topic_type for info in
                            self.get_publishers_info_by_topic(topic)})
        if len(published) > 1:
            self.get_logger().warning(f'{topic} has publishers of the types {published}: '
                                      f'recording {published[0]}', once=True)
        if published:
            return published[0]
        return types[0] if guess and len(types) == 1 else ''

    def _write(self, topic: str, data: bytes) -> None:
        if self._error:
            return
        if self.paused:
            self.skipped_while_paused += 1
            return
        try:
            self.bag.write(topic, self.get_clock().now().nanoseconds, data)
        except BagError as exc:
            self._stop(f'recording stopped: {exc}')
            return
        if topic in self.latest_stamp_ns:
            self.latest_stamp_ns[topic] = max(self.latest_stamp_ns[topic],
                                              header_stamp_ns(data))

    def _stop(self, reason: str) -> None:
        self._error = reason
        self.get_logger().error(reason)
        for sub in filter(None, self._subscriptions_by_topic.values()):
            self.destroy_subscription(sub)
        self._discovery.cancel()
        self._publish_diagnostics()

    def _on_pause(self, request: SetBool.Request, response: SetBool.Response):
        if self._error:
            response.success, response.message = False, self._error
            return response
        self.paused = bool(request.data)
        response.success = True
        response.message = f'{"paused" if self.paused else "recording"}: {self.bag.path}'
        self.get_logger().info(f'recorder {response.message}')
        self._publish_diagnostics()
        return response

    def _on_split(self, request: Trigger.Request, response: Trigger.Response):
        """Close this bag complete and go on in the next part, with the same topics."""
        if self._error:
            response.success, response.message = False, self._error
            return response
        old = self.bag
        name = f'{self._experiment}_part{len(self.parts) + 1}'
        try:
            new = BagRecorder(new_bag_path(self._dir, name), self._storage,
                              {**self._custom, 'part': str(len(self.parts) + 1),
                               'previous_part': old.path.name})
            for topic, msgtype in self._types.items():
                new.add_topic(topic, msgtype)
            old.close()
        except BagError as exc:
            response.success, response.message = False, f'split failed: {exc}'
            self.get_logger().error(response.message)
            return response
        self.bag = new
        self.parts.append(new.path)
        response.success = True
        response.message = f'{old.path} closed ({sum(old.counts.values())} messages); ' \
            f'recording into {new.path}'
        self.get_logger().info(response.message)
        self._publish_diagnostics()
        return response

    def _publish_diagnostics(self) -> None:
        counts = dict(self.bag.counts)
        state = 'paused' if self.paused else 'recording'
        self._diagnostics.publish(diagnostic_array(self, [(
            f'{self.get_namespace().rstrip("/")}/recorder', 2 if self._error else
            (1 if self.paused else 0), self._error or f'{state} into {self.bag.path}',
            {'bag': self.bag.path, 'state': state, 'part': len(self.parts),
             'skipped_while_paused': self.skipped_while_paused,
             'messages': sum(counts.values()), **counts})]))

    def shutdown(self) -> None:
        """Close the bag: every message received is in it. (Logged past rosout: after a
        signal the context is gone.)"""
        log = quiet_logger(self)
        try:
            self.bag.close()
            log.info(f'bag closed: {self.bag.path} ({sum(self.bag.counts.values())} messages)')
        except BagError as exc:
            log.error(str(exc))


@contextlib.contextmanager
def recorder_beside(spinner, values: Mapping[str, object]) -> Iterator[RecorderNode]:
    """A recorder with these parameter values in the namespace and on the executor of
    `spinner`'s node (`vsa_ros.nodes.joint_client.Spinner`) for the block; its bag is
    closed whatever happens."""
    recorder = RecorderNode(namespace=spinner.node.get_namespace(), context=spinner.context,
                            parameter_overrides=[Parameter(k, value=v)
                                                 for k, v in values.items()])
    spinner.executor.add_node(recorder)
    try:
        yield recorder
    finally:
        spinner.executor.remove_node(recorder)
        recorder.shutdown()
        recorder.destroy_node()
