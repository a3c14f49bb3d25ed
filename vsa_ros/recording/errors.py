"""The recording's error, apart from the rosbags writer (a node names it at start-up
without loading rosbags). No ROS."""

__all__ = ['BagError']


class BagError(OSError):
    """The bag cannot be created, written or repaired (names the path and the cause)."""
