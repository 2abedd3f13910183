"""Every wrong answer kept in tests/answers/ fails its check; the solution passes it.

tests/answers/<answer id>/<mistake>.py holds one plausible wrong answer to one graded answer
cell, written before that cell's check (its first line says what is wrong). Each runs in-process
in place of the solution's answer (the lab's namespace from test_lab_checks.verdict), up to the
answer's check: it must fail as a CheckFailed, and not as an unwritten answer. Labs 8 and 9.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from test_lab_checks import verdict

from jerimun.checking import CheckFailed

ROOT = Path(__file__).resolve().parent.parent
ANSWERS = Path(__file__).resolve().parent / "answers"
LABS = {"lab8": "lab8-velocity.ipynb", "lab9": "lab9-trajectories.ipynb"}


def check_of(answer_id: str) -> str:
    lab, _, rest = answer_id.partition("-")
    return f"{lab}-check-{rest}"


# this file's labs only: tests/answers also holds lab 7's (test_lab7.py) and labs 1-6's
# (tests/answers/<lab>/..., test_wrong_answers.py)
WRONG = sorted((d.name, f.name) for d in ANSWERS.iterdir()
               if d.is_dir() and d.name.partition("-")[0] in LABS and d.name.partition("-")[2]
               for f in d.glob("*.py"))
GRADED = sorted({a for a, _ in WRONG})


def test_every_graded_answer_of_labs_8_and_9_has_three_wrong_answers():
    import json

    for lab, name in LABS.items():
        path = ROOT / "solutions" / name
        if not path.exists():
            continue
        nb = json.loads(path.read_text(encoding="utf-8"))
        ids = {c["metadata"]["jerimun"]["id"] for c in nb["cells"]}
        graded = {c["metadata"]["jerimun"]["id"] for c in nb["cells"]
                  if c["metadata"]["jerimun"]["role"] == "answer" and c["cell_type"] == "code"}
        assert graded, lab
        for answer_id in graded:
            assert check_of(answer_id) in ids, answer_id
            files = [f for a, f in WRONG if a == answer_id]
            assert len(files) >= 3, f"{answer_id}: {len(files)} wrong answers kept"


@pytest.mark.parametrize("seed", [None, "3"])
@pytest.mark.parametrize("answer_id", GRADED)
def test_the_solution_passes_its_check(answer_id, seed, monkeypatch):
    """With the checks' default inputs and with others (JERIMUN_CHECK_SEED: seed 3 once drew an
    ill-conditioned matrix that a too strict tolerance failed)."""
    if seed is not None:
        monkeypatch.setenv("JERIMUN_CHECK_SEED", seed)
    name = LABS[answer_id.split("-")[0]]
    assert verdict(name, answer_id, check_of(answer_id), None) is None


@pytest.mark.parametrize("answer_id, wrong", WRONG)
def test_a_wrong_answer_fails_its_check(answer_id, wrong):
    name = LABS[answer_id.split("-")[0]]
    code = (ANSWERS / answer_id / wrong).read_text(encoding="utf-8")
    assert code.startswith("# "), f"{wrong}: the first line says what is wrong"
    failure = verdict(name, answer_id, check_of(answer_id), code)
    assert isinstance(failure, CheckFailed), f"{answer_id}/{wrong} passes its check ({failure!r})"
    assert "not answered yet" not in str(failure)
