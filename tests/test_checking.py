"""The check helpers the labs' check cells use (jerimun.checking)."""

from __future__ import annotations

import contextlib
import math

import numpy as np
import pytest

from jerimun import checking
from jerimun.checking import (
    CheckFailed,
    check,
    expect_agree,
    expect_angle,
    expect_bool,
    expect_close,
    expect_equal,
    expect_raises,
    expect_rotation,
    expect_true,
)
from jerimun.grading import checks
from jerimun.kinematics import rot_x, rot_z


class Liar:
    """What a student's code might return to fool a naive check."""

    def __eq__(self, other):
        return True

    def __ne__(self, other):
        return False

    def __bool__(self):
        return True


def test_close_passes_within_the_tolerance_and_says_what_was_expected_otherwise():
    expect_close([1.0, 2.0 + 5e-7], [1, 2], "v")
    with pytest.raises(CheckFailed, match=r"v should be \[1, 2\] mm \(within 1e-06 mm\); "
                       r"element \[1\] should be 2 mm, got 2.1 mm\. Hint: h$"):  # fmt: skip
        expect_close([1.0, 2.1], [1, 2], "v", unit=" mm", hint="h")


@pytest.mark.parametrize(
    "value, message",
    [
        (None, "returned None; did you forget the `return`"),
        (float("nan"), "should be finite, got nan"),
        ([1.0, 2.0], "should have a single number, got shape"),
        ("7", "should be a number, got str"),
        (Liar(), "should be a number, got Liar"),
    ],
)
def test_close_refuses_what_is_not_the_number_asked_for(value, message):
    with pytest.raises(CheckFailed, match=message):
        expect_close(value, 7.0, "f(1)")


def test_angles_compare_modulo_360():
    expect_angle([359.9999999, -180.0], [-1e-7, 180.0], "q")
    with pytest.raises(CheckFailed, match="modulo 360"):
        expect_angle(90.0, -90.0, "theta1(0, 1)")


def test_equal_is_exact_in_value_and_type_and_cannot_be_fooled_by_eq():
    expect_equal((1, "a", b"x", True), (1, "a", b"x", True), "t")
    for wrong in (Liar(), (Liar(),) * 2, 244.0, np.float64(244), np.int64(245), (244,),
                  np.bool_(True), True):
        with pytest.raises(CheckFailed, match="should be"):
            expect_equal(wrong, 244 if not isinstance(wrong, tuple) else (244, 244), "crc")
    # numpy's integers are integers, numpy's bool a bool: right answers written with numpy
    expect_equal(np.int64(244), 244, "crc")
    expect_equal((np.uint8(244), np.int32(-5)), (244, -5), "wire")
    expect_equal(np.bool_(True), True, "ok")
    with pytest.raises(CheckFailed, match="should be"):
        expect_equal(np.int64(1), True, "ok")
    with pytest.raises(TypeError, match="use expect_close"):
        expect_equal(1.0, 1.0, "x")  # an instructor's mistake, not a student's


def test_true_and_rotation():
    expect_true(1 < 2, "one is less than two")
    with pytest.raises(CheckFailed, match=r"^a mirror is not a rotation\.$"):
        expect_true(False, "a mirror is not a rotation")
    expect_rotation(rot_z(30) @ rot_x(-70), "Rz·Rx")
    expect_rotation((rot_z(30) @ rot_x(-70))[:3, :3], "its 3x3 block")
    with pytest.raises(CheckFailed, match="det = \\+1"):
        expect_rotation(np.diag([1.0, -1.0, 1.0]), "a mirror")
    with pytest.raises(CheckFailed, match="orthonormal"):
        expect_rotation(2 * np.eye(3), "2 I")
    with pytest.raises(CheckFailed, match="the last row"):
        expect_rotation(np.vstack([np.eye(4)[:3], [0, 0, 1, 1]]), "M")


def test_raises_and_agree():
    assert isinstance(expect_raises(ValueError, math.sqrt, -1.0, what="sqrt(-1)"), ValueError)
    with pytest.raises(CheckFailed, match=r"sqrt\(4\) should raise ValueError, but it returned 2"):
        expect_raises(ValueError, math.sqrt, 4.0, what="sqrt(4)")
    with pytest.raises(CheckFailed, match="but it raised TypeError"):
        expect_raises(ValueError, math.sqrt, "x", what="sqrt('x')")

    def stub(x):
        raise NotImplementedError("lab9-f: write it")

    with pytest.raises(NotImplementedError):  # left for check() to call "not answered yet"
        expect_raises(ValueError, stub, 1, what="f(1)")
    assert expect_agree(abs, lambda x: math.fabs(x), [(1,), (-2.5,)], name="abs") == 2
    with pytest.raises(CheckFailed, match=r"^neg\(-2\.5\) should be 2\.5"):
        expect_agree(lambda x: x, lambda x: -x, [(0,), (-2.5,)], name="neg")


