"""``vsa-bag``: maintenance of recorded bags.

    vsa-bag repair BAG    rebuild a bag whose recorder was killed
    vsa-bag check BAG     can Foxglove decode every topic from the file alone? (exit 1: no)
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys

from vsa_ros.recording.bag import BagError, repair_bag
from vsa_ros.recording.mcap_check import check_bag, McapFormatError


def _repair(args: argparse.Namespace) -> int:
    try:
        counts = repair_bag(args.bag, args.storage)
    except BagError as exc:
        print(f'vsa-bag: error: {exc}', file=sys.stderr)
        return 2
    print(f'{args.bag}: rebuilt, {sum(counts.values())} messages')
    for topic, n in sorted(counts.items()):
        print(f'  {topic}: {n}')
    return 0


def _check(args: argparse.Namespace) -> int:
    try:
        channels, problems = check_bag(args.bag)
    except (OSError, McapFormatError) as exc:
        print(f'vsa-bag: error: {exc}', file=sys.stderr)
        return 2
    for ch in sorted(channels, key=lambda c: c.topic):
        print(f'  {ch.topic}: {ch.schema_name} ({ch.schema_encoding}, {ch.message_encoding}), '
              f'{ch.messages} messages')
    for problem in problems:
        print(f'vsa-bag: {problem}', file=sys.stderr)
    print(f'{args.bag}: ' + ('Foxglove can decode every topic' if not problems else
                             f'{len(problems)} topic(s) Foxglove cannot decode'))
    return 1 if problems else 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='vsa-bag', description=__doc__.split('\n')[0])
    sub = parser.add_subparsers(dest='command', required=True)
    repair = sub.add_parser('repair', help='rebuild a bag whose recorder was killed')
    repair.add_argument('bag', type=Path)
    repair.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap')
    check = sub.add_parser('check', help='check that Foxglove can decode every topic')
    check.add_argument('bag', type=Path)
    args = parser.parse_args(argv)
    return _repair(args) if args.command == 'repair' else _check(args)
