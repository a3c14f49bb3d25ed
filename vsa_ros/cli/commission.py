"""``vsa-commission``: the first thing to run on new hardware: is every drive of the plan
on its bus, and the drive the plan expects?

``vsa-commission [DESCRIPTION] [--hardware FILE]`` (the joint by default; finger, hand or a
description file: its drive plan) surveys every bus of the plan (`vsa_ros.epos4.survey`):
resets each bus's nodes, counts their boot-ups, reads each one's identity (0x1000,
0x1018) and names what differs from the plan: a missing drive, an unexpected node (and the
planned drive it may be, with a wrong node id), two nodes on one id, another vendor,
product or firmware. Nothing moves. It prints one line per drive and node and writes the
report (YAML) to ``--report``. Exit 0: every drive passed; 1: something failed (named);
2: the plan or a bus could not be used.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys
import time

__all__ = ['main']


def _plan_file(name: str, hardware: Path | None) -> Path:
    from vsa_ros.hand import hand_from_file
    from vsa_ros.hand.description import description_path
    from vsa_ros.paths import config_file
    if hardware:
        return hardware
    if name == 'joint':
        return config_file('hardware.yaml')
    return config_file(hand_from_file(description_path(name)).description.drives)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    name, argv = (argv[0], argv[1:]) if argv[:1] and not argv[0].startswith('-') \
        else ('joint', argv)
    prog = 'vsa-commission' + ('' if name == 'joint' else f' {name}')
    parser = argparse.ArgumentParser(prog=prog, description=__doc__.split('\n\n')[1])
    parser.add_argument('--hardware', type=Path, help="the drive plan (default: the "
                        "description's, config/hardware.yaml for the joint)")
    parser.add_argument('--report', type=Path, default=Path('commission_report.yaml'),
                        help='where the report goes (YAML)')
    parser.add_argument('--listen-s', type=float, default=None,
                        help='how long boot-ups are collected after the reset [s]')
    args = parser.parse_args(argv)

    import can
    import yaml

    from vsa_ros.epos4.errors import Epos4Error
    from vsa_ros.epos4.master import CanopenMaster
    from vsa_ros.epos4.params import build_bus_configs, epos4_driver_values
    from vsa_ros.epos4.survey import failed, LISTEN_S, survey_bus
    from vsa_ros.model.errors import ModelError
    from vsa_ros.params import ParameterError
    try:
        path = _plan_file(name, args.hardware)
        values = epos4_driver_values(path)
        buses = build_bus_configs(values)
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
            bus = can.Bus(interface=config.interface, channel=config.channel,
                          bitrate=config.bitrate)
        except (can.CanError, OSError, ValueError, ImportError) as exc:
            print(f'{prog}: error: bus.{config.name}.interface={config.interface!r} '
                  f'channel={config.channel!r}: cannot open ({exc})', file=sys.stderr)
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
    verdict = 'fail' if failed(findings) else 'pass'
    report = {'plan': str(path), 'verdict': verdict,
              'seconds': round(time.monotonic() - started, 2),
              'drives': [{'level': x.level, 'subject': x.subject, 'text': x.text}
                         for x in findings]}
    args.report.parent.mkdir(parents=True, exist_ok=True)
    args.report.write_text(yaml.safe_dump(report, sort_keys=False, width=100),
                           encoding='utf-8')
    fails = sum(x.level == 'fail' for x in findings)
    print(f'{prog}: {verdict}: {fails} of {len(findings)} failed; report {args.report}')
    return 1 if fails else 0


if __name__ == '__main__':
    sys.exit(main())
