"""BagRecorder: rosbag2 bags written with rosbags, raw CDR in, nothing lost.

The recorder is given serialized messages exactly as they came over DDS and writes them
unchanged. It never overwrites (a new directory per bag, named by time and experiment),
keeps a recovery journal (see `journal`) until the bag is closed, and `repair_bag`
rebuilds a bag whose recorder was killed.
"""

from __future__ import annotations

from collections.abc import Mapping
import datetime
import os
from pathlib import Path
import re
import shutil

from rosbags.rosbag2 import Writer, WriterError
from rosbags.rosbag2.enums import StoragePlugin
from rosbags.rosbag2.metadata import parse_qos
from rosbags.typesys import get_typestore, Stores

from vsa_ros.recording.errors import BagError
from vsa_ros.recording.journal import JOURNAL_NAME, JournalConnection, JournalWriter, read_journal

__all__ = ['BagRecorder', 'BagError', 'repair_bag', 'new_bag_path', 'STORAGES',
           'RELIABLE_QOS_YAML']

STORAGES = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}
#: rosbag2 metadata version Jazzy's rosbag2 reads (and writes).
BAG_VERSION = 9
#: offered_qos_profiles of our publishers (reliable, volatile, keep last 10).
RELIABLE_QOS_YAML = (
    '- history: 1\n  depth: 10\n  reliability: 1\n  durability: 2\n'
    '  deadline:\n    sec: 9223372036\n    nsec: 854775807\n'
    '  lifespan:\n    sec: 9223372036\n    nsec: 854775807\n  liveliness: 1\n'
    '  liveliness_lease_duration:\n    sec: 9223372036\n    nsec: 854775807\n'
    '  avoid_ros_namespace_conventions: false')
_TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def new_bag_path(directory: Path, experiment: str, now: datetime.datetime | None = None) -> Path:
    """``<directory>/<YYYYmmdd-HHMMSS>_<experiment>[_N]``: a name that does not exist yet."""
    stamp = (now or datetime.datetime.now()).strftime('%Y%m%d-%H%M%S')
    safe = re.sub(r'[^A-Za-z0-9_.-]+', '_', experiment).strip('_') or 'run'
    path, n = directory / f'{stamp}_{safe}', 1
    while path.exists():
        n += 1
        path = directory / f'{stamp}_{safe}_{n}'
    return path


class BagRecorder:
    """One open bag.

    Args:
        path: the bag directory to create (must not exist; its parent must be writable).
        storage: 'mcap' (default) or 'sqlite3'.
        custom_data: key -> text stored in the bag's metadata (experiment settings).

    Raises:
        BagError: the directory exists, the parent is not writable, or rosbags refuses.
    """

    def __init__(self, path: Path, storage: str = 'mcap',
                 custom_data: Mapping[str, str] | None = None) -> None:
        if storage not in STORAGES:
            raise BagError(f'storage={storage!r}: must be one of {sorted(STORAGES)}')
        self.path = Path(path)
        if self.path.exists():
            raise BagError(f'{self.path}: exists already; bags are never overwritten')
        parent = self.path.parent
        try:
            parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise BagError(f'{parent}: cannot create the bag directory ({exc})') from exc
        if not os.access(parent, os.W_OK):
            raise BagError(f'{parent}: not writable')
        self._writer = Writer(self.path, version=BAG_VERSION, storage_plugin=STORAGES[storage])
        for key, value in (custom_data or {}).items():
            self._writer.set_custom_data(key, str(value))
        try:
            self._writer.open()
            self._journal = JournalWriter(self.path / JOURNAL_NAME)
        except (OSError, WriterError) as exc:
            self._discard()
            raise BagError(f'{self.path}: cannot open the bag ({exc})') from exc
        except BaseException:          # interrupted while opening: leave no half bag
            self._discard()
            raise
        self._connections: dict[str, object] = {}
        self.counts: dict[str, int] = {}
        self.closed = False

    def add_topic(self, topic: str, msgtype: str, qos_yaml: str = RELIABLE_QOS_YAML) -> None:
        """Register a topic (``msgtype`` like ``sensor_msgs/msg/JointState``)."""
        if topic in self._connections:
            return
        connection = self._writer.add_connection(topic, msgtype, typestore=_TYPESTORE,
                                                 offered_qos_profiles=parse_qos(qos_yaml))
        self._journal.add_connection(JournalConnection(connection.id, topic, msgtype, qos_yaml))
        self._connections[topic] = connection
        self.counts[topic] = 0

    def write(self, topic: str, timestamp_ns: int, data: bytes | memoryview) -> None:
        """Write one serialized message, unchanged.

        Raises:
            BagError: the write failed (disk full, file gone); the bag stays repairable.
        """
        connection = self._connections[topic]
        try:
            self._writer.write(connection, timestamp_ns, data)
            self._journal.write(connection.id, timestamp_ns, data)
        except (OSError, WriterError) as exc:
            raise BagError(f'{self.path}: write to {topic} failed ({exc})') from exc
        self.counts[topic] += 1

    def _discard(self) -> None:
        """Remove a bag that never held a message (its opening failed or was interrupted)."""
        import shutil
        shutil.rmtree(self.path, ignore_errors=True)

    def close(self) -> None:
        """Finish the bag (metadata.yaml) and drop the journal. Idempotent."""
        if self.closed:
            return
        self.closed = True
        try:
            self._journal.close()
            self._writer.close()
        except (OSError, WriterError) as exc:
            raise BagError(f'{self.path}: closing failed ({exc}); run vsa-bag repair') from exc
        (self.path / JOURNAL_NAME).unlink()


def repair_bag(path: Path, storage: str = 'mcap') -> dict[str, int]:
    """Rebuild a bag whose recorder died, from its journal; returns messages per topic.

    The broken storage files are moved to ``<bag>/broken/``; the rebuilt bag takes the
    original directory's place.

    Raises:
        BagError: no journal (the bag was closed cleanly, or is not ours).
    """
    path = Path(path)
    journal = path / JOURNAL_NAME
    if not journal.is_file():
        if (path / 'metadata.yaml').is_file():
            raise BagError(f'{path}: closed cleanly, nothing to repair')
        raise BagError(f'{path}: no {JOURNAL_NAME}, cannot repair')
    workdir = path.parent / f'.{path.name}.repairing'
    if workdir.exists():
        shutil.rmtree(workdir)
    rebuilt = workdir / path.name          # same name: storage files keep the bag's name
    recorder = BagRecorder(rebuilt, storage, {'repaired_from': str(path)})
    topics: dict[int, str] = {}
    for record in read_journal(journal):
        if isinstance(record, JournalConnection):
            recorder.add_topic(record.topic, record.msgtype, record.qos)
            topics[record.id] = record.topic
        else:
            cid, stamp, data = record
            recorder.write(topics[cid], stamp, data)
    recorder.close()
    broken = rebuilt / 'broken'
    broken.mkdir()
    for item in path.iterdir():
        shutil.move(str(item), broken / item.name)
    path.rmdir()
    rebuilt.rename(path)
    workdir.rmdir()
    return dict(recorder.counts)
