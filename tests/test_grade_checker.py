"""The trusted checker and its channel, without a notebook: a real checker process, the student's
side served from this test (as the kernel would serve it).

What crosses is plain data; ``call_report`` shows inputs changed in place and shared results;
callbacks reach the checker's own functions; the seed fixes the checks' draws; a forged reply
is refused.
"""

from __future__ import annotations

import math
import os
import sys

import numpy as np
import pytest

from jerimun.grading import answer_server, wire
from jerimun.grading.checker_client import CheckerProcess

SHARED = [0.0]


def run(tmp_path, check: str, names: dict, seed: str = "1") -> dict:
    main = sys.modules["__main__"].__dict__
    spec = {"cells": [{"id": "c", "kind": "check", "source": check, "reads": sorted(names)}],
            "answer_names": sorted(names)}
    old = os.environ.get("JERIMUN_CHECK_SEED")
    os.environ["JERIMUN_CHECK_SEED"] = seed
    try:
        checker = CheckerProcess(tmp_path, spec)
    finally:
        if old is None:
            os.environ.pop("JERIMUN_CHECK_SEED")
        else:
            os.environ["JERIMUN_CHECK_SEED"] = old
    saved = {k: main.get(k) for k in names}
    main.update(names)
    try:
        checker.start("c", 20)
        answer_server.serve("c", str(tmp_path / "v.sock"))
        verdict = checker.verdict("c", 20)
    finally:
        checker.close()
        for k, v in saved.items():
            if v is None:
                main.pop(k, None)
            else:
                main[k] = v
    assert verdict is not None
    return verdict


def test_call_report_shows_a_mutated_input_and_a_shared_result(tmp_path):
    def grow(xs):
        xs.append(99)
        return SHARED

    check = ("res, after, same = grow.call_report([1, 2])\n"
             "assert res == [0.0] and after == ([1, 2, 99],) and not same\n"
             "res, after, same = grow.call_report([3])\n"
             "assert same, 'the second call returned the same list'\n")
    assert run(tmp_path, check, {"grow": grow}) == {"passed": True, "message": "",
                                                    "earned": None, "id": "c"}


def test_a_checker_function_is_called_back(tmp_path):
    def twice(f, x):
        return f(f(x))

    check = "assert twice(lambda v: v * 3, 2) == 18\n"
    assert run(tmp_path, check, {"twice": twice})["passed"]


def test_the_seed_fixes_the_draws(tmp_path):
    check = "import numpy as np\nraise AssertionError(repr(float(np.random.random())))\n"
    a = run(tmp_path / "a", check, {}, seed="5")["message"]
    b = run(tmp_path / "b", check, {}, seed="5")["message"]
    c = run(tmp_path / "c", check, {}, seed="6")["message"]
    assert a == b != c


def test_plain_data_only_and_exceptions_cut_short(tmp_path):
    def answer(x):
        if x == 0:
            raise ValueError("z" * 500)
        return {"pose": (1.5, math.inf), "arr": np.arange(3)}

    check = ("r = answer(1)\n"
             "import numpy as np\n"
             "assert type(r) is dict and r['pose'] == (1.5, float('inf'))\n"
             "assert r['arr'].dtype == np.int64 and r['arr'].tolist() == [0, 1, 2]\n"
             "answer(0)\n")
    verdict = run(tmp_path, check, {"answer": answer})
    assert verdict["message"].startswith("your code raised ValueError: ")
    assert len(verdict["message"]) < 200 and verdict["message"].endswith("…")


@pytest.mark.parametrize("body", [b"NaN", b'{"t": "nd", "dtype": "object", "shape": [1], '
                                  b'"data": [1]}', b'{"t": "pickle", "v": "gASV"}',
                                  b"[" * 100 + b"]" * 100])
def test_the_decoder_refuses_what_is_not_plain_data(body):
    with pytest.raises(wire.BadMessage):
        wire.decode(body)


def test_a_frame_over_the_cap_is_refused_before_it_is_read():
    import socket

    a, b = socket.socketpair()
    try:
        a.sendall((wire.MAX_BYTES + 1).to_bytes(4, "big"))
        with pytest.raises(wire.BadMessage):
            wire.receive(b)
    finally:
        a.close()
        b.close()


def test_a_check_that_binds_another_arm_reaches_the_students_functions(tmp_path):
    """``substituted`` and ``expect_cases(names=...)`` run on the trusted side, but the student's
    functions read the lab's ``arm`` in the kernel: the kernel's global is bound too, and put back
    (without it, the instructor's own answer failed every "another arm" case in the grader)."""
    from jerimun import Arm

    main = sys.modules["__main__"].__dict__
    exec("def reach():\n    return arm.a2\n", main)  # a student's function reading the lab's arm
    own = Arm()
    main["arm"] = own
    check = ("from jerimun import Arm\n"
             "from jerimun.checking import expect_cases, substituted\n"
             "arm = Arm()\n"
             "with substituted('arm', Arm(70, 150, 160, 95)):\n"
             "    assert reach() == 150, reach()\n"
             "assert reach() == 145, reach()\n"
             "expect_cases(reach, {'an arm with other link lengths': [((), 160.0)]},\n"
             "             name='reach', names={'arm': Arm(70, 160, 160, 95)})\n"
             "assert reach() == 145, reach()\n")
    try:
        assert run(tmp_path, check, {"reach": main["reach"]})["passed"]
        assert main["arm"] is own  # the kernel's own arm, put back
    finally:
        main.pop("reach", None)
        main.pop("arm", None)


def test_an_arm_crosses_with_its_calibration():
    import dataclasses

    from jerimun import Arm
    from jerimun.calibration import Calibration
    from jerimun.grading.checker import arm_data

    base = Arm().calibration
    other = Calibration(tuple(dataclasses.replace(j, servo_min_deg=25.0) for j in base.joints),
                        name="b")
    arm = answer_server.arm_from_data(arm_data(Arm(70, 150, 160, 95, calibration=other)))
    assert list(arm.lengths) == [70, 150, 160, 95]
    assert arm.calibration.joints == other.joints and arm.calibration.name == "b"
