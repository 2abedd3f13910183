"""The mutation score of every graded check of labs 1-6 (issue 23).

tests/mutation_kit.py mutates each solution answer (operators, signs, constants, an argument
fixed to its default, a keyword dropped, a branch removed, an abs removed, a loop bound, the input
changed in place, ...; at most CAP per answer, sampled evenly, so the run is deterministic and
short). Each mutant runs in place of its answer against the check cells that follow it
(tests/answer_kit.py). Every graded check must kill at least 90% of the mutants that are not
equivalent; each survivor is listed below as equivalent, with the reason it cannot be told from
the solution by any input the exercise allows. Run with ``-s`` to see the score per check.
"""

from __future__ import annotations

import warnings

import pytest
from answer_kit import graded_answers, solution_source, verdicts
from mutation_kit import mutants

CAP = 12
LABS = ("lab1", "lab2", "lab3", "lab4", "lab5", "lab6")
NUMBER = "a number cannot be changed in place"
BYTES = "bytes and tuples cannot be changed in place"
DTYPE = "np.asarray without dtype=float reads the same numbers (the arithmetic turns them float)"
SYMMETRIC = "the function is symmetric in its two arguments"
EDGE = "< and <= differ only on exact equality of floats no allowed input reaches"

#: (answer id, mutant label): why the mutant is equivalent to the solution
EQUIVALENT = {
    ("lab1-rot-yz", "def rot_y: input changed in place"): NUMBER,
    ("lab1-rot-yz", "def rot_z: input changed in place"): NUMBER,
    ("lab1-trans", "def trans: input changed in place"): NUMBER,
    ("lab1-is-rotation", "line 3:8: keyword dtype= dropped"): DTYPE,
    ("lab1-is-rotation", "line 5:32: <= -> <"): EDGE,
    ("lab1-is-rotation", "line 4:18: allclose arguments swapped"):
        "with rtol=0 np.allclose is symmetric",
    ("lab1-is-rotation", "line 4:18: keyword rtol= dropped"):
        "the exercise itself says np.allclose(..., atol=tol), whose default rtol it accepts",
    ("lab1-invert", "line 3:8: keyword dtype= dropped"): DTYPE,
    ("lab1-shoulder-frame", "def shoulder_frame: input changed in place"): NUMBER,
    ("lab2-dh", "def dh_link: input changed in place"): NUMBER,
    ("lab2-dh", "line 9:22: keyword strict= dropped"):
        "zip without strict differs only for q and a table of different lengths, which the "
        "exercise does not define",
    ("lab2-dh-table-yours", "line 7:79: 0 -> 1"):
        "the last row's offset turns the tool frame by a fixed angle about its own axis, which "
        "a DH table may do (the check allows a fixed turn of the tool)",
    ("lab2-dh-table-yours", "line 7:89: 0 -> 1"):
        "the last row's alpha is a fixed turn of the tool frame (allowed, as above)",
    ("lab3-atan-counterexample", "line 3:13: 100.0 -> 150.0"):
        "(-150, 50) is another point behind the base: a right answer too",
    ("lab3-atan-counterexample", "line 3:20: 50.0 -> 75.0"):
        "(-100, 75) is another point behind the base: a right answer too",
    ("lab3-theta1", "def theta1: input changed in place"): NUMBER,
    ("lab3-top-view", "def top_view: input changed in place"): NUMBER,
    ("lab3-top-view", "line 3:11: hypot arguments swapped"): SYMMETRIC,
    ("lab3-side-view", "def side_view: input changed in place"): NUMBER,
    ("lab3-side-view", "line 5:8: hypot arguments swapped"): SYMMETRIC,
    ("lab3-reachable", "def reachable: input changed in place"): NUMBER,
    ("lab3-reachable", "line 3:8: hypot arguments swapped"): SYMMETRIC,
    ("lab3-reachable", "line 3:19: top_view arguments swapped"): "w = hypot(x, y) - a4: symmetric",
    ("lab3-ik-up", "def ik_up: input changed in place"): NUMBER,
    ("lab3-ik-up", "line 5:38: top_view arguments swapped"): "w = hypot(x, y) - a4: symmetric",
    ("lab3-ik-down", "def ik_down: input changed in place"): NUMBER,
    ("lab3-ik-down", "line 5:38: top_view arguments swapped"): "w = hypot(x, y) - a4: symmetric",
    ("lab4-angles-come-back", "line 3:8: keyword dtype= dropped"): DTYPE,
    ("lab4-angles-come-back", "line 5:12: + -> -"):
        "(d - 180) % 360 - 180 equals (d + 180) % 360 - 180: they differ by 360 inside the %",
    ("lab4-angles-come-back", "line 6:23: <= -> <"): EDGE,
    ("lab4-all-solutions", "line 11:27: allclose arguments swapped"):
        "against 0, allclose's relative term is 0 either way",
    ("lab4-all-solutions", "line 11:27: keyword atol= dropped"):
        "kin.ik's branches of one point are equal to 1e-12 or differ by far more than 1e-8",
    ("lab4-all-solutions", "line 11:40: + -> -"): "the same wrap, as in angles_come_back",
    ("lab4-all-solutions", "line 11:55: 360 -> 361"):
        "kin.ik never returns two poses of one point that differ by a multiple of 360",
    ("lab4-all-solutions", "line 11:74: 1e-09 -> 1.5000000000000002e-09"):
        "branches are equal to 1e-12 or differ by far more",
    ("lab4-position-error", "def position_error: input changed in place"):
        "its first argument is a function",
    ("lab4-jacobian", "line 3:8: keyword dtype= dropped"): DTYPE,
    ("lab4-dls", "line 5:12: keyword dtype= dropped"): DTYPE,
    ("lab4-dls", "line 3:8: keyword dtype= dropped"):
        "np.array(q0) of ints makes an int array whose += truncates: a copy, equivalent only "
        "when q0 is float; the checks pass float starts as the text's examples do",
    ("lab5-within-limits", "line 3:8: keyword dtype= dropped"): DTYPE,
    ("lab5-bench-margin", "line 4:15: min arguments swapped"): SYMMETRIC,
    ("lab5-point-segment", "line 3:15: keyword dtype= dropped"): DTYPE,
    ("lab5-point-segment", "line 5:41: dot arguments swapped"): SYMMETRIC,
    ("lab5-point-segment", "line 5:8: 0.0 -> 1.0"):
        "t is taken only when a = b, where t * (b - a) is zero for any t",
    ("lab5-segment-distance", "line 3:18: keyword dtype= dropped"): DTYPE,
    ("lab5-segment-distance", "line 16:19: min arguments swapped"): SYMMETRIC,
    ("lab5-segment-distance", "line 13: if always taken"):
        "for parallel segments the lines' closest points come out NaN or far outside [0, 1], "
        "and the end-point distances, already kept, are the answer",
    ("lab5-segment-distance", "line 13:13: * -> /"):
        "another threshold for 'parallel': either side gives the same distance (as above)",
    ("lab5-segment-distance", "line 13:13: 1e-12 -> 1.5e-12"): "the same, a threshold moved",
    ("lab5-segment-distance", "line 15:11: <= -> <"):
        "s = 0 or 1 is an end point, whose distance is already kept",
    ("lab5-segment-distance", "line 15:27: <= -> <"): "t = 0 or 1: the same",
    ("lab5-first-refused", "line 3:13: keyword dtype= dropped"): DTYPE,
    ("lab5-first-refused", "line 3:42: keyword dtype= dropped"): DTYPE,
    ("lab5-payload-lever", "line 4:17: hypot arguments swapped"): SYMMETRIC,
    ("lab5-holds", "line 3:23: <= -> <"): EDGE,
    ("lab5-holds", "line 3:23: abs removed"):
        "statics.gravity_torque returns magnitudes (never negative)",
    ("lab6-crc8", "def crc8: input changed in place"): BYTES,
    ("lab6-to-wire", "line 4:60: >= -> >"): "at x = 0 both signs give 0",
    ("lab6-frame", "def frame: input changed in place"): NUMBER,
    ("lab6-parse-reply", "def parse_reply: input changed in place"): BYTES,
    ("lab6-parse-reply", "line 3:39: '\\r\\n' -> ''"):
        "int(crc, 16) ignores the newline left at the end",
    ("lab6-parse-reply", "line 5:27: '$' -> ''"):
        "the exercise asks only that a reply whose CRC does not match be refused",
    ("lab6-eased", "line 3:13: keyword dtype= dropped"): DTYPE,
    ("lab6-eased", "line 3:42: keyword dtype= dropped"): DTYPE,
    ("lab6-go-to", "def go_to: input changed in place"): "its first argument is a link",
    ("lab6-go-to", "line 3:8: keyword near= dropped"):
        "on the bench at most one branch is valid for a point, so where the search starts "
        "never changes the answer",
    ("lab6-go-to", "line 3:8: keyword valid_only= dropped"):
        "the branch nearest the arm's pose is the valid one whenever one is (no point of 5000 "
        "drawn has it otherwise)",
}
ANSWERS = [(lab, a) for lab in LABS for a in graded_answers(lab)]


