"""``jerimun grade SUBMISSIONS --course solutions/ --out grades.csv``: autograde a class.

    jerimun grade submissions/ --course solutions/ --out grades.csv
    jerimun grade lms-export/ --course solutions/ --out out/grades.csv --jobs 4 --timeout 20

SUBMISSIONS holds one folder per student (``alice/lab1.ipynb``) or flat ``<student>_<lab>.ipynb``
files. Writes grades.csv (student, lab, check, points, max_points, status, message), totals.csv
(one row per student, one column per lab) and feedback/<student>/<lab>.md. Exit 0 when every
submission was graded (whatever the marks), 1 when some row needs the instructor (flagged,
crashed, error) or a notebook was skipped (a name matching no lab), 2 for bad input. Only the
labs someone handed in are reported (the others are named on stderr and left out).
How and why: :mod:`jerimun.grade`, docs/instructor.md.
"""

from __future__ import annotations

import argparse
import sys


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("submissions", help="folder of submissions: one folder per student, "
                        "or <student>_<lab>.ipynb files")
    parser.add_argument("--course", required=True,
                        help="the solution notebooks (folder or one .ipynb), e.g. solutions/")
    parser.add_argument("--out", default="grades.csv", help="the grades CSV (default grades.csv)")
    parser.add_argument("--totals", default=None,
                        help="the gradebook CSV (default: totals.csv beside --out)")
    parser.add_argument("--feedback", default=None,
                        help="folder for feedback files (default: feedback/ beside --out)")
    parser.add_argument("--jobs", type=int, default=None,
                        help="notebooks graded at once (default: all cores)")
    parser.add_argument("--timeout", type=float, default=30.0,
                        help="seconds one cell may run (default 30)")
    parser.add_argument("--allow-flagged", action="store_true",
                        help="keep the run-time result of answers the static scan flags "
                        "(default: such a lab scores 0 and is marked flagged)")
    parser.add_argument("--keep", default=None, metavar="DIR",
                        help="keep the spliced notebooks and the pytest log in DIR")
    parser.add_argument("--manual", action="append", default=None, metavar="SCORES.csv",
                        help="the instructor's points for written answers (student, lab, "
                        "question, points[, comment]: the filled review/<lab>.csv); repeatable")


def run(args: argparse.Namespace) -> int:
    from .grade import grade

    report = grade(args.submissions, args.course, args.out, jobs=args.jobs, timeout=args.timeout,
                   totals=args.totals, feedback=args.feedback, allow_flagged=args.allow_flagged,
                   keep=args.keep, manual=args.manual)
    print(report.scope, file=sys.stderr)
    for warning in report.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    counts = ", ".join(f"{n} {status}" for status, n in report.status_counts().items())
    per = report.seconds / report.notebooks if report.notebooks else 0.0
    print(f"graded {report.notebooks} notebooks of {len(report.students)} students in "
          f"{len(report.labs)} labs in {report.seconds:.1f} s ({per:.2f} s per notebook): {counts}")
    for path in report.files[:2]:
        print(f"wrote {path}")
    print(f"wrote {len(report.files) - 2} feedback files")
    for path in report.reviews:
        print(f"wrote {path} (written answers to grade by hand)")
    attention = [r for r in report.rows if r.status in ("flagged", "crashed", "error")]
    for r in attention[:20]:
        print(f"needs a look: {r.student} {r.lab} {r.check}: {r.status}: {r.message}",
              file=sys.stderr)
    if report.skipped:
        print(f"not graded: {len(report.skipped)} notebook(s) matched no student and lab "
              "(see the warnings above); rename them <student>_<lab>.ipynb", file=sys.stderr)
    return 1 if attention or report.skipped else 0
