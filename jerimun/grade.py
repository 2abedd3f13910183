"""Grade a class: every student's answers, run against the instructor's own checks.

nbval compares a notebook with the outputs stored in that same file, so a student's saved file
would be graded against itself. :func:`grade` trusts nothing in a submission except the source
of its answer cells, found by the stable ids the release wrote:

1. each submission's answer cells are spliced into the instructor's solution notebook (a deleted
   answer gets the released stub, added cells are ignored, the stored outputs, kernelspec and
   check cells of the submission are never read);
2. the spliced notebooks run under ``pytest --nbval-lax --nbval-current-env`` with a per-cell
   timeout, each in its own kernel, several at a time;
3. in the kernel, :mod:`jerimun.grading.kernel_guard` restores trusted state before every
   instructor cell and certifies each check that ran to its end with a fresh nonce, which nbval
   compares with the reference the grader stored; a check earns its points only then;
4. results are mapped back through the course's cell ids (never nbval's "Cell N" names) into
   ``grades.csv`` (one row per student x lab x check), ``totals.csv`` (one row per student, one
   column per lab) and one feedback file per student and lab.

>>> import csv, io
>>> rows = [Row("ann", "lab1", "c1", 2, 2, "passed", ""), Row("ann", "lab1", "c2", 0, 3, "failed",
...         "AssertionError")]
>>> buf = io.StringIO(); write_totals(buf, rows, ["lab1"]); print(buf.getvalue().strip())
student,lab1,total
ann,2,2
"""

from __future__ import annotations

import csv
import json
import os
import re
import shutil
import tempfile
import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

from .errors import InvalidInput
from .grading.course import Lab, load_course
from .grading.kernel_guard import NOTES
from .grading.submissions import (
    Submission,
    Unreadable,
    discover,
    read_answers,
    splice,
    write_spliced,
)

__all__ = ["GradeReport", "Row", "grade", "write_grades", "write_totals"]

COLUMNS = ("student", "lab", "check", "points", "max_points", "status", "message")
STATUSES = ("passed", "failed", "timeout", "crashed", "missing", "corrupt", "flagged", "error",
            "manual")


@dataclass(frozen=True, order=True)
class Row:
    """One line of ``grades.csv``: one check of one lab of one student."""

    student: str
    lab: str
    check: str
    points: int
    max_points: int
    status: str
    message: str
    #: the message as the student's feedback file shows it (None: derived from ``message``)
    feedback: str | None = field(default=None, compare=False)
    #: the check failed in its hidden tests: feedback never shows what they said
    hidden: bool = field(default=False, compare=False)


@dataclass
class GradeReport:
    """What :func:`grade` found and wrote."""

    rows: list[Row]
    labs: list[str]
    students: list[str]
    warnings: list[str] = field(default_factory=list)
    files: list[Path] = field(default_factory=list)
    seconds: float = 0.0
    notebooks: int = 0
    #: which labs were graded and which the course has but nobody handed in here
    scope: str = ""
    #: notebooks found but not graded (a name matching no lab): the run needs the instructor
    skipped: list[str] = field(default_factory=list)
    #: the review files of written answers (jerimun.grading.manual)
    reviews: list[Path] = field(default_factory=list)

    def total(self, student: str, lab: str | None = None) -> int:
        return sum(r.points for r in self.rows
                   if r.student == student and (lab is None or r.lab == lab))

    def status_counts(self) -> dict[str, int]:
        counts: dict[str, int] = {}
        for row in self.rows:
            counts[row.status] = counts.get(row.status, 0) + 1
        return dict(sorted(counts.items()))


_HEX = re.compile(r"0x[0-9a-fA-F]{4,}")


def _clean(text: str, workdir: Path | None = None, limit: int = 400) -> str:
    if workdir is not None:
        text = text.replace(str(workdir) + os.sep, "").replace(str(workdir), "")
    text = _HEX.sub("0x…", text)
    text = " / ".join(line.strip() for line in text.splitlines() if line.strip())
    return text if len(text) <= limit else text[: limit - 1] + "…"