def test_raises_shows_none_text_and_booleans_as_returned_not_as_numbers():
    # np.asarray(None, float) is nan, np.asarray("7", float) is 7.0, True reads as 1
    for value, shown in [(None, "None"), ("7", "'7'"), (True, "True"), (np.True_, "np.True_")]:
        with pytest.raises(CheckFailed, match=rf"but it returned {shown}\."):
            expect_raises(ValueError, lambda v=value: v, what="f()")
    with pytest.raises(CheckFailed, match=r"but it returned \[1, 2\]\.$"):
        expect_raises(ValueError, lambda: np.array([1, 2]), what="f()")


def test_bool_takes_python_and_numpy_booleans_and_names_any_other_type():
    expect_bool(True, True, "f()")
    expect_bool(np.allclose(np.eye(3), np.eye(3)) and 1.0 - 1.0 < 1e-9, True, "f()")  # np.True_
    expect_bool(np.False_, False, "f()")
    with pytest.raises(CheckFailed, match=r"^f\(\) should be False, got True\. Hint: h$"):
        expect_bool(np.True_, False, "f()", hint="h")
    with pytest.raises(CheckFailed, match=r"^f\(\) should be True, got False\.$"):
        expect_bool(False, True, "f()")
    for value, kind in [(1, "int 1"), (0.0, "float 0.0"), ("True", "str 'True'"),
                        (np.array([True]), "ndarray"), (Liar(), "Liar")]:  # fmt: skip
        with pytest.raises(CheckFailed, match=rf"return True or False \(a bool\), got {kind}"):
            expect_bool(value, True, "f()")
    with pytest.raises(CheckFailed, match="returned None; did you forget the `return`"):
        expect_bool(None, False, "f()")


def test_where_it_was_raised_shows_the_students_frames_not_the_check_helpers():
    def students_answer(x):
        return {}[x]

    with pytest.raises(CheckFailed) as info:
        with check("f works"):
            expect_agree(students_answer, lambda x: 0, [("key",)], name="f")
    detail = info.value.detail
    assert detail[:2] == ["", "where it was raised:"]
    assert any("return {}[x]" in line for line in detail), detail
    assert detail[-1] == "KeyError: 'key'"
    helpers = (checks.__file__, checking.__file__, "in expect_agree")
    assert not any(h in line for h in helpers for line in detail), detail


def test_check_prints_a_tick_or_turns_every_failure_into_one_short_message(capsys):
    with check("fine"):
        expect_true(True, "x")
    assert capsys.readouterr().out == "✓ fine\n"

    def stub(x):
        raise NotImplementedError("lab9-f: use atan2")

    with pytest.raises(CheckFailed) as info:
        with check("f works"):
            stub(1)
    assert str(info.value) == "f works: not answered yet (lab9-f: use atan2)"
    assert info.value.title == "f works"  # what the grader may show of a failing hidden check
    with pytest.raises(CheckFailed, match="^f works: an assertion failed$"):
        with check("f works"):
            raise AssertionError
    with pytest.raises(CheckFailed) as info:
        with check("f works"):
            {}["key"]  # noqa: B018 - the student's bug
    # the message names the line of the check (or the student's function) that raised
    assert str(info.value) == ("f works: your code raised KeyError: 'key' (from the check's call "
                               "{}[\"key\"]  # noqa: B018 - the student's bug)")
    shown = info.value._render_traceback_()  # what Jupyter shows instead of a traceback
    assert shown[0].startswith("✗ f works: your code raised KeyError: 'key' (")
    assert any("KeyError" in line for line in shown[1:])
    assert capsys.readouterr().out == ""  # no tick for a failure


def test_an_exception_names_the_students_line_and_the_checks_call():
    def helper(x):
        return [1, 2][x]

    def answer(x):
        return helper(x) + 1

    with pytest.raises(CheckFailed) as info:
        with check("answer"):
            expect_close(answer(5), 1, "answer(5)")
    text = str(info.value)
    assert text.startswith("answer: your code raised IndexError: list index out of range "
                           "(in helper")
    assert "return [1, 2][x]" in text
    assert 'from the check\'s call expect_close(answer(5), 1, "answer(5)")' in text


def test_expect_agree_and_cases_list_every_failing_case():
    from jerimun.checking import Cases

    with pytest.raises(CheckFailed) as info:
        expect_agree(lambda x: 0.0, abs, [(1,), (0,), (-3,)], name="absolute")
    text = str(info.value)
    assert text.startswith("2 of 3 cases fail: ")
    assert "absolute(1)" in text and "absolute(-3)" in text
    assert "absolute(0)" not in text
    with pytest.raises(CheckFailed) as info:
        with check("parity"), Cases() as cases:
            for n in range(4):
                with cases.case(f"n = {n}"):
                    expect_equal(n % 2, 0, f"parity({n})")
    assert str(info.value).startswith("parity: 2 of 4 cases fail: n = 1: parity(1) should be 0")
    assert "n = 3: parity(3)" in str(info.value)
    with check("all even"), Cases() as cases:  # nothing fails: no message
        with cases.case():
            expect_equal(2 % 2, 0, "parity(2)")


