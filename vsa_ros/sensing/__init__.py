"""Potentiometer sensing: calibration, checks and filtering; ADC sources. No ROS."""

from vsa_ros.sensing.pot_array import PotArrayFilter, PotArrayReading
from vsa_ros.sensing.potentiometer import Calibration
from vsa_ros.sensing.sources import IioChannel, SensorReadError

__all__ = ['Calibration', 'IioChannel', 'PotArrayFilter', 'PotArrayReading', 'SensorReadError']
