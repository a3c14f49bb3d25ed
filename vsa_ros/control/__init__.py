"""Control logic of the joint (commander), without ROS."""

from vsa_ros._lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'commander': 'Commander CommanderConfig Event Level Mode',
})
