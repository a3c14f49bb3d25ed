"""Session-wide test environment: DDS stays on this machine, one ROS domain per session
(per worker under pytest-xdist, as `make test` runs it)."""

import os

# Set before anything imports rclpy: Fast DDS reads these when the first context starts.
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
# xdist workers (gw0, gw1) share their controller's pid, which picks a pair of domains;
# the worker's number picks one of the pair. Without xdist: this process's pid.
_worker = os.environ.get('PYTEST_XDIST_WORKER', '')
_index = int(_worker[2:]) % 2 if _worker[2:].isdigit() else 0
_session = os.getppid() if _worker else os.getpid()
os.environ['ROS_DOMAIN_ID'] = str(10 + 2 * (_session % 100) + _index)
