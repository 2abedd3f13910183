"""Step 3, splice (and scan): each submission's answers put into the instructor's own solution
notebook, so a student's saved file is never graded against itself: a deleted answer gets the
released stub, added cells are ignored, the check cells are the instructor's.

Each answer is scanned statically on the way in (:mod:`~jerimun.course.grading.scan`, with the
lab's allow-list, :mod:`~jerimun.course.grading.allow`): a finding flags the checks it touches.
Where the work lives: :mod:`~jerimun.course.grading.outside` (``verdict="checker"``: the kernel
runs the answers, the checker the checks) and :func:`~jerimun.course.grading.submissions.splice`
(``verdict="kernel"``, the previous grader). Each notebook becomes a
:class:`~jerimun.course.grading.steps.run.Job` with its journal key, which changes with the
answers, the lab and every option that changes a mark.

>>> journal_settings(Settings(timeout=20, sandbox="none"))["timeout"]
20
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from jerimun.course.grading.journal import job_key
from jerimun.course.grading.outside import charged, name_notes, splice_outside
from jerimun.course.grading.settings import Settings
from jerimun.course.grading.steps.discover import Work
from jerimun.course.grading.steps.read import Reading, unread_rows
from jerimun.course.grading.steps.run import Job
from jerimun.course.grading.submissions import splice

__all__ = ["Spliced", "journal_settings", "splice_all"]


@dataclass
class Spliced:
    """The notebooks to run, and what the interpreting step needs to know of each."""

    jobs: list[Job] = field(default_factory=list)
    #: by job folder, per check: the scan's findings it is charged (``verdict="checker"``)
    touched: dict[str, dict[str, list[str]]] = field(default_factory=dict)
    #: by job folder, per check: what the checks took from the lab (names the answers rebound)
    renamed: dict[str, dict[str, list[str]]] = field(default_factory=dict)
    #: per (lab, answer cell), each student's code: for the list of answers alike
    code_answers: dict[tuple[str, str], dict[str, str]] = field(default_factory=dict)


def journal_settings(settings: Settings) -> dict[str, Any]:
    """The options a journaled result depends on (a result is reused only with the same)."""
    lims = settings.limits
    return {"timeout": settings.timeout, "output_limit": settings.output_limit,
            "sandbox": settings.sandbox, "limits": asdict(lims) if lims else None,
            "verdict": settings.verdict, "seed": settings.seed,
            **({"output_cap": settings.output_cap} if settings.output_cap else {})}


def splice_all(work: Work, reading: Reading, workdir: Path) -> Spliced:
    """A job per read submission, its spliced notebook bound for ``workdir/<n>/<lab>.ipynb``
    (and a copy in ``keep``); one that fails to splice gets its ``corrupt`` rows in
    ``reading``, as an unreadable file does."""
    settings = work.settings
    keyed = journal_settings(settings)
    lab_by_name = work.lab_by_name
    spliced = Spliced()
    for n, sub in enumerate(work.subs):
        if n not in reading.answers:
            continue
        lab = lab_by_name[sub.lab]
        key = (sub.student, sub.lab)
        answers, extra = reading.answers[n]
        try:  # whatever one file does, it is that student's corrupt row, never a stopped run
            if settings.verdict == "checker":
                nb, findings = splice_outside(lab, answers, output_limit=settings.output_limit)
                touched = charged(lab, answers, findings)
                renamed = name_notes(lab, answers)
            else:
                nb, findings = splice(lab, answers, output_limit=settings.output_limit)
            job_id = job_key(sub.student, sub.lab, answers, lab.nb, keyed)
        except Exception as exc:  # noqa: BLE001 (a reader's bug must not stop the class)
            reading.unread.add(key)
            reading.results[key] = unread_rows(lab, exc)
            continue
        if settings.verdict == "checker":
            spliced.touched[f"{n:05d}"] = touched
            spliced.renamed[f"{n:05d}"] = renamed
        reading.notes[key] += extra
        for cid, source in answers.items():
            spliced.code_answers.setdefault((sub.lab, cid), {})[sub.student] = source
        folder = workdir / f"{n:05d}"
        path = folder / f"{sub.lab}.ipynb"
        if settings.keep:
            kept = Path(settings.keep) / folder.name / path.name
            kept.parent.mkdir(parents=True, exist_ok=True)
            kept.write_text(json.dumps(nb, indent=1), encoding="utf-8")
        spliced.jobs.append(Job(sub, path, nb, findings, job_id))
    return spliced
