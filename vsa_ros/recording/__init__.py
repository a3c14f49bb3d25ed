"""Recording to rosbag2 with rosbags, with crash recovery. No ROS."""

from vsa_ros._lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'errors': 'BagError',
    'bag': 'BagRecorder new_bag_path repair_bag',
})
