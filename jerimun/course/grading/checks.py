"""Check helpers for the labs' graded check cells (labs import them as ``jerimun.checking``).

This is the runtime side of the grader: the same code runs when a student runs a check cell in
Jupyter and inside the grading kernel, where :mod:`~jerimun.course.grading.kernel_guard` trusts it
and certifies what it decides. Released labs keep ``from jerimun.checking import ...`` (answers may
import neither module: the scan flags ``jerimun.grading`` and ``jerimun.checking``), and the
classes are named ``jerimun.checking.CheckFailed`` and ``jerimun.checking.Cases``, their public
path.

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

Checks that no answer can foresee (issue 23) compare the answer with a reference on cases grouped
by kind: :func:`expect_cases` takes ``{"a negative, non-integer angle": [...], ...}``; the visible
check lists one example of every kind, the hidden check draws more of each kind for the run from
:func:`case_rng` (seeded by ``JERIMUN_CHECK_SEED``, which the grader sets, else
:data:`DEFAULT_SEED`) and, when one fails, names only the kind and its visible example.
:func:`expect_fresh` checks what every answer keeps (inputs unchanged, a new result per call, the
same answer twice) through :func:`call_report`, which a trusted proxy of the student's function
provides itself; ``names=`` (or :func:`substituted`) runs cases on another arm.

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

import os
import traceback
import weakref
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from fractions import Fraction
from typing import Any

import numpy as np

from jerimun._moved import public_name
from jerimun.i18n import translate

_KIT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # jerimun/

__all__ = [
    "Cases",
    "CheckFailed",
    "call_report",
    "case_rng",
    "check",
    "expect_agree",
    "expect_angle",
    "expect_bool",
    "expect_cases",
    "expect_close",
    "expect_equal",
    "expect_fraction",
    "expect_fresh",
    "expect_raises",
    "expect_rotation",
    "expect_same_items",
    "expect_true",
    "recording",
    "run_seed",
    "substituted",
    "uses_data",
]


class CheckFailed(AssertionError):
    """A lab check did not pass; the message says what was expected.

    ``detail`` holds extra lines shown under the message (the student's own traceback when their
    code raised something unexpected).
    """

    def __init__(self, message: str, detail: Sequence[str] = (), title: str | None = None,
                 earned: Fraction | None = None) -> None:
        super().__init__(message)
        self.detail = list(detail)
        #: the title of the :func:`check` that failed: the property it tests, which the grader
        #: may show for a hidden check (never its message, code or data)
        self.title = title
        #: a partial check's share of its points (0 <= earned < 1), None when all or nothing;
        #: the grader believes it only from a check written in the instructor's check cell
        self.earned = earned

    def _render_traceback_(self) -> list[str]:  # IPython shows this instead of a traceback
        return ["✗ " + translate(str(self)), *map(translate, self.detail)]  # jerimun.i18n


CheckFailed.__module__ = "jerimun.checking"  # its public name (messages, tracebacks, pickles)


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
    if angles is True:
        diff = (diff + 180.0) % 360.0 - 180.0
    elif angles:  # a mask: which elements are angles (k, alpha, beta, gamma: the last three)
        mask = np.broadcast_to(np.asarray(angles, dtype=bool), diff.shape)
        diff = np.where(mask, (diff + 180.0) % 360.0 - 180.0, diff)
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
    if exp.size > 6:  # the shape is right: say which element is wrong, not "should be an array"
        raise CheckFailed(
            f"{what} is wrong at element {where}: it should be {_num(exp[idx])}{unit}, got "
            f"{_num(act[idx])}{unit}{within}.{_hint(hint)}"
        )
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
    if type(expected) is int and isinstance(actual, np.integer):
        return int(actual) == expected  # numpy's integers are integers
    if type(expected) is bool and isinstance(actual, np.bool_):
        return bool(actual) is expected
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
    numpy's integers count as integers and ``np.bool_`` as a bool; floats never do.

    >>> expect_equal(2 + 2, 4, "2 + 2")
    >>> expect_equal((np.int64(10), np.uint8(244)), (10, 244), "numpy integers")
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
    count, failures = 0, []
    for case in cases:
        call = f"{name}({', '.join(_arg(a) for a in case)})"
        expected = reference(*case)
        try:
            _compare(func(*case), expected, call, tol, "°" if angles else unit, "", angles)
        except CheckFailed as exc:
            failures.append(str(exc))
        count += 1
    _report(failures, count, hint)
    return count


def _report(failures: list[str], count: int, hint: str, most: int = 8) -> None:
    """Raise one CheckFailed listing every failing case (at most ``most`` of them, then a count)."""
    if not failures:
        return
    if len(failures) == 1:
        raise CheckFailed(f"{failures[0]}{_hint(hint)}")
    # each case's own hint once, at the end, not repeated after every case
    bases, hints = [], [hint] if hint else []
    for text in failures:
        base, _, own = text.partition(" Hint: ")
        base = base.rstrip()
        bases.append(base if base.endswith(".") else base + ".")  # whole sentences, each one
        if own and own not in hints:  # translatable on its own
            hints.append(own)
    shown = " ".join(bases[:most]) + (" ..." if len(bases) > most else "")
    raise CheckFailed(f"{len(failures)} of {count} cases fail: {shown}{_hint('; '.join(hints))}")


class Cases:
    """Collects the failures of several cases, so a check lists every failing case, not the first.

    Each ``with cases.case(label):`` block is one case; a :class:`CheckFailed` inside it is kept
    and the next case runs. Leaving the ``with Cases()`` block raises one CheckFailed naming every
    failing case. Anything else the student's code raises stops the check as usual.

    >>> with check("square"), Cases() as cases:
    ...     for x, want in ((2, 4), (3, 9), (-1, 1)):
    ...         with cases.case():
    ...             expect_close(x * abs(x), want, f"square({x})")
    Traceback (most recent call last):
        ...
    jerimun.checking.CheckFailed: square: square(-1) should be 1 (within 1e-06), got -1.

    Inside ``check(title, partial=True)`` each case has a ``weight`` (1 unless given) and the
    check earns the weight of the cases that passed, as a fraction of their total: see
    :func:`check`. There a case whose code raises (a ``ValueError``, a ``TypeError``) fails that
    case only; an unwritten answer (``NotImplementedError``) still fails the whole check.
    """

    def __init__(self, hint: str = "") -> None:
        self.hint = hint
        _FAILURES[self] = []
        self.count = 0
        self._record: Callable[[float, bool], None] | None = None

    @property
    def failures(self) -> list[str]:
        """The failing cases' messages so far (a copy: an answer that clears it changes nothing)."""
        return list(_FAILURES.get(self, ()))

    def __enter__(self) -> Cases:
        import sys

        opened = _OPEN[-1] if _OPEN else None
        # only the partial check opened in the same cell (the same frame) takes this block's
        # weights; a Cases opened anywhere else (an answer's own) tallies nothing there
        if opened is not None and opened[0] is sys._getframe(1):
            self._record = opened[1]
        return self

    @contextmanager
    def case(self, label: str = "", *, weight: float = 1) -> Iterator[None]:
        record = self._record
        if record is not None and not (
                isinstance(weight, (int, float)) and not isinstance(weight, bool)
                and 0 < weight < float("inf")):
            raise TypeError(f"a case's weight is a positive number, got {weight!r}")
        self.count += 1
        try:
            yield
        except CheckFailed as exc:
            _FAILURES[self].append(f"{label}: {exc}" if label else str(exc))
            if record is not None:
                record(weight, False)
            return
        except NotImplementedError:
            raise
        except Exception as exc:
            if record is None:
                raise
            # a partial check: this case fails, the next one runs
            text = f"your code raised {type(exc).__name__}: {exc}{_raised_at(exc)}"
            _FAILURES[self].append(f"{label}: {text}" if label else text)
            record(weight, False)
            return
        if record is not None:
            record(weight, True)

    def __exit__(self, kind: Any, exc: Any, tb: Any) -> None:
        if kind is None:
            _report(self.failures, max(self.count, len(self.failures)), self.hint)


