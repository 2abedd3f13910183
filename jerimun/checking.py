"""``jerimun.checking``: the check helpers labs import; they live in :mod:`jerimun.grading.checks`.

Released labs' check cells say ``from jerimun.checking import check, expect_close, ...``; this
module keeps that path working (the same objects, not copies, so the grading kernel's guard
trusts both names alike).

>>> from jerimun.checking import check, expect_close
>>> with check("the hypotenuse"):
...     expect_close((3 ** 2 + 4 ** 2) ** 0.5, 5.0, "hypot(3, 4)")
✓ the hypotenuse
>>> import jerimun.grading.checks as checks
>>> check is checks.check and CheckFailed is checks.CheckFailed
True
"""

from __future__ import annotations

from .grading.checks import (
    Cases,
    CheckFailed,
    call_report,
    case_rng,
    check,
    expect_agree,
    expect_angle,
    expect_bool,
    expect_cases,
    expect_close,
    expect_equal,
    expect_fraction,
    expect_fresh,
    expect_raises,
    expect_rotation,
    expect_same_items,
    expect_true,
    recording,
    run_seed,
    substituted,
    uses_data,
)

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
