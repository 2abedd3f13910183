"""The checker process behaves as the check would in Jupyter.

A checker's function that raises, called back by the student's code, gives the answer the same
kind of exception (lab 4's checks pass ``kin.ik``, which raises ``Unreachable`` for a point its
branch does not reach; the reference then says the answer must raise a ValueError). And
``expect_fresh`` sees an input changed in place or a shared result across the process boundary.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_grade_checker import run

from jerimun import Unreachable
from jerimun import kinematics as kin

FAR = (600.0, 0.0, 0.0)  # no branch reaches it


def test_an_ik_that_raises_unreachable_is_a_value_error_in_the_answer(tmp_path):
    def via(ik_function, p):
        return ik_function(p)

    with pytest.raises(Unreachable):  # what the answer gets in Jupyter
        kin.ik(FAR)

    check = ("from jerimun import kinematics as kin\n"
             "from jerimun.checking import expect_raises\n"
             f"expect_raises(ValueError, via, kin.ik, {FAR!r}, what='via(kin.ik, far)')\n")
    verdict = run(tmp_path, check, {"via": via})
    assert verdict["passed"], verdict["message"]


def test_the_answer_can_catch_the_kits_exception(tmp_path):
    def caught(ik_function, p):
        try:
            return ik_function(p)
        except Unreachable as exc:
            return f"caught {type(exc).__name__}: {exc}"

    check = ("from jerimun import kinematics as kin\n"
             f"got = caught(kin.ik, {FAR!r})\n"
             "assert isinstance(got, str) and got.startswith('caught Unreachable: '), got\n"
             "assert 'the checker' not in got, got\n")
    verdict = run(tmp_path, check, {"caught": caught})
    assert verdict["passed"], verdict["message"]


_SHARED = np.zeros(3)


def _shared(q):
    _SHARED[:] = q
    return _SHARED


def _in_place(q):
    q = np.asarray(q, dtype=float)
    q[:] = 0
    return 1.0


@pytest.mark.parametrize("func, said", [(_shared, "returns the same array"),
                                        (_in_place, "changes its input")])
def test_expect_fresh_sees_through_the_checker_process(tmp_path, func, said):
    # the checker runs as ``python -m``: its proxies must still be the kit's class, whose own
    # call_report reports what the kernel's call did to its inputs and result
    check = ("import numpy as np\nfrom jerimun.checking import expect_fresh\n"
             "expect_fresh(f, (np.array([1.0, 2, 3]),), 'f')\n")
    verdict = run(tmp_path, check, {"f": func})
    assert not verdict["passed"] and said in verdict["message"], verdict


def test_expect_fresh_takes_a_function_the_check_passes(tmp_path):
    def via(ik_function, q):
        return float(ik_function(q)[0])

    check = ("import numpy as np\nfrom jerimun.checking import expect_fresh\n"
             "expect_fresh(via, (lambda q: np.asarray(q) * 2, np.array([1.0, 2])), 'via')\n")
    verdict = run(tmp_path, check, {"via": via})
    assert verdict["passed"], verdict