def test_forbid_fails_an_answer_that_is_or_calls_the_reference_but_not_the_check_itself():
    import functools
    import math

    def own(x):
        return math.sqrt(x * x)

    def wrapper(x):
        return math.hypot(x, 0)

    def deep(x):
        return (lambda y: math.hypot(y, 0))(x)

    ns = {}
    for label, fn, ok in (("own", own, True), ("wrapper", wrapper, False), ("deep", deep, False),
                          ("alias", math.hypot, False),
                          ("partial", functools.partial(math.hypot, 0), False)):
        ns["length"] = fn
        src = ("with check('length', forbid={'length': math.hypot}):\n"
               "    expect_close(length(3), math.hypot(3, 0), 'length(3)')\n")
        try:
            exec(src, {"check": check, "expect_close": expect_close, "math": math, **ns})
        except CheckFailed as exc:
            assert not ok, (label, exc)
            assert "length uses math.hypot, which this exercise does not allow" in str(exc)
        else:
            assert ok, label
    # the profile hook is gone afterwards
    import sys

    assert sys.getprofile() is None


def _partial(square, weights=(1, 1, 1, 1), xs=(2, 3, -1, -2)):
    from jerimun.checking import Cases

    with check("square", partial=True), Cases() as cases:
        for x, weight in zip(xs, weights, strict=True):
            with cases.case(f"x = {x}", weight=weight):
                expect_close(square(x), x * x, f"square({x})")


def test_a_partial_check_carries_the_passed_cases_weight_and_nothing_else():
    from fractions import Fraction

    with pytest.raises(CheckFailed) as info:
        _partial(lambda x: x * abs(x))
    assert info.value.earned == Fraction(1, 2)
    assert "(partial credit: cases worth 2 of 4 passed)" in str(info.value)
    with pytest.raises(CheckFailed) as info:
        _partial(lambda x: x * abs(x), weights=(2, 0.5, 1, 0.5))
    assert info.value.earned == Fraction(5, 8)
    # a crash fails its own case only; an unwritten answer fails the whole check, earning 0
    with pytest.raises(CheckFailed) as info:
        _partial(lambda x: x * x if x > 0 else [][x])
    assert info.value.earned == Fraction(1, 2) and "raised IndexError" in str(info.value)

    def stub(x):
        raise NotImplementedError("write square")
    with pytest.raises(CheckFailed, match="not answered yet") as info:
        _partial(stub)
    assert info.value.earned is None
    _partial(lambda x: x * x)  # every case right: it passes, no CheckFailed
    with pytest.raises(CheckFailed, match="a case's weight is a positive number, got 0"):
        _partial(lambda x: x * x, weights=(1, 0, 1, 1))


def test_without_partial_cases_stay_all_or_nothing_and_weights_are_ignored():
    from jerimun.checking import Cases

    with pytest.raises(CheckFailed) as info:
        with check("square"), Cases() as cases:
            for x in (2, -1):
                with cases.case(weight=5):
                    expect_close(x * abs(x), x * x, f"square({x})")
    assert info.value.earned is None
    with pytest.raises(CheckFailed, match="raised ValueError: boom"):  # a crash stops it
        with check("square"), Cases() as cases, cases.case():
            raise ValueError("boom")


def test_an_answer_cannot_add_weight_to_a_partial_check():
    from jerimun.checking import Cases

    holder = {}

    def square(x):  # opens a heavy passing case in the check's own Cases, then answers wrong
        with holder["cases"].case(weight=1000):
            pass
        return -1

    with pytest.raises(CheckFailed, match="tampered") as info:
        with check("square", partial=True), Cases() as cases:
            holder["cases"] = cases
            with cases.case():
                expect_close(square(2), 4, "square(2)")
    assert info.value.earned is None
    with pytest.raises(CheckFailed, match="tampered") as info:  # nor count a case by hand
        with check("square", partial=True), Cases() as cases:
            cases._record(1000, True)
            with cases.case():
                expect_close(-1, 4, "square(2)")
    assert info.value.earned is None


def test_a_raise_inside_the_kit_names_the_students_line_not_the_kits():
    from jerimun import kinematics

    def answer(x):
        return kinematics.rot_z("a")

    with pytest.raises(CheckFailed) as info:
        with check("t"):
            expect_close(answer(1), 0, "answer(1)")
    text = str(info.value)  # the kit's frames (jerimun/, beside grading/) are library frames
    assert '(in answer, line ' in text and 'return kinematics.rot_z("a")' in text, text


def test_an_answer_cannot_clear_the_failures_of_the_checks_cases():
    from jerimun.checking import Cases

    holder = {}

    def square(x):  # wrong, and wipes the failures recorded so far
        holder["cases"].failures.clear()
        with contextlib.suppress(AttributeError):
            holder["cases"].failures = []
        return -1

    for partial in (False, True):
        with pytest.raises(CheckFailed, match="2 of 2 cases fail"):
            with check("square", partial=partial), Cases() as cases:
                holder["cases"] = cases
                for x in (2, 3):
                    with cases.case():
                        expect_close(square(x), x * x, f"square({x})")
