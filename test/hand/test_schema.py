"""The description format is strict: every level refuses an unknown key, a value of the
wrong kind and a key given twice, naming the file, the line and the key path; bad values
and mechanism files are refused with their file and line too; vsa-bringup exits 2 on
them before anything starts."""

import re

import pytest

from vsa_ros.description.description import DescriptionError, load_description
from vsa_ros.paths import config_file


def _variant(tmp_path, old: str, new: str, name: str = 'finger') -> tuple:
    """A copy of a shipped description with one text change; (path, the line where the
    change's first key stands)."""
    text = config_file(f'{name}.yaml').read_text().replace(
        'lever_built: mechanism.yaml', f'lever_built: {config_file("mechanism.yaml")}')
    assert old in text
    path = tmp_path / f'{name}_changed.yaml'
    path.write_text(text.replace(old, new, 1))
    before = text[:text.index(old)] + new[:len(new) - len(new.lstrip())]
    return path, before.count('\n') + 1


def _refusal(path) -> DescriptionError:
    with pytest.raises(DescriptionError) as caught:
        load_description(path)
    return caught.value


@pytest.mark.parametrize('name, old, new, field', [
    ('finger', 'length_m: 0.045', 'lenght_m: 0.045', 'fingers.finger.joints[0].lenght_m'),
    ('finger', 'routing: serial\n', 'rooting: serial\n', 'rooting'),
    ('finger', '  frictionloss_nm:', '  gravty: 9.81\n  frictionloss_nm:', 'sim.gravty'),
    ('finger', 'yaw: 0.0, plane', 'yaww: 0.0, plane', 'fingers.finger.base.yaww'),
    ('finger', 'upper: [{joint: mcp, side: upper, radius_m: 0.010}]',
     'upper: [{joint: mcp, side: upper, radius: 0.010}]', 'routings.serial.pip.upper[0].radius'),
    ('hand', 'object: {radius_m: 0.03,', 'object: {radius: 0.03,', 'sim.object.radius'),
    ('joint', "names: {joint: '{finger}_{joint}'", "names: {joints: '{finger}_{joint}'",
     'names.joints'),
    ('joint', '    joints:\n', '    joints:\n', None),
])
def test_an_unknown_key_at_any_level_is_refused_with_file_line_and_key_path(
        tmp_path, name, old, new, field):
    if field is None:                 # a finger's own keys: only base and joints
        old, new, field = '    base:', '    tip: {}\n    base:', 'fingers.finger.tip'
    path, line = _variant(tmp_path, old, new, name)
    error = _refusal(path)
    assert error.field == field
    assert str(error).startswith(f'{path}:{line}: {field}: unknown key (known: '), str(error)
    assert error.line == line


def test_the_four_typos_of_the_issue_name_file_line_and_the_keys_known(tmp_path):
    for old, new, field, known in (
            ('length_m: 0.045', 'lenght_m: 0.045', 'fingers.finger.joints[0].lenght_m',
             'length_m, mass_kg'),
            ('routing: serial\n', 'rooting: serial\n', 'rooting', 'routing'),
            ('  frictionloss_nm:', '  gravty: 9.81\n  frictionloss_nm:', 'sim.gravty',
             'timestep_s'),
            ('yaw: 0.0, plane', 'yaww: 0.0, plane', 'fingers.finger.base.yaww', 'yaw')):
        path, line = _variant(tmp_path, old, new)
        message = str(_refusal(path))
        assert re.match(rf'{re.escape(str(path))}:{line}: {re.escape(field)}: unknown key '
                        rf'\(known: [^)]*{known}', message), message


@pytest.mark.parametrize('old, new, field, value', [
    ('mass_kg: 0.020', 'mass_kg: "0.020"', 'fingers.finger.joints[0].mass_kg', '0.020'),
    ('mass_kg: 0.020', 'mass_kg: true', 'fingers.finger.joints[0].mass_kg', True),
    ('xyz: [0.0, 0.0, 0.15]', 'xyz: [0.0, 0.15]', 'fingers.finger.base.xyz', [0.0, 0.15]),
    ('{name: mcp,', '{name: 7,', 'fingers.finger.joints[0].name', 7),
    ('timestep_s: 0.001', 'timestep_s: [0.001]', 'sim.timestep_s', [0.001]),
    ('namespace: finger', 'namespace: {a: 1}', 'namespace', {'a': 1}),
])
def test_a_value_of_the_wrong_kind_is_refused(tmp_path, old, new, field, value):
    path, line = _variant(tmp_path, old, new)
    error = _refusal(path)
    assert (error.field, error.value, error.line) == (field, value, line)
    assert str(error).startswith(f'{path}:{line}: {field}=') and 'must be' in str(error)


