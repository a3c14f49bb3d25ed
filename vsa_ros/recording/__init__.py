"""Recording to rosbag2 with rosbags, with crash recovery. No ROS."""

from vsa_ros.recording.bag import BagError, BagRecorder, new_bag_path, repair_bag

__all__ = ['BagError', 'BagRecorder', 'new_bag_path', 'repair_bag']
