"""foxglove_bridge: the joint's topics and services over the Foxglove WebSocket protocol.

One channel per joint topic (and /diagnostics), with the ``ros2msg`` schema of its type;
the CDR bytes go through unchanged (raw subscriptions, as the recorder: nothing decoded on
the way, taken by a forwarder thread of its own, `_forwarder`), and a topic is subscribed
on DDS only while a client is subscribed to it.
Clients may publish to the setpoint topics and joint_trajectory (Foxglove's Publish panel):
each message is checked first (`vsa_ros.live.client_publish`: the commander's own rules)
and a refused one is answered with an error status naming the field and the value, and is
not forwarded. The nodes' std_srvs services (clear_faults, drives/*, recorder/*) are
offered through Foxglove's service capability once they exist. A trajectory the commander
rejects comes back to the clients as a warning with the commander's reason.

Binds 127.0.0.1 by default; another ``host`` is a deliberate choice (logged as a warning).
Layout: config/foxglove/vsa_joint.json; page: msg_docs/foxglove.md.
"""

from __future__ import annotations

import threading

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import foxglove
from foxglove import (
    Capability,
    Channel,
    Context,
    MessageSchema,
    Schema,
    Service,
    ServiceSchema,
    StatusLevel,
)
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message

from vsa_ros.control.setpoints import SETPOINT_RULES
from vsa_ros.live.client_publish import ClientPublishGate, ClientPublishRejected, ENCODINGS
from vsa_ros.live.params import FOXGLOVE_BRIDGE_PARAMS
from vsa_ros.live.schemas import message_schema, MessageSchemaText, service_schemas
from vsa_ros.nodes._forwarder import Forwarder
from vsa_ros.nodes._ros import (
    declare_parameters,
    diagnostic_array,
    publisher,
    quiet_logger,
    ros_class,
    subscription,
)
from vsa_ros.params import ParameterError

#: Subscription history of a forwarded topic (as the recorder's: bursts wait here).
BRIDGE_QUEUE_DEPTH = 100
LOOPBACK = ('127.0.0.1', 'localhost', '::1')
#: The forwarder waits at most this often: a burst's messages share one wait [s].
FORWARD_PACE_S = 0.004


def _sdk_schema(schema: MessageSchemaText) -> Schema:
    return Schema(name=schema.name, encoding=schema.encoding, data=schema.text.encode())


class _Listener:
    """Foxglove server callbacks (run in the SDK's threads): hand over to the node."""

    def __init__(self, node: FoxgloveBridgeNode) -> None:
        self.node = node

    def on_subscribe(self, client, channel) -> None:
        self.node.client_subscribed(channel.topic, +1)

    def on_unsubscribe(self, client, channel) -> None:
        self.node.client_subscribed(channel.topic, -1)

    def on_client_advertise(self, client, channel) -> None:
        self.node.client_advertise(client.id, channel)

    def on_client_unadvertise(self, client, client_channel_id: int) -> None:
        self.node.gate.unadvertise(client.id, client_channel_id)

    def on_message_data(self, client, client_channel_id: int, data: bytes) -> None:
        self.node.client_message(client.id, client_channel_id, data)


