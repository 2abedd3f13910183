"""The wrong-answer suite (issue 23): every answer in tests/answers fails or passes its checks.

``tests/answers/<lab>/<answer id>/wrong_*.py`` were written from the exercise text and the
solution answer alone, before the checks were rewritten; each one-line docstring says what is
wrong. Each runs in place of its answer cell, in-process (tests/answer_kit.py), against the check
cells that follow it: with the grader's seed unset (the student's run) every wrong answer fails at
least one of them; every right one passes all, with that seed and another (a grader's run).
"""

from __future__ import annotations

import warnings

import pytest
from answer_kit import graded_answers, solution_source, suite, verdicts

from jerimun.checking import CheckFailed

SUITE = suite()
LABS = ("lab1", "lab2", "lab3", "lab4", "lab5", "lab6")


def _id(entry: tuple) -> str:
    lab, answer, _, path = entry
    return f"{answer}/{path.stem}"


def _run(lab: str, answer: str, source: str, seed: int | None) -> dict:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a wrong answer's NaN warnings are not the point
        return verdicts(lab, answer, source, seed=seed)


def test_every_graded_answer_has_three_wrong_and_two_right_answers():
    have = {}
    for lab, answer, kind, _ in SUITE:
        have.setdefault((lab, answer), []).append(kind)
    wanted = {(lab, a) for lab in LABS for a in graded_answers(lab)}
    assert wanted <= set(have), f"no suite for {sorted(wanted - set(have))}"
    for key, kinds in have.items():
        assert kinds.count("wrong") >= 3 and kinds.count("right") >= 2, (key, kinds)
    for _, _, _, path in SUITE:  # each says what it is in a one-line docstring
        first = path.read_text(encoding="utf-8").splitlines()[0]
        assert first.startswith('"""') and first.endswith('"""') and len(first) > 20, path


@pytest.mark.parametrize("entry", [e for e in SUITE if e[2] == "wrong"], ids=_id)
def test_a_wrong_answer_fails_its_check(entry):
    lab, answer, _, path = entry
    source = path.read_text(encoding="utf-8")
    results = _run(lab, answer, source, None)  # the student's own run, the default seed
    assert results, f"no check follows {answer}"
    failed = [e for e in results.values() if e is not None]
    assert failed, f"{path.name} passes every check of {answer}"
    assert all(isinstance(e, CheckFailed) for e in failed), failed  # said as a check says it


@pytest.mark.parametrize("entry", [e for e in SUITE if e[2] == "right"], ids=_id)
def test_a_right_answer_written_another_way_passes(entry):
    lab, answer, _, path = entry
    source = path.read_text(encoding="utf-8")
    for seed in (None, 4242):
        failed = {c: str(e)[:300] for c, e in _run(lab, answer, source, seed).items() if e}
        assert not failed, f"{path.name} (seed {seed}): {failed}"


@pytest.mark.parametrize("lab", LABS)
def test_the_solution_passes_on_other_seeds(lab):
    for answer in graded_answers(lab):
        for seed in (1, 99):
            failed = {c: str(e)[:300] for c, e in
                      _run(lab, answer, solution_source(lab, answer), seed).items() if e}
            assert not failed, f"{answer} (seed {seed}): {failed}"


def test_a_hidden_failure_names_the_kind_and_a_visible_example_never_the_drawn_data():
    """A rot_y right everywhere but at a half turn passes the visible check (whose right angle is
    90°) and fails the hidden one, which names only the kind and the visible example of it."""
    source = (
        "def rot_y(theta):\n"
        "    if abs(theta) == 180:\n"
        "        return np.eye(4)\n"
        "    c, s = np.cos(np.radians(theta)), np.sin(np.radians(theta))\n"
        "    return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1.0]])\n"
        + "\ndef rot_z" + solution_source("lab1", "lab1-rot-yz").split("def rot_z")[1]
    )
    said = str(_run("lab1", "lab1-rot-yz", source, None)["lab1-check-rot-yz"])
    assert said == ("rot_y and rot_z, angles of every kind drawn for this run: rot_y is wrong "
                    "for a right angle (a case of the same kind as rot_y(90) in the visible "
                    "check)."), said
