"""The hidden checks of labs 8 and 9 draw their cases from JERIMUN_CHECK_SEED, which the grader
sets per course (a large 32-bit number): under any seed every case drawn must be one the
exercise's domain holds, so the instructor's own solution passes every check.

Each check runs in-process on the solution (test_lab_checks.verdict) under 12 seeds drawn from
the whole 32-bit range (fixed here, so a failure names its seed), plus seed 0, the largest and
4204289745: the course's seed, under which lab 8's Jacobian check once drew (0, 0, 300) with a4
pitched 44.9° down, out of reach, and failed the reference.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_lab_checks import verdict
from test_lab_wrong_answers import GRADED, LABS, check_of

DRAWN = np.random.default_rng(20261225).integers(0, 2**32, 12)  # (30 took 90 s of the suite)
SEEDS = [0, 2**32 - 1, 4204289745, *(int(s) for s in DRAWN)]


@pytest.mark.parametrize("answer_id", GRADED)
def test_the_solution_passes_its_check_under_any_seed(answer_id, monkeypatch):
    name = LABS[answer_id.split("-")[0]]
    failed = {}
    for seed in SEEDS:
        monkeypatch.setenv("JERIMUN_CHECK_SEED", str(seed))
        failure = verdict(name, answer_id, check_of(answer_id), None)
        if failure is not None:
            failed[seed] = repr(failure)[:300]
    assert not failed, f"{answer_id} fails under {len(failed)} of {len(SEEDS)} seeds: {failed}"
