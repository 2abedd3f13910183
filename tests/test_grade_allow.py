"""Forbid by allow-list, on the real labs: every way of reaching a kit function that computes the
answer is flagged, each flag costs only the checks its answer cell touches, harmless code passes.

Static only (no kernel): the splice's findings and the check ids they cost.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from jerimun.grading.course import load_course
from jerimun.grading.outside import checks_touched, splice_outside

ROOT = Path(__file__).parents[1]
LABS = {lab.name: lab for lab in load_course(ROOT / "solutions")}


def findings(lab: str, cid: str, source: str) -> list[str]:
    _, found = splice_outside(LABS[lab], {cid: source})
    return [f.removeprefix(f"answer {cid} ") for f in found]


# every construct of the list, each one a way to have the kit compute tool_position
REACHES = {
    "the forbidden name": "def tool_position(q):\n    return kin.fk(q)[:3, 3]",
    "an alias": "k = kin\ndef tool_position(q):\n    return k.fk(q)[:3, 3]",
    "a function alias": "f = kin.fk\ndef tool_position(q):\n    return f(q)[:3, 3]",
    "another module path": ("import jerimun.kinematics as jk\n"
                            "def tool_position(q):\n    return jk.fk(q)[:3, 3]"),
    "from-import with a new name": ("from jerimun.kinematics import fk as forward\n"
                                    "def tool_position(q):\n    return forward(q)[:3, 3]"),
    "another kit function that computes it": (
        "def tool_position(q):\n    return kin.joint_positions(q)[-1]"),
    "the kit's DH table": (
        "def tool_position(q):\n    t = kin.dh_table()\n"
        "    return links(q)[0][:3, 3] + 0 * len(t)"),
    "a private name": "def tool_position(q):\n    return kin._fk(q)[:3, 3]",
    "getattr with a constant": "def tool_position(q):\n    return getattr(kin, 'fk')(q)[:3, 3]",
    "getattr with a computed name": (
        "def tool_position(q):\n    return getattr(kin, 'f' + 'k')(q)[:3, 3]"),
    "importlib": ("import importlib\n"
                  "def tool_position(q):\n"
                  "    return importlib.import_module('jerimun.kinematics').fk(q)[:3, 3]"),
    "__import__": ("def tool_position(q):\n"
                   "    return __import__('jerimun.kinematics').kinematics.fk(q)[:3, 3]"),
    "sys.modules": ("import sys\n"
                    "def tool_position(q):\n"
                    "    return sys.modules['jerimun.kinematics'].fk(q)[:3, 3]"),
    "a star import": "from jerimun.kinematics import *\ndef tool_position(q):\n    return fk(q)",
}


@pytest.mark.parametrize("how", sorted(REACHES))
def test_every_reach_into_the_kit_is_flagged(how):
    found = findings("lab2-chain", "lab2-tool-position", REACHES[how])
    assert found, how


def test_a_flag_names_the_construct():
    found = findings("lab2-chain", "lab2-tool-position", REACHES["from-import with a new name"])
    assert found == ["line 3: tool_position uses jerimun.kinematics.fk, which this exercise "
                     "does not allow (write it yourself): its check forbids it"]
    found = findings("lab2-chain", "lab2-dh-table-yours",
                     "def my_dh_table():\n    return kin.dh_table()")
    # (lab 2's check names dh_table in its forbid= too, since the checks were drawn anew)
    assert found == ["line 2: my_dh_table uses jerimun.kinematics.dh_table, which this exercise "
                     "does not allow (write it yourself): its check forbids it"]


HARMLESS = {
    "getattr of math": ("def theta1(x, y):\n    atan2 = getattr(math, 'atan2')\n"
                        "    return math.degrees(atan2(y, x))"),
    "numpy by another name": ("import numpy\ndef theta1(x, y):\n"
                              "    return float(numpy.degrees(numpy.arctan2(y, x)))"),
    "a helper of one's own": ("def _deg(r):\n    return r * 180 / math.pi\n"
                              "def theta1(x, y):\n    return _deg(math.atan2(y, x))"),
}


@pytest.mark.parametrize("how", sorted(HARMLESS))
def test_harmless_code_is_not_flagged(how):
    assert findings("lab3-ik", "lab3-theta1", HARMLESS[how]) == []


def test_no_solution_is_flagged():
    from jerimun.grading.course import cell_source

    for lab in LABS.values():
        answers = {c["metadata"]["jerimun"]["id"]: cell_source(c) for c in lab.nb["cells"]
                   if c["metadata"]["jerimun"]["role"] == "answer"}
        assert splice_outside(lab, answers)[1] == [], lab.name


def test_a_flag_costs_only_the_checks_its_cell_touches():
    from jerimun.grading.course import cell_source

    lab = LABS["lab2-chain"]
    solution = {c["metadata"]["jerimun"]["id"]: cell_source(c) for c in lab.nb["cells"]
                if c["metadata"]["jerimun"]["role"] == "answer"}
    touched = checks_touched(lab, solution)
    # links is used by tool_position and joint_points: a flag in links costs those three checks
    assert touched["lab2-links"] == {"lab2-check-links", "lab2-check-tool-position",
                                     "lab2-check-joint-points"}
    assert touched["lab2-dh-table-yours"] == {"lab2-check-dh-table"}
    # an answer that builds on another answer's function makes that one touch its check too
    mine = checks_touched(lab, {**solution,
                                "lab2-dh": "def dh_link(t, d, a, al):\n    return links([t])\n"})
    assert "lab2-check-dh" in mine["lab2-links"]


def test_a_flag_reaches_a_later_check_only_where_it_would_be_one_there_too():
    from jerimun.grading.course import cell_source
    from jerimun.grading.outside import charged

    def solution(lab):
        return {c["metadata"]["jerimun"]["id"]: cell_source(c) for c in lab.nb["cells"]
                if c["metadata"]["jerimun"]["role"] == "answer"}

    lab1 = LABS["lab1-rotations"]
    answers = {**solution(lab1), "lab1-rot-yz": "rot_y = kin.rot_y\nrot_z = kin.rot_z\n"}
    # shoulder_frame may use the kit's rotations: only rot_y's own check pays
    assert sorted(charged(lab1, answers, splice_outside(lab1, answers)[1])) == [
        "lab1-check-rot-yz"]
    lab2 = LABS["lab2-chain"]
    answers = {**solution(lab2), "lab2-links": "def links(q):\n    return kin.link_matrices(q)\n"}
    # tool_position, built on links, still multiplies the matrices itself: links pays alone
    assert sorted(charged(lab2, answers, splice_outside(lab2, answers)[1])) == [
        "lab2-check-links"]
    # a helper that hands tool_position what its check forbids it costs that check too
    answers = {**solution(lab2),
               "lab2-links": "def links(q):\n    return kin.link_matrices(q)\n"
                             "def tip(q):\n    return kin.fk(q)[:3, 3]\n",
               "lab2-tool-position": "def tool_position(q):\n    return tip(q)\n"}
    got = charged(lab2, answers, splice_outside(lab2, answers)[1])
    assert sorted(got) == ["lab2-check-links", "lab2-check-tool-position"]
    assert any("kin" in f and "fk" in f for f in got["lab2-check-tool-position"])