Cases.__module__ = "jerimun.checking"
_CASE_CODE = Cases.case.__wrapped__.__code__  # type: ignore[attr-defined]
#: each Cases' failures, kept outside the object, so the notebook's ``cases`` name (which answer
#: code can reach) gives no handle on them
_FAILURES: weakref.WeakKeyDictionary[Cases, list[str]] = weakref.WeakKeyDictionary()
#: the partial checks open now, innermost last: (the frame of the cell that opened it, its tally)
_OPEN: list[tuple[Any, Callable[[float, bool], None]]] = []


def _arg(value: Any) -> str:
    if isinstance(value, (int, float, np.floating, np.integer)):
        return _num(value) if isinstance(value, (float, np.floating)) else str(int(value))
    if isinstance(value, (list, tuple, np.ndarray)) and _is_numeric(value):
        return _fmt(value)
    if isinstance(value, (list, tuple)):
        return f"a {type(value).__name__} of {len(value)}"
    if callable(value):
        return getattr(value, "__name__", "a function")
    return repr(value)[:60]


def _label(obj: Any) -> str:
    module = getattr(obj, "__module__", None) or ""
    name = getattr(obj, "__qualname__", None) or getattr(obj, "__name__", None) or repr(obj)
    return f"{public_name(module)}.{name}" if module else name  # jerimun.kinematics.rot_y