def _error_text(rec: dict[str, Any]) -> str:
    for ename, evalue in rec.get("errors", []):
        if ename in ("CheckFailed", "AnswerFailed"):
            return evalue
        if ename == "KeyboardInterrupt":
            continue
        return f"{ename}: {evalue}" if evalue else ename
    return ""


def _repairs(folder: Path) -> dict[str, list[str]]:
    found: dict[str, list[str]] = {}
    path = folder / NOTES
    if not path.exists():
        return found
    for line in path.read_text(encoding="utf-8", errors="replace").splitlines()[:1000]:
        try:
            rec = json.loads(line)
            if rec.get("when") == "before":
                found.setdefault(str(rec["cell"]), []).extend(str(r) for r in rec["repairs"])
        except (ValueError, KeyError, TypeError, AttributeError):
            continue
    return found


def interpret(lab: Lab, nb: dict[str, Any], records: list[dict[str, Any]], *, timeout: float,
              problem: str = "", repairs: dict[str, list[str]] | None = None
              ) -> list[tuple[str, int, str, str]]:
    """``(check id, points, status, message)`` for each check of one graded notebook."""
    return [(cid, pts, status, _compose(base, answer, fixed))
            for cid, pts, status, base, answer, fixed in _interpret(
                lab, nb, records, timeout=timeout, problem=problem, repairs=repairs)]


def _compose(base: str, answer: tuple[str, str] | None, fixed: str) -> str:
    message = base
    if answer:
        message += f" (answer {answer[0]}: {answer[1]})"
    if fixed:
        message += ("; " if message else "") + f"repaired before it ran: {fixed}"
    return message


HIDDEN = "[hidden test]"
_RAISED = re.compile(r"\braised ([A-Za-z_][\w.]*): ")
_SHOWN = 80  # characters of a student-raised exception's message shown in feedback


def _student_safe(text: str) -> str:
    """``text`` for a feedback file: what student code raised cut to its type and 80 characters.

    Student code can put anything in an exception's message (hidden tests' inputs it recorded);
    the instructor's CSV keeps the whole message.

    >>> _student_safe("top_view: your code raised ValueError: " + "x" * 200)[-12:]
    'xxxxxxxxxxx…'
    >>> _student_safe("KeyError: 'seen: (8, 15)'")
    "KeyError: 'seen: (8, 15)'"
    >>> _student_safe("AssertionError: reach(6, 8) should be 10")
    'AssertionError: reach(6, 8) should be 10'
    """
    found = _RAISED.search(text)
    head, tail = (text[: found.end()], text[found.end():]) if found else ("", text)
    if not found:
        kind = re.match(r"([A-Za-z_][\w.]*): ", text)
        if kind is None or kind.group(1) in ("AssertionError", "CheckFailed"):
            return text  # the instructor's own message (or the grader's)
        head, tail = text[: kind.end()], text[kind.end():]
    return head + (tail if len(tail) <= _SHOWN else tail[: _SHOWN - 1] + "…")


