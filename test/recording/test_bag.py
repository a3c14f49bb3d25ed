"""BagRecorder and repair: round trips through rosbags' Reader, no overwrite, torn journals."""

import datetime
import struct

import pytest
from rosbags.rosbag2 import Reader, ReaderError
import yaml

from vsa_ros.recording import BagError, BagRecorder, new_bag_path, repair_bag
from vsa_ros.recording.journal import JOURNAL_NAME


def _float64(value: float) -> bytes:
    return bytes([0, 1, 0, 0]) + struct.pack('<d', value)     # CDR little endian


def _record(path, n=50, storage='mcap', close=True):
    bag = BagRecorder(path, storage, {'experiment': 'unit', 'lever_angle_deg': '30'})
    bag.add_topic('/vsa/torque_estimate', 'std_msgs/msg/Float64')
    bag.add_topic('/vsa/stiffness_estimate', 'std_msgs/msg/Float64')
    sent = []
    for i in range(n):
        topic = '/vsa/torque_estimate' if i % 2 else '/vsa/stiffness_estimate'
        sent.append((topic, 1000 + i, _float64(i * 0.5)))
        bag.write(*sent[-1])
    if close:
        bag.close()
    return bag, sent


def _read(path):
    with Reader(path) as reader:
        return ([(c.topic, t, bytes(d)) for c, t, d in reader.messages()],
                list(reader.connections))


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_round_trip_is_byte_identical(tmp_path, storage):
    _, sent = _record(tmp_path / 'bag', storage=storage)
    got, connections = _read(tmp_path / 'bag')
    assert sorted(got, key=lambda m: m[1]) == sent
    assert {c.msgtype for c in connections} == {'std_msgs/msg/Float64'}
    assert all(c.ext.offered_qos_profiles[0].depth == 10 for c in connections)
    meta = yaml.safe_load((tmp_path / 'bag' / 'metadata.yaml').read_text())
    info = meta['rosbag2_bagfile_information']
    assert info['version'] == 9 and info['custom_data']['lever_angle_deg'] == '30'
    assert not (tmp_path / 'bag' / JOURNAL_NAME).exists()


def test_never_overwrites(tmp_path):
    _record(tmp_path / 'bag')
    with pytest.raises(BagError, match='never overwritten'):
        BagRecorder(tmp_path / 'bag')
    now = datetime.datetime(2026, 12, 13, 1, 2, 3)
    first = new_bag_path(tmp_path, 'stiffness 30deg', now)
    first.mkdir()
    assert first.name == '20261213-010203_stiffness_30deg'
    assert new_bag_path(tmp_path, 'stiffness 30deg', now).name.endswith('_2')


def test_unwritable_directory_is_a_clear_error(tmp_path):
    blocker = tmp_path / 'not_a_dir'
    blocker.write_text('x')
    with pytest.raises(BagError, match='not_a_dir'):
        BagRecorder(blocker / 'bag')
    with pytest.raises(BagError, match='storage'):
        BagRecorder(tmp_path / 'b', storage='rosbag1')


def test_repair_after_a_kill_recovers_everything_flushed(tmp_path):
    bag, sent = _record(tmp_path / 'bag', close=False)
    bag._journal.flush()              # what the OS has when the process is SIGKILLed
    with pytest.raises((ReaderError, FileNotFoundError)):
        Reader(tmp_path / 'bag').open()          # unreadable as it stands
    counts = repair_bag(tmp_path / 'bag')
    assert sum(counts.values()) == len(sent)
    got, _ = _read(tmp_path / 'bag')
    assert sorted(got, key=lambda m: m[1]) == sent
    assert (tmp_path / 'bag' / 'broken').is_dir()


def test_torn_journal_tail_is_ignored(tmp_path):
    bag, sent = _record(tmp_path / 'bag', close=False)
    bag._journal.flush()
    journal = tmp_path / 'bag' / JOURNAL_NAME
    journal.write_bytes(journal.read_bytes()[:-5])         # died mid-record
    assert sum(repair_bag(tmp_path / 'bag').values()) == len(sent) - 1


def test_repair_refuses_a_clean_bag(tmp_path):
    _record(tmp_path / 'bag')
    with pytest.raises(BagError, match='nothing to repair'):
        repair_bag(tmp_path / 'bag')
