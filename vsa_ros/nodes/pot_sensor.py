"""pot_sensor: potentiometer volts -> joint_states, for any description (by default the
single joint: lever_upper, lever_lower, finger_joint; `hand_pots` is the same node for the
hand, msg_docs/hand.md).

Sources: ``topic`` (pot_raw/<channel> Float64 [V], from sim_plant, the epos4_driver's
analog inputs or an ADC node; in `vsa-bringup`, whose plant or driver runs in the same
process, the same readings are handed over in process, `vsa_ros.sensing.feed`) or
``iio`` (Linux IIO sysfs, one device, `<channel>.iio_index`). Each tick takes the newest
reading of every channel through `vsa_ros.sensing.pot_array` (calibration, checks,
filters: all channels in one pass) and publishes one joint_states with the channels of
every finger heard from in full. An invalid or silent channel is published as NaN (the
commander then holds that finger) and reported, once per change, in the log and on
/diagnostics (`<ns>/<node>/<channel>` and `<ns>/<node>/<finger>`), never clamped to a
plausible angle.
"""

from __future__ import annotations

import math

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from vsa_ros.description.params import description_of_values
from vsa_ros.nodes._convert import make_joint_state
from vsa_ros.nodes._ros import (
    declare_parameters,
    diagnostic_array,
    publisher,
    subscription,
)
from vsa_ros.pacing import PreviousTick
from vsa_ros.sensing.feed import VoltsFeed
from vsa_ros.sensing.params import build_calibrations, pot_channel_specs, POTS_PARAMS
from vsa_ros.sensing.pot_array import PotArrayFilter, reason_kind
from vsa_ros.sensing.sources import IioChannel, SensorReadError

DIAGNOSTICS_PERIOD_S = 1.0


