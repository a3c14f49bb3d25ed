"""``vsa-demo`` (``make demo``): the simulated joint, commanded, recorded and reported.

1. The design figures of the built lever.
2. Starts ``vsa-bringup sim`` as its own process and drives it over DDS like a user would
   (stiffness and position setpoints, a load on ``sim/external_torque`` applied and removed
   at each); prints commanded vs achieved position, commanded vs measured stiffness (from
   the load step) and the torque estimate vs the true load.
3. Runs the shortened thesis stiffness experiment (``vsa-experiment stiffness --short``),
   one bag per run, and analyses the bags (``vsa-analyze``): report, CSV and figures.
Finishes by itself in about two minutes. ``vsa-demo DESCRIPTION`` (``joint``, ``finger``,
``hand``, a description file): that description in MuJoCo (`vsa_ros.cli.description_demo`;
the hand grasps the cylinder).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
from pathlib import Path
import sys
import time

#: (stiffness N*m/rad, position rad, load deflection rad) of the scripted scenario.
SCENARIO = ((0.1, 0.0, 0.1), (0.3, 0.2, 0.1), (1.0, -0.3, 0.1), (2.0, 0.4, 0.05),
            (0.5, -0.8, 0.1))
LEVER_ARM_MM = 50.0          # N/mm figures: force at the link tip per mm of tip travel


@dataclasses.dataclass
class Row:
    stiffness_cmd: float
    position_cmd: float
    position_achieved: float
    load_nm: float
    deflection_rad: float
    stiffness_measured: float
    stiffness_estimate: float
    torque_estimate: float

    @property
    def position_error(self) -> float:
        return self.position_achieved - self.position_cmd

    def pct(self, value: float, reference: float) -> float:
        return 100.0 * (value - reference) / reference


def _run_scenario(client, scenario) -> list[Row]:
    rows = []
    for k, q0, deflection in scenario:
        q_before = client.command(k, q0)
        load = k * deflection
        client.publish('sim/external_torque', load)
        client.sleep(0.2)
        q_after = client.settle()
        rows.append(Row(k, q0, q_before, load, q_after - q_before, load / (q_after - q_before),
                        client.get('stiffness_estimate'), client.get('torque_estimate')))
        client.publish('sim/external_torque', 0.0)
        client.sleep(0.2)
        client.settle()
        print(f'  k={k:<5} q0={q0:+.2f}: done', flush=True)
    return rows


def _table(rows: list[Row]) -> str:
    from vsa_ros.analysis.stiffness import nm_per_rad_to_n_per_mm
    head = ('| k cmd [N·m/rad] | q0 cmd [rad] | q achieved [rad] | error [rad] | load [N·m] '
            '| k measured | err % | k estimate | err % | τ estimate [N·m] | err % | '
            f'k measured [N/mm @ {LEVER_ARM_MM:.0f} mm] |')
    lines = [head, '|' + '---|' * 12]
    for r in rows:
        lines.append(
            f'| {r.stiffness_cmd:.3f} | {r.position_cmd:+.3f} | {r.position_achieved:+.4f} | '
            f'{r.position_error:+.4f} | {r.load_nm:.4f} | {r.stiffness_measured:.4f} | '
            f'{r.pct(r.stiffness_measured, r.stiffness_cmd):+.1f} | {r.stiffness_estimate:.4f} | '
            f'{r.pct(r.stiffness_estimate, r.stiffness_cmd):+.1f} | {r.torque_estimate:.5f} | '
            f'{r.pct(r.torque_estimate, r.load_nm):+.1f} | '
            f'{nm_per_rad_to_n_per_mm(r.stiffness_measured, LEVER_ARM_MM / 1000):.4f} |')
    return '\n'.join(lines)


def _design_report(out: Path) -> str:
    from vsa_ros.design.cli import main as design
    from vsa_ros.paths import config_file
    preset = config_file('presets/lever_built.yaml')
    for cmd in (['report', '--params', str(preset)],
                ['plot', '--params', str(preset), '--out', str(out)]):
        design(cmd)
    return str(out)


def _experiment(out: Path, namespace: str) -> list[Path]:
    """The shortened thesis protocol on the simulated joint (its own bringup), recorded."""
    from vsa_ros.cli.experiment import main as experiment
    bags = out / 'bags'
    before = set(bags.glob('*')) if bags.exists() else set()
    code = experiment(['stiffness', '--short', '--out', str(bags), '--namespace', namespace])
    if code != 0:
        raise RuntimeError(f'vsa-experiment exited with {code}')
    return sorted(p for p in set(bags.glob('*')) - before if (p / 'metadata.yaml').is_file())


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and not argv[0].startswith('-'):     # a description named: its MuJoCo demo
        from vsa_ros.cli import description_demo
        return description_demo.main(argv[0], argv[1:])
    parser = argparse.ArgumentParser(prog='vsa-demo', description=__doc__.split('\n')[0])
    parser.add_argument('--out', type=Path, default=Path('demo_output'),
                        help='where bags, reports and figures go (demo_output/)')
    parser.add_argument('--namespace', default='demo')
    parser.add_argument('--quick', action='store_true',
                        help='only the setpoint/load table, not the stiffness experiment')
    args = parser.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    args.out.mkdir(parents=True, exist_ok=True)
    started = time.monotonic()
    code = _setpoint_table(args)
    if code != 0 or args.quick:
        return code
    print('\n== stiffness experiment (shortened thesis protocol), recorded ==', flush=True)
    bags = _experiment(args.out, args.namespace)
    from vsa_ros.analysis.cli import main as analyze
    print(f'\n== analysis of {len(bags)} bags (vsa-analyze) ==', flush=True)
    code = analyze([str(b) for b in bags] + ['--out', str(args.out)])
    print(f'\nfigure: {args.out}/stiffness_vs_lever_angle.png; '
          f'{time.monotonic() - started:.0f} s in all')
    return code


def _setpoint_table(args) -> int:
    started = time.monotonic()

    print('== lever mechanism as built (thesis Table 1) ==', flush=True)
    _design_report(args.out)

    from vsa_ros.nodes.joint_client import JointClient
    from vsa_ros.nodes.spinner import Spinner
    print(f'\n== simulated joint: vsa-bringup sim --namespace {args.namespace} ==', flush=True)
    from vsa_ros.cli.bringup_child import BringupChild
    bringup = BringupChild(['sim', '--namespace', args.namespace],
                           open(args.out / 'bringup.log', 'w'))
    try:
        with Spinner(lambda context: JointClient('/' + args.namespace, name='demo',
                                                 sim_time=True, context=context)) as client:
            if not client.wait_for_joint(30.0):
                print('vsa-demo: error: the joint did not come up (see bringup.log)',
                      file=sys.stderr)
                return 1
            rows = _run_scenario(client, SCENARIO)
    finally:
        bringup.stop(timeout_s=20.0)
    table = _table(rows)
    (args.out / 'demo_report.md').write_text(
        '# vsa-demo: simulated joint\n\n' + table + '\n', encoding='utf-8')
    (args.out / 'demo_report.json').write_text(json.dumps(
        [dataclasses.asdict(r) for r in rows], indent=1), encoding='utf-8')
    print('\n' + table)
    worst_q = max(abs(r.position_error) for r in rows)
    worst_k = max(abs(r.pct(r.stiffness_measured, r.stiffness_cmd)) for r in rows)
    worst_t = max(abs(r.pct(r.torque_estimate, r.load_nm)) for r in rows)
    print(f'\nworst position error {worst_q:.4f} rad, stiffness {worst_k:.1f} %, torque '
          f'estimate {worst_t:.1f} %; {time.monotonic() - started:.0f} s. Report: '
          f'{args.out}/demo_report.md')
    return 0 if math.isfinite(worst_q) else 1