class FoxgloveBridgeNode(Node):
    def __init__(self, **kwargs) -> None:
        super().__init__('foxglove_bridge', **kwargs)
        v = declare_parameters(self, FOXGLOVE_BRIDGE_PARAMS)
        self._wanted = {self.resolve_topic_name(t) for t in v['topics']}
        self._wanted_services = {self.resolve_topic_name(s) for s in v['services']}
        self._service_timeout_s = float(v['service_timeout_s'])
        self._lock = threading.Lock()
        self._channels: dict[str, Channel] = {}
        self._types: dict[str, str] = {}
        self._subscribers: dict[str, int] = {}          # topic -> clients subscribed
        self._offered_services: set[str] = set()
        self.client_forwarded = self.refused = 0
        self.last_refusal = ''
        self._refused_reported = 0
        self.gate = self._make_gate(list(v['publish_topics']))
        self._forward_publishers = {topic: publisher(self, ros_class(msgtype), topic)
                            for topic, msgtype in self.gate.targets.items()}
        self._sdk_context = Context()
        self.forwarder = Forwarder('foxglove_bridge_forwarder', self.get_namespace(),
                                   self.context, self._make_sink(), BRIDGE_QUEUE_DEPTH,
                                   FORWARD_PACE_S)
        host, port = str(v['host']), int(v['port'])
        try:
            self.server = foxglove.start_server(
                name=f'vsa_ros {self.get_namespace()}', host=host, port=port,
                capabilities=[Capability.ClientPublish, Capability.Services],
                server_listener=_Listener(self), supported_encodings=list(ENCODINGS),
                context=self._sdk_context)
        except Exception as exc:            # the SDK reports a busy port as its own error
            self.forwarder.close()
            raise ParameterError('port', port, f'cannot serve on {host}:{port} ({exc})') from exc
        try:
            self._set_up(host, float(v['discovery_period_s']))
        except BaseException:
            self.server.stop()
            self.forwarder.close()
            raise

    def _set_up(self, host: str, discovery_period_s: float) -> None:
        if host not in LOOPBACK:
            self.get_logger().warning(
                f'host={host!r}: the joint can be watched and commanded by anyone who '
                f'reaches this machine on port {self.server.port}; no authentication')
        self._diagnostics = publisher(self, DiagnosticArray, '/diagnostics')
        subscription(self, DiagnosticStatus, 'trajectory_status', self._on_trajectory_status)
        self._discover()
        self.create_timer(discovery_period_s, self._discover)
        self.create_timer(1.0, self._publish_diagnostics)
        self.get_logger().info(f'Foxglove WebSocket on ws://{host}:{self.server.port} '
                               f'(open it in Foxglove: "Foxglove WebSocket" connection)')

    def _make_gate(self, relative: list[str]) -> ClientPublishGate:
        types = {'joint_trajectory': 'trajectory_msgs/msg/JointTrajectory',
                 **{t: 'std_msgs/msg/Float64' for t in SETPOINT_RULES}}
        unknown = [t for t in relative if t.split('/')[-1] not in types]
        if unknown:
            raise ParameterError('publish_topics', relative, f'{unknown}: clients may '
                                 f'publish only to {sorted(types)}')
        targets = {self.resolve_topic_name(t): types[t.split('/')[-1]] for t in relative}
        rules = {self.resolve_topic_name(t): (lambda msg, rule=SETPOINT_RULES[t.split('/')[-1]]:
                                              rule(msg.data))
                 for t in relative if t.split('/')[-1] in SETPOINT_RULES}
        return ClientPublishGate(targets, rules)

    # -- discovery (executor thread) ---------------------------------------------------
    def _discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self._wanted and topic not in self._channels and types:
                self._add_channel(topic, types[0])
        new = [(name, types[0]) for name, types in self.get_service_names_and_types()
               if name in self._wanted_services and name not in self._offered_services and types]
        for name, srvtype in new:
            self._add_service(name, srvtype)

    def _add_channel(self, topic: str, msgtype: str) -> None:
        self._types[topic] = msgtype
        self._channels[topic] = Channel(topic, message_encoding='cdr', context=self._sdk_context,
                                        schema=_sdk_schema(message_schema(msgtype)))
        self.get_logger().info(f'serving {topic} [{msgtype}]')

    def _add_service(self, name: str, srvtype: str) -> None:
        request, response = service_schemas(srvtype)
        schemas = ServiceSchema(
            srvtype, request=MessageSchema(encoding='cdr', schema=_sdk_schema(request)),
            response=MessageSchema(encoding='cdr', schema=_sdk_schema(response)))
        client = self.create_client(ros_class(srvtype), name)
        self.server.add_services([Service(name, schema=schemas, handler=lambda req, c=client:
                                          self._call(c, req))])
        self._offered_services.add(name)
        self.get_logger().info(f'offering service {name} [{srvtype}]')

    # -- subscriptions on demand (SDK thread) --------------------------------------------
    def client_subscribed(self, topic: str, change: int) -> None:
        """A client (un)subscribed (`change` +1 / −1): forward the topic while anyone is."""
        with self._lock:
            count = max(self._subscribers.get(topic, 0) + change, 0)
            self._subscribers[topic] = count
            msgtype = self._types.get(topic)
        if msgtype is None:
            return
        if change > 0 and count == 1:
            publishers = self.get_publishers_info_by_topic(topic)
            latched = bool(publishers) and all(
                p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in publishers)
            self.forwarder.add(topic, ros_class(msgtype), latched)
        elif change < 0 and count == 0:
            self.forwarder.remove(topic)

    def _make_sink(self):
        """(topic, CDR) -> its channel, stamped with ROS time under use_sim_time (the SDK
        stamps with the system clock otherwise)."""
        channels = self._channels
        if self.get_parameter('use_sim_time').value:
            clock = self.get_clock()
            return lambda topic, data: channels[topic].base.log(data, clock.now().nanoseconds)
        return lambda topic, data: channels[topic].base.log(data)

    # -- client publish (SDK thread) ----------------------------------------------------
    def client_advertise(self, client_id: int, channel) -> None:
        try:
            self.gate.advertise(client_id, channel.id, channel.topic, channel.encoding,
                                channel.schema_name)
        except ClientPublishRejected as exc:
            self._refuse(str(exc))

    def client_message(self, client_id: int, channel_id: int, data: bytes) -> None:
        try:
            topic, cdr = self.gate.accept(client_id, channel_id, data)
        except ClientPublishRejected as exc:
            self._refuse(str(exc))
            return
        self._forward_publishers[topic].publish(cdr)
        with self._lock:
            self.client_forwarded += 1

    def _refuse(self, reason: str) -> None:
        with self._lock:
            self.refused += 1
            self.last_refusal = reason
        self.get_logger().warning(f'client publish refused: {reason}')
        self.server.publish_status(reason, StatusLevel.Error)

    def _on_trajectory_status(self, msg: DiagnosticStatus) -> None:
        level = msg.level[0] if isinstance(msg.level, bytes) else int(msg.level)
        if level >= 1:                     # rejected or aborted: say why to the clients
            self.server.publish_status(f'{self.resolve_topic_name("joint_trajectory")} '
                                       f'{msg.message}', StatusLevel.Warning)

    # -- services (SDK thread) ----------------------------------------------------------
    def _call(self, client, req) -> bytes:
        """Call the ROS service for a client and return its CDR response.

        Raises (the SDK answers the client with a service call failure and the text):
            ValueError: malformed request; TimeoutError: the node did not answer.
        """
        service_type = client.srv_type
        if len(service_type.Request.get_fields_and_field_types()) == 0:
            request = service_type.Request()    # Trigger: the payload carries nothing
        else:
            try:
                request = deserialize_message(bytes(req.payload), service_type.Request)
            except Exception as exc:            # rclpy raises a bare RuntimeError-ish
                raise ValueError(f'{req.service_name}: {len(req.payload)} bytes are not a '
                                 f'CDR {service_type.__name__} request ({exc})') from exc
        if not client.service_is_ready():
            raise TimeoutError(f'{req.service_name}: no node offers it now')
        done = threading.Event()
        future = client.call_async(request)
        future.add_done_callback(lambda _: done.set())
        if not done.wait(self._service_timeout_s):
            client.remove_pending_request(future)
            raise TimeoutError(f'{req.service_name}: no answer within '
                               f'{self._service_timeout_s:g} s')
        return bytes(serialize_message(future.result()))

    # -- diagnostics --------------------------------------------------------------------
    def _publish_diagnostics(self) -> None:
        with self._lock:
            forwarded, refused, last = self.client_forwarded, self.refused, self.last_refusal
        fresh = refused > self._refused_reported        # a refusal since the last report
        self._refused_reported = refused
        self._diagnostics.publish(diagnostic_array(self, [(
            f'{self.get_namespace().rstrip("/")}/foxglove_bridge', 1 if fresh else 0,
            last if fresh else f'serving on port {self.server.port}',
            {'port': self.server.port, 'channels': len(self._channels),
             'topics_subscribed': self.forwarder.topics,
             'messages_forwarded': self.forwarder.forwarded,
             'services': len(self._offered_services), 'client_messages_forwarded': forwarded,
             'client_messages_refused': refused, 'last_refusal': last})]))

    def shutdown(self) -> None:
        """Stop forwarding and serving: clients are disconnected, channels closed."""
        self.forwarder.close()
        self.server.stop()
        for channel in self._channels.values():
            channel.close()
        quiet_logger(self).info('Foxglove WebSocket server stopped')
