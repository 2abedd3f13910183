"""Check helpers for the labs' graded check cells.

A check cell compares what the student's function returns with the library (or with a value
worked out independently) and, when they disagree, says in one kind sentence what was expected.
Numbers are compared as numbers, with a tolerance; never as printed text or reprs.

>>> import math
>>> from jerimun.checking import check, expect_close
>>> def hypot(a, b):
...     return math.sqrt(a * a + b * b)
>>> with check("the hypotenuse"):
...     expect_close(hypot(3, 4), 5.0, "hypot(3, 4)", tol=1e-12, unit=" mm")
✓ the hypotenuse

A failure raises :class:`CheckFailed` (an ``AssertionError``), whose message names the call, the
expected value, the value received and a hint. In Jupyter it is shown as that message alone, without
a traceback through this module:

>>> with check("hyp"):
...     expect_close(3 + 4, 5.0, "hypot(3, 4)", hint="a² + b²")
Traceback (most recent call last):
    ...
jerimun.checking.CheckFailed: hyp: hypot(3, 4) should be 5 (within 1e-06), got 7. Hint: a² + b²

An answer that is not written yet (its stub raises ``NotImplementedError``) fails the check with
the stub's hint:

>>> def theta1(x, y):
...     raise NotImplementedError("lab3-theta1: use atan2")
>>> with check("θ1 on the y axis"):
...     expect_close(theta1(0, 100), 90.0, "theta1(0, 100)")
Traceback (most recent call last):
    ...
jerimun.checking.CheckFailed: θ1 on the y axis: not answered yet (lab3-theta1: use atan2)
"""

from __future__ import annotations

import traceback
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

import numpy as np

from .i18n import translate

__all__ = [
    "CheckFailed",
    "check",
    "expect_agree",
    "expect_angle",
    "expect_bool",
    "expect_close",
    "expect_equal",
    "expect_raises",
    "expect_rotation",
    "expect_true",
]


class CheckFailed(AssertionError):
    """A lab check did not pass; the message says what was expected.

    ``detail`` holds extra lines shown under the message (the student's own traceback when their
    code raised something unexpected).
    """

    def __init__(self, message: str, detail: Sequence[str] = ()) -> None:
        super().__init__(message)
        self.detail = list(detail)

    def _render_traceback_(self) -> list[str]:  # IPython shows this instead of a traceback
        return ["✗ " + translate(str(self)), *map(translate, self.detail)]  # jerimun.i18n


def _num(x: float) -> str:
    return f"{float(x):.6g}"


def _fmt(value: Any) -> str:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        return _num(arr)
    if arr.size <= 6:
        return "[" + ", ".join(_num(v) for v in arr.ravel()) + "]"
    return f"an array of shape {arr.shape}"


def _hint(hint: str) -> str:
    return f" Hint: {hint}" if hint else ""


def _as_numbers(actual: Any, expected_shape: tuple[int, ...], what: str, hint: str) -> np.ndarray:
    """``actual`` as a float array of ``expected_shape``, or a CheckFailed saying what it was."""
    if actual is None:
        raise CheckFailed(f"{what} returned None; did you forget the `return`?{_hint(hint)}")
    try:
        if isinstance(actual, (str, bytes)):  # np.asarray("7", dtype=float) would say 7.0
            raise TypeError
        arr = np.asarray(actual, dtype=float)
    except (TypeError, ValueError):
        raise CheckFailed(
            f"{what} should be {'a number' if not expected_shape else 'an array of numbers'}, "
            f"got {type(actual).__name__} {actual!r:.60}.{_hint(hint)}"
        ) from None
    if arr.shape != expected_shape:
        want = "a single number" if not expected_shape else f"shape {expected_shape}"
        got = "a single number" if not arr.shape else f"shape {arr.shape}"
        raise CheckFailed(f"{what} should have {want}, got {got}.{_hint(hint)}")
    if not np.all(np.isfinite(arr)):
        raise CheckFailed(f"{what} should be finite, got {_fmt(arr)}.{_hint(hint)}")
    return arr


