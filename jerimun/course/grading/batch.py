"""Grade a class: every student's answers, run against the instructor's own checks.

nbval compares a notebook with the outputs stored in that same file, so a student's saved file
would be graded against itself. :func:`grade` trusts nothing in a submission except the source
of its answer cells, found by the stable ids the release wrote:

1. each submission's answer cells are spliced into the instructor's solution notebook (a deleted
   answer gets the released stub, added cells are ignored, the stored outputs, kernelspec and
   check cells of the submission are never read);
2. the spliced notebooks run under ``pytest --nbval-lax --nbval-current-env`` with a per-cell
   timeout, each in its own kernel, several at a time;
3. in the kernel, :mod:`jerimun.course.grading.kernel_guard` restores trusted state before every
   instructor cell and certifies each check that ran to its end with a fresh nonce, which nbval
   compares with the reference the grader stored; a check earns its points only then;
4. results are mapped back through the course's cell ids (never nbval's "Cell N" names) into
   ``grades.csv`` (one row per student x lab x check), ``totals.csv`` (one row per student, one
   column per lab) and one feedback file per student and lab.

The parts: :mod:`~jerimun.course.grading.submissions` (1), :mod:`~jerimun.course.grading.runner` and
:mod:`~jerimun.course.grading.sandbox` (2, or :mod:`~jerimun.course.grading.distributed` on dask
workers), :mod:`~jerimun.course.grading.kernel_guard` (3), :mod:`~jerimun.course.grading.results`
(4), with :mod:`~jerimun.course.grading.journal` and :mod:`~jerimun.course.grading.progress` for
long runs.

>>> from jerimun.grading.batch import grade
>>> grade("no-such-folder", "solutions/")
Traceback (most recent call last):
jerimun.errors.InvalidInput: no-such-folder: no such folder of submissions
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import IO, Any

from jerimun.course.grading import lms
from jerimun.course.grading.course import Lab, load_course
from jerimun.course.grading.course_file import add_late_rows, find_course_file
from jerimun.course.grading.distributed import SchedulerLost, parse_scheduler, run_distributed
from jerimun.course.grading.gradebook import read_grades, write_gradebook
from jerimun.course.grading.journal import Journal, job_key
from jerimun.course.grading.kernel_guard import NOTES
from jerimun.course.grading.lms import CLASH, unpack
from jerimun.course.grading.manual import add_manual_rows, read_scores
from jerimun.course.grading.outside import charged, name_notes, splice_outside
from jerimun.course.grading.progress import Progress
from jerimun.course.grading.recording import recording_rows
from jerimun.course.grading.regrade import merge_reviews, merge_rows, remove_stale_feedback, select
from jerimun.course.grading.results import (
    _PROPERTY,
    _SAFE,
    HIDDEN,
    RUNNING,
    GradeReport,
    Row,
    _clean,
    _compose,
    _interpret,
    _student_safe,
    student_folder,
    student_folders,
    write_outputs,
)
from jerimun.course.grading.sandbox import (
    MODES,
    SANDBOX_NOTE,
    Limits,
    Sandbox,
    describe,
    describe_limits,
)
from jerimun.course.grading.scratch import make_scratch, sweep_scratch
from jerimun.course.grading.submissions import (
    Submission,
    Unreadable,
    discover,
    read_answers,
    splice,
    write_spliced,
)
from jerimun.errors import InvalidInput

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
         limits: Limits | None, events: list[str] | None = None,
         output_cap: int | None = None) -> tuple[dict[str, dict[str, Any]], str, int]:
    """Run what the journal does not hold; ``(results by job key, why it stopped, resumed)``.

    Each result (``records``, ``problem``, ``repairs``, ``notes``) is journaled as it arrives.
    """
    from jerimun.course.grading.runner import run_batch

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
                               "output_cap": output_cap,
                               "seed": os.environ.get("JERIMUN_CHECK_SEED")})
                        for job in todo]
            try:
                said = run_distributed(payloads, scheduler, on_result=arrived)
            except SchedulerLost as exc:
                interrupted = str(exc)
                said = getattr(exc, "events", [])
            if events is not None:
                events += said or []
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
                on_done=done, output_cap=output_cap)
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


def write_alike(review: Path, labs: list[Lab], answers: dict[tuple[str, str], dict[str, str]]
                ) -> list[Path]:
    """``review/<lab>-alike.md``: per answer cell, students whose code is the same or nearly
    (:mod:`jerimun.course.grading.similar`), the released stub and the solution itself set aside."""
    from jerimun.course.grading.course import cell_source
    from jerimun.course.grading.similar import normal_code, similar_groups

    written = []
    for lab in labs:
        solution = {c["metadata"]["jerimun"]["id"]: cell_source(c) for c in lab.nb["cells"]}
        lines = [f"# {lab.name}: code answers alike across students, for a look", "",
                 "Compared without comments, blank lines or spacing; the released stub and the "
                 "solution's own code are left out. Alike is not copied: read them.", ""]
        found = False
        for cid in lab.answers:
            groups = similar_groups(answers.get((lab.name, cid), {}), normal_code,
                                    ignore=(lab.blank[cid], _solved(solution.get(cid, ""))))
            if groups:
                found = True
                lines += [f"## {cid}", "", *(f"- {', '.join(g.students)}: {g.how}"
                                             for g in groups), ""]
        path = review / f"{lab.name}-alike.md"
        if found:
            review.mkdir(parents=True, exist_ok=True)
            path.write_text("\n".join(lines), encoding="utf-8")
            written.append(path)
        elif path.is_file():
            path.unlink()  # an earlier run's list
    return written


def _solved(source: str) -> str:
    """An answer cell of the solution as a student who solved it would hand it in."""
    return "\n".join(line for line in source.splitlines() if "### " not in line)


def _old_labs(totals: Path, labs: list[str]) -> list[str]:
    """The labs of the class's totals.csv, with ``labs`` added at the end if new."""
    try:
        with open(totals, newline="", encoding="utf-8") as fh:
            header = next(csv.reader(fh))
    except (OSError, StopIteration, csv.Error):
        return labs
    old = [h for h in header[1:-1]]
    return old + [lab for lab in labs if lab not in old]


