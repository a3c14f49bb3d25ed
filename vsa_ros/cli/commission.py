"""``vsa-commission``: the first thing to run on new hardware: is every drive of the plan
on its bus, and the drive the plan expects?

``vsa-commission [DESCRIPTION] [--hardware FILE]`` (the joint by default; finger, hand or a
description file: its drive plan) surveys every bus of the plan (`vsa_ros.epos4.survey`):
resets each bus's nodes, counts their boot-ups, reads each one's identity (0x1000,
0x1018) and names what differs from the plan: a missing drive, an unexpected node (and the
planned drive it may be, with a wrong node id), two nodes on one id, another vendor,
product or firmware. Then, when every drive is as planned (and on hardware only with
``--yes``), the motion checks (`vsa_ros.commissioning.motion`): each motor winds its cable in
by ``--travel`` (0.15 rad at the output, at most 0.5) at ``--speed`` (0.5 rad/s) and back,
the others holding; from how the inputs of its joint's drives respond, per joint
(`vsa_ros.commissioning.wiring`): a reversed motor, a reversed pot, a pot on another input (swapped
analog inputs), a pot found nowhere; then the zero offsets from the pots as found. Any fault
stops every motion. It prints one line per drive, node and pot, writes the report (YAML) to
``--report`` and, with ``--write FILE``, the plan corrected (the inputs the pots were found
on, the zero offsets). Exit 0: everything passed; 1: something failed (named); 2: the plan,
the pots' file or a bus could not be used.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys
import time

__all__ = ['main', 'load_plan', 'why_not_move']


def load_plan(name: str, hardware: Path | None, pots: Path | None):
    """(plan file, driver values, buses, hand, pot wiring, calibrations) of a description
    (its drive plan unless `hardware`; its pots' file unless `pots`): a plan that does not
    drive every motor or read every pot is refused. Raises OSError, ModelError,
    ParameterError, ValueError."""
    from vsa_ros.description.description import description_path
    from vsa_ros.epos4.params import analog_wiring
    from vsa_ros.launch_plan import checked_plan, drive_plan_file
    from vsa_ros.model.build import model_from_file
    from vsa_ros.params import node_file_values, node_name
    from vsa_ros.paths import config_file
    from vsa_ros.sensing.params import build_calibrations, pot_channel_specs, POT_SENSOR_PARAMS
    hand = model_from_file(description_path(name))
    path = drive_plan_file(hardware, None, hand.description)
    buses, values = checked_plan(path, hand.description, 'virtual_can')
    file = hand.description.nodes['pots'][-1]
    node = node_name(file)
    flat = node_file_values(pots or config_file(file), (node,))
    specs = (*POT_SENSOR_PARAMS, *pot_channel_specs(hand.description))
    calibrations = build_calibrations({p.name: flat.get(p.name, p.default) for p in specs},
                                      hand.description.pot_channels)
    return path, values, buses, hand, analog_wiring(values), calibrations


def _open(config):
    import can
    try:
        return can.Bus(interface=config.interface, channel=config.channel,
                       bitrate=config.bitrate)
    except (can.CanError, OSError, ValueError, ImportError) as exc:
        raise OSError(f'bus.{config.name}.interface={config.interface!r} '
                      f'channel={config.channel!r}: cannot open ({exc})') from exc


def _motion_checks(args, prog, values, buses, hand, wiring, calibrations):
    """(findings, corrected pot inputs, zero offsets or None); raises Stopped."""
    from vsa_ros.commissioning.motion import (
        joint_plans,
        Motion,
        slow_buses,
        wind_each,
        zero_offsets,
    )
    from vsa_ros.commissioning.wiring import diagnose, findings, locate_elsewhere
    from vsa_ros.epos4.network import Epos4Network
    from vsa_ros.epos4.survey import Finding
    from vsa_ros.model.errors import ModelError
    motion = Motion(args.travel, args.speed)
    plans = joint_plans(hand, wiring)
    opened = []
    try:
        for config in buses:
            opened.append(_open(config))
        network = Epos4Network(zip(opened, slow_buses(buses, motion), strict=True),
                               master_id=int(values['master_node_id']))
        network.start()
        try:
            print(f'{prog}: winding each motor in by {motion.travel_rad:g} rad at '
                  f'{motion.speed_rad_s:g} rad/s and back, the others holding', flush=True)
            responses = wind_each(network, plans, motion, lambda line: print(line, flush=True))
            diagnoses = locate_elsewhere(
                [diagnose(p, responses[p.joint], motion.threshold_v) for p in plans],
                responses, motion.threshold_v)
            out = [f for d in diagnoses for f in findings(d)]
            found = {pot: where for d in diagnoses for pot, where in d.found.items()}
            try:
                zeros = zero_offsets(network, hand, diagnoses, calibrations, motion)
                out.append(Finding('pass', 'zeroing', ', '.join(
                    f'{c} {z} inc' for c, z in zeros.items())))
            except (ValueError, ModelError) as exc:
                zeros = None
                out.append(Finding('fail', 'zeroing', f'not done: {exc}'))
        finally:
            network.close()
    finally:
        for bus in opened:
            bus.shutdown()
    return out, found, zeros


def _write_plan(source: Path, target: Path, found, zeros) -> None:
    """The plan file with the pots on the inputs they were found on and the zero offsets."""
    from vsa_ros.yaml_files import round_trip_load, round_trip_write
    data = round_trip_load(source)
    params = next(v['ros__parameters'] for k, v in data.items() if 'epos4_driver' in k)
    analog = params.setdefault('analog', {})
    for pot, where in found.items():
        if where is not None:
            analog[pot] = where
    for drive, offset in (zeros or {}).items():
        params.setdefault(drive, {})['zero_offset_inc'] = int(offset)
    round_trip_write(data, target, f'{source} as vsa-commission found it (its comments kept)')


def why_not_move(buses, findings, *, travel_rad: float, yes: bool, survey_only: bool) -> str:
    """Why the motion checks do not run ('' when they do): asked not to, a survey that
    failed, or hardware (a bus that is not python-can's virtual one) without --yes."""
    from vsa_ros.epos4.survey import failed
    if survey_only:
        return 'asked for (--survey-only)'
    if failed(findings):
        return 'the survey failed: nothing moves until every drive is as planned'
    hardware = [b.name for b in buses if b.interface != 'virtual']
    if hardware and not yes:
        return (f'buses {hardware} are hardware and the checks move every motor by up to '
                f'{travel_rad:g} rad: add --yes to run them')
    return ''


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    named = bool(argv[:1]) and not argv[0].startswith('-')
    name, argv = (argv[0], argv[1:]) if named else ('joint', argv)
    prog = 'vsa-commission' + (f' {name}' if named else '')
    parser = argparse.ArgumentParser(prog=prog, description=__doc__.split('\n\n')[1])
    parser.add_argument('--hardware', type=Path, help="the drive plan (default: the "
                        "description's, config/hardware.yaml for the joint)")
    parser.add_argument('--report', type=Path, default=Path('commission_report.yaml'),
                        help='where the report goes (YAML)')
    parser.add_argument('--listen-s', type=float, default=None,
                        help='how long boot-ups are collected after the reset [s]')
    parser.add_argument('--pots', type=Path, help="the pots' calibrations (default: "
                        'config/pot_sensor.yaml for the joint, config/hand_pots.yaml)')
    parser.add_argument('--travel', type=float, default=0.15,
                        help='how far each motor winds in [rad at the output, at most 0.5]')
    parser.add_argument('--speed', type=float, default=0.5,
                        help='how fast [rad/s at the output, at most 1]')
    parser.add_argument('--yes', action='store_true', help='move the motors on hardware '
                        '(virtual buses move without it)')
    parser.add_argument('--survey-only', action='store_true', help='move nothing')
    parser.add_argument('--write', type=Path, help='the plan as found (pot inputs, zero '
                        'offsets) to this file')
    args = parser.parse_args(argv)

    import yaml

    from vsa_ros.commissioning.motion import Motion, Stopped
    from vsa_ros.epos4.errors import Epos4Error
    from vsa_ros.epos4.master import CanopenMaster
    from vsa_ros.epos4.survey import failed, Finding, LISTEN_S, survey_bus
    from vsa_ros.model.errors import ModelError
    from vsa_ros.params import ParameterError
    try:
        Motion(args.travel, args.speed)
        path, values, buses, hand, wiring, calibrations = load_plan(name, args.hardware, args.pots)
    except (OSError, ModelError, ParameterError, ValueError) as exc:
        print(f'{prog}: error: {exc}', file=sys.stderr)
        return 2
    listen_s = LISTEN_S if args.listen_s is None else args.listen_s
    started = time.monotonic()
    print(f'{prog}: {sum(len(b.drives) for b in buses)} drives on {len(buses)} bus(es) of '
          f'{path}; surveying (nothing moves)', flush=True)
    findings = []
    for config in buses:
        try:
            bus = _open(config)
        except OSError as exc:
            print(f'{prog}: error: {exc}', file=sys.stderr)
            return 2
        master = CanopenMaster(bus, int(values['master_node_id']))
        try:
            findings += survey_bus(master, config, listen_s=listen_s)
        except Epos4Error as exc:
            print(f'{prog}: error: bus {config.name}: {exc}', file=sys.stderr)
            return 2
        finally:
            master.close()
            bus.shutdown()
    for finding in findings:
        print(finding.line(), flush=True)
    found = zeros = None
    why = why_not_move(buses, findings, travel_rad=args.travel, yes=args.yes,
                       survey_only=args.survey_only)
    if not why:
        try:
            moved, found, zeros = _motion_checks(args, prog, values, buses, hand, wiring,
                                                 calibrations)
        except (Stopped, Epos4Error) as exc:
            moved = [Finding('fail', 'motion', f'stopped, every motor held and disabled: '
                             f'{exc}')]
        for finding in moved:
            print(finding.line(), flush=True)
        findings += moved
    if why:
        print(f'{prog}: motion checks not run: {why}', flush=True)
    verdict = 'fail' if failed(findings) else 'pass'
    report = {'plan': str(path), 'verdict': verdict,
              'seconds': round(time.monotonic() - started, 2),
              'motion_checks': why or 'run',
              'drives': [{'level': x.level, 'subject': x.subject, 'text': x.text}
                         for x in findings]}
    if args.write and found is not None:
        _write_plan(path, args.write, found, zeros)
        report['written'] = str(args.write)
        print(f'{prog}: the plan as found: {args.write}')
    args.report.parent.mkdir(parents=True, exist_ok=True)
    args.report.write_text(yaml.safe_dump(report, sort_keys=False, width=100),
                           encoding='utf-8')
    fails = sum(x.level == 'fail' for x in findings)
    print(f'{prog}: {verdict}: {fails} of {len(findings)} failed; report {args.report}')
    return 1 if fails else 0