class PotSensorNode(Node):
    #: Its name (the section of its parameter files) and the description it reads when
    #: hand_file is ''.
    NAME, DEFAULT_DESCRIPTION = 'pot_sensor', 'joint.yaml'

    def __init__(self, volts_feed: VoltsFeed | None = None, **kwargs) -> None:
        """`volts_feed` (not a ROS parameter: `vsa-bringup`): the topic source's readings
        from a node in this process, instead of subscribing to pot_raw/<channel>."""
        super().__init__(self.NAME, **kwargs)
        v = declare_parameters(self, POTS_PARAMS)
        description = description_of_values(v, self.DEFAULT_DESCRIPTION)
        v.update(declare_parameters(self, pot_channel_specs(description)))
        self.channels = channels = description.pot_channels
        calibrations = build_calibrations(v, channels)
        self._filter = PotArrayFilter(
            channels, [calibrations[ch] for ch in channels],
            median_window=int(v['median_window']),
            lowpass_cutoff_hz=float(v['lowpass_cutoff_hz']),
            freeze_timeout_s=float(v['freeze_timeout_s']),
            sample_timeout_s=float(v['sample_timeout_s']))
        n = len(channels)
        self._volts = np.full(n, np.nan)
        self._sampled_at = np.full(n, np.nan)
        self._all_heard: tuple[slice, list[str]] | None = None    # (see `_shown`)
        # A finger is published once all of its channels have been heard from.
        self._finger_of = np.array([[f.name for f in description.fingers].index(
            description.finger_of(ch)) for ch in channels])
        self._finger_names = [f.name for f in description.fingers]
        self._reasons: tuple[str, ...] = tuple(f'{ch}: no reading yet' for ch in channels)
        self._positions = self._velocities = np.full(n, np.nan)
        # What each finger's health was last logged as (start: not heard from, unlogged).
        self._reported = [reason_kind(m) for m in self._finger_messages(self._reasons)]

        self._joint_states = publisher(self, JointState, 'joint_states')
        self._diagnostics = publisher(self, DiagnosticArray, '/diagnostics')
        self._iio: list[IioChannel] = []
        self._index = {ch: i for i, ch in enumerate(channels)}
        # Fed in process only by a source of every channel (some may come from elsewhere).
        fed = v['source'] == 'topic' and volts_feed is not None and \
            set(channels) <= set(volts_feed.channels)
        if fed:
            volts_feed.connect(self._take)
        elif v['source'] == 'topic':
            for i, ch in enumerate(channels):
                subscription(self, Float64, f'pot_raw/{ch}',
                             lambda msg, i=i: self._sample(i, msg.data))
        else:
            try:
                self._iio = [IioChannel(v['iio_device'], int(v[f'{ch}.iio_index']))
                             for ch in channels]
            except SensorReadError as exc:
                raise FileNotFoundError(f'iio_device: {exc}') from exc
        self._sample_ages = PreviousTick()
        self._last_tick_s = -math.inf             # the clock at the last tick [s]
        self.create_timer(1.0 / float(v['rate_hz']), self._on_timer)
        self.create_timer(DIAGNOSTICS_PERIOD_S, self._publish_diagnostics)
        self.get_logger().info(f'{self.NAME}: source {v["source"]}'
                               f'{" (in process)" if fed else ""}, {n} channels of '
                               f'{len(self._finger_names)} finger(s) at {v["rate_hz"]:g} Hz: '
                               + (', '.join(channels) if n <= 3 else description.source))

    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _sample(self, index: int, volts: float) -> None:
        self._volts[index] = volts
        self._sampled_at[index] = self._now_s()

    def _take(self, volts) -> None:
        """One reading of the in-process feed (channel -> V)."""
        now = self._now_s()
        for ch, value in volts.items():
            i = self._index.get(ch)
            if i is not None:
                self._volts[i], self._sampled_at[i] = value, now

    def _read_iio(self, now: float) -> None:
        for i, source in enumerate(self._iio):
            try:
                self._volts[i] = source.read()
            except SensorReadError as exc:
                self._volts[i] = np.nan
                self.get_logger().error(str(exc), throttle_duration_sec=5.0)
            self._sampled_at[i] = now

    def _on_timer(self) -> None:
        stamp = self.get_clock().now()
        now = stamp.nanoseconds * 1e-9
        # On sim time two ticks can see one clock (two /clock messages taken before the
        # timer ran): a second joint_states of the same stamp, filtered once more, is not
        # a new reading (robot_state_publisher keeps the first of a stamp, and a reader
        # matching /tf to joint_states by stamp found the other).
        if now <= self._last_tick_s:
            return
        self._last_tick_s = now
        if self._iio:
            self._read_iio(now)
        # Ages judged at the previous tick (`PreviousTick`): a late tick is not a silence.
        reading = self._filter.update(self._volts, self._sampled_at,
                                      self._sample_ages.judge(now))
        self._reasons = reading.reasons
        self._positions, self._velocities = reading.position_rad, reading.velocity_rad_s
        self._note(reading.reasons)
        shown, names = self._shown()
        if not names:
            return
        self._joint_states.publish(make_joint_state(
            stamp.to_msg(), names, reading.position_rad[shown], reading.velocity_rad_s[shown]))

    def _shown(self) -> tuple[np.ndarray | slice, list[str]]:
        """The channels of the fingers heard from on every channel, and their names (every
        channel, once each has been heard from: a channel heard from stays so)."""
        if self._all_heard is not None:
            return self._all_heard
        heard = np.isfinite(self._sampled_at)
        shown = ~np.isin(self._finger_of, np.unique(self._finger_of[~heard]))
        names = [c for c, s in zip(self.channels, shown, strict=True) if s]
        if heard.all():
            self._all_heard = (slice(None), names)
        return shown, names

    def _finger_messages(self, reasons: tuple[str, ...]) -> list[str]:
        """Each finger's invalid channels, joined ('' when all of them are valid)."""
        return ['; '.join(r for r, owner in zip(reasons, self._finger_of, strict=True)
                          if r and owner == f) for f in range(len(self._finger_names))]

    def _note(self, reasons: tuple[str, ...]) -> None:
        """Log a finger's change of health once, not at every tick."""
        messages = self._finger_messages(reasons)
        kinds = [reason_kind(m) for m in messages]
        if kinds == self._reported:
            return
        for finger, message, kind, before in zip(self._finger_names, messages, kinds,
                                                 self._reported, strict=True):
            if kind == before:
                continue
            if message:
                self.get_logger().error(f'{finger}: channel invalid: {message}')
            else:
                self.get_logger().info(f'{finger}: all channels valid')
        self._reported = kinds
        self._publish_diagnostics()

    def _publish_diagnostics(self) -> None:
        """One status per channel (its reason, angle and rate) and one per finger."""
        base = f'{self.get_namespace().rstrip("/")}/{self.NAME}'
        messages = self._finger_messages(self._reasons)
        fingers = len(self._finger_names)
        invalid = np.bincount(self._finger_of[np.array(self._reasons, object) != ''],
                              minlength=fingers)
        channels = np.bincount(self._finger_of, minlength=fingers)
        statuses = [(f'{base}/{ch}', 2 if reason else 0, reason or 'ok',
                     {'position_rad': float(q), 'velocity_rad_s': float(qd)})
                    for ch, reason, q, qd in zip(self.channels, self._reasons,
                                                 self._positions, self._velocities,
                                                 strict=True)]
        statuses += [(f'{base}/{finger}', 2 if message else 0, message or 'ok',
                      {'invalid_channels': int(invalid[f]), 'channels': int(channels[f])})
                     for f, (finger, message) in enumerate(zip(self._finger_names, messages,
                                                               strict=True))]
        self._diagnostics.publish(diagnostic_array(self, statuses))


class HandPotsNode(PotSensorNode):
    """The same node for the hand (config/hand_pots.yaml)."""

    NAME, DEFAULT_DESCRIPTION = 'hand_pots', 'hand.yaml'
