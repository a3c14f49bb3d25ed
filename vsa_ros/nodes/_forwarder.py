"""Raw DDS messages to a sink, in a thread of their own, without the executor's per-message
machinery.

rclpy's executors rebuild the whole wait set for every wait and wrap every message in a
Task: at the joint's ~1 100 messages/s that alone took 15–30 % of a core in the Foxglove
bridge. The forwarder owns a node of its own (not in any executor) with one raw
subscription per forwarded topic, waits on them all in one wait set, and drains every
ready one (``take_message`` until empty) into its sink, at most once every `pace_s` so
that the messages of one publishing burst share a wait. Subscriptions are added and
removed by the forwarder's thread itself (requests are queued and a guard condition wakes
it), so no entity changes under a wait. Uses rclpy's wait-set binding
(`rclpy.impl.implementation_singleton`), as its executors do; rclpy is pinned.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
import contextlib
import threading
import time

from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

__all__ = ['Forwarder']

#: Longest wait before looking at the request queue again [s].
_WAIT_NS = 100_000_000


class Forwarder:
    """Forward raw messages of topics to `sink(topic, data)` from a thread.

    Args:
        name: of the forwarder's own node. namespace, context: as the owning node's.
        sink: called with (topic, CDR bytes) for every message, in the forwarder thread.
        depth: history depth of each subscription (reliable).
        pace_s: the shortest time between two waits.
    """

    def __init__(self, name: str, namespace: str, context, sink: Callable[[str, bytes], None],
                 depth: int = 100, pace_s: float = 0.004) -> None:
        self.node = Node(name, namespace=namespace, context=context,
                         start_parameter_services=False)
        self._sink, self._pace_s = sink, pace_s
        self._qos = QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
        self._requests: deque = deque()
        self._subscriptions: dict[str, object] = {}
        self._wake = self.node.create_guard_condition(lambda: None)
        self._running = True
        self.forwarded = 0
        self._thread = threading.Thread(target=self._run, name=f'{name}_forward', daemon=True)
        self._thread.start()

    @property
    def topics(self) -> list[str]:
        return sorted(self._subscriptions)

    def add(self, topic: str, msg_type, latched: bool = False) -> None:
        """Start forwarding `topic` (thread-safe); `latched`: its publishers keep their last
        message for late subscribers (transient local: /tf_static, robot_description),
        which a subscription of that durability then gets at once."""
        self._requests.append(('add', topic, (msg_type, latched)))
        self._wake.trigger()

    def remove(self, topic: str) -> None:
        """Stop forwarding `topic` (thread-safe)."""
        self._requests.append(('remove', topic, None))
        self._wake.trigger()

    def close(self) -> None:
        """Stop the thread and destroy the node."""
        self._running = False
        self._wake.trigger()
        self._thread.join(timeout=5.0)
        self.node.destroy_node()

    # -- the forwarder thread -------------------------------------------------------------
    def _apply(self) -> None:
        while self._requests:
            action, topic, what = self._requests.popleft()
            if action == 'add' and topic not in self._subscriptions:
                msg_type, latched = what
                qos = QoSProfile(depth=self._qos.depth, reliability=ReliabilityPolicy.RELIABLE,
                                 durability=DurabilityPolicy.TRANSIENT_LOCAL) if latched \
                    else self._qos
                self._subscriptions[topic] = self.node.create_subscription(
                    msg_type, topic, lambda _: None, qos, raw=True)
            elif action == 'remove' and topic in self._subscriptions:
                self.node.destroy_subscription(self._subscriptions.pop(topic))

    def _run(self) -> None:
        context = self.node.context
        next_wait = 0.0
        while self._running and context.ok():
            # The wait set lives as long as the set of subscriptions does: building it
            # anew for every wait is what makes the executors expensive.
            with contextlib.ExitStack() as stack:
                subs = list(self._subscriptions.items())
                for _, sub in subs:
                    stack.enter_context(sub.handle)
                stack.enter_context(self._wake.handle)
                stack.enter_context(context.handle)
                wait_set = _rclpy.WaitSet(len(subs), 1, 0, 0, 0, 0, context.handle)
                while self._running and context.ok() and not self._requests:
                    delay = next_wait - time.monotonic()
                    if delay > 0.0:
                        time.sleep(delay)
                    next_wait = time.monotonic() + self._pace_s
                    wait_set.clear_entities()
                    for _, sub in subs:
                        wait_set.add_subscription(sub.handle)
                    wait_set.add_guard_condition(self._wake.handle)
                    try:
                        wait_set.wait(_WAIT_NS)
                    except Exception:        # the context went down under the wait: stop
                        if not context.ok() or not self._running:
                            return
                        raise
                    ready = set(wait_set.get_ready_entities('subscription'))
                    for topic, sub in subs:
                        if sub.handle.pointer in ready:
                            self._drain(topic, sub)
            self._apply()

    def _drain(self, topic: str, sub) -> None:
        """Every message waiting on `sub` (its handle is held by the wait loop)."""
        while True:
            taken = sub.handle.take_message(sub.msg_type, True)
            if taken is None:
                return
            self._sink(topic, taken[0])
            self.forwarded += 1
