"""Potentiometer sensing: calibration, checks and filtering; ADC sources. No ROS."""

from vsa_ros._lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'pot_array': 'PotArrayFilter PotArrayReading',
    'potentiometer': 'Calibration',
    'sources': 'IioChannel SensorReadError',
})
