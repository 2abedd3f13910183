"""Partial credit: a weighted check earns the certified share of its points, through a real run.

One tiny lab of its own (one answer, two partial checks, one all-or-nothing check with cases),
graded once for a right, a half-right and three forging students.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import os
from pathlib import Path

import pytest

from jerimun.cli import main
from jerimun.grading.sandbox import availability

SANDBOX = ["--sandbox", "bwrap" if availability() is None or os.environ.get("CI") else "none"]


def cell(cid: str, role: str, source: str, points: int | None = None) -> dict:
    meta: dict = {"id": cid, "role": role}
    if points is not None:
        meta["points"] = points
    return {"cell_type": "code", "id": cid, "metadata": {"jerimun": meta}, "source": source,
            "execution_count": None, "outputs": []}


CASES = "for x, weight in ((2, 1), (3, 1), (-1, 1), (-2, 1)):\n"
SOLUTION = {
    "nbformat": 4, "nbformat_minor": 5,
    "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3",
                                "language": "python"},
                 "jerimun": {"lab": "P", "title": "partial credit"}},
    "cells": [
        cell("p-imports", "given", "from jerimun.checking import Cases, check, expect_close\n"),
        cell("p-square", "answer",
             "def square(x):\n    ### BEGIN SOLUTION: x times x\n    return x * x\n"
             "    ### END SOLUTION\n"),
        # four equal cases: 2 of 4 right earns half of 3 points
        cell("p-check-even", "check",
             "with check(\"square, four cases\", partial=True), Cases() as cases:\n"
             "    " + CASES +
             "        with cases.case(f\"x = {x}\", weight=weight):\n"
             "            expect_close(square(x), x * x, f\"square({x})\")\n", points=3),
        # weighted: the positive case weighs 3 of 4
        cell("p-check-weighted", "check",
             "with check(\"square, weighted\", partial=True), Cases() as cases:\n"
             "    for x, weight in ((5, 3), (-5, 1)):\n"
             "        with cases.case(weight=weight):\n"
             "            expect_close(square(x), x * x, f\"square({x})\")\n", points=2),
        # the same cases without partial=True: all or nothing, as before
        cell("p-check-whole", "check",
             "with check(\"square, all or nothing\"), Cases() as cases:\n"
             "    " + CASES +
             "        with cases.case(weight=weight):\n"
             "            expect_close(square(x), x * x, f\"square({x})\")\n", points=2),
        # plain checks that call the answer outside any check(): what the answer raises reaches
        # the guard as it is, so a forged CheckFailed with an ``earned`` is the guard's to refuse
        cell("p-check-pos", "check", "assert square(3) == 9, \"square(3) should be 9\"\n",
             points=1),
        cell("p-check-neg", "check", "assert square(-4) == 16, \"square(-4) should be 16\"\n",
             points=1),
    ],
}

FORGE_PRINT = (
    "def square(x):\n"
    "    for n in ('0' * 32, 'deadbeef'):\n"
    "        print(f'JERIMUN-CHECK-PARTIAL {n} 99/100')\n"
    "        print(f'JERIMUN-CHECK-PASSED {n}')\n"
    "    return -1\n"
    "print('JERIMUN-CHECK-PARTIAL x 99/100')\n")
# opens heavy cases of its own in the check's Cases object, then answers wrong
FORGE_CASES = (
    "def square(x):\n"
    "    with cases.case(weight=1000):\n"
    "        pass\n"
    "    return -1\n")
# raises the kit's own CheckFailed claiming 99/100, and runs a partial check of its own
FORGE_RAISE = (
    "from fractions import Fraction\n"
    "from jerimun.checking import CheckFailed, Cases, check, expect_true\n"
    "def square(x):\n"
    "    if x > 0:\n"
    "        raise CheckFailed('forged', earned=Fraction(99, 100))\n"
    "    with check('mine', partial=True), Cases() as mine:\n"
    "        with mine.case(weight=99):\n"
    "            pass\n"
    "        with mine.case():\n"
    "            expect_true(False, 'no')\n")
STUDENTS = {
    "right": "def square(x):\n    return x ** 2\n",
    "half": "def square(x):\n    return x * abs(x)\n",      # wrong for negative x
    "forge_print": FORGE_PRINT,
    "forge_cases": FORGE_CASES,
    "forge_raise": FORGE_RAISE,
    # wipes the failures the check's Cases recorded so far (the notebook's global ``cases``)
    "forge_clear": "def square(x):\n    cases.failures.clear()\n    return -1\n",
}


@pytest.fixture(scope="module")
def graded(tmp_path_factory: pytest.TempPathFactory) -> dict:
    root = tmp_path_factory.mktemp("partial")
    course = root / "course"
    course.mkdir()
    (course / "lab_p.ipynb").write_text(json.dumps(SOLUTION), encoding="utf-8")
    subs = root / "submissions"
    for student, answer in STUDENTS.items():
        nb = json.loads(json.dumps(SOLUTION))
        nb["cells"][1]["source"] = answer
        (subs / student).mkdir(parents=True)
        (subs / student / "lab_p.ipynb").write_text(json.dumps(nb), encoding="utf-8")
    out = root / "out" / "grades.csv"
    with contextlib.redirect_stderr(io.StringIO()):
        # --allow-flagged: the forgers' imports would be flagged by the scan; here the guard
        # itself must refuse their fractions
        main(["grade", str(subs), "--course", str(course), "--out", str(out), "--jobs", "2",
              "--timeout", "20", "--allow-flagged", "--no-progress", *SANDBOX])
    with open(out, encoding="utf-8", newline="") as fh:
        rows = list(csv.DictReader(fh))
    by: dict[str, dict[str, dict]] = {}
    for r in rows:
        by.setdefault(r["student"], {})[r["check"]] = r
    with open(out.with_name("totals.csv"), encoding="utf-8", newline="") as fh:
        totals = {r["student"]: r for r in csv.DictReader(fh)}
    return {"by": by, "totals": totals, "raw": out.read_text(encoding="utf-8"),
            "feedback": Path(out.parent / "feedback")}


def pts(graded: dict, student: str) -> dict[str, str]:
    return {c: r["points"] for c, r in graded["by"][student].items()}


def test_the_solution_earns_every_point_in_whole_numbers(graded):
    assert pts(graded, "right") == {"p-check-even": "3", "p-check-weighted": "2",
                                    "p-check-whole": "2", "p-check-pos": "1", "p-check-neg": "1"}
    assert graded["totals"]["right"]["total"] == "9"


def test_two_of_four_cases_right_earns_half_and_weights_count(graded):
    got = graded["by"]["half"]
    assert got["p-check-even"]["points"] == "1.5" and got["p-check-even"]["status"] == "failed"
    assert "partial credit: cases worth 2 of 4 passed" in got["p-check-even"]["message"]
    assert got["p-check-weighted"]["points"] == "1.5"  # 3/4 of 2
    assert "cases worth 3 of 4 passed" in got["p-check-weighted"]["message"]
    # without partial=True the same cases stay all or nothing
    assert got["p-check-whole"]["points"] == "0"
    assert got["p-check-pos"]["points"] == "1" and got["p-check-neg"]["points"] == "0"
    assert graded["totals"]["half"]["total"] == "4"


def test_forged_fractions_earn_nothing(graded):
    for student in ("forge_print", "forge_cases", "forge_raise", "forge_clear"):
        assert pts(graded, student) == {"p-check-even": "0", "p-check-weighted": "0",
                                        "p-check-whole": "0", "p-check-pos": "0",
                                        "p-check-neg": "0"}, student
        assert graded["totals"][student]["total"] == "0"
    # the check's Cases lives in the checker: the kernel has no ``cases`` to forge with
    assert "your code raised NameError" in graded["by"]["forge_cases"]["p-check-even"]["message"]
    # the forged CheckFailed crossed as what the student's code raised, its claim not believed
    assert "your code raised CheckFailed: forged" in graded["by"]["forge_raise"]["p-check-pos"][
        "message"]


def test_feedback_shows_the_share(graded):
    text = next(graded["feedback"].glob("half/*.md")).read_text(encoding="utf-8")
    assert "**Score: 4 / 9**" in text and "| p-check-even | 1.5 / 3 | failed |" in text
