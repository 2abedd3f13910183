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

The parts: :mod:`~jerimun.grading.submissions` (1), :mod:`~jerimun.grading.runner` and
:mod:`~jerimun.grading.sandbox` (2, or :mod:`~jerimun.grading.distributed` on dask workers),
:mod:`~jerimun.grading.kernel_guard` (3), :mod:`~jerimun.grading.results` (4), with
:mod:`~jerimun.grading.journal` and :mod:`~jerimun.grading.progress` for long runs.

>>> from jerimun.grading.batch import grade
>>> grade("no-such-folder", "solutions/")
Traceback (most recent call last):
jerimun.errors.InvalidInput: no-such-folder: no such folder of submissions
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import IO, Any

from ..errors import InvalidInput
from .course import Lab, load_course
from .distributed import SchedulerLost, parse_scheduler, run_distributed
from .journal import Journal, job_key
from .kernel_guard import NOTES
from .manual import add_manual_rows, read_scores
from .outside import charged, name_notes, splice_outside
from .progress import Progress
from .results import (
    _PROPERTY,
    HIDDEN,
    RUNNING,
    GradeReport,
    Row,
    _clean,
    _compose,
    _interpret,
    _student_safe,
    write_outputs,
)
from .sandbox import MODES, SANDBOX_NOTE, Limits, Sandbox, describe
from .submissions import Submission, Unreadable, discover, read_answers, splice, write_spliced

__all__ = ["VERDICTS", "grade"]

#: where a check's verdict is given: a trusted process outside the kernel, or (the previous
#: grader, the benchmark's baseline) the kernel itself
VERDICTS = ("checker", "kernel")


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
            elif rec.get("when") == "timeout":  # what the cell was running when interrupted
                found.setdefault(f"{rec['cell']}{RUNNING}", []).append(str(rec["running"]))
        except (ValueError, KeyError, TypeError, AttributeError):
            continue
    return found


def _cpu_limit(labs: list[Lab], timeout: float) -> int:
    """CPU seconds a kernel may use: every cell of the longest lab at its full timeout, + 60."""
    cells = max(sum(c["cell_type"] == "code" for c in lab.nb["cells"]) for lab in labs)
    return int((cells + 1) * timeout) + 60


def _sandbox_notes(folder: Path) -> list[str]:
    """What the sandbox stopped that the rows would not otherwise say (processes left running)."""
    try:
        left = int(json.loads((folder / SANDBOX_NOTE).read_text(encoding="utf-8"))["left"])
    except (OSError, ValueError, KeyError, TypeError):
        return []
    if left <= 0:
        return []
    return [f"the sandbox stopped {left} process(es) the answers left running"]


@dataclass
class _Job:
    """One notebook to run: whose, where its spliced copy goes, and its journal key."""

    sub: Submission
    path: Path
    nb: dict[str, Any]
    findings: list[str]
    key: str


