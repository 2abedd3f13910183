"""``jerimun grade SUBMISSIONS --course solutions/ --out grades.csv``: autograde a class.

    jerimun grade submissions/ --course solutions/ --out grades.csv
    jerimun grade lms-export/ --course solutions/ --out out/grades.csv --jobs 4 --timeout 20

SUBMISSIONS holds one folder per student (``alice/lab1.ipynb``) or flat ``<student>_<lab>.ipynb``
files. Writes grades.csv (student, lab, check, points, max_points, status, message), totals.csv
(one row per student, one column per lab) and feedback/<student>/<lab>.md. Only the labs someone
handed in are reported (the others are named on stderr and left out). Every kernel runs in a
bubblewrap sandbox unless ``--sandbox none``. How and why: :mod:`jerimun.grading`,
docs/instructor.md.

    jerimun grade submissions/ --course solutions/ --out grades.csv --scheduler tcp://lab01:8786
    jerimun grade submissions/ --course solutions/ --out grades.csv --scheduler local:4 --resume

Results are journaled as they arrive (``grades.csv.journal.jsonl``): ``--resume`` regrades only
what a stopped run did not finish. Progress goes to stderr: a bar on a terminal, a line per tenth
of the batch otherwise.

Exit status (see :data:`EXIT_CODES`): 0 every submission graded and no row needs a look
(whatever the marks); 1 some row needs a look (flagged, timeout, crashed, error) or a notebook was
skipped (a name matching no lab); 2 bad input, or the sandbox cannot run here; 3 the run stopped
before the end (the dask scheduler was lost): what finished is written, rerun with ``--resume``.
"""

from __future__ import annotations

import argparse
import sys

#: the rows an instructor must look at: the mark is not the answer's own
NEEDS_A_LOOK = ("flagged", "timeout", "crashed", "error")
EXIT_CODES = {
    0: "every submission graded, no row needs a look (whatever the marks)",
    1: "some row needs a look (" + ", ".join(NEEDS_A_LOOK) + ") or a notebook was skipped",
    2: "bad input, or the sandbox cannot run on this machine (the message says what to do)",
    3: "stopped before the end (the dask scheduler was lost): finished rows are written, "
       "the rest are error rows; run again with --resume",
}
EPILOG = "exit status:\n" + "\n".join(f"  {code}  {text}" for code, text in EXIT_CODES.items())


def configure(parser: argparse.ArgumentParser) -> None:
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.epilog = EPILOG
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
    parser.add_argument("--sandbox", choices=("bwrap", "none"), default="bwrap",
                        help="run each kernel in a bubblewrap sandbox (default), or 'none': "
                        "student code runs with your rights (said in the summary)")
    parser.add_argument("--verdict", choices=("checker", "kernel"), default="checker",
                        help="where a check's verdict is given: a trusted process outside the "
                        "student's kernel (default), or 'kernel': the previous grader, kept "
                        "as the benchmark's baseline")
    parser.add_argument("--seed", type=int, default=None,
                        help="the checks' random draws start from this (default: one drawn "
                        "from the course's notebooks; written in grades.csv, so a regrade with "
                        "it is identical)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="grade on the workers of a dask scheduler (tcp://host:8786), or "
                        "local:N to start N local worker processes")
    parser.add_argument("--resume", action="store_true",
                        help="keep the results a stopped run journaled; grade only the rest")
    parser.add_argument("--no-progress", action="store_true",
                        help="no progress bar or progress lines on stderr")
    parser.add_argument("--memory", type=int, default=None, metavar="MB",
                        help="sandbox: address space of a kernel's process (default 4096 MB)")
    parser.add_argument("--processes", type=int, default=None, metavar="N",
                        help="sandbox: processes and threads a kernel may have (default 256)")


def run(args: argparse.Namespace) -> int:
    from .grade import grade

    report = grade(args.submissions, args.course, args.out, jobs=args.jobs, timeout=args.timeout,
                   totals=args.totals, feedback=args.feedback, allow_flagged=args.allow_flagged,
                   keep=args.keep, manual=args.manual, sandbox=args.sandbox, limits=_limits(args),
                   scheduler=args.scheduler, resume=args.resume, verdict=args.verdict,
                   seed=args.seed,
                   progress=None if args.no_progress else sys.stderr)
    print(report.scope, file=sys.stderr)
    for warning in report.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    counts = ", ".join(f"{n} {status}" for status, n in report.status_counts().items())
    per = report.seconds / report.notebooks if report.notebooks else 0.0
    attention = [r for r in report.rows if r.status in NEEDS_A_LOOK]
    print(f"graded {report.notebooks} notebooks of {len(report.students)} students in "
          f"{len(report.labs)} labs in {report.seconds:.1f} s ({per:.2f} s per notebook): "
          f"{counts}; {len(attention)} rows need a look; {report.sandbox}"
          + (f"; {report.resumed} taken from the journal (--resume)" if report.resumed else ""))
    for path in report.files[:2]:
        print(f"wrote {path}")
    print(f"wrote {len(report.files) - 2} feedback files")
    for path in report.reviews:
        print(f"wrote {path} (written answers to grade by hand)")
    for r in attention[:20]:
        print(f"needs a look: {r.student} {r.lab} {r.check}: {r.status}: {r.message}",
              file=sys.stderr)
    if report.skipped:
        print(f"not graded: {len(report.skipped)} notebook(s) matched no student and lab "
              "(see the warnings above); rename them <student>_<lab>.ipynb", file=sys.stderr)
    if report.interrupted:
        print(f"stopped: {report.interrupted}; the rows finished are written, the others are "
              "error rows: run the same command with --resume to grade only those",
              file=sys.stderr)
        return 3
    return 1 if attention or report.skipped else 0


def _limits(args: argparse.Namespace) -> object:
    if args.memory is None and args.processes is None:
        return None
    import dataclasses

    from .grading.sandbox import Limits

    changes = {}
    if args.memory is not None:
        changes["memory_bytes"] = args.memory << 20 if args.memory > 0 else args.memory
    if args.processes is not None:
        changes["processes"] = args.processes
    return dataclasses.replace(Limits(), **changes)
