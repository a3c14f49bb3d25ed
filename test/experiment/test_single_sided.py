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