def _run(jobs_list: list[_Job], journal: Journal, workdir: Path, *, resume: bool, jobs: int,
         timeout: float, box: Sandbox | None, scheduler: str | None, progress: IO[str] | None,
         limits: Limits | None) -> tuple[dict[str, dict[str, Any]], str, int]:
    """Run what the journal does not hold; ``(results by job key, why it stopped, resumed)``.

    Each result (``records``, ``problem``, ``repairs``, ``notes``) is journaled as it arrives.
    """
    from .runner import run_batch

    outcome: dict[str, dict[str, Any]] = {}
    prior = journal.load() if resume else {}
    journal.start(resume)
    todo = []
    for job in jobs_list:
        if job.key in prior and job.key not in outcome:
            outcome[job.key] = prior[job.key]
        else:
            todo.append(job)
    resumed = len(jobs_list) - len(todo)
    if progress is not None and resume:
        print(f"resuming: {resumed} of {len(jobs_list)} notebooks taken from {journal.path.name}, "
              f"{len(todo)} to grade", file=progress, flush=True)
    bar = Progress(len(jobs_list), done=resumed, stream=progress) if progress else None

    def arrived(job: _Job, result: dict[str, Any]) -> None:
        if job.key in outcome:
            return  # never counted twice
        outcome[job.key] = result
        journal.append(job.key, result)
        if bar is not None:
            bar.update()

    interrupted = ""
    try:
        if todo and scheduler:
            payloads = [(job, {"nb": job.nb, "lab": job.sub.lab, "folder": job.path.parent.name,
                               "workdir": str(workdir), "timeout": timeout,
                               "sandbox": "bwrap" if limits else "none",
                               "limits": asdict(limits) if limits else None,
                               "seed": os.environ.get("JERIMUN_CHECK_SEED")})
                        for job in todo]
            try:
                run_distributed(payloads, scheduler, on_result=arrived)
            except SchedulerLost as exc:
                interrupted = str(exc)
        elif todo:
            by_path = {str(job.path.resolve()): job for job in todo}
            for job in todo:
                job.path.parent.mkdir()
                write_spliced(job.nb, job.path)

            def done(path: Path, records: list[dict[str, Any]]) -> None:
                folder = path.parent
                arrived(by_path[str(path.resolve())], {
                    "records": records, "problem": "", "repairs": _repairs(folder),
                    "notes": _sandbox_notes(folder)})

            records, problem = run_batch(
                [job.path for job in todo], jobs=jobs, timeout=timeout, workdir=workdir,
                budget=_budget([job.nb for job in todo], timeout, jobs), sandbox=box,
                on_done=done)
            for job in todo:  # a run stopped by its budget: what it has, and why
                if job.key not in outcome:
                    folder = job.path.parent
                    outcome[job.key] = {"records": records.get(str(job.path.resolve()), []),
                                        "problem": problem, "repairs": _repairs(folder),
                                        "notes": _sandbox_notes(folder)}
    finally:
        if bar is not None:
            bar.close()
    return outcome, interrupted, resumed


def _budget(nbs: list[dict[str, Any]], timeout: float, jobs: int) -> float:
    cells = sum(len(nb["cells"]) for nb in nbs)
    return (cells * (timeout + 6.0) + 20.0 * len(nbs)) / max(1, jobs) + 120.0


