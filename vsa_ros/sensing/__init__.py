"""Potentiometer sensing: calibration, checks and filtering; ADC sources. No ROS."""

from vsa_ros.sensing.potentiometer import Calibration, ChannelReading, PotChannelFilter
from vsa_ros.sensing.sources import IioChannel, SensorReadError

__all__ = ['Calibration', 'ChannelReading', 'IioChannel', 'PotChannelFilter', 'SensorReadError']
