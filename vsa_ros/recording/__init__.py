"""Recording to rosbag2 with rosbags, with crash recovery. No ROS."""

from vsa_ros._lazy import lazy_exports

_EXPORTS = {
    'BagError': 'errors',
    'BagRecorder': 'bag',
    'new_bag_path': 'bag',
    'repair_bag': 'bag',
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