def _budget(nbs: list[dict[str, Any]], timeout: float, jobs: int) -> float:
    cells = sum(len(nb["cells"]) for nb in nbs)
    return (cells * (timeout + 6.0) + 20.0 * len(nbs)) / max(1, jobs) + 120.0


def grade(submissions: str | Path, course: str | Path, out: str | Path = "grades.csv", *,
          jobs: int | None = None, timeout: float = 30.0, totals: str | Path | None = None,
          feedback: str | Path | None = None, allow_flagged: bool = False,
          output_limit: int = 1_000_000, keep: str | Path | None = None,
          sandbox: str = "bwrap", limits: Limits | None = None, scheduler: str | None = None,
          resume: bool = False, progress: IO[str] | None = None,
          manual: Any = None, review: str | Path | None = None,
          course_file: str | Path | None = None, gradebook: str | None = None,
          student: str | None = None, lab: str | None = None,
          output_cap: int | None = None, verdict: str = "checker", seed: int | None = None,
          _times: dict[Path, Any] | None = None) -> GradeReport:
    """Grade every submission in ``submissions`` (a folder, or an LMS's download zip) against
    the solution notebooks in ``course``.

    Writes ``out`` (grades.csv), ``totals`` (default: ``totals.csv`` beside it) and ``feedback``
    (default: ``feedback/`` beside it, ``<student>/<lab>.md``). ``keep``: a folder to keep the
    spliced notebooks in (they are otherwise deleted). ``sandbox``: ``"bwrap"`` (each kernel in
    a :mod:`~jerimun.course.grading.sandbox`, with ``limits``; refused with advice where it cannot
    run) or ``"none"``. ``scheduler``: a dask scheduler's address or ``local:N`` to grade on dask
    workers (:mod:`~jerimun.course.grading.distributed`) instead of ``jobs`` local processes.
    ``resume``: reuse the results a stopped run wrote to ``<out>.journal.jsonl``.
    ``progress``: a stream for progress (a bar on a terminal, lines otherwise), or None.
    ``manual``: score CSV(s) for the written answers, ``review``: where their review files go
    (default: ``review/`` beside ``out``); see :mod:`jerimun.course.grading.manual`.
    ``gradebook``: ``"canvas"`` or ``"moodle"``: also write ``gradebook-<format>.csv`` beside
    ``out``, for the LMS's grade import (:mod:`jerimun.course.grading.gradebook`).
    ``student``, ``lab``: regrade only that student (name in any case, or LMS user id) and/or
    lab, and update the class's files beside ``out`` in place
    (:mod:`jerimun.course.grading.regrade`); a ``submissions`` folder that is one student's own (it
    holds the lab notebooks) does the same. ``course_file``: the course's ``course.toml`` (default:
    beside the solutions, if there): due dates and the late rule, the roster, hand-grading precision
    (:mod:`jerimun.course.grading.course_file`).
    ``output_cap``: bytes of output one cell may keep on the grader's side (default
    :data:`~jerimun.course.grading.cell_limits.OUTPUT_CAP`, 2 MB; past it the cell's output is cut).
    ``verdict``: ``"checker"`` (each check runs in a trusted process outside the kernel, which
    gives the verdict: :mod:`~jerimun.course.grading.checker`) or ``"kernel"`` (the previous grader:
    the check runs in the kernel and certifies itself with a nonce; kept as the benchmark's
    baseline). ``seed``: what the checks' random draws start from (``JERIMUN_CHECK_SEED``;
    None: one drawn from the course's notebooks, so the same course grades the same way),
    written in every row so a regrade with it is identical.

    Every submission is read defensively (:mod:`~jerimun.course.grading.reading`): whatever one file
    is or holds, it becomes that student's ``corrupt`` rows with the reason, never a stopped run.
    A lab that fewer than half of the students handed in is graded for those who did; the others
    get no row for it (an empty cell in totals.csv), and ``report.scope`` says so.

    Returns the :class:`GradeReport`. A run stopped by a lost scheduler writes no grades, totals
    or feedback (it does not have every row): the journal keeps what finished, for ``--resume``,
    and ``report.interrupted`` says why.
    """

    sub_root = Path(submissions)
    only_lab = lab  # (the name ``lab`` is the loops' below)
    if sub_root.is_file() and sub_root.suffix.lower() == ".zip":  # the LMS's download as it is
        unzipped = Path(tempfile.mkdtemp(prefix="jerimun-unzip-"))
        try:
            times = unpack(sub_root, unzipped)
            return grade(unzipped, course, out, jobs=jobs, timeout=timeout, totals=totals,
                         feedback=feedback, allow_flagged=allow_flagged,
                         output_limit=output_limit, keep=keep, sandbox=sandbox, limits=limits,
                         scheduler=scheduler, resume=resume, progress=progress, manual=manual,
                         review=review, course_file=course_file, gradebook=gradebook,
                         student=student, lab=lab, output_cap=output_cap, verdict=verdict,
                         seed=seed, _times=times)
        finally:
            shutil.rmtree(unzipped, ignore_errors=True)
    started = time.monotonic()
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
    course_file = find_course_file(course, course_file)  # due dates, the late rule, the roster
    if gradebook is not None and course_file.roster is None:  # before grading, not after
        write_gradebook([], course_file, gradebook, Path(os.devnull))
    if student is None and any(lms.lab_of_file(p.name, [lab.name for lab in course_labs])
                               for p in sub_root.glob("*.ipynb")):
        # one student's own folder (submissions/diego): regrade diego among the class
        student, sub_root = lms.parse_folder(sub_root.resolve().name)[0], sub_root.resolve().parent
    if seed is None:  # the course's own: the same course and submissions give the same files
        import hashlib

        digest = hashlib.sha256(json.dumps([lab.nb for lab in course_labs],
                                           sort_keys=True).encode()).digest()
        seed = int.from_bytes(digest[:4], "big")
    # a bad score sheet stops the run before grading
    scores = read_scores(manual, course_labs, course_file.precision)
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
    names = [lab.name for lab in course_labs]
    subs, warnings = discover(sub_root, names, exclude=own, times=_times)
    regrading = student is not None or only_lab is not None
    if course_file.roster is not None and not regrading:  # who handed nothing in gets 0
        absent = course_file.roster.absent(subs)
        subs += [Submission(e.name, name, None, user_id=e.id) for e in absent for name in names]
        if absent:
            warnings.append(f"{len(absent)} student(s) of the roster handed nothing in here: "
                            + ", ".join(e.name for e in absent[:10])
                            + (", …" if len(absent) > 10 else "") + " (missing rows, 0 points)")
    student_folders(s.student for s in subs)  # two names sharing a folder stop the run here
    if regrading:
        subs = select(subs, student, only_lab)
        warnings = [w for w in warnings if not w.endswith("skipped")]  # others' files: not now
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
    class_size = len({s.student for s in subs})
    # a lab only a few handed in (fewer than half the class): graded for them, and the others
    # get no row for it (an empty cell in totals.csv), never a column of zeros
    few = [name for name, n in counts.items() if 2 * n < class_size]
    subs = [s for s in subs if s.path is not None or s.lab not in few]
    scope = "grading " + ", ".join(f"{n} ({counts[n]} submissions)" for n in counts)
    left_out = [lab.name for lab in course_labs if lab.name not in handed]
    if left_out:
        scope += f"; no submissions for {', '.join(left_out)}: left out"
    if few:
        scope += "; " + ", ".join(few) + f" handed in by fewer than half of the {class_size} " \
                 "students: graded for them only (no row, an empty cell in totals.csv, for " \
                 "the others)"

    swept = sweep_scratch()  # a killed run's scratch (hidden checks included) goes now
    workdir, lock = make_scratch()
    journal = Journal(Journal.beside(out), workdir)
    interrupted = ""
    events: list[str] = []
    unread: set[tuple[str, str]] = set()
    if swept:
        events.append(f"removed {swept} scratch folder(s) a killed grading run left behind")
    try:
        results: dict[tuple[str, str], list[tuple[str, int | float, str, str]]] = {}
        # per graded check: (feedback text, hidden) when it differs from the CSV's message
        student_view: dict[tuple[str, str, str], tuple[str, bool]] = {}
        notes: dict[tuple[str, str], list[str]] = {}
        jobs_list: list[_Job] = []
        code_answers: dict[tuple[str, str], dict[str, str]] = {}  # for the alike list
        settings = {"timeout": timeout, "output_limit": output_limit, "sandbox": sandbox,
                    "limits": asdict(lims) if lims else None, "verdict": verdict,
                    "seed": seed, **({"output_cap": output_cap} if output_cap else {})}
        touched: dict[str, dict[str, list[str]]] = {}  # per check, the findings it is charged
        renamed: dict[str, dict[str, list[str]]] = {}  # what the checks took from the lab
        for n, sub in enumerate(subs):
            lab = lab_by_name[sub.lab]
            key = (sub.student, sub.lab)
            notes[key] = list(sub.notes)
            if sub.path is None:
                results[key] = [(c.id, 0, "missing", "no notebook handed in") for c in lab.checks]
                continue
            try:  # whatever one file does, it is that student's corrupt row, never a stopped run
                if sub.refused:
                    raise Unreadable(sub.refused)
                answers, extra = read_answers(sub.path, lab, root=sub_root)
                if verdict == "checker":
                    nb, findings = splice_outside(lab, answers, output_limit=output_limit)
                    touched[f"{n:05d}"] = charged(lab, answers, findings)
                    renamed[f"{n:05d}"] = name_notes(lab, answers)
                else:
                    nb, findings = splice(lab, answers, output_limit=output_limit)
                job_id = job_key(sub.student, sub.lab, answers, lab.nb, settings)
            except Unreadable as exc:
                unread.add(key)
                results[key] = [(c.id, 0, "corrupt", _clean(str(exc))) for c in lab.checks]
                continue
            except Exception as exc:  # noqa: BLE001 (a reader's bug must not stop the class)
                unread.add(key)
                why = _clean(f"not graded: reading it failed ({type(exc).__name__}: {exc})")
                results[key] = [(c.id, 0, "corrupt", why) for c in lab.checks]
                continue
            notes[key] += extra
            for cid, source in answers.items():
                code_answers.setdefault((sub.lab, cid), {})[sub.student] = source
            folder = workdir / f"{n:05d}"
            path = folder / f"{sub.lab}.ipynb"
            if keep:
                kept = Path(keep) / folder.name / path.name
                kept.parent.mkdir(parents=True, exist_ok=True)
                kept.write_text(json.dumps(nb, indent=1), encoding="utf-8")
            jobs_list.append(_Job(sub, path, nb, findings, job_id))
        previous_seed = os.environ.get("JERIMUN_CHECK_SEED")
        os.environ["JERIMUN_CHECK_SEED"] = str(seed)  # the runs' environment: the checkers'
        try:
            outcome, interrupted, resumed = _run(
                jobs_list, journal, workdir, resume=resume, jobs=jobs, timeout=timeout, box=box,
                scheduler=scheduler, progress=progress, limits=lims, events=events,
                output_cap=output_cap)
        finally:
            if previous_seed is None:
                os.environ.pop("JERIMUN_CHECK_SEED", None)
            else:
                os.environ["JERIMUN_CHECK_SEED"] = previous_seed
        if interrupted:  # no totals or feedback for rows it does not have: the journal has them
            report = GradeReport(rows=[], labs=[lab.name for lab in labs],
                                 students=sorted({s.student for s in subs}), warnings=warnings,
                                 notebooks=len(jobs_list), scope=scope, events=events)
            report.interrupted = interrupted
            report.resumed = resumed
            report.seconds = time.monotonic() - started
            report.files = [journal.path]
            return report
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
        peak = _grader_peak(workdir)
    finally:
        shutil.rmtree(workdir, ignore_errors=True)
        lock.close()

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
    review = Path(review) if review else out.parent / "review"
    if regrading:  # scores of the others are the class's, already in its files
        mine = {lms.fold(s.student) for s in subs}
        # this student's points already in the class's review sheets stay, unless given anew
        sheets = [review / f"{lab.name}.csv" for lab in labs
                  if (review / f"{lab.name}.csv").is_file()]
        kept = read_scores(sheets, course_labs, course_file.precision) if sheets else {}
        scores = {k: v for k, v in {**kept, **scores}.items() if lms.fold(k[0]) in mine}
    rows += recording_rows(subs, lab_by_name)  # lab 7's recording: grading/recording.py
    fresh = Path(tempfile.mkdtemp(prefix="jerimun-review-")) if regrading else review
    rows, reviews = add_manual_rows(rows, labs, subs, scores, fresh,  # graded by hand
                                    root=sub_root, unread=unread)
    rows = add_late_rows(rows, subs, course_file)  # a late lab's deduction, a row of its own
    students = sorted({s.student for s in subs})
    lab_names = [lab.name for lab in labs]
    new_rows = rows
    if regrading:  # the class's files, with only these students' rows replaced
        keys = {(s.student, s.lab) for s in subs}
        old = read_grades(out) if out.is_file() else []
        rows = merge_rows(old, rows, keys)
        students = sorted({r.student for r in rows} | set(students))
        lab_names = _old_labs(totals, lab_names)
        reviews = merge_reviews(review, fresh, labs, keys)
        shutil.rmtree(fresh, ignore_errors=True)
        for key in keys:  # the regraded lab's old feedback file goes, a new one is written
            (feedback / student_folder(key[0]) / f"{_SAFE.sub('_', key[1])}.md").unlink(
                missing_ok=True)
    report = GradeReport(rows=rows, labs=lab_names, students=students,
                         warnings=warnings, notebooks=len(jobs_list), scope=scope,
                         skipped=[w for w in warnings if w.endswith("skipped")],
                         clashes=[w for w in warnings if CLASH in w],
                         sandbox=describe(box) if not (remote and lims) else
                         "each kernel sandboxed (bubblewrap) on the dask workers")
    if not regrading:  # code answers alike across the class, for a look
        reviews += write_alike(review, labs, code_answers)
    report.reviews = reviews
    report.events = events
    report.limits = describe_limits(box if box is not None else lims)
    report.grader_peak_mb = peak
    write_outputs(report, out, totals, feedback, labs, feedback_rows=new_rows)
    if not regrading:  # feedback folders of students an earlier run had and this one has not
        remove_stale_feedback(feedback, students)
    if gradebook is not None:  # the file the LMS imports (jerimun.grading.gradebook)
        book = out.with_name(f"gradebook-{gradebook}.csv")
        report.warnings += write_gradebook(rows, course_file, gradebook, book,
                                           {s.student: s.user_id for s in subs if s.user_id})
        report.gradebook = book
    from jerimun.course.i18n.feedback import (
        translate_feedback,  # a Portuguese lab's feedback in Portuguese
    )

    # only the files read as notebooks are read again (never a refused or corrupt one)
    translate_feedback(feedback, [s for s in subs if s.path is not None and not s.refused
                                  and (s.student, s.lab) not in unread], course,
                       student_folder=student_folder)
    report.seconds = time.monotonic() - started
    report.resumed = resumed
    journal.finish()
    return report


def _grader_peak(workdir: Path) -> float:
    """The largest resident memory any of the run's pytest processes reported, MB."""
    from jerimun.course.grading.runner import PEAK_SUFFIX

    peak = 0.0
    for path in workdir.glob("*" + PEAK_SUFFIX):
        try:
            peak = max(peak, float(path.read_text(encoding="utf-8")))
        except (OSError, ValueError):
            continue
    return peak
