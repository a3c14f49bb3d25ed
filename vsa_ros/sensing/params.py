"""The pots' parameters (source, filters; the two-point calibration of every channel of a
description: `pot_channel_specs`) and the calibrations built from them."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
import math

from vsa_ros.description.params import DESCRIPTION_PARAMS
from vsa_ros.params import float_spec as _f
from vsa_ros.params import ParameterError, ParamSpec, Value
from vsa_ros.sensing.potentiometer import Calibration

__all__ = ['POT_VOLTS_PER_RAD', 'LEVER_POT_OFFSET_V', 'JOINT_POT_OFFSET_V', 'pot_offsets',
           'calibration_specs', 'POT_SENSOR_PARAMS', 'POTS_PARAMS', 'pot_channel_specs',
           'build_calibrations']


#: A 300° pot across 5 V.
POT_VOLTS_PER_RAD = 5.0 / math.radians(300.0)
#: What a pot reads at 0 rad, in every sim and the pots' default calibration: a lever's
#: near the bottom (it swings one way from its zero-stiffness stop), a joint's mid-range.
LEVER_POT_OFFSET_V, JOINT_POT_OFFSET_V = 0.5, 2.5


def pot_offsets(description) -> list[float]:
    """Each pot's reading at 0 rad [V], in `description.pot_channels` order."""
    return [LEVER_POT_OFFSET_V] * len(description.lever_names) + \
        [JOINT_POT_OFFSET_V] * len(description.joint_names)


def calibration_specs(ch: str, v0: float, low: float, high: float, iio_index: int
                      ) -> tuple[ParamSpec, ...]:
    """A channel's calibration: defaults v0 [V] at 0 rad, 300° across 5 V, the angle band
    low ... high [rad], its IIO channel number."""
    gain = POT_VOLTS_PER_RAD
    return (
        _f(f'{ch}.volts_a', v0, f'{ch} calibration: reading at angle_a_rad', 'V', -100, 100),
        _f(f'{ch}.angle_a_rad', 0.0, f'{ch} calibration: first known angle', 'rad', -7, 7),
        _f(f'{ch}.volts_b', v0 + gain, f'{ch} calibration: reading at angle_b_rad', 'V',
           -100, 100),
        _f(f'{ch}.angle_b_rad', 1.0, f'{ch} calibration: second known angle', 'rad', -7, 7),
        _f(f'{ch}.min_v', 0.05, f'{ch} lowest plausible reading', 'V', -100, 100),
        _f(f'{ch}.max_v', 4.95, f'{ch} highest plausible reading', 'V', -100, 100),
        _f(f'{ch}.min_rad', low, f'{ch} lowest plausible angle', 'rad', -7, 7),
        _f(f'{ch}.max_rad', high, f'{ch} highest plausible angle', 'rad', -7, 7),
        ParamSpec(f'{ch}.iio_index', iio_index, f'{ch} IIO channel number', '', 0, 63),
    )


POT_SENSOR_PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec('source', 'topic', 'where volts come from: pot_raw/<channel> topics or Linux IIO',
              choices=('topic', 'iio')),
    _f('rate_hz', 100.0, 'joint_states publish (and IIO poll) rate', 'Hz', 1.0, 2000.0),
    ParamSpec('median_window', 5, 'median filter length (odd; 1 = off)', 'samples', 1, 101),
    _f('lowpass_cutoff_hz', 20.0, 'first-order low-pass cut-off (0 = off)', 'Hz', 0.0, 1000.0),
    _f('freeze_timeout_s', 0.5, 'unchanged raw value for this long = fault (0 = off)', 's',
       0.0, 60.0),
    _f('sample_timeout_s', 0.2, 'no sample for this long = channel invalid', 's', 0.005, 60.0),
    ParamSpec('iio_device', '/sys/bus/iio/devices/iio:device0', 'IIO device directory'),
)


#: The pots node's (pot_sensor, hand_pots) without its channels' calibrations.
POTS_PARAMS: tuple[ParamSpec, ...] = DESCRIPTION_PARAMS + tuple(
    s for s in POT_SENSOR_PARAMS if '.' not in s.name)


def pot_channel_specs(description) -> tuple[ParamSpec, ...]:
    """Every channel's calibration (`<channel>.volts_a` ...), the defaults the sims'
    pots read (`pot_offsets`, 300° across 5 V); a joint's angle band its limit plus 0.1
    rad, a lever's -0.05 ... 2 rad; IIO channel numbers in order."""
    limits = {name: j.limit_rad for f in description.fingers
              for j, name in zip(f.joints, f.joint_names, strict=True)}
    return tuple(spec for index, (ch, v0) in enumerate(zip(
        description.pot_channels, pot_offsets(description), strict=True))
        for spec in calibration_specs(ch, v0, *((-limits[ch] - 0.1, limits[ch] + 0.1)
                                                 if ch in limits else (-0.05, 2.0)),
                                      iio_index=index))


def build_calibrations(values: Mapping[str, Value], channels: Sequence[str]
                       ) -> dict[str, Calibration]:
    """Per-channel calibrations; raises `ParameterError` naming the bad one."""
    out = {}
    for ch in channels:
        try:
            out[ch] = Calibration(*(float(values[f'{ch}.{k}']) for k in (
                'volts_a', 'angle_a_rad', 'volts_b', 'angle_b_rad', 'min_v', 'max_v', 'min_rad',
                'max_rad')))
        except ValueError as exc:
            key = str(exc).split('=')[0]
            raise ParameterError(f'{ch}.{key}', values.get(f'{ch}.{key}'), str(exc)) from exc
    if values['median_window'] % 2 == 0:
        raise ParameterError('median_window', values['median_window'], 'must be odd')
    return out
