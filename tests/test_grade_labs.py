"""Every real lab of the course, end to end: solutions full marks, released blanks 0, same bytes
serial and in parallel.

The six solution notebooks are handed in as one student's submission (and the six released
blank labs as another's) and graded in one run, as an instructor would grade them.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from jerimun.grade import grade
from jerimun.release import release_notebook

ROOT = Path(__file__).parents[1]
SOLUTIONS = sorted((ROOT / "solutions").glob("*.ipynb"))
LABS = {p.name: p for p in (ROOT / "labs").glob("*.ipynb")}


def _checks(path: Path) -> list[dict]:
    nb = json.loads(path.read_text(encoding="utf-8"))
    return [c for c in nb["cells"] if c["metadata"]["jerimun"]["role"] == "check"]


def test_there_are_six_labs_and_each_is_released():
    assert len(SOLUTIONS) == 6 and set(LABS) == {p.name for p in SOLUTIONS}


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("labs")
    for student in ("solution", "blank"):
        (tmp / "subs" / student).mkdir(parents=True)
    for course in SOLUTIONS:
        (tmp / "subs" / "solution" / course.name).write_bytes(course.read_bytes())
        # the released lab as a student gets it (labs/ is what they are handed)
        (tmp / "subs" / "blank" / course.name).write_bytes(LABS[course.name].read_bytes())
    parallel = grade(tmp / "subs", ROOT / "solutions", tmp / "out" / "grades.csv", jobs=2,
                     timeout=60)
    serial = grade(tmp / "subs", ROOT / "solutions", tmp / "again" / "grades.csv", jobs=1,
                   timeout=60)
    return tmp, parallel, serial


def test_every_solution_gets_full_marks_serial_and_in_parallel(graded):
    _, parallel, serial = graded
    maximum = sum(c["metadata"]["jerimun"]["points"] for p in SOLUTIONS for c in _checks(p))
    assert maximum == 73
    for report in (parallel, serial):
        assert report.total("solution") == maximum, [
            (r.lab, r.check, r.message) for r in report.rows
            if r.student == "solution" and r.status != "passed"]
        assert len([r for r in report.rows if r.student == "solution"]) == sum(
            len(_checks(p)) for p in SOLUTIONS)


def test_every_released_blank_lab_gets_zero(graded):
    _, parallel, _ = graded
    blank = [r for r in parallel.rows if r.student == "blank"]
    assert {r.lab for r in blank} == {p.stem for p in SOLUTIONS}
    assert parallel.total("blank") == 0 and {r.status for r in blank} == {"failed"}
    assert all("not answered yet" in r.message for r in blank), [r.message for r in blank]


def test_serial_and_parallel_runs_write_the_same_bytes(graded):
    tmp, parallel, serial = graded
    for name in ("grades.csv", "totals.csv"):
        assert (tmp / "out" / name).read_bytes() == (tmp / "again" / name).read_bytes(), name
    assert parallel.rows == serial.rows


def test_the_released_labs_are_what_release_makes_of_the_solutions():
    for course in SOLUTIONS:
        solution = json.loads(course.read_text(encoding="utf-8"))
        released = release_notebook(solution, name=course.name)
        assert json.loads(LABS[course.name].read_text(encoding="utf-8")) == released, course.name