@pytest.mark.parametrize('old, new, field, value', [
    ('mass_kg: 0.020', 'mass_kg: -0.020', 'fingers.finger.joints[0].mass_kg', -0.02),
    ('length_m: 0.045', 'length_m: -0.045', 'fingers.finger.joints[0].length_m', -0.045),
    ('length_m: 0.030', 'length_m: 0.0', 'fingers.finger.joints[1].length_m', 0.0),
    ('radius_m: 0.012', 'radius_m: .nan', 'fingers.finger.joints[2].radius_m', None),
])
def test_a_negative_length_or_mass_is_refused_with_its_line(tmp_path, old, new, field, value):
    path, line = _variant(tmp_path, old, new)
    error = _refusal(path)
    assert (error.field, error.line) == (field, line)
    assert value is None or error.value == value
    assert str(error).startswith(f'{path}:{line}: {field}=')


def test_a_key_given_twice_is_refused_with_both_lines(tmp_path):
    path, line = _variant(tmp_path, '  damping_nm_s_per_rad: 0.001\n',
                          '  damping_nm_s_per_rad: 0.001\n  damping_nm_s_per_rad: 0.002\n')
    error = _refusal(path)
    assert error.line == line + 1
    assert f'lines {line} and {line + 1}' in str(error) and 'damping_nm_s_per_rad' in str(error)


def test_a_mechanism_file_that_is_missing_or_wrong_is_refused_with_its_own_line(tmp_path):
    path, line = _variant(tmp_path, f'lever_built: {config_file("mechanism.yaml")}',
                          'lever_built: no_such_mechanism.yaml')
    error = _refusal(path)
    assert (error.field, error.line) == ('mechanisms.lever_built', line)
    assert 'no such file' in str(error)
    mechanism = config_file('mechanism.yaml').read_text()
    for old, new, key in (('pretension: 0.0', 'pretension: -0.02', 'mechanism.pretension'),
                          ('mass_kg: 0.02', 'mass_kg: -0.02', 'link.mass_kg'),
                          ('spring_rate_n_per_mm', 'spring_rate_n_per_m', 'scale.')):
        bad = tmp_path / 'bad_mechanism.yaml'
        bad.write_text(mechanism.replace(old, new, 1))
        mechanism_line = mechanism[:mechanism.index(old)].count('\n') + 1
        path, line = _variant(tmp_path, f'lever_built: {config_file("mechanism.yaml")}',
                              f'lever_built: {bad}')
        error = _refusal(path)
        assert (error.field, error.line) == ('mechanisms.lever_built', line)
        assert f'{bad}:{mechanism_line}:' in str(error) and key in str(error), str(error)


def test_the_shipped_descriptions_pass_the_schema():
    for name in ('joint', 'finger', 'hand'):
        assert load_description(config_file(f'{name}.yaml')).joint_names


def test_vsa_bringup_refuses_a_bad_description_with_exit_2_before_starting(tmp_path, capsys):
    from vsa_ros.nodes.bringup import main
    path, line = _variant(tmp_path, 'length_m: 0.045', 'lenght_m: 0.045')
    assert main([str(path), 'sim']) == 2
    err = capsys.readouterr()
    assert f'{path}:{line}: fingers.finger.joints[0].lenght_m: unknown key' in err.err
    assert 'vsa-bringup' in err.err and err.out == ''          # nothing started


def test_a_calibrated_copy_keeps_the_comments_and_order_a_person_wrote(tmp_path):
    from vsa_ros.description.variant import write_variant
    out = write_variant(tmp_path / 'calibrated_finger.yaml', 'finger',
                        {'finger_pip': {'scale.spring_rate_n_per_mm': 1.7,
                                        'joint.radius_m': 0.0151}})
    text, shipped = out.read_text(), config_file('finger.yaml').read_text()
    comments = [line for line in shipped.splitlines() if line.startswith('# ')]
    assert comments and all(c in text for c in comments)
    keys = [line.split(':')[0] for line in shipped.splitlines() if re.match(r'^\w+:', line)]
    assert [line.split(':')[0] for line in text.splitlines() if re.match(r'^\w+:', line)] == keys
    copy = load_description(out)                                 # strict, and changed
    assert copy.fingers[0].joints[1].radius_m == 0.0151
    mechanism = (tmp_path / 'calibrated_finger_finger_pip.yaml').read_text()
    assert '# Thesis Table 1' in mechanism and 'spring_rate_n_per_mm: 1.7' in mechanism


def test_a_copy_of_the_hand_changes_one_finger_not_the_fingers_an_alias_shares(tmp_path):
    """hand.yaml's fingers share one joint list (&finger_joints, *finger_joints): a change
    to the index's mcp stays the index's."""
    from vsa_ros.description.variant import write_variant
    out = write_variant(tmp_path / 'hand_copy.yaml', 'hand',
                        {'index_mcp': {'joint.radius_m': 0.021},
                         'thumb_mcp': {'joint.radius_m': 0.019}})
    radii = {f.name: f.joints[0].radius_m for f in load_description(out).fingers}
    assert radii == {'index': 0.021, 'middle': 0.02, 'thumb': 0.019}