def _unwrap(obj: Any) -> Any:
    for _ in range(8):  # functools.partial, a bound method, a numpy dispatcher, a decorator
        inner = getattr(obj, "func", None) or getattr(obj, "__func__", None) or getattr(
            obj, "_implementation", None) or getattr(obj, "__wrapped__", None)
        if inner is None or inner is obj:
            return obj
        obj = inner
    return obj


def _codes(obj: Any) -> set[Any]:
    """The code objects of a function and of every function defined inside it."""
    code = getattr(_unwrap(obj), "__code__", None)
    found: set[Any] = set()
    stack = [code] if code is not None else []
    while stack:
        c = stack.pop()
        if c in found:
            continue
        found.add(c)
        stack.extend(k for k in c.co_consts if hasattr(k, "co_code"))
    return found


class _Tripwire:
    """A profile hook noting when a banned function runs *inside* a student's answer.

    A call of the banned function counts only when the answer's own code is on the stack above
    it, so the check itself may still call the kit's reference to compare with.
    """

    def __init__(self, answers: dict[str, Any], banned: dict[str, tuple[Any, ...]]) -> None:
        self.found: list[str] = []
        self.answer_codes: dict[Any, str] = {}
        for name, obj in answers.items():
            for code in _codes(obj):
                self.answer_codes.setdefault(code, name)
        self.by_code: dict[Any, tuple[str, set[str]]] = {}
        self.by_id: dict[int, tuple[str, set[str]]] = {}
        for name, objs in banned.items():
            for obj in objs:
                target = _unwrap(obj)
                code = getattr(target, "__code__", None)
                entry = (self.by_code if code is not None else self.by_id).setdefault(
                    code if code is not None else id(obj), (_label(obj), set()))
                entry[1].add(name)
                # the answer *is* the banned function (rot_y = kin.rot_y, a partial of it)
                if _unwrap(answers.get(name)) is target or (
                        code is not None and code in _codes(answers.get(name))):
                    self._note(name, _label(obj))

    def _note(self, name: str, label: str) -> None:
        text = f"{name} uses {label}"
        if text not in self.found:
            self.found.append(text)

    def __call__(self, frame: Any, event: str, arg: Any) -> None:
        if event == "call":
            hit = self.by_code.get(frame.f_code)
            up = frame.f_back
        elif event == "c_call":
            hit = self.by_id.get(id(arg))
            up = frame
        else:
            return
        if hit is None:
            return
        label, names = hit
        while up is not None:
            name = self.answer_codes.get(up.f_code)
            if name in names:
                self._note(name, label)
                return
            up = up.f_back


def _banned(forbid: dict[str, Any], ns: dict[str, Any]) -> tuple[dict, dict]:
    answers = {name: ns.get(name) for name in forbid}
    banned = {name: tuple(v) if isinstance(v, (tuple, list)) else (v,)
              for name, v in forbid.items()}
    return answers, banned