def grade(submissions: str | Path, course: str | Path, out: str | Path = "grades.csv", *,
          jobs: int | None = None, timeout: float = 30.0, totals: str | Path | None = None,
          feedback: str | Path | None = None, allow_flagged: bool = False,
          output_limit: int = 1_000_000, keep: str | Path | None = None,
          sandbox: str = "bwrap", limits: Limits | None = None, scheduler: str | None = None,
          resume: bool = False, progress: IO[str] | None = None,
          manual: Any = None, review: str | Path | None = None, verdict: str = "checker",
          seed: int | None = None) -> GradeReport:
    """Grade every submission in ``submissions`` against the solution notebooks in ``course``.

    Writes ``out`` (grades.csv), ``totals`` (default: ``totals.csv`` beside it) and ``feedback``
    (default: ``feedback/`` beside it, ``<student>/<lab>.md``). ``keep``: a folder to keep the
    spliced notebooks in (they are otherwise deleted). ``sandbox``: ``"bwrap"`` (each kernel in
    a :mod:`~jerimun.grading.sandbox`, with ``limits``; refused with advice where it cannot run)
    or ``"none"``. ``scheduler``: a dask scheduler's address or ``local:N`` to grade on dask
    workers (:mod:`~jerimun.grading.distributed`) instead of ``jobs`` local processes.
    ``resume``: reuse the results a stopped run wrote to ``<out>.journal.jsonl``.
    ``progress``: a stream for progress (a bar on a terminal, lines otherwise), or None.
    ``manual``: score CSV(s) for the written answers, ``review``: where their review files go
    (default: ``review/`` beside ``out``); see :mod:`jerimun.grading.manual`.
    ``verdict``: ``"checker"`` (each check runs in a trusted process outside the kernel, which
    gives the verdict: :mod:`~jerimun.grading.checker`) or ``"kernel"`` (the previous grader:
    the check runs in the kernel and certifies itself with a nonce; kept as the benchmark's
    baseline). ``seed``: what the checks' random draws start from (``JERIMUN_CHECK_SEED``;
    None: one drawn from the course's notebooks, so the same course grades the same way),
    written in every row so a regrade with it is identical.
    Returns the :class:`GradeReport`; a run stopped by a lost scheduler still writes every file
    (the notebooks not graded get ``error`` rows) and says so in ``report.interrupted``.
    """

    started = time.monotonic()
    sub_root = Path(submissions)
    if not sub_root.is_dir():
        raise InvalidInput(f"{sub_root}: no such folder of submissions")
    if timeout <= 0:
        raise InvalidInput(f"timeout {timeout!r} s: a positive number of seconds is allowed")
    jobs = (os.cpu_count() or 1) if jobs is None else jobs
    if jobs < 1:
        raise InvalidInput(f"jobs {jobs!r}: a positive number is allowed")
    if sandbox not in MODES:
        raise InvalidInput(f"sandbox {sandbox!r}: one of {', '.join(MODES)} is allowed")
    if scheduler is not None:
        parse_scheduler(scheduler)
    if verdict not in VERDICTS:
        raise InvalidInput(f"verdict {verdict!r}: one of {', '.join(VERDICTS)} is allowed")
    course_labs = load_course(course)
    if seed is None:  # the course's own: the same course and submissions give the same files
        import hashlib

        digest = hashlib.sha256(json.dumps([lab.nb for lab in course_labs],
                                           sort_keys=True).encode()).digest()
        seed = int.from_bytes(digest[:4], "big")
    scores = read_scores(manual, course_labs)  # a bad score sheet stops the run before grading
    out = Path(out)
    totals = Path(totals) if totals else out.with_name("totals.csv")
    feedback = Path(feedback) if feedback else out.parent / "feedback"
    own = [out, totals, feedback, *([keep] if keep else [])]
    box = None
    lims = None
    remote = scheduler is not None and parse_scheduler(scheduler)[0] == "address"
    if sandbox == "bwrap":
        lims = limits or Limits(cpu_seconds=_cpu_limit(course_labs, timeout))
        if not remote:  # before any work: a machine without it is told at once
            box = Sandbox.plan([course, sub_root, out.parent, totals.parent, feedback,
                                *([keep] if keep else [])], lims)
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
    journal = Journal(Journal.beside(out), workdir)
    interrupted = ""
    try:
        results: dict[tuple[str, str], list[tuple[str, int | float, str, str]]] = {}
        # per graded check: (feedback text, hidden) when it differs from the CSV's message
        student_view: dict[tuple[str, str, str], tuple[str, bool]] = {}
        notes: dict[tuple[str, str], list[str]] = {}
        jobs_list: list[_Job] = []
        settings = {"timeout": timeout, "output_limit": output_limit, "sandbox": sandbox,
                    "limits": asdict(lims) if lims else None, "verdict": verdict,
                    "seed": seed}
        touched: dict[str, dict[str, list[str]]] = {}  # per check, the findings it is charged
        renamed: dict[str, dict[str, list[str]]] = {}  # what the checks took from the lab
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
            if verdict == "checker":
                nb, findings = splice_outside(lab, answers, output_limit=output_limit)
                touched[f"{n:05d}"] = charged(lab, answers, findings)
                renamed[f"{n:05d}"] = name_notes(lab, answers)
            else:
                nb, findings = splice(lab, answers, output_limit=output_limit)
            folder = workdir / f"{n:05d}"
            path = folder / f"{sub.lab}.ipynb"
            if keep:
                kept = Path(keep) / folder.name / path.name
                kept.parent.mkdir(parents=True, exist_ok=True)
                kept.write_text(json.dumps(nb, indent=1), encoding="utf-8")
            jobs_list.append(_Job(sub, path, nb, findings,
                                  job_key(sub.student, sub.lab, answers, lab.nb, settings)))
        previous_seed = os.environ.get("JERIMUN_CHECK_SEED")
        os.environ["JERIMUN_CHECK_SEED"] = str(seed)  # the runs' environment: the checkers'
        try:
                outcome, interrupted, resumed = _run(
                jobs_list, journal, workdir, resume=resume, jobs=jobs,
                timeout=timeout, box=box, scheduler=scheduler,
                                        progress=progress, limits=lims)
        finally:
            if previous_seed is None:
                os.environ.pop("JERIMUN_CHECK_SEED", None)
            else:
                os.environ["JERIMUN_CHECK_SEED"] = previous_seed
        for job in jobs_list:
            sub, path, nb, findings = job.sub, job.path, job.nb, job.findings
            lab = lab_by_name[sub.lab]
            key = (sub.student, sub.lab)
            done = outcome.get(job.key) or {
                "records": [], "repairs": {}, "notes": [],
                "problem": f"not graded: {interrupted}; run again with --resume"}
            parts = _interpret(lab, nb, done["records"], timeout=timeout,
                               problem=done["problem"], repairs=done["repairs"])
            notes[key] += done["notes"]
            got = []
            for cid, pts, st, base, answer, fixed in parts:
                hidden = base.startswith(HIDDEN)
                msg = _compose(base, answer, fixed)
                prop = _PROPERTY.match(base) if hidden else None
                told = _compose(
                    ("a hidden test of this check failed"
                     + (f": {prop.group(1)}" if prop else "") + " (its details are not shown)")
                    if hidden else _student_safe(base),
                    (answer[0], _student_safe(answer[1])) if answer else None, fixed)
                said = renamed.get(job.path.parent.name, {}).get(cid)
                if said:
                    msg = "; ".join([msg, *said]) if msg else "; ".join(said)
                    told = "; ".join([told, *said]) if told else "; ".join(said)
                mine = findings
                if verdict == "checker":  # a flag costs the checks it touches, no others
                    mine = touched.get(job.path.parent.name, {}).get(cid, [])
                if mine and not allow_flagged:
                    shown = "; ".join(mine[:3]) + ("; …" if len(mine) > 3 else "")
                    flag = f"not auto-graded, review by hand: {shown} (run-time result: {st}"
                    msg = flag + (f": {msg})" if msg else ")")
                    told = flag + (f": {told})" if told else ")")
                    pts, st = 0, "flagged"
                got.append((cid, pts, st, _clean(msg, workdir, 800)))
                student_view[(*key, cid)] = (_clean(told, workdir, 800), hidden)
            results[key] = got
        if keep and (workdir / "pytest.log").exists():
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
                            feedback=told, hidden=hidden, seed=str(seed)))
    order = {(lab.name, c.id): i for lab in labs for i, c in enumerate(lab.checks)}
    rows.sort(key=lambda r: (r.student, r.lab, order[(r.lab, r.check)]))
    rows, reviews = add_manual_rows(rows, labs, subs, scores,  # written answers, graded by hand
                                    Path(review) if review else out.parent / "review")
    students = sorted({s.student for s in subs})
    report = GradeReport(rows=rows, labs=[lab.name for lab in labs], students=students,
                         warnings=warnings, notebooks=len(jobs_list), scope=scope,
                         skipped=[w for w in warnings if w.endswith("skipped")],
                         sandbox=describe(box) if not (remote and lims) else
                         "each kernel sandboxed (bubblewrap) on the dask workers")
    report.reviews = reviews
    write_outputs(report, out, totals, feedback, labs)
    from ..i18n_feedback import translate_feedback  # a Portuguese lab's feedback in Portuguese

    translate_feedback(feedback, subs, course)
    report.seconds = time.monotonic() - started
    report.resumed = resumed
    if interrupted:
        report.interrupted = interrupted
    else:
        journal.finish()
    return report
