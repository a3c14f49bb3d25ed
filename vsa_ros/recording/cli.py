"""``vsa-bag``: maintenance of recorded bags (``vsa-bag repair BAG``)."""

from __future__ import annotations

import argparse
from pathlib import Path
import sys

from vsa_ros.recording.bag import BagError, repair_bag


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='vsa-bag', description=__doc__)
    sub = parser.add_subparsers(dest='command', required=True)
    repair = sub.add_parser('repair', help='rebuild a bag whose recorder was killed')
    repair.add_argument('bag', type=Path)
    repair.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap')
    args = parser.parse_args(argv)
    try:
        counts = repair_bag(args.bag, args.storage)
    except BagError as exc:
        print(f'vsa-bag: error: {exc}', file=sys.stderr)
        return 2
    print(f'{args.bag}: rebuilt, {sum(counts.values())} messages')
    for topic, n in sorted(counts.items()):
        print(f'  {topic}: {n}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