@contextmanager
def check(title: str, *, forbid: dict[str, Any] | None = None,
          partial: bool = False) -> Iterator[None]:
    """One graded check: prints ``✓ title`` when the block passes, raises CheckFailed otherwise.

    A student's ``NotImplementedError`` becomes "not answered yet", and any other exception from
    their code becomes a short message with their own traceback beneath it.

    ``forbid`` maps an answer's name to what it may not call (a function, or a tuple of them):
    the check fails, saying so, when the answer is that function or calls it, directly or through
    a helper, while the block runs; the check itself may still call it to compare with.

    >>> import math
    >>> def hyp(a, b):
    ...     return math.hypot(a, b)
    >>> with check("hyp by hand", forbid={"hyp": math.hypot}):
    ...     expect_close(hyp(3, 4), math.hypot(3, 4), "hyp(3, 4)")
    Traceback (most recent call last):
        ...
    jerimun.checking.CheckFailed: hyp by hand: hyp uses math.hypot, which this exercise does not \
allow (write it yourself), so it earns nothing here

    ``partial=True`` gives partial credit: the check's :class:`Cases` block weighs its cases
    (``cases.case(label, weight=2)``; 1 unless given) and when some fail, the CheckFailed says
    which and carries ``earned``, the passed cases' weight over the total (a
    :class:`fractions.Fraction`); the grader turns it into points. Anything else that fails in
    the block (an ``expect_...`` outside the cases, an unwritten answer, a ``forbid``) earns 0.
    Without ``partial`` a check is all or nothing and weights are ignored.

    >>> with check("squares", partial=True), Cases() as cases:
    ...     for x, want, weight in ((2, 4, 1), (3, 9, 2), (-1, 1, 1)):
    ...         with cases.case(f"x = {x}", weight=weight):
    ...             expect_close(x * abs(x), want, f"square({x})")
    Traceback (most recent call last):
        ...
    jerimun.checking.CheckFailed: squares: x = -1: square(-1) should be 1 (within 1e-06), got -1. \
(partial credit: cases worth 3 of 4 passed)
    >>> try:
    ...     with check("squares", partial=True), Cases() as cases:
    ...         for x in (2, 3, -1):
    ...             with cases.case(weight=1 + (x == 3)):
    ...                 expect_close(x * abs(x), x * x, f"square({x})")
    ... except CheckFailed as exc:
    ...     print(exc.earned)
    3/4
    """
    import sys

    wire = None
    caller = sys._getframe(2)  # the cell's frame (this generator <- contextmanager <- cell)
    if forbid:
        wire = _Tripwire(*_banned(forbid, caller.f_globals))
        previous = sys.getprofile()
        sys.setprofile(wire)
    tally = [0.0, 0.0]  # weight passed, weight in all (only the cases of this cell's Cases)
    tampered: list[str] = []
    if partial:
        _OPEN.append((caller, _tally(caller, tally, tampered)))
        opened = _OPEN[-1]
    try:
        try:
            yield
        finally:
            if wire is not None:
                sys.setprofile(previous)
            if partial and opened in _OPEN:
                _OPEN.remove(opened)
        if wire is not None and wire.found:
            raise CheckFailed(_forbidden(wire.found))
        if tampered:
            raise CheckFailed(tampered[0])
    except CheckFailed as exc:
        if wire is not None and wire.found and not str(exc).startswith(_forbidden(wire.found)):
            raise CheckFailed(f"{title}: {_forbidden(wire.found)}", title=title) from None
        if tampered:
            raise CheckFailed(f"{title}: {tampered[0]}", title=title) from None
        earned = None
        if partial and tally[1] > 0 and tally[0] < tally[1] and not (
                wire is not None and wire.found):
            earned = _fraction(tally[0], tally[1])
        if earned is not None:
            raise CheckFailed(
                f"{title}: {exc} (partial credit: cases worth {_num(tally[0])} of "
                f"{_num(tally[1])} passed)", exc.detail, title=title, earned=earned) from None
        raise CheckFailed(f"{title}: {exc}", exc.detail, title=title) from None
    except NotImplementedError as exc:
        why = str(exc) or "the answer cell still raises NotImplementedError"
        raise CheckFailed(f"{title}: not answered yet ({why})", title=title) from None
    except AssertionError as exc:
        raise CheckFailed(f"{title}: {str(exc) or 'an assertion failed'}", title=title) from None
    except Exception as exc:
        if wire is not None and wire.found:
            raise CheckFailed(f"{title}: {_forbidden(wire.found)}", title=title) from None
        raise CheckFailed(
            f"{title}: your code raised {type(exc).__name__}: {exc}{_raised_at(exc)}", _where(exc),
            title=title) from exc
    print(f"✓ {title}")


def _fraction(passed: float, total: float) -> Fraction:
    """``passed / total`` as a fraction (weights may be floats such as 0.5)."""
    return Fraction(passed).limit_denominator(10**6) / Fraction(total).limit_denominator(10**6)


def _tally(owner: Any, tally: list[float], tampered: list[str]) -> Callable[[float, bool], None]:
    """The callable that counts one case of a partial check, for the cases of ``owner`` only.

    It counts a case only when :meth:`Cases.case` calls it for a ``with`` written in the check's
    own cell: an answer that opens cases of its own (``with cases.case(weight=99): pass``) or
    calls it directly spoils the check instead of adding weight.
    """
    import sys

    def record(weight: float, passed: bool) -> None:
        frame = sys._getframe(1)
        exit_ = frame.f_back if frame.f_code is _CASE_CODE else None
        if exit_ is None or exit_.f_back is not owner:
            tampered.append("tampered: a case was counted from outside the check's own cell, "
                            "so it earns nothing")
            return
        tally[1] += weight
        if passed:
            tally[0] += weight

    return record


def _own(filename: str) -> bool:
    """True for this file: the check helpers' frames (``jerimun.checking`` is this module)."""
    return filename == __file__


def _library(filename: str) -> bool:
    here = _KIT
    return (filename.startswith(here) or "site-packages" in filename or "/lib/python" in filename
            or filename.startswith("<frozen"))


def _raised_at(exc: BaseException) -> str:
    """Where the student's code raised: their innermost line, and the check's call that led there.

    Inside the grader, cells have no source on disk, so only names and line numbers appear (never
    a line of a hidden test).
    """
    frames = [f for f in traceback.extract_tb(exc.__traceback__) if not _own(f.filename)]
    if not frames:
        return ""
    theirs = [f for f in frames[1:] if not _library(f.filename)]
    parts = []
    if theirs:
        f = theirs[-1]
        parts.append(f"in {f.name}, line {f.lineno}" + (f": {f.line.strip()}" if f.line else ""))
        if _library(frames[-1].filename) and frames[-1] is not f:
            parts.append(f"inside {frames[-1].name}")
    call = frames[0]
    if call.line:
        parts.append(f"from the check's call {call.line.strip()[:100]}")
    elif not theirs:
        parts.append(f"at line {call.lineno} of the check")
    return " (" + ", ".join(parts) + ")" if parts else ""


