"""``jerimun.grade``: the grader's entry points, kept here for old imports.

The grader lives in :mod:`jerimun.grading`: :mod:`jerimun.grading.batch` (:func:`grade`, the run)
and :mod:`jerimun.grading.results` (rows and the files written from them).
"""

from __future__ import annotations

from jerimun.course.grading.batch import grade
from jerimun.course.grading.results import (
    COLUMNS,
    STATUSES,
    GradeReport,
    Row,
    interpret,
    write_feedback,
    write_grades,
    write_outputs,
    write_totals,
)

__all__ = ["COLUMNS", "STATUSES", "GradeReport", "Row", "grade", "interpret", "write_feedback",
           "write_grades", "write_outputs", "write_totals"]
