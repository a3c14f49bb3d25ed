"""vsa-experiment single-sided (Figure 26/29) in simulation: CSV and figure, model-true."""

import csv

import pytest

from vsa_ros.cli.experiment import main


def test_single_sided_writes_readings_within_the_stated_resolution(tmp_path, capsys):
    assert main(['single-sided', '--out', str(tmp_path), '--increment-g', '100',
                 '--max-g', '2000', '--resolution-mm', '0.5']) == 0
    path = next(tmp_path.glob('single_sided_*.csv'))
    rows = list(csv.DictReader(path.open()))
    assert len(rows) == 20
    for row in rows:
        assert float(row['force_n']) == pytest.approx(float(row['mass_g']) / 1000 * 9.81)
        assert abs(float(row['deflection_measured_mm'])
                   - float(row['deflection_model_mm'])) <= 0.25 + 1e-9
    deflections = [float(r['deflection_model_mm']) for r in rows]
    assert deflections == sorted(deflections)
    assert path.with_suffix('.png').read_bytes()[:4] == b'\x89PNG'


def test_single_sided_on_a_joint_of_a_description_is_its_mechanism(tmp_path):
    from vsa_ros.experiment.target import experiment_target
    assert main(['single-sided', '--out', str(tmp_path), '--description', 'hand', '--joint',
                 'index_dip', '--increment-g', '500', '--max-g', '1500']) == 0
    rows = list(csv.DictReader(next(tmp_path.glob('single_sided_*.csv')).open()))
    curve = experiment_target('hand', 'index_dip').model().curve
    assert [float(r['deflection_model_mm']) for r in rows] == pytest.approx(
        [curve.deflection_at_tension(float(r['force_n'])) * 1000 for r in rows])
    assert main(['single-sided', '--out', str(tmp_path), '--description', 'hand']) == 2