def _forbidden(found: list[str]) -> str:
    return (", ".join(found) + ", which this exercise does not allow (write it yourself), so it "
            "earns nothing here")


def _where(exc: BaseException) -> list[str]:
    """The last two frames of ``exc``'s traceback outside this module, and the exception line:
    the student's own code, not the check helpers that called it."""
    frames = [f for f in traceback.extract_tb(exc.__traceback__) if not _own(f.filename)]
    lines = [*traceback.format_list(frames[-2:]), *traceback.format_exception_only(type(exc), exc)]
    return ["", "where it was raised:", *(ln.rstrip("\n") for ln in lines)]


# ---- cases drawn for each run, compared by kind (issue 23) ----------------------------------
#: the seed when the grader sets none (``JERIMUN_CHECK_SEED``): a student's run is reproducible
DEFAULT_SEED = 23


def run_seed() -> int:
    """The seed of this run's drawn cases: ``JERIMUN_CHECK_SEED`` (set by the grader for each run
    and written in its rows), else :data:`DEFAULT_SEED`, so a run in Jupyter is reproducible.

    >>> import os
    >>> os.environ.pop("JERIMUN_CHECK_SEED", None) and None
    >>> run_seed()
    23
    """
    import zlib

    text = os.environ.get("JERIMUN_CHECK_SEED", "").strip()
    if not text:
        return DEFAULT_SEED
    try:
        return int(text)
    except ValueError:
        return zlib.crc32(text.encode())


def case_rng(label: str) -> np.random.Generator:
    """A numpy generator for one check's drawn cases, from the run's seed and the check's label
    (each check draws its own stream, so adding a case to one check changes no other).

    >>> a, b = case_rng("lab3-theta1").uniform(size=3), case_rng("lab3-theta1").uniform(size=3)
    >>> bool((a == b).all()), bool((a == case_rng("lab3-ik-up").uniform(size=3)).any())
    (True, False)
    """
    import zlib

    return np.random.default_rng([run_seed() & 0xFFFFFFFF, zlib.crc32(label.encode())])


def _mutables(value: Any, out: dict[int, Any], depth: int = 0) -> dict[int, Any]:
    """The mutable objects reachable in ``value`` (arrays, lists, dicts), by id."""
    if depth > 4:
        return out
    if isinstance(value, (np.ndarray, list, dict, set, bytearray)):
        out[id(value)] = value
    if isinstance(value, dict):
        for v in value.values():
            _mutables(v, out, depth + 1)
    elif isinstance(value, (list, tuple)):
        for v in value:
            _mutables(v, out, depth + 1)
    return out


#: the local stand-in of a proxy's memory: (function, its previous result), by function id
_PREVIOUS: dict[int, tuple[Any, Any]] = {}