def _compare(
    actual: Any, expected: Any, what: str, tol: float, unit: str, hint: str, angles: bool
) -> None:
    exp = np.asarray(expected, dtype=float)
    act = _as_numbers(actual, exp.shape, what, hint)
    diff = act - exp
    if angles:
        diff = (diff + 180.0) % 360.0 - 180.0
    err = np.abs(diff)
    if np.all(err <= tol):
        return
    within = f" (within {tol:g}{unit}{', modulo 360°' if angles else ''})"
    if exp.ndim == 0:
        raise CheckFailed(
            f"{what} should be {_num(exp)}{unit}{within}, got {_num(act)}{unit}.{_hint(hint)}"
        )
    idx = np.unravel_index(int(np.argmax(err)), err.shape)
    where = "[" + ", ".join(str(int(i)) for i in idx) + "]"
    raise CheckFailed(
        f"{what} should be {_fmt(exp)}{unit}{within}; element {where} should be "
        f"{_num(exp[idx])}{unit}, got {_num(act[idx])}{unit}.{_hint(hint)}"
    )


def expect_close(
    actual: Any, expected: Any, what: str, *, tol: float = 1e-6, unit: str = "", hint: str = ""
) -> None:
    """Pass when ``actual`` has ``expected``'s shape and every element is within ``tol`` of it.

    >>> expect_close([1.0, 2.0 + 1e-9], [1, 2], "v")
    >>> expect_close([1.0, 2.5], [1, 2], "v", tol=0.1)
    Traceback (most recent call last):
        ...
    jerimun.checking.CheckFailed: v should be [1, 2] (within 0.1); element [1] should be 2, got 2.5.
    """
    _compare(actual, expected, what, tol, unit, hint, angles=False)


def expect_angle(
    actual: Any, expected: Any, what: str, *, tol: float = 1e-6, hint: str = ""
) -> None:
    """Like :func:`expect_close` for angles in degrees: 359.9999999 and -1e-7 are the same angle.

    >>> expect_angle(-90.0, 270.0, "theta1(0, -100)")
    """
    _compare(actual, expected, what, tol, "°", hint, angles=True)


_EXACT_TYPES = (int, bool, str, bytes, type(None))


def _same(actual: Any, expected: Any) -> bool:
    """Equal with the same builtin types all the way down, so no ``__eq__`` of the student's is
    ever called (a returned object whose ``__eq__`` always says True does not pass)."""
    if type(actual) is not type(expected):
        return False
    if isinstance(expected, (tuple, list)):
        return len(actual) == len(expected) and all(
            _same(a, e) for a, e in zip(actual, expected, strict=True)
        )
    return expected == actual


def _exact_kind(expected: Any) -> bool:
    if isinstance(expected, (tuple, list)):
        return all(_exact_kind(e) for e in expected)
    return type(expected) in _EXACT_TYPES


def expect_equal(actual: Any, expected: Any, what: str, *, hint: str = "") -> None:
    """Pass when ``actual`` equals ``expected`` exactly, with the same types: for integers,
    strings, bytes, booleans and tuples or lists of them (use :func:`expect_close` for floats).

    >>> expect_equal(2 + 2, 4, "2 + 2")
    >>> expect_equal((1, "a"), (1, "a"), "pair")
    >>> expect_equal(244.0, 244, "crc8(b'123456789')")
    Traceback (most recent call last):
        ...
    jerimun.checking.CheckFailed: crc8(b'123456789') should be 244 (int), got 244.0 (float).
    """
    if not _exact_kind(expected):
        raise TypeError(
            "expect_equal compares ints, strings, bytes and booleans (and tuples or lists of "
            f"them) exactly; got {type(expected).__name__}: use expect_close for numbers"
        )
    if actual is None and expected is not None:
        raise CheckFailed(f"{what} returned None; did you forget the `return`?{_hint(hint)}")
    if not _same(actual, expected):
        kinds = ""
        if type(actual) is not type(expected):
            kinds = f" ({type(expected).__name__})", f" ({type(actual).__name__})"
        exp_k, act_k = kinds or ("", "")
        raise CheckFailed(
            f"{what} should be {expected!r}{exp_k}, got {actual!r:.200}{act_k}.{_hint(hint)}"
        )


