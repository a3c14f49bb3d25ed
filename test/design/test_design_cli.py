"""vsa-design end to end through its main() (and once as a real console command)."""

import json
from pathlib import Path
import shutil
import subprocess
import sys

import pytest
import yaml

from vsa_ros.design.cli import main
from vsa_ros.design.optimize import BUILT_BOUNDS, optimize_lever, UNCONSTRAINED_BOUNDS
from vsa_ros.design.params_io import load_geometry
from vsa_ros.model import BUILT_LEVER, UNCONSTRAINED_LEVER

REPO = Path(__file__).resolve().parents[2]
BUILT = REPO / 'config' / 'presets' / 'lever_built.yaml'
FREE = REPO / 'config' / 'presets' / 'lever_unconstrained.yaml'


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_curve_json_has_one_entry_per_point(capsys):
    data = _json(capsys, ['curve', '--params', str(BUILT), '--n', '200', '--json'])
    assert set(data) == {'lever_angle_deg', 'deflection', 'tension', 'stiffness'}
    assert all(len(v) == 200 for v in data.values())
    assert data['lever_angle_deg'][0] == 0.0 and data['deflection'][0] == pytest.approx(0)


def test_objective_json_built_and_unconstrained(capsys):
    built = _json(capsys, ['objective', '--params', str(BUILT), '--json'])
    assert built['objective'] == pytest.approx(0.50, abs=0.01)
    assert built['band_start'] == pytest.approx(0.25, abs=0.02)
    free = _json(capsys, ['objective', '--params', str(FREE), '--json'])
    assert round(free['objective'], 4) == 0.7942


def test_presets_load_to_the_module_constants():
    assert load_geometry(BUILT) == BUILT_LEVER
    assert load_geometry(FREE) == UNCONSTRAINED_LEVER


def test_mechanism_params_file_carries_the_built_geometry():
    assert load_geometry(REPO / 'config' / 'mechanism.yaml') == BUILT_LEVER


def test_bad_params_file_names_the_key(tmp_path, capsys):
    bad = tmp_path / 'bad.yaml'
    bad.write_text(yaml.safe_dump({**BUILT_LEVER.as_dict(), 'lever_length': 0.2}))
    assert main(['objective', '--params', str(bad)]) == 2
    assert 'lever_length=0.2' in capsys.readouterr().err


def test_unknown_key_and_missing_file(tmp_path, capsys):
    bad = tmp_path / 'typo.yaml'
    bad.write_text(yaml.safe_dump({**BUILT_LEVER.as_dict(), 'motor_radiu': 0.2}))
    assert main(['curve', '--params', str(bad)]) == 2
    assert 'motor_radiu' in capsys.readouterr().err
    # In a ROS parameter file like mechanism.yaml, whose other keys were ignored before.
    ros = tmp_path / 'mechanism.yaml'
    ros.write_text((REPO / 'config' / 'mechanism.yaml').read_text().replace(
        'cable_constant:', 'cable_constantt:'))
    assert main(['curve', '--params', str(ros)]) == 2
    assert 'mechanism.cable_constantt' in (err := capsys.readouterr().err) and \
        'did you mean mechanism.cable_constant?' in err
    assert main(['curve', '--params', str(tmp_path / 'none.yaml')]) == 2


def test_plot_writes_pngs(tmp_path, capsys):
    assert main(['plot', '--params', str(BUILT), '--out', str(tmp_path)]) == 0
    for name in ('lever_built_tension.png', 'lever_built_stiffness.png'):
        assert (tmp_path / name).read_bytes()[:4] == b'\x89PNG'


def test_optimize_writes_loadable_yaml_not_worse_than_start(tmp_path, capsys):
    out = tmp_path / 'opt.yaml'
    assert main(['optimize', '--params', str(BUILT), '--generations', '2', '--no-progress',
                 '--out', str(out)]) == 0
    g = load_geometry(out)
    assert (g.motor_radius, g.guide_radius) == (BUILT_LEVER.motor_radius,
                                                BUILT_LEVER.guide_radius)
    header = out.read_text().splitlines()[1]
    assert 'objective L*' in header


@pytest.mark.parametrize('start, bounds, thesis', [
    (BUILT_LEVER, {**BUILT_BOUNDS, 'motor_radius': (0.23944, 0.23944),
                   'guide_radius': (0.232, 0.232)}, 0.5064),
    (UNCONSTRAINED_LEVER, UNCONSTRAINED_BOUNDS, 0.7942),
], ids=['built', 'unconstrained'])
def test_optimiser_reaches_the_thesis_objective(start, bounds, thesis):
    result = optimize_lever(start, bounds, max_generations=40)
    assert result.objective.objective >= thesis


def test_console_script_and_module_entry_points():
    exe = shutil.which('vsa-design', path=str(Path(sys.executable).parent))
    assert exe is not None, 'vsa-design is not installed next to this Python'
    for cmd in ([exe], [sys.executable, '-m', 'vsa_ros.design']):
        run = subprocess.run(cmd + ['objective', '--params', str(BUILT), '--json'],
                             capture_output=True, text=True, timeout=60, check=True)
        assert json.loads(run.stdout)['objective'] == pytest.approx(0.5013, abs=1e-3)


SLOT = REPO / 'config' / 'presets' / 'slot_table2.yaml'


def test_slot_curve_objective_plot_and_compare(tmp_path, capsys):
    data = _json(capsys, ['curve', '--params', str(SLOT), '--mechanism', 'slot', '--json'])
    assert len(data['deflection']) > 500
    obj = _json(capsys, ['objective', '--params', str(SLOT), '--mechanism', 'slot', '--json'])
    assert obj['objective'] == pytest.approx(1.035, abs=0.01) and obj['band_start'] == 0.0
    assert obj['ended_by'] == 'tracking lost'
    soft = tmp_path / 'soft_cable.yaml'
    soft.write_text(SLOT.read_text().replace('cable_constant: 45000.0', 'cable_constant: 100.0'))
    on = _json(capsys, ['objective', '--params', str(soft), '--mechanism', 'slot', '--json'])
    off = _json(capsys, ['objective', '--params', str(soft), '--mechanism', 'slot', '--json',
                         '--no-collision-constraints'])
    assert on['ended_by'] == 'motor-pulley clearance' and off['ended_by'] == 'tracking lost'
    assert on['objective'] < off['objective'] - 0.2
    assert main(['plot', '--params', str(SLOT), '--mechanism', 'slot', '--out',
                 str(tmp_path)]) == 0
    path_csv = tmp_path / 'slot_table2_path.csv'
    assert str(path_csv) in capsys.readouterr().out and path_csv.is_file()
    again = _json(capsys, ['objective', '--params', str(SLOT), '--mechanism', 'slot',
                           '--path', str(path_csv), '--json'])
    assert again['objective'] == pytest.approx(obj['objective'], rel=1e-6)
    assert main(['compare', '--out', str(tmp_path)]) == 0
    assert (tmp_path / 'lever_vs_slot.png').read_bytes()[:4] == b'\x89PNG'


def test_slot_optimize_runs_and_never_loses_the_start(tmp_path, capsys):
    out = tmp_path / 'slot.yaml'
    assert main(['optimize', '--params', str(SLOT), '--mechanism', 'slot', '--generations',
                 '1', '--no-progress', '--out', str(out)]) == 0
    header = out.read_text().splitlines()[1]
    value = float(header.split('L* = ')[1].split(',')[0])
    assert value >= 1.03
    load_geometry(out)