def call_report(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> tuple[Any, tuple, bool]:
    """Call ``fn`` on copies of ``args``: (its result, the args after the call, whether the result
    shares an array, list or dict with the result of the previous call).

    A trusted proxy of a student's function (the grader's side) has its own ``call_report``,
    which is used when present; on a plain callable the same is done here.

    >>> shared = []
    >>> def grow(x):
    ...     x.append(1)
    ...     return shared
    >>> result, after, same = call_report(grow, [0])
    >>> after, same, call_report(grow, [0])[2]
    (([0, 1],), False, True)
    """
    import copy

    own = getattr(type(fn), "call_report", None)
    if own is not None and type(fn).__module__.startswith("jerimun."):
        return fn.call_report(*args, **kwargs)
    given = copy.deepcopy(args)
    result = fn(*given, **copy.deepcopy(kwargs))
    before = _PREVIOUS.get(id(fn))
    same = False
    if before is not None and before[0] is fn:
        old = _mutables(before[1], {})
        same = any(k in old and old[k] is v for k, v in _mutables(result, {}).items())
    _PREVIOUS[id(fn)] = (fn, result)
    return result, given, same


def _equal(a: Any, b: Any) -> bool:
    """Exactly equal as plain data (arrays by value, NaN equal to NaN), never calling a custom
    ``__eq__`` of the student's."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)) and type(a) is type(b):
        if len(a) != len(b):
            return False
        if not (_is_numeric(a) and _is_numeric(b)):
            return all(_equal(x, y) for x, y in zip(a, b, strict=True))
    if a is None or b is None or isinstance(a, (str, bytes, bool)) or isinstance(b, (str, bytes)):
        return type(a) is type(b) and a == b
    if _is_numeric(a) and _is_numeric(b):
        x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        return x.shape == y.shape and bool(np.array_equal(x, y, equal_nan=True))
    return a is b


def expect_fresh(func: Callable[..., Any], args: Sequence[Any], what: str, *,
                 hint: str = "") -> Any:
    """What every answer must keep: its inputs unchanged, a new object on every call (no shared
    module-level array), the same answer on a second call. Returns the first result.

    >>> import numpy as np
    >>> def double(v):
    ...     return 2 * np.asarray(v, dtype=float)
    >>> expect_fresh(double, (np.array([1.0, 2.0]),), "double").tolist()
    [2.0, 4.0]
    >>> def double_in_place(v):
    ...     v *= 2
    ...     return v
    >>> expect_fresh(double_in_place, (np.array([1.0, 2.0]),), "double")
    Traceback (most recent call last):
        ...
    jerimun.checking.CheckFailed: double changes its input (argument 1 differs after the call): \
work on a copy, the caller's values are not yours to change.
    """
    import copy

    pristine = copy.deepcopy(tuple(args))
    first, after, _ = call_report(func, *args)
    for i, (old, new) in enumerate(zip(pristine, after, strict=True), start=1):
        if not _equal(old, new):
            raise CheckFailed(
                f"{what} changes its input (argument {i} differs after the call): work on a "
                f"copy, the caller's values are not yours to change.{_hint(hint)}")
    kept = copy.deepcopy(first)
    second, _, same = call_report(func, *args)
    if same:
        raise CheckFailed(
            f"{what} returns the same array or list on every call, so a second call changes "
            f"the first result: make a new one inside the function.{_hint(hint)}")
    if not _equal(kept, second):
        raise CheckFailed(f"{what} gives another answer when called again with the same "
                          f"arguments: it should depend on its arguments only.{_hint(hint)}")
    return first


class _Raises:
    """The expected outcome of a case whose reference raises: ``kind`` of exception."""

    def __init__(self, kind: type[BaseException]) -> None:
        self.kind = kind


def _call_text(name: str, args: Sequence[Any]) -> str:
    return f"{name}({', '.join(_arg(a) for a in args)})"


def expect_cases(
    func: Callable[..., Any],
    kinds: dict[str, Sequence[Any]],
    *,
    name: str,
    reference: Callable[..., Any] | None = None,
    compare: Callable[[Any, Any, str], None] | None = None,
    examples: dict[str, Sequence[Any]] | None = None,
    raises: type[BaseException] = ValueError,
    tol: float = 1e-6,
    unit: str = "",
    angles: bool | Sequence[bool] = False,
    hint: str = "",
    names: dict[str, Any] | None = None,
) -> int:
    """Compare ``func`` with the reference on cases grouped by what they are; returns the count.

    ``kinds`` maps a description of a kind of case ("a negative, non-integer angle") to its cases:
    argument tuples when a ``reference`` computes the expected value, else ``(args, expected)``
    pairs (or an exception class the answer must raise). A reference that raises ``raises`` (a
    ValueError by default) for a case means the answer must raise it too.
    ``compare(actual, expected, what)`` compares (default: numbers
    within ``tol``, modulo 360° with ``angles``: True, or a mask of which elements are angles).

    In a visible check (no ``examples``) a failure names the call. In a hidden check, pass the
    visible check's ``kinds`` as ``examples``: a failure then names only the kind and the visible
    example of that kind, never the drawn data; every hidden kind needs a visible example.
    ``names`` binds notebook globals while the cases run (``{"arm": Arm(a2=150)}``: another arm
    for the answer and the reference alike), as :func:`substituted` does.

    >>> import math
    >>> SEEN = {"a negative number": [((-2.0,), 2.0)]}
    >>> expect_cases(abs, SEEN, name="size")
    1
    >>> expect_cases(lambda x: x, {"a negative number": [(-3.5,)]}, name="size",
    ...              reference=abs, examples=SEEN)
    Traceback (most recent call last):
        ...
    jerimun.checking.CheckFailed: size is wrong for a negative number (a case of the same kind \
as size(-2) in the visible check).
    """
    import copy
    import sys

    if names:
        ns, missing = sys._getframe(1).f_globals, object()
        saved = {k: ns.get(k, missing) for k in names}
        ns.update(names)
        told = _tell_substitute(ns, names)
        try:
            return expect_cases(func, kinds, name=name, reference=reference, compare=compare,
                                examples=examples, raises=raises, tol=tol, unit=unit,
                                angles=angles, hint=hint)
        finally:
            _tell_restore(ns, told)
            for k, v in saved.items():
                if v is missing:
                    ns.pop(k, None)
                else:
                    ns[k] = v
    if compare is None:
        def compare(actual: Any, expected: Any, what: str) -> None:
            _compare(actual, expected, what, tol, "°" if angles is True else unit, "", angles)
    failures: list[str] = []
    count = 0
    for kind, group in kinds.items():
        if examples is not None and kind not in examples:
            raise TypeError(f"the hidden kind {kind!r} has no visible example")
        for case in group:
            if reference is None:
                args, expected = tuple(case[0]), case[1]
                if isinstance(expected, type) and issubclass(expected, Exception):
                    expected = _Raises(expected)  # the answer must raise it
            else:
                args = tuple(case)
                try:
                    expected = reference(*copy.deepcopy(args))
                except raises:
                    expected = _Raises(raises)
            count += 1
            call = _call_text(name, args)
            try:
                if isinstance(expected, _Raises):
                    expect_raises(expected.kind, func, *copy.deepcopy(args), what=call)
                else:
                    compare(func(*copy.deepcopy(args)), expected, call)
            except NotImplementedError:
                raise
            except CheckFailed as exc:
                if examples is None:
                    failures.append(f"{kind}: {exc}")
                else:
                    failures.append(_hidden_failure(name, kind, examples))
                    break
            except Exception as exc:
                if examples is None:  # this case fails, the next ones run (a visible check)
                    failures.append(f"{kind}: {call}: your code raised "
                                    f"{type(exc).__name__}: {exc}{_raised_at(exc)}")
                    continue
                failures.append(f"{_hidden_failure(name, kind, examples)[:-1]}: your code "
                                f"raised {type(exc).__name__}.")
                break
    # two cases at most: the message stays short enough for a feedback line, hint included
    _report(failures, count if examples is None else len(kinds), hint, most=2)
    return count


def _hidden_failure(name: str, kind: str, examples: dict[str, Sequence[Any]]) -> str:
    first = examples[kind][0]
    shown = first[0] if isinstance(first, tuple) and len(first) == 2 and isinstance(
        first[0], tuple) else first
    return (f"{name} is wrong for {kind} (a case of the same kind as "
            f"{_call_text(name, tuple(shown))} in the visible check).")


def _tell_substitute(ns: Any, names: dict[str, Any]) -> list[str]:
    """Where the check runs on the grader's trusted side, its namespace binds the same names in
    the student's kernel too (:mod:`jerimun.course.grading.checker`); in Jupyter, nothing to
    tell."""
    tell = getattr(ns, "substitute", None)
    done: list[str] = []
    if tell is not None:
        for key, value in names.items():
            tell(key, value)
            done.append(key)
    return done


def _tell_restore(ns: Any, names: list[str]) -> None:
    tell = getattr(ns, "restore", None)
    if tell is not None:
        for key in reversed(names):
            tell(key)


@contextmanager
def substituted(name: str, value: Any) -> Iterator[None]:
    """Bind the notebook's global ``name`` to ``value`` while the block runs (another arm, other
    link lengths or another calibration), then put the student's own back.

    >>> arm = "the lab's arm"
    >>> with substituted("arm", "another arm"):
    ...     print(arm)
    another arm
    >>> arm
    "the lab's arm"
    """
    import sys

    ns = sys._getframe(2).f_globals
    missing = object()
    old = ns.get(name, missing)
    ns[name] = value
    told = _tell_substitute(ns, {name: value})
    try:
        yield
    finally:
        _tell_restore(ns, told)
        if old is missing:
            ns.pop(name, None)
        else:
            ns[name] = old


def uses_data(func: Callable[..., Any], objects: dict[str, Any]) -> list[str]:
    """The labels of ``objects`` (a kit table, say) that ``func``'s code reads by any global name
    or attribute name that holds one of them, directly or through its helpers.

    >>> import math
    >>> def f(x):
    ...     return math.pi * x
    >>> uses_data(f, {"math.pi": math.pi}), uses_data(abs, {"math.pi": math.pi})
    (['math.pi'], [])
    """
    found: list[str] = []
    seen: set[int] = set()
    stack = [func]
    while stack:
        obj = _unwrap(stack.pop())
        code = getattr(obj, "__code__", None)
        if code is None or id(code) in seen:
            continue
        seen.add(id(code))
        env = getattr(obj, "__globals__", {})
        names = set()
        for c in _codes(obj):
            names.update(c.co_names)
        for n in names:
            value = env.get(n)
            for label, target in objects.items():
                if (value is target or n == label.rsplit(".", 1)[-1]) and label not in found:
                    found.append(label)
            if callable(value) and getattr(value, "__globals__", None) is env:
                stack.append(value)  # a helper of the student's: follow it
    return found


def expect_same_items(actual: Any, expected: Sequence[Any], what: str, *, tol: float = 1e-6,
                      angles: bool = False, hint: str = "") -> None:
    """Pass when ``actual`` holds the items of ``expected`` (arrays of numbers) in any order, each
    once: no item missing, none twice, none extra (angles compared modulo 360° with ``angles``).

    >>> expect_same_items([[0, 360.0], [1, 2]], [[1, 2], [0, 0]], "solutions", angles=True)
    >>> expect_same_items([[1, 2], [1, 2]], [[1, 2], [0, 0]], "solutions")
    Traceback (most recent call last):
        ...
    jerimun.checking.CheckFailed: solutions has [1, 2] twice (or more) and misses 1 of the \
