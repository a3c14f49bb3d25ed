"""Bad files refused, each with exit 2 and one line naming the file and what is wrong, and
nothing written: bags that are empty, truncated, another experiment's or no bags at all
(vsa-analyze, vsa-calibrate), and parameter files with a misspelt key (vsa-calibrate
--params; the sim's truth)."""

import json
from pathlib import Path

import pytest
from test_analysis import write_run

from vsa_ros.analysis.cli import main as analyze
from vsa_ros.calibration.cli import main as calibrate
from vsa_ros.params import ParameterError
from vsa_ros.sim.params import sim_truth_values


def _bag(tmp_path, name, **kw) -> Path:
    return write_run(tmp_path / name, k=0.3, **kw)


def _empty(tmp_path) -> Path:
    bag = _bag(tmp_path, 'empty')
    for data in bag.glob('*.mcap'):
        data.write_bytes(b'')
    return bag


def _truncated(tmp_path) -> Path:
    bag = _bag(tmp_path, 'truncated')
    for data in bag.glob('*.mcap'):
        data.write_bytes(data.read_bytes()[:len(data.read_bytes()) // 2])
    return bag


def _foreign(tmp_path) -> Path:           # a step-load run's bag given as a stiffness run
    return _bag(tmp_path, 'step_load', extra={'protocol': 'vsa-experiment step-load'})


def _unknown(tmp_path) -> Path:           # a bag of no experiment vsa-analyze knows
    return _bag(tmp_path, 'other', extra={'protocol': 'a pick-and-place demo'})


def _not_a_bag(tmp_path) -> Path:
    folder = tmp_path / 'notes'
    folder.mkdir()
    (folder / 'metadata.yaml').write_text('- just\n- a list\n')
    return folder


def _text_file(tmp_path) -> Path:
    path = tmp_path / 'run.txt'
    path.write_text('hello\n')
    return path


BAD = {'empty': (_empty, 'cannot read'), 'truncated': (_truncated, 'cannot read'),
       'foreign': (_foreign, "'vsa-experiment step-load' run, not a stiffness run"),
       'not a bag': (_not_a_bag, 'not a rosbag2'), 'a file': (_text_file, 'not a bag')}
#: vsa-analyze reads a step-load run as one: what it cannot place is another's bag.
BAD_TO_ANALYZE = {**BAD, 'foreign': (_unknown, "'a pick-and-place demo' run, not a stiffness")}


@pytest.mark.parametrize('case', sorted(BAD))
def test_vsa_analyze_refuses_it_naming_the_file(tmp_path, capsys, case):
    make, reason = BAD_TO_ANALYZE[case]
    path = make(tmp_path)
    out = tmp_path / 'report'
    assert analyze([str(path), '--out', str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(path) in err and reason in err, err
    assert not out.exists()


@pytest.mark.parametrize('case', sorted(BAD))
def test_vsa_calibrate_refuses_it_naming_the_file(tmp_path, capsys, case):
    make, reason = BAD[case]
    path = make(tmp_path)
    out = tmp_path / 'calibrated.yaml'
    code = calibrate([str(path), '--out', str(out), '--bootstrap', '0'])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and str(path) in err, err
    assert reason in err or case == 'a file', err      # (a file: "not a bag, ... or a .csv")
    assert not out.exists()


def test_a_misspelt_parameter_is_refused_naming_the_closest(tmp_path, capsys):
    params = tmp_path / 'mechanism.yaml'
    params.write_text('/**:\n  ros__parameters:\n    scale:\n      spring_rate_n_per_mmm: 2.0\n')
    out = tmp_path / 'calibrated.yaml'
    bag = _bag(tmp_path, 'run')
    assert calibrate([str(bag), '--params', str(params), '--out', str(out)]) == 2
    err = capsys.readouterr().err
    assert 'scale.spring_rate_n_per_mmm' in err and str(params) in err
    assert 'did you mean scale.spring_rate_n_per_mm?' in err and not out.exists()


def test_a_misspelt_truth_is_refused(tmp_path):
    truth = tmp_path / 'truth.yaml'
    truth.write_text(json.dumps({'/**/sim_plant': {'ros__parameters': {
        'truth': {'spring_rate_scal': 1.1}}}}))
    with pytest.raises(ParameterError, match=r'truth.spring_rate_scal.*did you mean '
                                             r'truth.spring_rate_scale'):
        sim_truth_values(truth)
