"""The grader never changes a student's names: right answers that pass in Jupyter pass here.

The previous grader restored the names a given cell's loop left behind (``lo, hi`` in lab 5,
``e`` in lab 4) before every check, so an answer keeping its own ``lo, hi`` or ``e`` at the top
of its cell was marked down. Now the kernel restores nothing, and where a check takes a name
from the lab's cells that an answer also sets, the feedback says which and why.
"""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path

import pytest

from jerimun.grade import grade
from jerimun.grading.sandbox import availability

ROOT = Path(__file__).parents[1]
SANDBOX = "bwrap" if availability() is None or os.environ.get("CI") else "none"

ANSWERS = {
    "lab5-safety": {"lab5-within-limits": (
        "arm = Arm()  # my own arm object, as in Jupyter\n"
        "lo, hi = 0, 1  # my own names: which end of a joint's range\n"
        "def within_limits(q):\n"
        "    q = np.asarray(q, dtype=float)\n"
        "    ends = (arm.calibration.joint_min_deg, arm.calibration.joint_max_deg)\n"
        "    return bool(np.all((ends[lo] <= q) & (q <= ends[hi])))\n")},
    "lab4-round-trip": {"lab4-jacobian": (
        "e = 1e-6  # the finite-difference step\n"
        "def jacobian(q, h=None):\n"
        "    h = e if h is None else h\n"
        "    q = np.asarray(q, dtype=float)\n"
        "    J = np.zeros((3, 4))\n"
        "    for i in range(4):\n"
        "        d = np.zeros(5)\n"
        "        d[i] = h\n"
        "        J[:, i] = (kin.fk(q + d)[:3, 3] - kin.fk(q - d)[:3, 3]) / (2 * h)\n"
        "    return J\n")},
}


@pytest.fixture(scope="module")
def rows(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("names")
    for lab, answers in ANSWERS.items():
        nb = json.loads((ROOT / "solutions" / f"{lab}.ipynb").read_text(encoding="utf-8"))
        for c in nb["cells"]:
            if c["metadata"]["jerimun"]["id"] in answers:
                c["source"] = answers[c["metadata"]["jerimun"]["id"]]
        (tmp / "subs" / "ana").mkdir(parents=True, exist_ok=True)
        (tmp / "subs" / "ana" / f"{lab}.ipynb").write_text(json.dumps(nb), encoding="utf-8")
    grade(tmp / "subs", ROOT / "solutions", tmp / "out" / "grades.csv", jobs=2, timeout=60,
          sandbox=SANDBOX)
    with open(tmp / "out" / "grades.csv", encoding="utf-8") as fh:
        return {r["check"]: r for r in csv.DictReader(fh)}


def test_an_answers_own_lo_hi_and_e_are_left_alone(rows):
    for check in ("lab5-check-within-limits", "lab4-check-jacobian", "lab4-check-dls"):
        assert rows[check]["status"] == "passed", rows[check]
        assert rows[check]["points"] == rows[check]["max_points"]


def test_a_name_the_check_takes_from_the_lab_is_named(rows):
    # the check of within_limits reads the lab's ``arm``, which the answer also sets
    message = rows["lab5-check-within-limits"]["message"]
    assert "your answer cell lab5-within-limits sets arm" in message
    assert "the check used the lab's arm" in message
