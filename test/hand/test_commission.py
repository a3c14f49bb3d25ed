"""vsa-commission's motion checks against a quasi-static bench (sim/static_bench: the
description's model on emulated drives over python-can virtual buses, wired as a bench may
be): a bench wired as planned passes and is zeroed; swapped analog inputs, a reversed motor,
a reversed pot and a pot on another joint's drive are each named; the plan it writes passes;
a fault stops every motion."""

from pathlib import Path
import time

import pytest
import yaml

from vsa_ros.cli.commission import load_plan, main
from vsa_ros.epos4.cia402 import State
from vsa_ros.epos4.params import analog_wiring, epos4_driver_values
from vsa_ros.paths import config_file
from vsa_ros.sim.static_bench import Bench, StaticBench


@pytest.fixture
def bench(tmp_path):
    """bench(description, plan file, Bench) -> (the plan on virtual buses, the running
    static bench); every bench stopped at the end."""
    running = []

    def make(name: str, source: str, wired: Bench = Bench(), stiffness=0.3):
        data = yaml.safe_load(config_file(source).read_text())
        params = data['/**/epos4_driver']['ros__parameters']
        tag = f'commission_{time.monotonic_ns()}'
        for bus_name, bus in params['bus'].items():
            bus.update(interface='virtual', channel=f'{tag}_{bus_name}')
        plan = tmp_path / f'{name}_plan.yaml'
        plan.write_text('# the bench as planned: a comment --write keeps\n' +
                        yaml.safe_dump(data, sort_keys=False))
        _, _, buses, hand, wiring, calibrations = load_plan(name, plan, None)
        emulated = StaticBench(hand, buses, wiring, calibrations, wired,
                               stiffness_nm_per_rad=stiffness)
        emulated.start()
        running.append(emulated)
        return plan, emulated
    yield make
    for emulated in running:
        emulated.stop()


def _run(name, plan, tmp_path, *extra):
    report = tmp_path / 'report.yaml'
    code = main(([] if name == 'joint' else [name]) + [
        '--hardware', str(plan), '--report', str(report), '--listen-s', '0.2', *extra])
    return code, yaml.safe_load(report.read_text())


def _lines(out: str) -> dict[str, str]:
    return {line.split(': ')[0].split(None, 1)[1]: line for line in out.splitlines()
            if line[:4] in ('PASS', 'FAIL', 'WARN')}


def test_a_joint_wired_as_planned_passes_and_is_zeroed(bench, tmp_path, capsys):
    plan, _ = bench('joint', 'hardware.yaml', Bench(zero_offset_inc={'motor_upper': 3000}))
    written = tmp_path / 'found.yaml'
    code, report = _run('joint', plan, tmp_path, '--write', str(written))
    out = capsys.readouterr().out
    assert code == 0 and report['verdict'] == 'pass' and report['motion_checks'] == 'run', out
    lines = _lines(out)
    assert lines['motor_upper'].startswith('PASS') and lines['motor_lower'].startswith('PASS')
    for pot, where in (('lever_upper', 'motor_upper:1'), ('finger_joint', 'motor_upper:2'),
                       ('lever_lower', 'motor_lower:1')):
        assert lines[pot].startswith(f'PASS  {pot}: on {where} as planned'), lines[pot]
    assert 'not checked' in lines['lever_upper']          # the levers respond alike
    values = epos4_driver_values(written)                 # a plan the driver takes
    assert '# the bench as planned: a comment --write keeps' in written.read_text()
    assert values['motor_upper.zero_offset_inc'] == pytest.approx(3000, abs=250)
    assert values['motor_lower.zero_offset_inc'] == pytest.approx(0, abs=250)


def test_swapped_analog_inputs_are_named_and_the_plan_it_writes_passes(bench, tmp_path,
                                                                       capsys):
    plan, _ = bench('joint', 'hardware.yaml', Bench(analog={
        'lever_upper': 'motor_upper:2', 'finger_joint': 'motor_upper:1'}))
    written = tmp_path / 'found.yaml'
    code, report = _run('joint', plan, tmp_path, '--write', str(written))
    lines = _lines(capsys.readouterr().out)
    assert code == 1 and report['verdict'] == 'fail'
    assert 'on motor_upper:2, not motor_upper:1 as planned (swapped analog inputs on ' \
           'motor_upper)' in lines['lever_upper']
    assert 'on motor_upper:1, not motor_upper:2' in lines['finger_joint']
    assert lines['lever_lower'].startswith('PASS') and lines['motor_upper'].startswith('PASS')
    wiring = analog_wiring(epos4_driver_values(written))
    assert wiring['lever_upper'] == ('motor_upper', 2)
    assert wiring['finger_joint'] == ('motor_upper', 1)
    code, report = _run('joint', written, tmp_path)       # the same bench, the plan found
    assert code == 0 and report['verdict'] == 'pass', capsys.readouterr().out


