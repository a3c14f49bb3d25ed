"""What a Foxglove client may publish into the joint, checked before it reaches DDS.

A client advertises a channel (topic, encoding, schema name), then sends messages on it.
Only the topics the bridge is configured to take (the setpoints, joint_trajectory) are
accepted, with their own type; each message must decode as that type (CDR as sent by
Foxglove's Publish panel, or JSON), and a setpoint must pass the commander's own rule
(`vsa_ros.control.setpoints`). What passes goes on as CDR; what does not raises
`ClientPublishRejected` naming the topic, the field and the value, and is not forwarded.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
import dataclasses
import json
import math
from typing import Any

from vsa_ros.live.schemas import cdr_from_json, decode_cdr, SchemaError

__all__ = ['ClientPublishGate', 'ClientPublishRejected', 'ENCODINGS', 'normalize_type']

#: Client message encodings taken, in order of preference (Foxglove picks the first).
ENCODINGS = ('cdr', 'json')

#: Message check: decoded message -> why it must not go on, or None.
MessageRule = Callable[[Any], 'str | None']


class ClientPublishRejected(ValueError):
    """A client's advertisement or message that is not forwarded (the reason is the text)."""


def normalize_type(name: str) -> str:
    """``std_msgs/Float64`` or ``std_msgs/msg/Float64`` -> ``std_msgs/msg/Float64``."""
    parts = name.strip().split('/')
    return f'{parts[0]}/msg/{parts[1]}' if len(parts) == 2 else name.strip()


@dataclasses.dataclass(frozen=True)
class _Advertised:
    topic: str
    encoding: str


class ClientPublishGate:
    """The topics clients may publish to, and the channels they have advertised.

    Args:
        targets: absolute topic -> message type (``std_msgs/msg/Float64``).
        rules: absolute topic -> a check of the decoded message (optional per topic).
    """

    def __init__(self, targets: Mapping[str, str],
                 rules: Mapping[str, MessageRule] | None = None) -> None:
        self.targets = dict(targets)
        self.rules = dict(rules or {})
        self._channels: dict[tuple[int, int], _Advertised] = {}

    def advertise(self, client_id: int, channel_id: int, topic: str, encoding: str,
                  schema_name: str) -> None:
        """Take a client's channel, or raise `ClientPublishRejected` saying why not."""
        if topic not in self.targets:
            raise ClientPublishRejected(
                f'publish to {topic!r} refused: clients may publish only to '
                f'{sorted(self.targets)}')
        if encoding not in ENCODINGS:
            raise ClientPublishRejected(f'{topic}: encoding {encoding!r} not supported '
                                        f'(one of {list(ENCODINGS)})')
        wanted = self.targets[topic]
        if schema_name and normalize_type(schema_name) != wanted:
            raise ClientPublishRejected(f'{topic}: schema {schema_name!r} refused: the topic '
                                        f'is {wanted}')
        self._channels[(client_id, channel_id)] = _Advertised(topic, encoding)

    def unadvertise(self, client_id: int, channel_id: int) -> None:
        self._channels.pop((client_id, channel_id), None)

    def accept(self, client_id: int, channel_id: int, data: bytes) -> tuple[str, bytes]:
        """(topic, CDR bytes) to publish for a client's message.

        Raises:
            ClientPublishRejected: unknown channel, undecodable data, or a value the
                topic's rule refuses (nothing is forwarded).
        """
        channel = self._channels.get((client_id, channel_id))
        if channel is None:
            raise ClientPublishRejected(f'client {client_id} channel {channel_id}: not '
                                        'advertised (or refused when it was)')
        msgtype = self.targets[channel.topic]
        try:
            if channel.encoding == 'json':
                cdr = cdr_from_json(msgtype, _json_object(data))
            else:
                cdr = bytes(data)
            message = decode_cdr(msgtype, cdr)
        except SchemaError as exc:
            raise ClientPublishRejected(f'{channel.topic}: {exc}; not forwarded') from exc
        rule = self.rules.get(channel.topic)
        error = rule(message) if rule else None
        if error:
            raise ClientPublishRejected(f'{channel.topic}: {error}; not forwarded')
        return channel.topic, cdr


def _json_object(data: bytes) -> Any:
    try:
        value = json.loads(bytes(data).decode('utf-8'),
                           parse_constant=lambda c: {'NaN': math.nan, 'Infinity': math.inf,
                                                     '-Infinity': -math.inf}[c])
    except (UnicodeDecodeError, ValueError) as exc:
        raise SchemaError(f'not a JSON object ({exc})') from exc
    return value
