"""The notes a student's feedback file may carry about their notebook, listed for translation.

The grader appends notes about a submission to its rows (:mod:`~jerimun.course.grading.submissions`
reads the notebook, :mod:`~jerimun.course.grading.lms` picks between copies); the feedback file
shows them in the student's language. They are written where they arise; this function repeats their
templates so that :mod:`jerimun.course.i18n.extract` finds them and ``jerimun/locale/<lang>.po``
has an entry for each (a note whose wording changes there and not here is shown in English).

>>> len(notes()) > 5
True
"""

from __future__ import annotations

from typing import Any

__all__ = ["notes"]


def notes(added: Any = 1, cid: Any = "", name: Any = "", lab: Any = "", graded: Any = "",
          why: Any = "", dropped: Any = "", newer: Any = 0, older: Any = 0) -> tuple[str, ...]:
    """Every note's template (with example values: only the templates matter)."""
    return (
        f"{added} cell(s) the student added were ignored",
        f"answer cell {cid} is missing: graded as blank",
        f"answer cell {cid} appears twice: the first one is graded",
        f"answer cell {cid} is no longer a code cell: graded as blank",
        f"kernelspec {name!r} ignored: graded with the course's Python",
        f"two notebooks for {lab}: graded {graded} ({why}), not {dropped}",
        f"the newer Canvas submission ({newer} after {older})",
        "the later submission time",
        "the LMS's later copy",
        "the shallower copy",
        "the first by name (nothing says which is newer; file times are not used)",
    )