def _interpret(lab: Lab, nb: dict[str, Any], records: list[dict[str, Any]], *, timeout: float,
               problem: str = "", repairs: dict[str, list[str]] | None = None
               ) -> list[tuple[str, int, str, str, tuple[str, str] | None, str]]:
    """``(check id, points, status, message, answer error or None, repairs)`` per check."""
    by_id = {rec["id"]: rec for rec in records}
    points = {c.id: c.points for c in lab.checks}
    out: list[tuple[str, int, str, str, tuple[str, str] | None, str]] = []
    death = ""          # why the kernel is gone, once it is
    stopped = ""        # the kernel was stopped after a cell ignored the timeout's interrupt
    answer_error: tuple[str, str] | None = None
    for cell in nb["cells"]:
        meta = cell["metadata"]["jerimun_grade"]
        kind, cid = meta["kind"], meta["id"]
        rec = by_id.get(cid)
        where = "the grader's first cell" if kind == "guard" else f"{kind} cell {cid}"
        status, message = "passed", ""
        if rec is None:
            status, message = "error", problem or "no result: the grading run stopped early"
        elif rec["outcome"] == "passed" and (kind != "check" or rec.get("marker")):
            status = "passed"
        else:
            reason = rec.get("reason", "")
            if reason.startswith("kernel-died"):
                text = reason.split(": ", 1)[1]
                status, message = "crashed", f"{text} while this cell ran"
                death = death or f"{text} in {where}"
            elif "Kernel dead" in reason or "kernel died" in reason.lower():
                if stopped:
                    status, message = "timeout", stopped
                else:
                    status, message = "crashed", death or "the kernel was not running"
            elif "Timeout" in reason or "timed out" in reason:
                status, message = "timeout", f"ran past the {timeout:g} s cell timeout"
                if "Failed to interrupt" in reason or "waiting for output" in reason:
                    stopped = stopped or (f"the kernel was stopped after {where} ran past the "
                                          f"{timeout:g} s cell timeout")
            elif rec["when"] == "setup":
                status, message = "error", f"the kernel did not start: {reason}"
            else:
                status = "failed"
                message = _error_text(rec) or (
                    "the check did not print its pass certificate (its output was altered)"
                    if kind == "check" else reason)
        if kind == "answer" and status != "passed":
            answer_error = (cid, message)
        if kind != "check":
            continue
        blamed = answer_error if status == "failed" else None
        fixed = (repairs or {}).get(cid)
        shown = ""
        if fixed:
            shown = ", ".join(sorted(set(fixed))[:4]) + (", …" if len(set(fixed)) > 4 else "")
        out.append((cid, points[cid] if status == "passed" else 0, status, message, blamed, shown))
    return out


def _budget(nbs: list[dict[str, Any]], timeout: float, jobs: int) -> float:
    cells = sum(len(nb["cells"]) for nb in nbs)
    return (cells * (timeout + 6.0) + 20.0 * len(nbs)) / max(1, jobs) + 120.0


