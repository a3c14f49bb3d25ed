"""Session-wide test environment: DDS stays on this machine, one ROS domain per session
(per worker under pytest-xdist, as `make test` runs it)."""

import os
from pathlib import Path

# Set before anything imports rclpy: Fast DDS reads these when the first context starts.
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
# Participants announce themselves five times a second (config/dds/quick_discovery.xml):
# a client started beside a running stack finds it in a fraction of a second, not 0-3 s.
os.environ.setdefault('FASTRTPS_DEFAULT_PROFILES_FILE', str(
    Path(__file__).resolve().parents[1] / 'config' / 'dds' / 'quick_discovery.xml'))
# xdist workers (gw0 ... gw3) share their controller's pid, which picks a block of four
# domains; the worker's number picks one of the block. Without xdist: this process's pid.
# (Domains 10 ... 209: Fast DDS's ports stay below 65 535 up to domain 232.)
_worker = os.environ.get('PYTEST_XDIST_WORKER', '')
_index = int(_worker[2:]) if _worker[2:].isdigit() else 0
if _index >= 4:
    raise RuntimeError(f'{_worker}: at most 4 xdist workers (one ROS domain each)')
_session = os.getppid() if _worker else os.getpid()
os.environ['ROS_DOMAIN_ID'] = str(10 + 4 * (_session % 50) + _index)


#: The files that run longest (36-80 s of a worker on 2026-12-25), then the folders of long
#: ones, first: `make test` hands whole files to two workers in collection order, and a
#: long file handed out last keeps one worker busy while the other has nothing left (the
#: quick unit files fill the gaps at the end instead).
_LONGEST = ('test_experiment_dynamic.py', 'test_calibration_sim.py', 'test_hand_sim.py',
            'test_finger_sim.py', 'test_ctl.py', 'test_joint_trajectory.py',
            'test_commission.py', 'test_demo.py', 'test_experiment_description.py',
            'test_hand_zero.py', 'test_motion_stack_joint.py')
_LONG_FOLDERS = ('system', 'hand', 'nodes', 'calibration')


def pytest_collection_modifyitems(session, config, items) -> None:
    def rank(item) -> int:
        parts = item.path.relative_to(config.rootpath).parts
        if parts[-1] in _LONGEST:
            return _LONGEST.index(parts[-1])
        folder = parts[1] if len(parts) > 2 else ''
        return len(_LONGEST) + (_LONG_FOLDERS.index(folder) if folder in _LONG_FOLDERS
                                else len(_LONG_FOLDERS))
    items.sort(key=rank)                 # (stable: the order within each rank is kept)
