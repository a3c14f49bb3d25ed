"""pot_sensor: potentiometer volts -> joint_states (lever_upper, lever_lower, finger_joint).

Sources: ``topic`` (pot_raw/<channel> Float64, from sim_plant or an ADC node) or ``iio``
(Linux IIO sysfs). Per-channel calibration, checks and filtering are in
`vsa_ros.sensing.potentiometer`; an invalid or silent channel is published as NaN and
reported on /diagnostics, never clamped to a plausible angle.
"""

from __future__ import annotations

import math

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from vsa_ros.nodes._convert import make_joint_state
from vsa_ros.nodes._ros import (
    declare_parameters,
    diagnostic_array,
    main_for,
    publisher,
    subscription,
)
from vsa_ros.pacing import PreviousTick
from vsa_ros.sensing.params import build_calibrations, POT_SENSOR_PARAMS
from vsa_ros.sensing.pot_array import reason_kind
from vsa_ros.sensing.potentiometer import ChannelReading, PotChannelFilter
from vsa_ros.sensing.sources import IioChannel, SensorReadError
from vsa_ros.sim.plant import POT_CHANNELS

DIAGNOSTICS_PERIOD_S = 1.0


class PotSensorNode(Node):
    def __init__(self, **kwargs) -> None:
        super().__init__('pot_sensor', **kwargs)
        v = declare_parameters(self, POT_SENSOR_PARAMS)
        calibrations = build_calibrations(v)
        self._filters = {ch: PotChannelFilter(
            ch, calibrations[ch], median_window=int(v['median_window']),
            lowpass_cutoff_hz=float(v['lowpass_cutoff_hz']),
            freeze_timeout_s=float(v['freeze_timeout_s'])) for ch in POT_CHANNELS}
        self._readings: dict[str, ChannelReading] = {
            ch: ChannelReading(math.nan, math.nan, False, f'{ch}: no reading yet')
            for ch in POT_CHANNELS}
        self._sample_time: dict[str, float] = {}
        self._sample_timeout_s = float(v['sample_timeout_s'])
        self._reported = {ch: r.reason for ch, r in self._readings.items()}

        self._joint_states = publisher(self, JointState, 'joint_states')
        self._diagnostics = publisher(self, DiagnosticArray, '/diagnostics')
        self._iio: dict[str, IioChannel] = {}
        if v['source'] == 'topic':
            for ch in POT_CHANNELS:
                subscription(self, Float64, f'pot_raw/{ch}',
                             lambda msg, ch=ch: self._sample(ch, msg.data))
        else:
            try:
                self._iio = {ch: IioChannel(v['iio_device'], int(v[f'{ch}.iio_index']))
                             for ch in POT_CHANNELS}
            except SensorReadError as exc:
                raise FileNotFoundError(f'iio_device: {exc}') from exc
        self._sample_ages = PreviousTick()
        self.create_timer(1.0 / float(v['rate_hz']), self._on_timer)
        self.create_timer(DIAGNOSTICS_PERIOD_S, self._publish_diagnostics)
        self.get_logger().info(f'pot_sensor: source {v["source"]}, channels {POT_CHANNELS}')

    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _sample(self, ch: str, volts: float) -> None:
        now = self._now_s()
        self._readings[ch] = self._filters[ch].update(volts, now)
        self._sample_time[ch] = now

    def _on_timer(self) -> None:
        now = self._now_s()
        judged = self._sample_ages.judge(now)          # a late tick: `PreviousTick`
        for ch, source in self._iio.items():
            try:
                self._sample(ch, source.read())
            except SensorReadError as exc:
                self._readings[ch] = ChannelReading(math.nan, math.nan, False, str(exc))
        if len(self._sample_time) < len(POT_CHANNELS):
            return                        # publish once every channel has been heard from
        readings = []
        for ch in POT_CHANNELS:
            reading = self._readings[ch]
            last = self._sample_time.get(ch)
            if last is not None and judged - last > self._sample_timeout_s:
                reading = ChannelReading(math.nan, math.nan, False,
                                         f'{ch}: no sample for {now - last:.2f} s')
                self._filters[ch].reset()
            readings.append(reading)
            self._note(ch, reading)
        self._joint_states.publish(make_joint_state(
            self.get_clock().now().to_msg(), POT_CHANNELS,
            [r.position_rad for r in readings], [r.velocity_rad_s for r in readings]))

    def _note(self, ch: str, reading: ChannelReading) -> None:
        """Log a channel's change of health once, not at every sample."""
        reason = '' if reading.valid else reading.reason
        before = self._reported.get(ch, None)
        self._reported[ch] = reason
        if before is not None and reason_kind(before) == reason_kind(reason):
            return                        # the same fault, only its figures changed
        if reason:
            self.get_logger().error(f'channel invalid: {reason}')
        else:
            self.get_logger().info(f'{ch}: valid')
        self._publish_diagnostics()

    def _publish_diagnostics(self) -> None:
        ns = self.get_namespace().rstrip('/')
        statuses = []
        for ch in POT_CHANNELS:
            r = self._readings[ch]
            reason = self._reported.get(ch, r.reason)
            statuses.append((f'{ns}/pot_sensor/{ch}', 2 if reason else 0,
                             reason or 'ok', {'position_rad': r.position_rad,
                                              'velocity_rad_s': r.velocity_rad_s}))
        self._diagnostics.publish(diagnostic_array(self, statuses))


def main() -> None:
    main_for(PotSensorNode)


if __name__ == '__main__':
    main()
