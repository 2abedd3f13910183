"""The autograder, in one package: ``jerimun grade`` is its command, :func:`grade` its one entry
(``from jerimun.course.grading import grade``; the old path ``jerimun.grade`` is this package).

:func:`~jerimun.course.grading.batch.grade` is a short function: it makes one
:class:`~jerimun.course.grading.settings.Settings` (every option, checked once) and calls the
steps of :mod:`jerimun.course.grading.steps` in order, each a module with one entry, each handing
the next a plain object. Open the step a fault belongs to, then the module doing its work:

1. **discover** what is to be graded: :mod:`~jerimun.course.grading.steps.discover`
   (``find_work`` -> ``Work``). The work: :mod:`~jerimun.course.grading.course` (the instructor's
   solution notebooks, their answer and check cells), :mod:`~jerimun.course.grading.course_file`
   (``course.toml``: due dates, extensions, the late rule, hand-grading precision) and
   :mod:`~jerimun.course.grading.roster` (the LMS's class export),
   :mod:`~jerimun.course.grading.submissions` (finding the students' notebooks),
   :mod:`~jerimun.course.grading.lms` (whose each file is: Canvas's and Moodle's download names
   and zips; :mod:`~jerimun.course.grading.student_notes` lists the notes it writes),
   :mod:`~jerimun.course.grading.regrade` (one student or lab), the sandbox's plan.
2. **read** each submission's answer cells: :mod:`~jerimun.course.grading.steps.read`
   (``read_all`` -> ``Reading``); :mod:`~jerimun.course.grading.reading` reads each file
   defensively (no link, no FIFO, a size cap); an unreadable one is its ``corrupt`` rows.
3. **scan and splice** the answers into the instructor's notebook:
   :mod:`~jerimun.course.grading.steps.splice` (``splice_all`` -> ``Spliced``, one job per
   notebook). The work: :mod:`~jerimun.course.grading.scan` (a static look at answer code for
   reaches into the grader or kernel) and :mod:`~jerimun.course.grading.allow` (what of the kit
   each answer may use); :mod:`~jerimun.course.grading.outside` (the splice for the verdict given
   outside the kernel: what the kernel runs, what the checker runs, which checks a flag costs).
4. **run** the spliced notebooks: :mod:`~jerimun.course.grading.steps.run` (``run_all`` ->
   ``Ran``). The work: :mod:`~jerimun.course.grading.runner` (pytest + nbval, a kernel each,
   several at a time; the raw result of each notebook),
   :mod:`~jerimun.course.grading.nbval_plugin` (records each cell's result under the course's
   stable cell id, notices a kernel that died), :mod:`~jerimun.course.grading.sandbox` (each
   kernel in bubblewrap, with limits: seccomp, a cgroup where the machine allows it) and
   :mod:`~jerimun.course.grading.cell_limits` (an output cap, hard deadlines per cell and
   notebook), :mod:`~jerimun.course.grading.checker` (the trusted process that runs the check
   cells and gives the verdict; :mod:`~jerimun.course.grading.checker_client` starts it beside
   each kernel, :mod:`~jerimun.course.grading.answer_server` serves its calls in the kernel,
   :mod:`~jerimun.course.grading.wire` is the channel between them),
   :mod:`~jerimun.course.grading.kernel_guard` (the previous grader's, ``verdict="kernel"``:
   restores trusted state in the kernel and certifies that a check ran to its end),
   :mod:`~jerimun.course.grading.distributed` (the same run on dask workers: a task's payload
   carries all it needs), :mod:`~jerimun.course.grading.journal` (results kept as they arrive,
   ``--resume``), :mod:`~jerimun.course.grading.progress`, :mod:`~jerimun.course.grading.scratch`
   (the run's locked scratch folder, and the sweep of one a killed run left).
5. **interpret** records to rows: :mod:`~jerimun.course.grading.steps.interpret`
   (``interpret_all`` -> rows); the work: :mod:`~jerimun.course.grading.results`.
6. **write** the files: :mod:`~jerimun.course.grading.steps.write` (``write_all`` ->
   ``GradeReport``): grades.csv, totals.csv and feedback (:mod:`~jerimun.course.grading.results`),
   the rows the course adds (:mod:`~jerimun.course.grading.recording`: lab 7's recording;
   :mod:`~jerimun.course.grading.manual`: written answers graded by hand; the late rows of
   :mod:`~jerimun.course.grading.course_file`), answers alike across students for a look
   (:mod:`~jerimun.course.grading.similar`), the CSV Canvas's or Moodle's grade import takes
   (:mod:`~jerimun.course.grading.gradebook`), a Portuguese lab's feedback in Portuguese
   (:mod:`jerimun.course.i18n.feedback`).

Beside the pipeline: :mod:`~jerimun.course.grading.checks`, the check helpers a lab's check
cells call (``check``, ``Cases``, ``expect_close``, ...), in Jupyter and in the grading kernel
alike. Released labs import them by their public path, ``from jerimun.checking import ...`` (a
re-export).
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

# the entry and the rows it writes, imported on first use (PEP 562): a check cell's
# ``jerimun.checking`` imports this package, and must not load the whole grader
_NAMES = {
    "grade": "batch",
    "Settings": "settings",
    **{name: "results" for name in ("COLUMNS", "STATUSES", "GradeReport", "Row", "interpret",
                                    "write_feedback", "write_grades", "write_outputs",
                                    "write_totals")},
}
__all__ = sorted(_NAMES)


def __getattr__(name: str) -> Any:
    where = _NAMES.get(name)
    if where is None:
        raise AttributeError(f"module 'jerimun.course.grading' has no attribute {name!r}")
    value = getattr(import_module(f"jerimun.course.grading.{where}"), name)
    globals()[name] = value
    return value