def test_a_reversed_motor_is_named_and_nothing_is_zeroed(bench, tmp_path, capsys):
    plan, _ = bench('joint', 'hardware.yaml', Bench(reversed_motors=frozenset({'motor_lower'})))
    code, report = _run('joint', plan, tmp_path)
    lines = _lines(capsys.readouterr().out)
    assert code == 1
    assert 'a reversed motor' in lines['motor_lower'] and lines['motor_upper'].startswith('PASS')
    assert all(lines[p].startswith('PASS') for p in ('lever_upper', 'lever_lower',
                                                     'finger_joint'))
    assert lines['zeroing'].startswith('FAIL  zeroing: not done')


def test_on_a_finger_a_reversed_pot_and_a_pot_on_another_joints_drive_are_named(
        bench, tmp_path, capsys):
    plan, _ = bench('finger', 'presets/finger_drives.yaml',
                    Bench(reversed_pots=frozenset({'finger_pip_lever_lower'}),
                          analog={'finger_mcp': 'finger_pip_lower:2'}),
                    stiffness=(1.5, 0.8, 0.4))            # mcp, pip, dip: with gravity
    code, report = _run('finger', plan, tmp_path)
    lines = _lines(capsys.readouterr().out)
    assert code == 1
    assert 'reading backwards' in lines['finger_pip_lever_lower']
    assert 'on finger_pip_lower:2, not finger_mcp_upper:2 as planned (a drive of another ' \
           'joint than finger_mcp)' in lines['finger_mcp']
    fails = [d['subject'] for d in report['drives'] if d['level'] != 'pass']
    assert fails == ['finger_mcp', 'finger_pip_lever_lower', 'zeroing'], report['drives']


def test_a_fault_stops_every_motion_and_leaves_the_drives_disabled(bench, tmp_path, capsys):
    plan, emulated = bench('joint', 'hardware.yaml')
    emulated.drives['motor_lower'].stalled = True         # it faults once it must move
    code, report = _run('joint', plan, tmp_path)
    lines = _lines(capsys.readouterr().out)
    assert code == 1
    assert 'stopped, every motor held and disabled' in lines['motion'] and \
        'motor_lower' in lines['motion'], lines
    assert emulated.drives['motor_upper'].state is State.SWITCH_ON_DISABLED
    assert 'lever_upper' not in lines                     # no diagnosis from half a run


def test_a_travel_beyond_the_limit_is_refused_before_anything(tmp_path, capsys):
    assert main(['--travel', '0.8', '--report', str(tmp_path / 'r.yaml')]) == 2
    assert 'travel_rad=0.8: must be in (0, 0.5]' in capsys.readouterr().err
    assert not Path(tmp_path / 'r.yaml').exists()


def test_on_hardware_nothing_moves_without_yes_nor_after_a_failed_survey():
    from vsa_ros.cli.commission import why_not_move
    from vsa_ros.epos4 import BusConfig, DriveConfig
    from vsa_ros.epos4.survey import Finding
    drives = (DriveConfig(1, 'motor_upper'), DriveConfig(2, 'motor_lower'))
    real = [BusConfig('can0', drives, interface='socketcan')]
    ok = [Finding('pass', 'motor_upper', 'EPOS4 found')]
    said = why_not_move(real, ok, travel_rad=0.15, yes=False, survey_only=False)
    assert "buses ['can0'] are hardware" in said and 'add --yes' in said
    assert why_not_move(real, ok, travel_rad=0.15, yes=True, survey_only=False) == ''
    bad = ok + [Finding('fail', 'motor_lower', 'missing')]
    assert 'survey failed' in why_not_move(real, bad, travel_rad=0.15, yes=True,
                                           survey_only=False)
    virtual = [BusConfig('can0', drives, interface='virtual')]
    assert why_not_move(virtual, ok, travel_rad=0.15, yes=False, survey_only=False) == ''
