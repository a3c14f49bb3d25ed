"""Potentiometer sensing: calibration, checks and filtering; ADC sources. No ROS."""

from vsa_ros._lazy import lazy_exports

_EXPORTS = {
    'PotArrayFilter': 'pot_array',
    'PotArrayReading': 'pot_array',
    'Calibration': 'potentiometer',
    'IioChannel': 'sources',
    'SensorReadError': 'sources',
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
