"""``jerimun release SOLUTIONS LABS``: write the student versions of the solution notebooks.

    jerimun release solutions/ labs/            # write labs/<name>.ipynb for each solution
    jerimun release solutions/ labs/ --check    # write nothing; exit 1 if labs/ is out of date

The rules (markers, cell metadata) are in :mod:`jerimun.release`.
"""

from __future__ import annotations

import argparse
import sys


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("source", help="the solutions folder (or one solution .ipynb)")
    parser.add_argument("dest", help="the folder for the student versions, e.g. labs/")
    parser.add_argument(
        "--check",
        action="store_true",
        help="write nothing; exit 1 when DEST differs from a fresh release (for CI)",
    )


def run(args: argparse.Namespace) -> int:
    from .release import release

    report = release(args.source, args.dest, check=args.check)
    for path in report.written:
        print(f"wrote {path}")
    for path in report.differs:
        print(f"out of date: {path} (run: jerimun release {args.source} {args.dest})")
    for path in report.orphans:
        print(f"stale: {path} has no solution in {args.source} any more", file=sys.stderr)
    if args.check:
        if report.clean:
            print(f"{args.dest}: {len(report.unchanged)} labs match a fresh release")
            return 0
        return 1
    print(f"{len(report.written)} written, {len(report.unchanged)} unchanged")
    return 0
