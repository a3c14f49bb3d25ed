"""Control logic of the joint (commander), without ROS."""

from vsa_ros._lazy import lazy_exports

_EXPORTS = {
    'Commander': 'commander',
    'CommanderConfig': 'commander',
    'Event': 'commander',
    'Level': 'commander',
    'Mode': 'commander',
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
