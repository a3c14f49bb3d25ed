"""Session-wide test environment: DDS stays on this machine, one ROS domain per session
(per worker under pytest-xdist, as `make test` runs it)."""

import os

# Set before anything imports rclpy: Fast DDS reads these when the first context starts.
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
# xdist workers (gw0 ... gw3) share their controller's pid, which picks a block of four
# domains; the worker's number picks one of the block. Without xdist: this process's pid.
# (Domains 10 ... 209: Fast DDS's ports stay below 65 535 up to domain 232.)
_worker = os.environ.get('PYTEST_XDIST_WORKER', '')
_index = int(_worker[2:]) if _worker[2:].isdigit() else 0
if _index >= 4:
    raise RuntimeError(f'{_worker}: at most 4 xdist workers (one ROS domain each)')
_session = os.getppid() if _worker else os.getpid()
os.environ['ROS_DOMAIN_ID'] = str(10 + 4 * (_session % 50) + _index)
