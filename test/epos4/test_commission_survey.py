"""vsa-commission's survey (--survey-only: bare emulated drives, no pots) on python-can
virtual buses: a plan wired as it says passes; a missing drive, a wrong node id, two drives
on one id and another product are each named, with exit 1 and the report written."""

import itertools
import time

import can
import pytest
import yaml

from vsa_ros.cli.commission import main
from vsa_ros.epos4.virtual_drive import VirtualEpos4Rack
from vsa_ros.paths import config_file

_n = itertools.count()


@pytest.fixture
def bench(tmp_path):
    """The finger's plan (3 buses, 6 drives) on virtual channels of its own; `power(...)`
    emulates the drives a bench has on each bus: {bus: [(node id, kwargs), ...]}."""
    tag = f'commission_{next(_n)}_{time.monotonic_ns()}'
    data = yaml.safe_load(config_file('presets/finger_drives.yaml').read_text())
    params = data['/**/epos4_driver']['ros__parameters']
    channels = {}
    for name, bus in params['bus'].items():
        bus.update(interface='virtual', channel=f'{tag}_{name}')
        channels[name] = bus['channel']
    plan = tmp_path / 'finger_drives.yaml'
    plan.write_text(yaml.safe_dump(data))
    racks, buses = [], []

    def power(wiring):
        for name, nodes in wiring.items():
            for node_id, kwargs in nodes:     # one rack per drive: ids may repeat
                buses.append(can.Bus(interface='virtual', channel=channels[name]))
                racks.append(VirtualEpos4Rack(buses[-1], [node_id], **kwargs))
                racks[-1].start()
    yield plan, power, tmp_path / 'report.yaml'
    for rack in racks:
        rack.stop()
    for bus in buses:
        bus.shutdown()


AS_PLANNED = {'finger_mcp': [(1, {}), (2, {})], 'finger_pip': [(1, {}), (2, {})],
              'finger_dip': [(1, {}), (2, {})]}


def test_a_bench_wired_as_planned_passes(bench, capsys):
    plan, power, report = bench
    power(AS_PLANNED)
    assert main(['finger', '--hardware', str(plan), '--report', str(report),
                 '--listen-s', '0.2', '--survey-only']) == 0
    out = capsys.readouterr().out
    assert out.count('PASS') == 6 and 'FAIL' not in out, out
    assert 'finger_pip_lower (node 2, bus finger_pip): EPOS4 found, product 0x65520000, ' \
           'firmware 0x0170' in out
    assert 'motion checks not run: asked for (--survey-only)' in out
    written = yaml.safe_load(report.read_text())
    assert written['verdict'] == 'pass' and len(written['drives']) == 6


def test_every_miswiring_is_named(bench, capsys):
    plan, power, report = bench
    power({'finger_mcp': [(1, {}), (5, {})],                    # lower drive set to id 5
           'finger_pip': [(1, {})],                             # lower drive missing
           'finger_dip': [(1, {'product_code': 0x61500000}),    # another product
                          (2, {}), (2, {})]})                   # two drives on id 2
    assert main(['finger', '--hardware', str(plan), '--report', str(report),
                 '--listen-s', '0.2']) == 1
    out = capsys.readouterr().out
    lines = {line.split(': ')[0].split(None, 1)[1]: line for line in out.splitlines()
             if line[:4] in ('PASS', 'FAIL', 'WARN')}
    assert 'missing' in lines['finger_mcp_lower (node 2, bus finger_mcp)']
    node5 = lines['node 5 (bus finger_mcp)']
    assert 'unexpected' in node5
    assert 'is it finger_mcp_lower (node 2) with a wrong node id?' in node5
    assert lines['finger_pip_upper (node 1, bus finger_pip)'].startswith('PASS')
    assert 'missing' in lines['finger_pip_lower (node 2, bus finger_pip)']
    assert "product code 0x61500000, not the plan's 0x65520000" in \
        lines['finger_dip_upper (node 1, bus finger_dip)']
    assert '2 boot-ups: 2 nodes share this id' in \
        lines['finger_dip_lower (node 2, bus finger_dip)']
    written = yaml.safe_load(report.read_text())
    assert written['verdict'] == 'fail'
    assert sum(d['level'] == 'fail' for d in written['drives']) == 5


def test_an_unknown_description_or_a_bad_plan_is_exit_2(tmp_path, capsys):
    assert main(['no_such_hand', '--report', str(tmp_path / 'r.yaml')]) == 2
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/**/epos4_driver:\n  ros__parameters:\n    buses: []\n')
    assert main(['--hardware', str(bad), '--report', str(tmp_path / 'r.yaml')]) == 2
    err = capsys.readouterr().err
    assert 'no_such_hand' in err and 'buses' in err
    assert not (tmp_path / 'r.yaml').exists()