def grade(submissions: str | Path, course: str | Path, out: str | Path = "grades.csv", *,
          jobs: int | None = None, timeout: float = 30.0, totals: str | Path | None = None,
          feedback: str | Path | None = None, allow_flagged: bool = False,
          output_limit: int = 1_000_000, keep: str | Path | None = None,
          manual: Any = None, review: str | Path | None = None) -> GradeReport:
    """Grade every submission in ``submissions`` against the solution notebooks in ``course``.

    Writes ``out`` (grades.csv), ``totals`` (default: ``totals.csv`` beside it) and ``feedback``
    (default: ``feedback/`` beside it, ``<student>/<lab>.md``). ``keep``: a folder to keep the
    spliced notebooks in (they are otherwise deleted). ``manual``: score CSV(s) for the
    written answers, ``review``: where their review files go (default: ``review/`` beside
    ``out``); see :mod:`jerimun.grading.manual`. Returns the :class:`GradeReport`.
    """
    from .grading.manual import add_manual_rows, read_scores
    from .grading.runner import run_batch

    started = time.monotonic()
    sub_root = Path(submissions)
    if not sub_root.is_dir():
        raise InvalidInput(f"{sub_root}: no such folder of submissions")
    if timeout <= 0:
        raise InvalidInput(f"timeout {timeout!r} s: a positive number of seconds is allowed")
    jobs = (os.cpu_count() or 1) if jobs is None else jobs
    if jobs < 1:
        raise InvalidInput(f"jobs {jobs!r}: a positive number is allowed")
    course_labs = load_course(course)
    scores = read_scores(manual, course_labs)  # a bad score sheet stops the run before grading
    out = Path(out)
    totals = Path(totals) if totals else out.with_name("totals.csv")
    feedback = Path(feedback) if feedback else out.parent / "feedback"
    own = [out, totals, feedback, *([keep] if keep else [])]
    subs, warnings = discover(sub_root, [lab.name for lab in course_labs], exclude=own)
    # only the labs handed in here: a gradebook import must not get zeros for the others
    handed = {s.lab for s in subs if s.path is not None}
    labs = [lab for lab in course_labs if lab.name in handed]
    if not labs:
        raise InvalidInput(f"{sub_root}: no notebook for any lab of the course "
                           f"({', '.join(lab.name for lab in course_labs)})")
    subs = [s for s in subs if s.lab in handed]
    lab_by_name = {lab.name: lab for lab in labs}
    counts = {lab.name: sum(s.lab == lab.name and s.path is not None for s in subs)
              for lab in labs}
    scope = "grading " + ", ".join(f"{n} ({counts[n]} submissions)" for n in counts)
    left_out = [lab.name for lab in course_labs if lab.name not in handed]
    if left_out:
        scope += f"; no submissions for {', '.join(left_out)}: left out"

    workdir = Path(tempfile.mkdtemp(prefix="jerimun-grade-")).resolve()
    try:
        results: dict[tuple[str, str], list[tuple[str, int, str, str]]] = {}
        # per graded check: (feedback text, hidden) when it differs from the CSV's message
        student_view: dict[tuple[str, str, str], tuple[str, bool]] = {}
        notes: dict[tuple[str, str], list[str]] = {}
        jobs_list: list[tuple[Submission, Path, dict[str, Any], list[str]]] = []
        for n, sub in enumerate(subs):
            lab = lab_by_name[sub.lab]
            key = (sub.student, sub.lab)
            notes[key] = list(sub.notes)
            if sub.path is None:
                results[key] = [(c.id, 0, "missing", "no notebook handed in") for c in lab.checks]
                continue
            try:
                answers, extra = read_answers(sub.path, lab)
            except Unreadable as exc:
                results[key] = [(c.id, 0, "corrupt", _clean(str(exc))) for c in lab.checks]
                continue
            notes[key] += extra
            nb, findings = splice(lab, answers, output_limit=output_limit)
            folder = workdir / f"{n:05d}"
            folder.mkdir()
            path = folder / f"{sub.lab}.ipynb"
            write_spliced(nb, path)
            if keep:
                kept = Path(keep) / folder.name / path.name
                kept.parent.mkdir(parents=True, exist_ok=True)
                kept.write_text(json.dumps(nb, indent=1), encoding="utf-8")
            jobs_list.append((sub, path, nb, findings))
        records, problem = ({}, "")
        if jobs_list:
            records, problem = run_batch(
                [p for _, p, _, _ in jobs_list], jobs=jobs, timeout=timeout, workdir=workdir,
                budget=_budget([nb for _, _, nb, _ in jobs_list], timeout, jobs))
        for sub, path, nb, findings in jobs_list:
            lab = lab_by_name[sub.lab]
            key = (sub.student, sub.lab)
            parts = _interpret(lab, nb, records.get(str(path.resolve()), []), timeout=timeout,
                               problem=problem, repairs=_repairs(path.parent))
            got = []
            for cid, pts, st, base, answer, fixed in parts:
                hidden = base.startswith(HIDDEN)
                msg = _compose(base, answer, fixed)
                told = _compose(
                    "a hidden test of this check failed (its details are not shown)" if hidden
                    else _student_safe(base),
                    (answer[0], _student_safe(answer[1])) if answer else None, fixed)
                if findings and not allow_flagged:
                    shown = "; ".join(findings[:3]) + ("; …" if len(findings) > 3 else "")
                    flag = f"not auto-graded, review by hand: {shown} (run-time result: {st}"
                    msg = flag + (f": {msg})" if msg else ")")
                    told = flag + (f": {told})" if told else ")")
                    pts, st = 0, "flagged"
                got.append((cid, pts, st, _clean(msg, workdir, 800)))
                student_view[(*key, cid)] = (_clean(told, workdir, 800), hidden)
            results[key] = got
        if keep:
            shutil.copy2(workdir / "pytest.log", Path(keep) / "pytest.log")
    finally:
        shutil.rmtree(workdir, ignore_errors=True)

    rows = []
    for (student, lab_name), checks in results.items():
        lab = lab_by_name[lab_name]
        extra = "; ".join(_clean(n) for n in notes.get((student, lab_name), []))
        for cid, pts, status, message in checks:
            max_points = next(c.points for c in lab.checks if c.id == cid)
            told, hidden = student_view.get((student, lab_name, cid), (message, False))
            if extra:
                message = f"{message}; {extra}" if message else extra
                told = f"{told}; {extra}" if told else extra
            rows.append(Row(student, lab_name, cid, pts, max_points, status, message,
                            feedback=told, hidden=hidden))
    order = {(lab.name, c.id): i for lab in labs for i, c in enumerate(lab.checks)}
    rows.sort(key=lambda r: (r.student, r.lab, order[(r.lab, r.check)]))
    rows, reviews = add_manual_rows(rows, labs, subs, scores,  # written answers, graded by hand
                                    Path(review) if review else out.parent / "review")
    students = sorted({s.student for s in subs})
    report = GradeReport(rows=rows, labs=[lab.name for lab in labs], students=students,
                         warnings=warnings, notebooks=len(jobs_list), scope=scope,
                         skipped=[w for w in warnings if w.endswith("skipped")])
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, "w", newline="", encoding="utf-8") as fh:
        write_grades(fh, rows)
    with open(totals, "w", newline="", encoding="utf-8") as fh:
        write_totals(fh, rows, report.labs, students)
    report.files = [out, totals, *write_feedback(feedback, rows, labs)]
    report.reviews = reviews
    report.seconds = time.monotonic() - started
    return report


