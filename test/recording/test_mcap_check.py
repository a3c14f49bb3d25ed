"""The Foxglove check of a bag: our own MCAP reading, types built from the file alone."""

from pathlib import Path

import pytest

from vsa_ros.live.schemas import cdr_from_json
from vsa_ros.recording.bag import BagRecorder
from vsa_ros.recording.mcap_check import check_bag, McapFormatError, read_mcap_channels


def _bag(tmp_path: Path) -> Path:
    bag = BagRecorder(tmp_path / 'b')
    bag.add_topic('/vsa/joint_states', 'sensor_msgs/msg/JointState')
    bag.add_topic('/vsa/stiffness_setpoint', 'std_msgs/msg/Float64')
    bag.add_topic('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray')
    for i in range(3):
        bag.write('/vsa/joint_states', i, cdr_from_json('sensor_msgs/msg/JointState', {
            'name': ['finger_joint'], 'position': [0.1 * i], 'header': {'frame_id': 'x'}}))
    bag.write('/diagnostics', 5, cdr_from_json('diagnostic_msgs/msg/DiagnosticArray', {
        'status': [{'name': '/vsa/commander', 'message': 'running',
                    'values': [{'key': 'mode', 'value': 'running'}]}]}))
    bag.close()
    return tmp_path / 'b'


def test_a_recorded_bag_decodes_from_its_own_schemas(tmp_path):
    channels, problems = check_bag(_bag(tmp_path))
    assert problems == []
    by_topic = {c.topic: c for c in channels}
    js = by_topic['/vsa/joint_states']
    assert (js.message_encoding, js.schema_encoding, js.messages) == ('cdr', 'ros2msg', 3)
    assert 'MSG: builtin_interfaces/Time' in js.schema_text
    assert by_topic['/vsa/stiffness_setpoint'].messages == 0


def test_a_broken_schema_is_found(tmp_path):
    bag = _bag(tmp_path)
    mcap = next(bag.glob('*.mcap'))
    data = mcap.read_bytes()
    # Cut the position field out of every copy of the JointState definition (same length,
    # so the records still parse): decoding with what the file says must now fail.
    old = b'float64[] position\n'
    mcap.write_bytes(data.replace(old, b'uint8 posi'.ljust(len(old) - 1) + b'\n'))
    _, problems = check_bag(bag)
    assert any(p.startswith('/vsa/joint_states: cannot decode') for p in problems), problems


def test_not_mcap(tmp_path):
    path = tmp_path / 'x.mcap'
    path.write_bytes(b'hello')
    with pytest.raises(McapFormatError, match='not an MCAP file'):
        read_mcap_channels(path)
    with pytest.raises(McapFormatError, match='nothing: no such file'):
        check_bag(tmp_path / 'nothing')
    (tmp_path / 'folder').mkdir()
    with pytest.raises(McapFormatError, match=r'folder: not a bag \(no .mcap file'):
        check_bag(tmp_path / 'folder')


def _empty(tmp_path):
    (tmp_path / 'bag').mkdir()
    return tmp_path / 'bag'


def _truncated(tmp_path):
    bag = _bag(tmp_path)
    mcap = next(bag.glob('*.mcap'))
    mcap.write_bytes(mcap.read_bytes()[:40])
    return bag


def _not_a_bag(tmp_path):
    (tmp_path / 'notes.txt').write_text('a lab note, not a bag')
    return tmp_path / 'notes.txt'


#: input -> what the one line says about it
BAD = {'empty': (_empty, 'not a bag'), 'truncated': (_truncated, ''),
       'not_a_bag': (_not_a_bag, 'not an MCAP file'),
       'missing': (lambda tmp_path: tmp_path / 'nowhere', 'no such file')}


@pytest.mark.parametrize('case', sorted(BAD))
@pytest.mark.parametrize('command', ('check', 'repair'))
def test_vsa_bag_refuses_it_with_exit_2_naming_the_file(tmp_path, capsys, case, command):
    from vsa_ros.recording.cli import main
    make, says = BAD[case]
    path = make(tmp_path)
    before = sorted(p.name for p in tmp_path.rglob('*'))
    assert main([command, str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(path) in err[0], err
    if command == 'check':
        assert says in err[0], err
    assert sorted(p.name for p in tmp_path.rglob('*')) == before      # nothing written