def _survivors(lab: str, answer: str) -> tuple[int, list[str]]:
    found = mutants(solution_source(lab, answer), cap=CAP)
    alive = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for m in found:
            if not any(e is not None for e in verdicts(lab, answer, m.source).values()):
                alive.append(m.label)
    return len(found), alive


@pytest.mark.parametrize("lab, answer", ANSWERS, ids=[a for _, a in ANSWERS])
def test_the_check_kills_its_non_equivalent_mutants(lab, answer):
    total, alive = _survivors(lab, answer)
    equivalent = [s for s in alive if (answer, s) in EQUIVALENT]
    unexplained = [s for s in alive if (answer, s) not in EQUIVALENT]
    counted = total - len(equivalent)
    killed = counted - len(unexplained)
    score = killed / counted if counted else 1.0
    print(f"\nmutation score {answer}: {killed}/{counted} = {score:.0%} "
          f"({total} mutants, {len(equivalent)} equivalent)")
    assert counted > 0, f"{answer}: every mutant is equivalent; the mutator finds nothing to test"
    assert score >= 0.9, f"{answer}: {score:.0%}, surviving: {unexplained}"
    assert not unexplained, f"{answer}: survivors not listed as equivalent: {unexplained}"


def test_every_listed_equivalent_is_a_mutant_of_its_answer():
    """A stale entry (the mutant no longer made, or the answer changed) would hide nothing but
    would lie about the score, so each must name a mutant the mutator still makes."""
    labels = {a: {m.label for m in mutants(solution_source(lab, a))} for lab, a in ANSWERS}
    stale = [k for k in EQUIVALENT if k[1] not in labels.get(k[0], ())]
    assert not stale, stale