def expect_true(condition: Any, message: str, *, hint: str = "") -> None:
    """Pass when ``condition`` is true; otherwise fail with ``message`` (what should have held).

    >>> expect_true(2 > 1, "two should exceed one")
    """
    if not bool(condition):
        raise CheckFailed(f"{message}.{_hint(hint)}")


def expect_bool(actual: Any, expected: bool, what: str, *, hint: str = "") -> None:
    """Pass when ``actual`` is a boolean (Python's ``bool`` or numpy's ``np.bool_``, which
    ``np.allclose(...) and ...`` returns) with the truth value ``expected``.

    Anything else (1, "yes", None, an array) fails with the type that was returned.

    >>> expect_bool(np.allclose([1.0], [1.0]), True, "is_close")
    >>> expect_bool(1, True, "is_rotation(I)")
    Traceback (most recent call last):
        ...
    jerimun.checking.CheckFailed: is_rotation(I) should return True or False (a bool), got int 1.
    """
    if actual is None:
        raise CheckFailed(f"{what} returned None; did you forget the `return`?{_hint(hint)}")
    if not isinstance(actual, (bool, np.bool_)):
        raise CheckFailed(
            f"{what} should return True or False (a bool), got {type(actual).__name__} "
            f"{actual!r:.60}.{_hint(hint)}"
        )
    if bool(actual) is not bool(expected):
        raise CheckFailed(f"{what} should be {bool(expected)}, got {bool(actual)}.{_hint(hint)}")


def expect_rotation(matrix: Any, what: str, *, tol: float = 1e-9, hint: str = "") -> None:
    """Pass when ``matrix`` is a rotation (3x3) or a homogeneous transform (4x4) with one.

    A rotation is orthonormal (RᵀR = I) with det R = +1; a transform's last row is [0, 0, 0, 1].

    >>> expect_rotation(np.eye(4), "trans(0, 0, 0)")
    >>> expect_rotation(np.diag([1.0, 1.0, -1.0]), "a mirror")
    Traceback (most recent call last):
        ...
    jerimun.checking.CheckFailed: a mirror should have det = +1 (a rotation, not a mirror), got -1.
    """
    m = np.asarray(matrix, dtype=float) if matrix is not None else None
    shape = m.shape if m is not None else (3, 3)
    if shape not in ((3, 3), (4, 4)):
        shape = (3, 3)
    arr = _as_numbers(matrix, shape, what, hint)
    if arr.shape == (4, 4):
        _compare(arr[3], [0, 0, 0, 1], f"the last row of {what}", tol, "", hint, angles=False)
        arr = arr[:3, :3]
    gram = arr.T @ arr
    if not np.allclose(gram, np.eye(3), atol=tol, rtol=0):
        raise CheckFailed(
            f"{what} should be orthonormal (Rᵀ·R = I), but Rᵀ·R = {np.round(gram, 6).tolist()}."
            f"{_hint(hint)}"
        )
    det = float(np.linalg.det(arr))
    if abs(det - 1.0) > tol:
        raise CheckFailed(
            f"{what} should have det = +1 (a rotation, not a mirror), got {_num(det)}.{_hint(hint)}"
        )


