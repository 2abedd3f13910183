"""The validator (the paper's premise 5): refuse any pose or motion that would hurt the arm.

A pose is valid when

* every joint's servo angle is within its limits (from the arm's calibration),
* every capsule of the arm (links and gripper; :mod:`jerimun.arm.collision`) stays above the bench
  with its whole radius plus the clearance,
* no two capsules that share no joint come closer than the clearance (self-collision), and
* no servo must hold more gravity torque than its rating (:mod:`jerimun.arm.statics`).

>>> from jerimun import Arm
>>> arm = Arm()
>>> bool(arm.check([0, 0, 0, 0, 0]))
True
>>> arm.check([0, -20, 62, -20, 0]).reasons
('elbow 2.0° past its joint range (-80° to 60°)',)
>>> arm.check([0, 60, 30, 0, 0]).reasons
('wrist 34.5 mm below the bench', 'tool 144.5 mm below the bench')
>>> arm.check([[0, 0, 0, 0, 0], [0, 0, 70, 0, 0]]).ok.tolist()
[True, False]

Each rule is written once, in :func:`margins`, as arithmetic over a small namespace: numpy for
N poses (no Python loop over poses), or, for one pose, symbols, so that the same arithmetic is
recorded once per arm as flat pure-Python code (under 10 µs a check: what a live slider or the
link needs).  Tests hold the runs equal on random poses, and against an independent check.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np

from jerimun.arm.calibration import JOINTS, LIMIT_TOL_DEG
from jerimun.arm.collision import (
    POINTS,
    SCALAR,
    VECTOR,
    Geometry,
    capsule_margins,
    display,
    load_geometry,
)
from jerimun.arm.kinematics import MAX_ANGLE_DEG, _has_bool, _sincosd, _sincosd_array
from jerimun.arm.statics import TORQUE_JOINTS, hold_limit, torques, validate_payload
from jerimun.errors import InvalidInput, NoSafeSolution, Rejected, Unreachable
from jerimun.i18n import translate

__all__ = [
    "Check",
    "Checks",
    "SafetyModel",
    "model",
    "check",
    "check_path",
    "path_samples",
    "choose_ik",
    "validate_q",
    "validate_payload",
]


# ---- the data every rule reads ------------------------------------------------------------
@dataclass(frozen=True)
class SafetyModel:
    """Everything the rules read, as plain floats: lengths, calibrated limits, the geometry."""

    lengths: tuple[float, float, float, float]
    geometry: Geometry
    zero: tuple[float, ...]  # servo angle at joint angle 0, per joint of q
    direction: tuple[float, ...]
    servo_min: tuple[float, ...]
    servo_max: tuple[float, ...]
    joint_min: tuple[float, ...]
    joint_max: tuple[float, ...]
    levers_mm: tuple[float, float, float]  # farthest arm point from the shoulder, elbow, wrist axis
    labels: tuple[str, ...]  # one per margin, in the order margins() returns them

    @property
    def limit_spec(self) -> tuple[tuple[float, float, float, float], ...]:
        """(zero, direction, servo min, servo max) per joint of q."""
        spec = self.__dict__.get("_limit_spec")
        if spec is None:
            tol = LIMIT_TOL_DEG  # the same tolerance the pulse conversion allows
            spec = tuple(
                (z0, d, lo - tol, hi + tol)
                for z0, d, lo, hi in zip(
                    self.zero, self.direction, self.servo_min, self.servo_max, strict=True
                )
            )
            object.__setattr__(self, "_limit_spec", spec)
        return spec


def _build(arm: Any) -> SafetyModel:
    cal = arm.calibration
    g = load_geometry(getattr(arm, "geometry_source", None))
    lengths = (arm.a1, arm.a2, arm.a3, arm.a4)
    five = [cal[n] for n in JOINTS]
    seg = (lengths[0],) + lengths[1:]  # POINTS[i] -> POINTS[i+1]
    levers = []
    for _, j in TORQUE_JOINTS:
        far = [sum(seg[j : c.b]) + c.radius_mm for c in g.capsules if not c.fixed and c.a >= j]
        levers.append(max(far, default=0.0))
    labels = [f"{n} servo limit" for n in JOINTS]
    labels += [f"{display(g.capsules[i].name)} above the bench" for i in g.bench_capsules]
    labels += [
        f"{display(g.capsules[i].name)} clear of the {display(g.capsules[j].name)}"
        for i, j in g.pairs
    ]
    labels += [f"{n} holding torque" for n, _ in TORQUE_JOINTS]
    return SafetyModel(
        lengths=lengths,
        geometry=g,
        zero=tuple(j.zero_deg for j in five),
        direction=tuple(float(j.direction) for j in five),
        servo_min=tuple(j.servo_min_deg for j in five),
        servo_max=tuple(j.servo_max_deg for j in five),
        joint_min=tuple(j.joint_min_deg for j in five),
        joint_max=tuple(j.joint_max_deg for j in five),
        levers_mm=(levers[0], levers[1], levers[2]),
        labels=tuple(labels),
    )


def model(arm: Any) -> SafetyModel:
    """The arm's :class:`SafetyModel`, built once and kept on the arm (rebuilt if it changes).

    The collision and statics data come from ``arm.geometry_source`` (a path to an arm.json)
    when the arm has one, else from the kit's ``jerimun/data/arm.json``.
    """
    cached = getattr(arm, "_safety_model", None)
    cal = arm.calibration
    key = (arm.lengths, getattr(arm, "geometry_source", None))
    if cached is None or cached[0] is not cal or cached[1] != key:
        cached = (cal, key, _build(arm))
        arm._safety_model = cached
    return cached[2]


# ---- input ---------------------------------------------------------------------------------
def _text(value: Any) -> str:
    t = repr(value)
    return t if len(t) <= 60 else t[:57] + "..."


def validate_q(q: Any, name: str = "q") -> tuple[list[float] | None, np.ndarray | None]:
    """(floats, None) for one pose, (None, (N, 5) array) for many; else InvalidInput."""
    if type(q) in (list, tuple) and len(q) == 5:
        out = []
        for v in q:  # bool is not `int` here, so True/False go down the general path
            if (type(v) is float or type(v) is int) and -MAX_ANGLE_DEG <= v <= MAX_ANGLE_DEG:
                out.append(float(v))
            else:
                break
        else:
            return out, None
    if isinstance(q, (str, bytes)):
        raise InvalidInput(f"{name} must be 5 joint angles in degrees; got the text {_text(q)}")
    if _has_bool(q) or (isinstance(q, np.ndarray) and q.dtype.kind == "b"):
        raise InvalidInput(f"{name} must be 5 joint angles in degrees, numbers and not "
                           f"True/False; got {_text(q)}")
    try:
        arr = np.asarray(q, dtype=float)
    except OverflowError:
        raise InvalidInput(f"{name} must be 5 joint angles in degrees, numbers within "
                           f"±{MAX_ANGLE_DEG:g}; got a number too large for a float") from None
    except (TypeError, ValueError):
        raise InvalidInput(
            f"{name} must be 5 joint angles in degrees (numbers); got {_text(q)}"
        ) from None
    if arr.ndim not in (1, 2) or arr.shape[-1] != 5:
        raise InvalidInput(
            f"{name} must have shape (5,) or (N, 5) (joint angles in degrees); "
            f"got shape {arr.shape}"
        )
    finite = np.isfinite(arr)
    if not finite.all():
        bad = tuple(np.argwhere(~finite)[0])
        where = f"{name}[{', '.join(str(int(b)) for b in bad)}]"
        raise InvalidInput(f"{where} is {arr[bad]}; joint angles must be finite numbers (degrees)")
    big = np.abs(arr) > MAX_ANGLE_DEG
    if big.any():
        bad = tuple(np.argwhere(big)[0])
        where = f"{name}[{', '.join(str(int(b)) for b in bad)}]"
        raise InvalidInput(f"{where} is {arr[bad]:g}; joint angles must be within "
                           f"±{MAX_ANGLE_DEG:g} degrees")
    if arr.ndim == 1:
        return arr.tolist(), None
    return None, arr


# ---- geometry in the arm's plane -------------------------------------------------------------
def planar(xp: Any, m: SafetyModel, q: Sequence[Any]) -> tuple[list[Any], list[Any]]:
    """Reach r and height z (mm) of the five joint origins in the arm's plane, one pose.

    The same chain as :func:`jerimun.arm.kinematics.joint_positions` seen in the arm's plane
    (r = the horizontal distance along the arm's azimuth), with its exact degree sine and
    cosine; a test holds them equal.  It exists only because one numpy call costs more than
    the whole check of one pose.  ``xp.sincosd`` is the kinematics' ``_sincosd``.
    """
    a1, a2, a3, a4 = m.lengths
    s2, c2 = xp.sincosd(q[1])
    p3 = q[1] + 90.0 + q[2]
    s3, c3 = xp.sincosd(p3)
    s4, c4 = xp.sincosd(p3 + q[3])
    re, ze = a2 * s2, a1 + a2 * c2
    rw, zw = re + a3 * s3, ze + a3 * c3
    return [0.0, 0.0, re, rw, rw + a4 * s4], [0.0, a1, ze, zw, zw + a4 * c4]


_PLANAR = SimpleNamespace(sincosd=_sincosd)


def planar_one(m: SafetyModel, q: Sequence[float]) -> tuple[list[float], list[float]]:
    """:func:`planar` in pure math: two lists of five floats."""
    return planar(_PLANAR, m, q)


def planar_many(arm: Any, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Reach and height (mm) of the joint origins for (N, 5) poses, from ``arm.joint_positions``:
    two (5, N) arrays."""
    p = arm.joint_positions(q)  # (N, 5, 3)
    s1, c1 = _sincosd_array(q[:, 0])
    r = p[:, :, 0] * c1[:, None] + p[:, :, 1] * s1[:, None]
    return np.ascontiguousarray(r.T), np.ascontiguousarray(p[:, :, 2].T)


# ---- the rules, once -------------------------------------------------------------------------
def margins(xp: Any, m: SafetyModel, q: Any, r: Any, z: Any, payload: float) -> list[Any]:
    """Every margin of a pose, >= 0 when that rule holds, in the order of ``m.labels``.

    Degrees for the servo limits, mm for bench and self-collision, kgf·cm for torques.
    ``q``, ``r``, ``z`` hold per-joint floats (one pose, ``xp`` = SCALAR) or arrays (``VECTOR``).
    """
    minimum = xp.minimum
    out = [  # servo angle s = zero + direction·θ; margins s − min and max − s
        minimum((z0 - lo) + d * qi, (hi - z0) - d * qi)
        for qi, (z0, d, lo, hi) in zip(q, m.limit_spec, strict=True)
    ]
    out += capsule_margins(xp, m.geometry, r, z)
    limit = hold_limit(m.geometry)  # hold_fraction × the stall torque
    out += [limit - abs(t) for t in torques(m.geometry, r, payload)]
    return out


def _reasons(m: SafetyModel, q: Sequence[float], payload: float) -> tuple[str, ...]:
    """The short sentences for one pose's broken rules (empty when valid)."""
    r, z = planar_one(m, q)
    mg = margins(SCALAR, m, q, r, z, payload)
    g = m.geometry
    out: list[str] = []
    for i, name in enumerate(JOINTS):
        if mg[i] < 0:
            # in joint degrees (the angles the student gives); the servo's own degrees, which
            # depend on how its horn was mounted, stay out of the sentence
            lo, hi = m.joint_min[i], m.joint_max[i]
            over = q[i] - hi if q[i] > hi else lo - q[i]
            out.append(f"{name} {abs(over):.1f}° past its joint range ({lo:g}° to {hi:g}°)")
    k = 5
    for ci in g.bench_capsules:
        if mg[k] < 0:
            cap = g.capsules[ci]
            low = cap.a if z[cap.a] <= z[cap.b] else cap.b
            height = z[low] - g.bench_z_mm
            if height < 0:
                out.append(f"{POINTS[low]} {-height:.1f} mm below the bench")
            else:
                need = cap.radius_mm + g.clearance_mm
                out.append(
                    f"{display(cap.name)} {-mg[k]:.1f} mm too close to the bench "
                    f"({POINTS[low]} {height:.1f} mm above it, needs {need:g} mm)"
                )
        k += 1
    for ci, cj in g.pairs:
        if mg[k] < 0:
            a, b = g.capsules[ci], g.capsules[cj]
            gap = mg[k] + g.clearance_mm
            if gap < 0:
                out.append(f"{display(b.name)} hits the {display(a.name)} ({-gap:.1f} mm overlap)")
            else:
                out.append(
                    f"{display(b.name)} {-mg[k]:.1f} mm too close to the {display(a.name)} "
                    f"({gap:.1f} mm apart, needs {g.clearance_mm:g} mm)"
                )
        k += 1
    taus = torques(g, r, payload)
    load = f" with a {payload:g} kg payload" if payload else ""
    for (name, _), tau in zip(TORQUE_JOINTS, taus, strict=True):
        if mg[k] < 0:
            held = f"{abs(tau):.1f}"
            if float(held) <= hold_limit(g):  # just over: enough digits to show it is more
                held = f"{abs(tau):.3f}"
            out.append(
                f"{name} must hold {held} kgf·cm{load}, more than the "
                f"{hold_limit(g):g} kgf·cm an {g.servo_model} may hold "
                f"({100 * g.hold_fraction:g}% of its {g.servo_stall_torque_kgf_cm:g} kgf·cm stall "
                "torque)"
            )
        k += 1
    return tuple(dict.fromkeys(out))  # the same point below the bench may end two capsules


# ---- the same rules, flattened for one pose --------------------------------------------------
# ``margins`` is plain arithmetic with no branch on a value, so running it once on symbols
# records it as straight-line code.  That code, compiled once per model with every constant
# folded in, is what one-pose checks run: the same rules, without the per-call loops, tuple
# indexing and namespace look-ups (about 3x faster).  Tests hold it equal to ``margins`` on
# numpy arrays and on the pure-math namespace.
class _Sym:
    """A value in the trace: the name of a local in the generated code."""

    __slots__ = ("tr", "name")

    def __init__(self, tr: _Tape, name: str) -> None:
        self.tr, self.name = tr, name

    def __str__(self) -> str:
        return self.name

    def _op(self, a: Any, sym: str, b: Any) -> _Sym:
        return _emit(self.tr, f"{_lit(a)} {sym} {_lit(b)}")

    def __add__(self, o: Any) -> Any:
        return self if _is(o, 0.0) else self._op(self, "+", o)

    def __radd__(self, o: Any) -> Any:
        return self if _is(o, 0.0) else self._op(o, "+", self)

    def __sub__(self, o: Any) -> Any:
        return self if _is(o, 0.0) else self._op(self, "-", o)

    def __rsub__(self, o: Any) -> Any:
        return -self if _is(o, 0.0) else self._op(o, "-", self)

    def __mul__(self, o: Any) -> Any:
        if _is(o, 0.0):
            return 0.0
        return self if _is(o, 1.0) else self._op(self, "*", o)

    __rmul__ = __mul__

    def __truediv__(self, o: Any) -> Any:
        return self if _is(o, 1.0) else self._op(self, "/", o)

    def __rtruediv__(self, o: Any) -> Any:
        return self._op(o, "/", self)

    def __neg__(self) -> _Sym:
        return _emit(self.tr, f"-{self.name}")

    def __abs__(self) -> _Sym:
        return _emit(self.tr, f"abs({self.name})")


def _is(x: Any, v: float) -> bool:
    return not isinstance(x, _Sym) and x == v


def _lit(x: Any) -> str:
    return x.name if isinstance(x, _Sym) else f"({float(x)!r})"


class _Tape:
    """The generated lines, and each expression's local (the same expression is computed once)."""

    def __init__(self) -> None:
        self.lines: list[str] = []
        self.memo: dict[str, _Sym] = {}


def _emit(tr: _Tape, expr: str) -> _Sym:
    hit = tr.memo.get(expr)
    if hit is None:
        hit = tr.memo[expr] = _Sym(tr, f"t{len(tr.lines)}")
        tr.lines.append(f"    {hit.name} = {expr}")
    return hit


def _trace_ns(tr: _Tape) -> Any:
    def minimum(a: Any, b: Any) -> Any:
        if not isinstance(a, _Sym) and not isinstance(b, _Sym):
            return min(a, b)
        a_, b_ = _lit(a), _lit(b)
        return _emit(tr, f"{a_} if {a_} < {b_} else {b_}")

    def sqrt(a: Any) -> Any:
        return math.sqrt(a) if not isinstance(a, _Sym) else _emit(tr, f"_sqrt({a.name})")

    def clip_ratio(num: Any, den: Any, floor: Any) -> Any:
        n, d, f = _lit(num), _lit(den), _lit(floor)
        if not isinstance(den, _Sym) and not isinstance(floor, _Sym):
            if den <= floor:
                return 0.0
            x = num / den
        else:
            x = _emit(tr, f"0.0 if {d} <= {f} else {n} / {d}")
        if not isinstance(x, _Sym):
            return min(max(x, 0.0), 1.0)
        return _emit(tr, f"0.0 if {x} < 0.0 else (1.0 if {x} > 1.0 else {x})")

    def sincosd(a: Any) -> tuple[Any, Any]:
        if not isinstance(a, _Sym):
            return _sincosd(a)
        s, c = _Sym(tr, f"t{len(tr.lines)}s"), _Sym(tr, f"t{len(tr.lines)}c")
        tr.lines.append(f"    {s.name}, {c.name} = _sincosd({a.name})")
        return s, c

    return SimpleNamespace(minimum=minimum, sqrt=sqrt, clip_ratio=clip_ratio, sincosd=sincosd)


_NAME = re.compile(r"\bt\d+\b")


def _inline(lines: list[str]) -> list[str]:
    """Fold every temporary used exactly once into its one use, in parentheses: the same
    operations in the same order, with fewer stores and loads."""
    uses: dict[str, int] = {}
    for line in lines:
        rhs = line.split(" = ", 1)[1] if " = " in line else line
        for name in _NAME.findall(rhs):
            uses[name] = uses.get(name, 0) + 1
    folded: dict[str, str] = {}
    out = []
    for line in lines:
        lhs, sep, rhs = line.partition(" = ")
        if not sep:  # the return line
            lhs, rhs = "", line
        rhs = _NAME.sub(lambda mt: f"({folded.pop(mt[0])})" if mt[0] in folded else mt[0], rhs)
        name = lhs.strip()
        if sep and _NAME.fullmatch(name) and uses.get(name) == 1:
            folded[name] = rhs
        else:
            out.append(f"{lhs}{sep}{rhs}" if sep else rhs)
    assert not folded, folded
    return out


def _compile_one(m: SafetyModel) -> Any:
    """``f(q0, q1, q2, q3, q4, payload) -> margins``: :func:`planar` then :func:`margins`,
    as flat code."""
    tr = _Tape()
    ns = _trace_ns(tr)
    q = [_Sym(tr, f"q{i}") for i in range(5)]
    r, z = planar(ns, m, q)
    out = margins(ns, m, q, r, z, _Sym(tr, "payload"))
    args = "q0, q1, q2, q3, q4, payload"
    lines = _inline(tr.lines + [f"    return [{', '.join(map(_lit, out))}]"])
    src = "\n".join([f"def margins_one({args}):", *lines])
    env: dict[str, Any] = {"_sqrt": math.sqrt, "_sincosd": _sincosd}
    exec(compile(src, "<jerimun.safety rules for one pose>", "exec"), env)  # noqa: S102
    fn = env["margins_one"]
    fn.source = src
    return fn


def margins_one(m: SafetyModel, q: Sequence[float], payload: float) -> list[float]:
    """Every margin of one pose (pure math), through the model's compiled rules."""
    fn = m.__dict__.get("_one")
    if fn is None:
        fn = _compile_one(m)
        object.__setattr__(m, "_one", fn)
    return fn(q[0], q[1], q[2], q[3], q[4], payload)


# ---- results ---------------------------------------------------------------------------------
class Check:
    """The verdict on one pose (or one motion): truthy only when valid.

    ``.ok`` (bool), ``.reasons`` (tuple of short sentences, empty when valid), ``.margins``
    (dict: rule -> margin, >= 0 when it holds; for a pose), ``.pose`` (for a motion: the first
    refused pose on the way, else None).
    """

    __slots__ = ("ok", "reasons", "_margins", "_labels", "pose")

    def __init__(
        self,
        ok: bool,
        reasons: tuple[str, ...] = (),
        margins: Sequence[float] | None = None,
        labels: tuple[str, ...] = (),
        pose: np.ndarray | None = None,
    ) -> None:
        self.ok = ok
        self.reasons = tuple(map(translate, reasons))  # in the student's language (jerimun.i18n)
        self._margins = margins
        self._labels = labels
        self.pose = pose

    def __bool__(self) -> bool:
        return self.ok

    @property
    def margins(self) -> dict[str, float]:
        if self._margins is None:
            return {}
        return {k: float(v) for k, v in zip(self._labels, self._margins, strict=True)}

    def raise_if_invalid(self, what: str = "pose") -> None:
        """Raise :class:`~jerimun.errors.Rejected` with the reasons unless valid."""
        if not self.ok:
            raise Rejected(f"{what} refused: " + "; ".join(self.reasons), self.reasons)

    def __repr__(self) -> str:
        return f"Check(ok={self.ok}, reasons={self.reasons!r})"


class Checks:
    """The verdicts on N poses: ``.ok`` is a bool array (N,); ``.reasons`` a tuple of N tuples
    (made on first access, for the refused poses only); ``.margins`` an (N, K) array with
    ``.labels``.  Truthy only when every pose is valid; ``checks[i]`` is a :class:`Check`.
    """

    def __init__(
        self,
        m: SafetyModel,
        q: np.ndarray,
        margins: list[np.ndarray],
        payload: float,
        reasons: bool = False,
    ) -> None:
        self._m, self._q, self._list, self._payload = m, q, margins, payload
        ok = np.ones(len(q), dtype=bool)
        for mk in margins:
            ok &= mk >= 0.0
        self.ok = ok
        self._reasons: tuple[tuple[str, ...], ...] | None = None
        if reasons:
            _ = self.reasons

    @property
    def labels(self) -> tuple[str, ...]:
        return self._m.labels

    @property
    def margins(self) -> np.ndarray:
        return np.stack(self._list, axis=-1) if self._list else np.zeros((len(self._q), 0))

    @property
    def reasons(self) -> tuple[tuple[str, ...], ...]:
        if self._reasons is None:
            bad = set(np.flatnonzero(~self.ok).tolist())
            self._reasons = tuple(
                _reasons(self._m, self._q[i].tolist(), self._payload) if i in bad else ()
                for i in range(len(self._q))
            )
        return self._reasons

    def __bool__(self) -> bool:
        return bool(self.ok.all())

    def __len__(self) -> int:
        return len(self.ok)

    def __getitem__(self, i: int) -> Check:
        row = [float(mk[i]) for mk in self._list]
        return Check(bool(self.ok[i]), self.reasons[i], row, self._m.labels)

    def __iter__(self) -> Iterator[Check]:
        return (self[i] for i in range(len(self)))

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray:
        return self.ok if dtype is None else self.ok.astype(dtype)

    def __repr__(self) -> str:
        return f"Checks({int(self.ok.sum())} of {len(self.ok)} valid)"


# ---- the public checks -----------------------------------------------------------------------
def _check_one(m: SafetyModel, q: list[float], payload: float) -> Check:
    mg = margins_one(m, q, payload)
    if min(mg) >= 0.0:
        return Check(True, (), mg, m.labels)
    return Check(False, _reasons(m, q, payload), mg, m.labels)


def _margins_many(arm: Any, m: SafetyModel, q: np.ndarray, payload: float) -> list[np.ndarray]:
    r, z = planar_many(arm, q)
    return margins(VECTOR, m, list(q.T), list(r), list(z), payload)


def check(arm: Any, q: Any, *, payload: float = 0.0, reasons: bool = False) -> Check | Checks:
    """Is the pose valid?  ``q``: 5 joint angles in degrees, or an (N, 5) array of poses.

    One pose gives a :class:`Check` (reasons always included); N poses a :class:`Checks` with
    one flag per pose (``reasons=True`` makes the sentences at once, else on first access).
    ``payload`` (kg) hangs at the tool point for the torque rule.  Non-finite or wrongly
    shaped input raises :class:`~jerimun.errors.InvalidInput` naming the argument.
    """
    m = model(arm)
    payload = validate_payload(payload) if payload else 0.0
    one, many = validate_q(q)
    if one is not None:
        return _check_one(m, one, payload)
    assert many is not None
    return Checks(m, many, _margins_many(arm, m, many, payload), payload, reasons)


def path_samples(arm: Any, q0: Sequence[float], q1: Sequence[float]) -> int:
    """How many steps :func:`check_path` cuts the motion q0 -> q1 into.

    Moving by Δθ (radians), a joint moves every point of the arm beyond it by at most Δθ times
    its distance from the joint's axis, and that distance is at most the joint's lever (the
    links beyond it plus the widest radius there).  So in a step of the joint-space line no
    point moves more than Σ |Δθ_j| · lever_j / n; n is the smallest whole number that makes
    that at most ``path_step_mm``.  The base (θ1) and gripper (θ5) are left out: turning about
    the base axis moves the arm rigidly around the axis of the base column and the bench's
    normal, so no clearance changes, and θ5 turns the gripper capsule about its own axis.

    >>> from jerimun import Arm
    >>> path_samples(Arm(), [0, 0, 0, 0, 0], [0, 90, 0, 0, 0])    # 90° × 445 mm / 2 mm
    350
    """
    m = model(arm)
    travel = sum(
        abs(q1[j] - q0[j]) * math.pi / 180.0 * lever
        for (_, j), lever in zip(TORQUE_JOINTS, m.levers_mm, strict=True)
    )
    return max(1, math.ceil(travel / m.geometry.path_step_mm - 1e-9))


def worst_pose(margins: Sequence[np.ndarray]) -> int:
    """The index of the pose whose most broken rule is broken the most (the smallest margin).

    >>> worst_pose([np.array([1.0, -0.5, -3.0]), np.array([2.0, 0.0, 1.0])])
    2
    """
    return int(np.argmin(np.min(np.vstack([np.asarray(mk, dtype=float) for mk in margins]),
                                axis=0)))


def check_path(arm: Any, q0: Any, q1: Any, *, payload: float = 0.0) -> Check:
    """Is the joint-space motion from ``q0`` to ``q1`` (straight in joint angles) valid all the way?

    The motion is checked at ``path_samples(arm, q0, q1) + 1`` evenly spaced poses, both ends
    included, close enough that no point of the arm moves more than ``path_step_mm`` (2 mm)
    from one to the next: between two checked poses a part can come at most half a step
    (bench) or one step (two moving parts) closer than the checked poses show, which the
    clearance (2 mm) absorbs, so no part can pass into the bench or another part unseen.
    The result's ``.pose`` is the first refused pose, and the reasons say where it lies; when
    the motion gets worse after that, reasons for the worst pose follow ("worst at 65% of the
    way: ...").
    """
    m = model(arm)
    payload = validate_payload(payload) if payload else 0.0
    a, _ = validate_q(q0, "q0")
    b, _ = validate_q(q1, "q1")
    if a is None or b is None:
        raise InvalidInput("check_path takes one pose each for q0 and q1, shape (5,)")
    reasons: list[str] = []
    first: np.ndarray | None = None
    for label, end in (("start", a), ("end", b)):
        c = _check_one(m, end, payload)
        if not c:
            reasons += [f"{label} pose: {r}" for r in c.reasons]
            if first is None:
                first = np.array(end)
    if reasons:
        return Check(False, tuple(reasons), pose=first)
    n = path_samples(arm, a, b)
    s = np.linspace(0.0, 1.0, n + 1)[1:-1]
    if len(s):
        qa, qb = np.array(a), np.array(b)
        poses = qa + s[:, None] * (qb - qa)
        margins = _margins_many(arm, m, poses, payload)
        ok = Checks(m, poses, margins, payload).ok
        if not ok.all():
            k = int(np.argmin(ok))
            pose = poses[k]
            why = _reasons(m, pose.tolist(), payload)
            where = f"{100 * s[k]:.0f}% of the way"
            out = [f"{where}: {r}" for r in why]
            w = worst_pose(margins)
            if w != k:  # the first refusal is often a graze; say where it is worst, too
                where = f"worst at {100 * s[w]:.0f}% of the way"
                out += [f"{where}: {r}" for r in _reasons(m, poses[w].tolist(), payload)]
            return Check(False, tuple(out), pose=pose)
    return Check(True, ())


# ---- choosing among IK branches ----------------------------------------------------------
def _allowed(value: Any, name: str, options: tuple[str, ...]) -> tuple[str, ...]:
    from jerimun.arm import kinematics as kin

    return options if value is None else (kin._check_choice(value, name, options),)


def choose_ik(
    arm: Any,
    p: Any,
    *,
    elbow: str | None = None,
    reach: str | None = None,
    tool: str | None = None,
    near: Any = None,
    theta5: float | None = None,
    pitch: float = 0.0,
) -> np.ndarray:
    """The valid IK solution for point ``p`` (mm) nearest the pose ``near`` (default: rest).

    Every branch (up to eight: reach front/back × elbow up/down × tool forward/backward, see
    :func:`jerimun.arm.kinematics.ik`) allowed by ``elbow``, ``reach`` and ``tool`` (None = any) is
    solved and checked; among the valid ones the one the servos reach soonest from ``near``
    (at the calibrated max speeds) wins, ties broken by joint-space distance.  On the base
    axis θ1 is ``near``'s.  θ5 (the gripper) is ``theta5``, else kept from ``near``, else 0.
    ``pitch`` (degrees below the bench, 0: level) is a4's on every branch searched.

    No branch reaches ``p``: :class:`~jerimun.errors.Unreachable`.  Some do but the validator
    refuses each: :class:`~jerimun.errors.NoSafeSolution` with every branch's reasons.  When
    the branches asked for find nothing but others would, the error names those.

    >>> from jerimun import Arm
    >>> choose_ik(Arm(), [200, 0, 150]).round(3).tolist()     # front, elbow up, tool forward
    [0.0, -31.631, 44.015, -12.384, 0.0]
    >>> choose_ik(Arm(), [-255, 0, 320]).round(3).tolist()    # behind the base: tool backward
    [0.0, -51.688, -48.897, -79.415, 0.0]
    >>> choose_ik(Arm(), [200, 0, 10])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    jerimun.errors.NoSafeSolution: point (200, 0, 10) mm is within reach, but the validator ...
    """
    from jerimun.arm import kinematics as kin

    elbows = _allowed(elbow, "elbow", kin.ELBOWS)
    reaches = _allowed(reach, "reach", kin.REACHES)
    tools = _allowed(tool, "tool", kin.TOOLS)
    if near is None:
        start = [0.0] * 5
    else:
        start, _ = validate_q(near, "near")
        if start is None:
            raise InvalidInput("near must be one pose of 5 joint angles in degrees, shape (5,)")
    if theta5 is None:
        t5 = float(start[4])
    else:
        t5 = kin._check_number(theta5, "theta5", "an angle in degrees")
    pt = kin.as_point(p)  # text, NaN or a wrong shape refused by name
    pitch = kin._check_number(pitch, "pitch", "an angle in degrees")
    m = model(arm)
    axis_t1 = float(kin.wrap180(start[0]) + 0.0)
    solutions: list[np.ndarray] = []
    rejected: list[tuple[str, list[float]]] = []
    others: list[str] = []  # valid on a branch not asked for
    unreachable: Unreachable | None = None
    for name in kin.BRANCHES:
        rch, elb, tl = name.split("/")
        asked = rch in reaches and elb in elbows and tl in tools
        try:
            q = kin._ik_one(pt, arm.lengths, elb, rch, tl, t5, axis_t1, pitch)
        except Unreachable as exc:
            if asked:
                unreachable = unreachable or exc
            continue
        qs = q.tolist()
        ok = min(margins_one(m, qs, 0.0)) >= 0.0
        if not asked:
            if ok:
                others.append(name)
        elif ok:
            solutions.append(q)
        else:
            rejected.append((kin.branch_words(name), qs))
    if solutions:
        cal = arm.calibration
        s0 = np.array(start)
        return min(
            solutions, key=lambda q: (cal.min_duration(s0, q), float(np.linalg.norm(q - s0)))
        ).copy()
    x, y, zz = pt
    hint = ""
    if others:
        hint = ("; a valid pose reaches it on the branches " + ", ".join(others)
                + " (reach/elbow/tool): leave elbow, reach and tool unset to let the validator "
                "choose among all of them")
    if not rejected:  # no branch asked for reaches the point
        assert unreachable is not None
        if not others:
            reached = kin.reaching_branches(pt, arm.lengths, pitch=pitch)
            if reached:
                hint = ("; it is reached (by poses the validator refuses) on the branches "
                        + ", ".join(reached) + " (reach/elbow/tool)")
        if hint:
            raise Unreachable(f"{unreachable}{hint}") from None
        raise unreachable
    refused, summary = [], []
    for branch, qs in rejected:  # the sentences only now: every branch is refused
        why = _reasons(m, qs, 0.0)
        refused += [f"{branch}: {r}" for r in why]
        more = f" (and {len(why) - 1} more)" if len(why) > 1 else ""
        summary.append(f"{branch}: {why[0]}{more}")
    raise NoSafeSolution(
        f"point ({x:g}, {y:g}, {zz:g}) mm is within reach, but the validator refuses every "
        "pose that reaches it" + (" on the branches asked for" if others else "") + ": "
        + "; ".join(summary) + hint,
        tuple(refused),
    )