2 expected items.
    """
    if actual is None:
        raise CheckFailed(f"{what} returned None; did you forget the `return`?{_hint(hint)}")
    items = [np.asarray(e, dtype=float) for e in expected]
    got = list(actual) if isinstance(actual, (list, tuple)) else None
    if got is None:
        raise CheckFailed(f"{what} should be a list, got {type(actual).__name__}.{_hint(hint)}")
    if len(got) != len(items):
        raise CheckFailed(f"{what} should have {len(items)} items, got {len(got)}.{_hint(hint)}")
    shape = items[0].shape if items else ()
    arrays = [_as_numbers(g, shape, f"item {i} of {what}", hint) for i, g in enumerate(got)]
    free = list(range(len(arrays)))
    missing = 0
    for e in items:
        for i in free:
            d = arrays[i] - e
            if angles:
                d = (d + 180.0) % 360.0 - 180.0
            if np.all(np.abs(d) <= tol):
                free.remove(i)
                break
        else:
            missing += 1
    if missing:
        raise CheckFailed(f"{what} has {_fmt(arrays[free[0]])} twice (or more) and misses "
                          f"{missing} of the {len(items)} expected items.{_hint(hint)}"
                          if _twice(arrays, free[0], tol, angles) else
                          f"{what} misses {missing} of the {len(items)} expected items, and has "
                          f"{_fmt(arrays[free[0]])} instead.{_hint(hint)}")


def _twice(arrays: list[np.ndarray], i: int, tol: float, angles: bool) -> bool:
    for j, other in enumerate(arrays):
        d = other - arrays[i]
        if angles:
            d = (d + 180.0) % 360.0 - 180.0
        if j != i and np.all(np.abs(d) <= tol):
            return True
    return False


def expect_fraction(actual: Any, expected: float | None, what: str, *, name: str = "s",
                    tol: float = 1e-9, hint: str = "") -> None:
    """Pass when ``actual`` is None as ``expected`` is, or a fraction ``name`` in [0, 1] within
    ``tol`` of ``expected`` (an index, a percentage or a bool is said to be one).

    >>> expect_fraction(0.25, 0.25, "first_refused(q0, q1)")
    >>> expect_fraction(68, 0.34, "first_refused(q0, q1)")
    Traceback (most recent call last):
        ...
    jerimun.checking.CheckFailed: first_refused(q0, q1): s must be in [0, 1], got 68.
    """
    if expected is None:
        if actual is not None:
            raise CheckFailed(f"{what} should be None (no pose refused), got {_arg(actual)}."
                              f"{_hint(hint)}")
        return
    if actual is None:
        raise CheckFailed(f"{what} should be {_num(expected)}, got None.{_hint(hint)}")
    if isinstance(actual, (bool, np.bool_)):
        raise CheckFailed(f"{what}: {name} should be a number in [0, 1], got {actual!r}."
                          f"{_hint(hint)}")
    value = _as_numbers(actual, (), what, hint)
    if not 0.0 <= float(value) <= 1.0:
        raise CheckFailed(f"{what}: {name} must be in [0, 1], got {_num(value)}.{_hint(hint)}")
    _compare(value, expected, what, tol, "", hint, angles=False)


class _Recording:
    """A stand-in for ``target`` that passes every attribute through and notes the calls of the
    named methods, with every argument bound by name (defaults filled in)."""

    def __init__(self, target: Any, methods: tuple[str, ...]) -> None:
        object.__setattr__(self, "_target", target)
        object.__setattr__(self, "calls", {m: [] for m in methods})

    def __getattr__(self, name: str) -> Any:
        value = getattr(self._target, name)
        if name not in self.calls:
            return value
        import inspect

        def noted(*args: Any, **kwargs: Any) -> Any:
            bound = inspect.signature(value).bind(*args, **kwargs)
            bound.apply_defaults()
            self.calls[name].append(dict(bound.arguments))
            return value(*args, **kwargs)

        return noted


def recording(target: Any, *methods: str) -> Any:
    """``target`` (a link, say) with the calls of ``methods`` noted in ``.calls[method]``, each a
    dict of its arguments by name, defaults included: what an answer asked for, not only what it
    got.

    >>> class Link:
    ...     def move(self, q, duration=1.0):
    ...         return "moving"
    >>> spy = recording(Link(), "move")
    >>> spy.move([0, 0, 0, 0, 0]), spy.calls["move"][0]["duration"]
    ('moving', 1.0)
    """
    return _Recording(target, methods)