def write_grades(fh: IO[str], rows: Iterable[Row]) -> None:
    """``grades.csv``: a header and one row per student x lab x check, in the given order."""
    writer = csv.writer(fh, lineterminator="\n")
    writer.writerow(COLUMNS)
    for r in rows:
        writer.writerow([r.student, r.lab, r.check, r.points, r.max_points, r.status, r.message])


def write_totals(fh: IO[str], rows: Iterable[Row], labs: list[str],
                 students: list[str] | None = None) -> None:
    """``totals.csv`` for a gradebook: one row per student, one column of points per lab."""
    rows = list(rows)
    students = students or sorted({r.student for r in rows})
    writer = csv.writer(fh, lineterminator="\n")
    writer.writerow(["student", *labs, "total"])
    for s in students:
        per_lab = [sum(r.points for r in rows if r.student == s and r.lab == lab) for lab in labs]
        writer.writerow([s, *per_lab, sum(per_lab)])


_SAFE = re.compile(r"[^A-Za-z0-9._-]+")


def write_feedback(folder: Path, rows: list[Row], labs: list[Lab]) -> list[Path]:
    """One Markdown file per student and lab: score, what passed, what failed and why.

    Messages of hidden tests are withheld (only that a hidden test failed is said), what
    student code raised is cut to its type and 80 characters (it may have recorded a hidden
    test's inputs), and no check's code is ever shown.
    """
    written = []
    groups: dict[tuple[str, str], list[Row]] = {}
    for r in rows:
        groups.setdefault((r.student, r.lab), []).append(r)
    for (student, lab), items in groups.items():
        got = sum(r.points for r in items)
        most = sum(r.max_points for r in items)
        lines = [f"# {lab}: feedback for {student}", "", f"**Score: {got} / {most}**", "",
                 "| check | points | result |", "|---|---|---|"]
        details = []
        for r in items:
            lines.append(f"| {r.check} | {r.points} / {r.max_points} | {r.status} |")
            if r.status == "passed":
                continue
            message = r.feedback
            if message is None:  # a row built by hand: judge from the instructor's message
                message = _student_safe(r.message)
            if HIDDEN in message or (r.hidden and r.feedback is None):
                message = "a hidden test of this check failed (its details are not shown)"
            details.append(f"- **{r.check}** ({r.status}): {message}")
        if details:
            lines += ["", "## What to look at", "", *details]
        else:
            lines += ["", "Every check passed."]
        path = folder / _SAFE.sub("_", student) / f"{_SAFE.sub('_', lab)}.md"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("\n".join(lines) + "\n", encoding="utf-8")
        written.append(path)
    return written
