"""A real lab of the course, end to end: solution full marks, released blank 0, same bytes twice."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from jerimun.grade import grade
from jerimun.release import release_notebook

SOLUTIONS = sorted((Path(__file__).parents[1] / "solutions").glob("*.ipynb"))


@pytest.mark.skipif(not SOLUTIONS, reason="no solution notebooks in solutions/")
def test_first_real_lab_solution_full_marks_blank_zero(tmp_path):
    course = SOLUTIONS[0]
    solution = json.loads(course.read_text(encoding="utf-8"))
    blank = release_notebook(solution, name=course.name)
    for student, nb in (("solution", solution), ("blank", blank)):
        (tmp_path / "subs" / student).mkdir(parents=True)
        (tmp_path / "subs" / student / course.name).write_text(json.dumps(nb), encoding="utf-8")
    report = grade(tmp_path / "subs", course, tmp_path / "out" / "grades.csv", jobs=2,
                   timeout=60)
    checks = [c for c in solution["cells"] if c["metadata"]["jerimun"]["role"] == "check"]
    maximum = sum(c["metadata"]["jerimun"]["points"] for c in checks)
    assert maximum > 0 and len(report.rows) == 2 * len(checks)
    assert report.total("solution") == maximum, [r for r in report.rows if r.status != "passed"]
    assert report.total("blank") == 0
    assert {r.status for r in report.rows if r.student == "blank"} == {"failed"}
    # deterministic: a second run, serial this time, writes the same bytes
    again = grade(tmp_path / "subs", course, tmp_path / "again" / "grades.csv", jobs=1,
                  timeout=60)
    for name in ("grades.csv", "totals.csv"):
        first = (tmp_path / "out" / name).read_bytes()
        assert first == (tmp_path / "again" / name).read_bytes(), name
    assert again.rows == report.rows
