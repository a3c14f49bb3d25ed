"""Control logic of the joint (commander), without ROS."""

from vsa_ros.control.commander import Commander, CommanderConfig, Event, Level, Mode

__all__ = ['Commander', 'CommanderConfig', 'Event', 'Level', 'Mode']