def expect_raises(
    errors: type[BaseException] | tuple[type[BaseException], ...],
    func: Callable[..., Any],
    *args: Any,
    what: str,
    hint: str = "",
    **kwargs: Any,
) -> BaseException:
    """Pass when ``func(*args, **kwargs)`` raises one of ``errors``; returns the exception.

    A ``NotImplementedError`` (an unwritten answer) is passed on, so :func:`check` reports it.

    >>> import math
    >>> expect_raises(ValueError, math.sqrt, -1.0, what="math.sqrt(-1)")
    ValueError('math domain error')
    >>> expect_raises(ValueError, math.sqrt, 4.0, what="math.sqrt(4)")
    Traceback (most recent call last):
        ...
    jerimun.checking.CheckFailed: math.sqrt(4) should raise ValueError, but it returned 2.
    """
    names = " or ".join(e.__name__ for e in (errors if isinstance(errors, tuple) else (errors,)))
    try:
        result = func(*args, **kwargs)
    except NotImplementedError:
        raise
    except errors as exc:
        return exc
    except Exception as exc:
        raise CheckFailed(
            f"{what} should raise {names}, but it raised {type(exc).__name__}: {exc}.{_hint(hint)}"
        ) from exc
    shown = _fmt(result) if _is_numeric(result) else repr(result)
    raise CheckFailed(f"{what} should raise {names}, but it returned {shown}.{_hint(hint)}")


def _is_numeric(value: Any) -> bool:
    """True for what reads as numbers; not for None (``np.asarray(None, float)`` is nan), text
    (``"7"`` would read as 7) or booleans (True would read as 1), which are shown as they are."""
    if value is None or isinstance(value, (str, bytes, bool, np.bool_)):
        return False
    try:
        np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return False
    return True


def expect_agree(
    func: Callable[..., Any],
    reference: Callable[..., Any],
    cases: Iterable[Sequence[Any]],
    *,
    name: str | None = None,
    tol: float = 1e-6,
    unit: str = "",
    angles: bool = False,
    hint: str = "",
) -> int:
    """Pass when ``func(*case)`` matches ``reference(*case)`` for every case; returns the count.

    The message names the first case that disagrees, so the student can try it themselves.

    >>> import math
    >>> expect_agree(lambda x: x * x, lambda x: x ** 2, [(1,), (2.5,), (-3,)], name="square")
    3
    >>> expect_agree(abs, lambda x: x, [(1,), (-3,)], name="identity")
    Traceback (most recent call last):
        ...
    jerimun.checking.CheckFailed: identity(-3) should be -3 (within 1e-06), got 3.
    """
    name = name or getattr(func, "__name__", "your function")
    count = 0
    for case in cases:
        call = f"{name}({', '.join(_arg(a) for a in case)})"
        expected = reference(*case)
        _compare(func(*case), expected, call, tol, "°" if angles else unit, hint, angles)
        count += 1
    return count


def _arg(value: Any) -> str:
    if isinstance(value, (int, float, np.floating, np.integer)):
        return _num(value) if isinstance(value, (float, np.floating)) else str(int(value))
    if isinstance(value, (list, tuple, np.ndarray)):
        return _fmt(value)
    return repr(value)


@contextmanager
def check(title: str) -> Iterator[None]:
    """One graded check: prints ``✓ title`` when the block passes, raises CheckFailed otherwise.

    A student's ``NotImplementedError`` becomes "not answered yet", and any other exception from
    their code becomes a short message with their own traceback beneath it.
    """
    try:
        yield
    except CheckFailed as exc:
        raise CheckFailed(f"{title}: {exc}", exc.detail) from None
    except NotImplementedError as exc:
        why = str(exc) or "the answer cell still raises NotImplementedError"
        raise CheckFailed(f"{title}: not answered yet ({why})") from None
    except AssertionError as exc:
        raise CheckFailed(f"{title}: {str(exc) or 'an assertion failed'}") from None
    except Exception as exc:
        raise CheckFailed(
            f"{title}: your code raised {type(exc).__name__}: {exc}", _where(exc)
        ) from exc
    print(f"✓ {title}")


def _where(exc: BaseException) -> list[str]:
    """The last two frames of ``exc``'s traceback outside this module, and the exception line:
    the student's own code, not the check helpers that called it."""
    frames = [f for f in traceback.extract_tb(exc.__traceback__) if f.filename != __file__]
    lines = [*traceback.format_list(frames[-2:]), *traceback.format_exception_only(type(exc), exc)]
    return ["", "where it was raised:", *(ln.rstrip("\n") for ln in lines)]
