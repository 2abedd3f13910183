"""The paper's kinematics (section 2.1), each equation once.

Pure functions on numbers and numpy arrays: angles in degrees, lengths in mm.
Nothing here imports matplotlib, pyserial or ipywidgets.

The joint vector is ``q = (θ1, θ2, θ3, θ4, θ5)``: base, shoulder, elbow, wrist and
the gripper (θ5 turns about the tool axis, so it never moves the tool point).
All zeros is the paper's rest pose: a2 vertical, a3 and a4 horizontal.

>>> fk([0, 0, 0, 0, 0])[:3, 3].tolist()
[280.0, 0.0, 208.0]

What the paper gets wrong, and what is done here instead:

* eq. 1.2 and 1.6 use ``atan(y/x)``: it loses the quadrant and divides by zero
  at x = 0.  Here ``atan2`` is used for θ1 and α.
* eq. 1.9 is printed garbled; it means θ4 = −θ2 − θ3.
* only elbow-up is given; elbow-down (θ2 = 90 − α + γ, θ3 = 90 + β) and the
  two branches that reach over the base (θ1 + 180°) are solved too.
* ``acos`` outside [−1, 1] means out of reach: :class:`~jerimun.errors.Unreachable`
  names the limit and the distance by which it is missed, never a NaN.

Triangle angles γ and β are computed as ``atan2(4·area, …)`` with Heron's
area grouped for stability rather than ``acos``: the same angles as eqs. 1.7 and 1.8,
but accurate to the last bits even when the arm is nearly straight or folded,
so FK(IK(p)) returns p within 1e-9 mm on every branch.
"""

from __future__ import annotations

import json
import math
import os
import struct
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from jerimun.errors import InvalidInput, Unreachable

__all__ = [
    "Lengths",
    "PAPER_LENGTHS",
    "ELBOWS",
    "REACHES",
    "TOOLS",
    "BRANCHES",
    "Branches",
    "branch_name",
    "branch_words",
    "reaching_branches",
    "rot_x",
    "rot_y",
    "rot_z",
    "trans",
    "link_matrices",
    "fk",
    "fk_product",
    "joint_positions",
    "ik",
    "ik_all",
    "ik_branches",
    "RoundTrip",
    "round_trip",
    "round_trip_error",
    "dh_table",
    "fk_dh",
    "wrap180",
    "as_pose",
    "as_point",
    "MAX_ANGLE_DEG",
    "tool_pitch",
    "joint_axes",
    "jacobian",
    "pitch_jacobian",
    "manipulability",
    "velocity_ellipsoid",
    "rpy_matrix",
    "rpy",
    "axis_angle_matrix",
    "axis_angle",
]


class Lengths(NamedTuple):
    """Link lengths in mm: base to shoulder, shoulder to elbow, elbow to wrist, wrist to tool."""

    a1: float
    a2: float
    a3: float
    a4: float


def _paper_lengths() -> Lengths:
    # plain open() beside this file: importlib.resources would add ~5 ms to `import jerimun`
    package = os.path.dirname(os.path.dirname(__file__))  # jerimun/, whose data/ holds arm.json
    with open(os.path.join(package, "data", "arm.json"), encoding="utf-8") as f:
        data = json.load(f)
    links = data["links_mm"]
    return Lengths(*(float(links[k]) for k in ("a1", "a2", "a3", "a4")))


#: The paper's Jeri-Mun (section 2.1.1), read from ``jerimun/data/arm.json``.
PAPER_LENGTHS: Lengths = _paper_lengths()

ELBOWS = ("up", "down")
REACHES = ("front", "back")
TOOLS = ("forward", "backward")

# Reach tolerance: a point computed by FK at full stretch may land 1e-13 mm outside
# a2 + a3; anything within this many mm of a reach limit is taken as on it.
_REACH_TOL_MM = 1e-9
# A point this close to the base axis is on it: any θ1 reaches it within this many mm.
_AXIS_TOL_MM = 1e-12

_DEG = math.pi / 180.0
_RAD = 180.0 / math.pi


# ---- degree trigonometry, exact at multiples of 90° -----------------------------------------
# sin(pi) is 1.2e-16 in floating point, not 0; a value this small can only come from an angle
# within ~1e-13° of a multiple of 90°, so it is set to the exact 0 (rest pose: z = 208, not
# 208.00000000000001).  Both paths below apply the same rule.
_TINY = 1e-15


def _sincosd(deg: float) -> tuple[float, float]:
    """sin and cos of an angle in degrees; exact at multiples of 90°."""
    t = deg * _DEG
    s, c = math.sin(t), math.cos(t)
    if -_TINY < s < _TINY:
        s = 0.0
    if -_TINY < c < _TINY:
        c = 0.0
    return s, c


def _sincosd_array(deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    t = deg * _DEG
    s, c = np.sin(t), np.cos(t)
    s[np.abs(s) < _TINY] = 0.0
    c[np.abs(c) < _TINY] = 0.0
    return s, c


def wrap180(deg: Any) -> Any:
    """Wrap angles in degrees to the interval (−180, 180].

    >>> wrap180(270.0), wrap180(-180.0), wrap180(180.0)
    (-90.0, 180.0, 180.0)
    """
    if isinstance(deg, np.ndarray):
        w = 180.0 - np.remainder(180.0 - deg, 360.0)
        return np.where(w == -180.0, 180.0, w)
    w = 180.0 - (180.0 - deg) % 360.0
    return 180.0 if w == -180.0 else w


# ---- input checking -----------------------------------------------------------------------------
def _describe(value: Any) -> str:
    text = " ".join(repr(value).split())  # an array's repr spans lines
    return text if len(text) <= 60 else text[:57] + "..."


#: The largest joint angle taken, in degrees (a billion: far past any servo, and still a float
#: that holds fractions of a degree); a larger one is refused as input, not computed with.
MAX_ANGLE_DEG = 1e9


def _has_bool(value: Any) -> bool:
    """True/False among the numbers of a list or tuple (nested once): numpy would take it as 1/0."""
    if type(value) in (list, tuple):
        return any(
            isinstance(v, (bool, np.bool_))
            or (type(v) in (list, tuple) and any(isinstance(u, (bool, np.bool_)) for u in v))
            for v in value
        )
    return isinstance(value, (bool, np.bool_))


def _bool_error(name: str, what: str, value: Any) -> InvalidInput:
    return InvalidInput(
        f"{name} must be {what}, numbers and not True/False; got {_describe(value)}"
    )


def _as_array(
    value: Any, name: str, width: int, what: str, limit: float | None = None
) -> np.ndarray:
    """Return ``value`` as a float array of shape (width,) or (N, width), or raise InvalidInput.

    ``limit``: the largest magnitude allowed (angles: :data:`MAX_ANGLE_DEG`).
    """
    if isinstance(value, (str, bytes)):
        raise InvalidInput(f"{name} must be {what}; got the text {_describe(value)}")
    if _has_bool(value):
        raise _bool_error(name, what, value)
    try:
        raw = np.asarray(value)
    except ValueError:  # ragged nesting
        raise InvalidInput(f"{name} must be {what} (numbers); got {_describe(value)}") from None
    if raw.dtype.kind == "b":
        raise _bool_error(name, what, value)
    if raw.dtype.kind == "O" and _has_huge_int(value):
        raise InvalidInput(f"{name} must be {what}; got a number too large for a float in "
                           f"{_describe(value)}")
    if raw.dtype.kind not in "iuf":  # None, text, complex and other objects are not angles
        raise InvalidInput(f"{name} must be {what} (numbers); got {_describe(value)}")
    arr = raw.astype(float, copy=False)
    if arr.ndim not in (1, 2) or arr.shape[-1] != width:
        raise InvalidInput(
            f"{name} must have shape ({width},) or (N, {width}) ({what}); "
            f"got {_describe(value) + ' of ' if arr.ndim == 0 else ''}shape {arr.shape}"
        )
    if not np.isfinite(arr).all():
        bad = np.argwhere(~np.isfinite(arr))[0]
        where = f"{name}[{bad[0]}]" if arr.ndim == 1 else f"{name}[{bad[0]}, {bad[1]}]"
        raise InvalidInput(f"{where} is {arr[tuple(bad)]}; {what} must be finite numbers")
    if limit is not None and not (np.abs(arr) <= limit).all():
        bad = np.argwhere(~(np.abs(arr) <= limit))[0]
        where = f"{name}[{bad[0]}]" if arr.ndim == 1 else f"{name}[{bad[0]}, {bad[1]}]"
        raise InvalidInput(f"{where} is {arr[tuple(bad)]:g}; {what} must be within "
                           f"±{limit:g}")
    return arr


def _has_huge_int(value: Any) -> bool:
    flat = value if type(value) in (list, tuple) else [value]
    for v in flat:
        for u in (v if type(v) in (list, tuple) else [v]):
            if isinstance(u, int) and not isinstance(u, bool) and abs(u) > 1.7e308:
                return True
    return False


_PLAIN_NUMBERS = frozenset((float, int, np.float64, np.float32, np.int64, np.int32))


def _scalar_args(value: Any, width: int, limit: float = math.inf) -> list[float] | None:
    """Fast path for one pose or point: ``width`` finite numbers as floats, else None.

    None sends the value down the general path, which accepts arrays and explains errors
    (booleans, a number too large for a float, one past ``limit``).
    """
    if type(value) is np.ndarray:
        if value.shape != (width,) or value.dtype.kind not in "fiu":
            return None
        value = value.tolist()
    elif (type(value) is not list and type(value) is not tuple) or len(value) != width:
        return None
    if not _PLAIN_NUMBERS.issuperset(map(type, value)):  # True/False (ints to Python), text...
        return None
    try:
        total = sum(value)  # a text, a list or a complex number fails here or below
        if total - total != 0.0:  # inf - inf and nan - nan are nan
            return None
        out = list(map(float, value))  # OverflowError: an int too large for a float
    except (TypeError, OverflowError):
        return None
    if -limit < min(out) and max(out) < limit:
        return out
    return None


def as_pose(q: Any, name: str = "q") -> list[float]:
    """One pose, checked: five finite joint angles in degrees as floats, else InvalidInput.

    For callers that take one pose from a user (the link, the panel), so that text, NaN or a
    wrong length is refused by name before anything is computed or sent.

    >>> as_pose((0, 10, 20.5, 0, 0))
    [0.0, 10.0, 20.5, 0.0, 0.0]
    >>> as_pose("0 0 0 0 0")
    Traceback (most recent call last):
    ...
    jerimun.errors.InvalidInput: q must be 5 joint angles in degrees; got the text '0 0 0 0 0'
    """
    return _one(q, name, 5, "5 joint angles in degrees", MAX_ANGLE_DEG)


def as_point(p: Any, name: str = "p") -> list[float]:
    """One point, checked: x, y, z as finite floats in mm, else InvalidInput.

    >>> as_point([200, 0, 150])
    [200.0, 0.0, 150.0]
    """
    return _one(p, name, 3, "one point (x, y, z) in mm")


def _one(
    value: Any, name: str, width: int, what: str, limit: float | None = None
) -> list[float]:
    fast = _scalar_args(value, width, math.inf if limit is None else limit)
    if fast is not None:
        return fast
    if not isinstance(value, (str, bytes)):
        try:
            shape = np.shape(value)
        except ValueError:  # ragged: _as_array explains it
            shape = (width,)
        if shape != (width,):
            raise InvalidInput(f"{name} must be {what}, shape ({width},); "
                               f"got {_describe(value)} of shape {shape}")
    return _as_array(value, name, width, what, limit).tolist()


def _check_number(
    value: Any, name: str, what: str, limit: float = MAX_ANGLE_DEG
) -> float:
    if isinstance(value, (bool, np.bool_)):
        raise InvalidInput(f"{name} must be {what}, a number and not True/False; got {value}")
    if not isinstance(value, (int, float, np.integer, np.floating)):
        raise InvalidInput(f"{name} must be {what} (a number); got {_describe(value)}")
    if not -limit <= value <= limit:  # NaN, inf and an int too large for a float
        raise InvalidInput(f"{name} must be {what}, finite and within ±{limit:g}; "
                           f"got {_describe(value)}")
    return float(value)


def _check_choice(value: Any, name: str, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        options = " or ".join(repr(a) for a in allowed)
        raise InvalidInput(f"{name} must be {options}; got {_describe(value)}")
    return value


def _lengths(lengths: Sequence[float] | None) -> Lengths:
    if lengths is None:
        return PAPER_LENGTHS
    return lengths if type(lengths) is Lengths else Lengths(*lengths)


# ---- the elementary homogeneous transforms (section 2.1.1) --------------------------------------
def _batch(angle: Any) -> tuple[np.ndarray, np.ndarray, tuple[int, ...]]:
    a = np.asarray(angle, dtype=float)
    s, c = _sincosd_array(np.atleast_1d(a).ravel())
    return s.reshape(a.shape), c.reshape(a.shape), a.shape


def _homogeneous(shape: tuple[int, ...]) -> np.ndarray:
    m = np.zeros(shape + (4, 4))
    m[..., 0, 0] = m[..., 1, 1] = m[..., 2, 2] = m[..., 3, 3] = 1.0
    return m


def rot_x(theta: Any) -> np.ndarray:
    """Homogeneous rotation by ``theta`` degrees about x (section 2.1.1); arrays give (..., 4, 4).

    >>> rot_x(90).round(12)[:3, :3].tolist()
    [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]
    """
    s, c, shape = _batch(theta)
    m = _homogeneous(shape)
    m[..., 1, 1], m[..., 1, 2], m[..., 2, 1], m[..., 2, 2] = c, -s, s, c
    return m


def rot_y(theta: Any) -> np.ndarray:
    """Homogeneous rotation by ``theta`` degrees about y (section 2.1.1).

    Note the sign: +θ turns z towards +x, so a positive shoulder angle leans the arm forward.

    >>> (rot_y(90) @ [0, 0, 1, 1]).tolist()
    [1.0, 0.0, 0.0, 1.0]
    """
    s, c, shape = _batch(theta)
    m = _homogeneous(shape)
    m[..., 0, 0], m[..., 0, 2], m[..., 2, 0], m[..., 2, 2] = c, s, -s, c
    return m


def rot_z(theta: Any) -> np.ndarray:
    """Homogeneous rotation by ``theta`` degrees about z (section 2.1.1).

    >>> (rot_z(90) @ [1, 0, 0, 1]).tolist()
    [0.0, 1.0, 0.0, 1.0]
    """
    s, c, shape = _batch(theta)
    m = _homogeneous(shape)
    m[..., 0, 0], m[..., 0, 1], m[..., 1, 0], m[..., 1, 1] = c, -s, s, c
    return m


def trans(dx: float = 0.0, dy: float = 0.0, dz: float = 0.0) -> np.ndarray:
    """Homogeneous translation by (dx, dy, dz) mm (Foley et al., section 2.1.1).

    >>> trans(1, 2, 3)[:3, 3].tolist()
    [1.0, 2.0, 3.0]
    """
    d = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (dx, dy, dz)))
    m = _homogeneous(d[0].shape)
    m[..., 0, 3], m[..., 1, 3], m[..., 2, 3] = d
    return m


# ---- forward kinematics (section 2.1.1) --------------------------------------------------------
def link_matrices(
    q: Any, lengths: Sequence[float] | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The paper's four link matrices M1_0, M2_1, M3_2, M4_3, exactly as printed.

    ``q`` is (5,) or (N, 5) degrees; each matrix is (4, 4) or (N, 4, 4).

    >>> M10, M21, M32, M43 = link_matrices([0, 0, 0, 0, 0])
    >>> (M10 @ M21 @ M32 @ M43)[:3, 3].tolist()
    [280.0, 0.0, 208.0]
    """
    q = _as_array(q, "q", 5, "joint angles in degrees", MAX_ANGLE_DEG)
    a1, a2, a3, a4 = _lengths(lengths)
    t1, t2, t3, t4, t5 = np.moveaxis(q, -1, 0)
    m10 = trans(0, 0, a1) @ rot_z(t1) @ rot_y(t2)  # M1_0 = T(0,0,a1)·Rz(θ1)·Ry(θ2)
    m21 = trans(0, 0, a2) @ rot_y(90.0 + t3)  # M2_1 = T(0,0,a2)·Ry(90 + θ3)
    m32 = trans(0, 0, a3) @ rot_y(t4)  # M3_2 = T(0,0,a3)·Ry(θ4)
    m43 = trans(0, 0, a4) @ rot_z(t5)  # M4_3 = T(0,0,a4)·Rz(θ5)
    return m10, m21, m32, m43


def fk_product(q: Any, lengths: Sequence[float] | None = None) -> np.ndarray:
    """FK as the paper writes it: M4_0 = M1_0 · M2_1 · M3_2 · M4_3 (eq. 5), by matrix products.

    :func:`fk` computes the same matrix in closed form, faster; a test holds them equal.

    >>> fk_product([0, 0, 0, 0, 0])[:3, 3].tolist()
    [280.0, 0.0, 208.0]
    """
    m10, m21, m32, m43 = link_matrices(q, lengths)
    return m10 @ m21 @ m32 @ m43  # eq. (5)


# The product of eq. 5 multiplied out.  Every joint but θ1 and θ5 turns about the local y
# axis, so the chain folds into the plane of the arm: with φ2 = θ2, φ3 = θ2 + 90 + θ3 and
# φ4 = φ3 + θ4 (the absolute angles of a2, a3 and a4 from the vertical),
#   M4_0 = Rz(θ1) · [planar part: x' = Σ a_i sin φ_i, z = a1 + Σ a_i cos φ_i] · Ry(φ4) · Rz(θ5).
_pack16 = struct.Struct("16d").pack


def _sincos_snapped(rad: float) -> tuple[float, float]:
    """sin and cos of one angle in radians, each snapped to 0 within _TINY (as _sincosd)."""
    s, c = math.sin(rad), math.cos(rad)
    return (0.0 if -_TINY < s < _TINY else s), (0.0 if -_TINY < c < _TINY else c)


def _fk_one(q: Sequence[float], a: Lengths) -> np.ndarray:
    # one pose in plain floats: the hot path of a slider or a serial loop, so the sines and
    # cosines are written out, each snapped as in _sincosd (as the batch path snaps them: both
    # give fk([0, 90, 0, 0, 0]) x = 145 exactly), and the matrix is built in one copy
    t1, t2, t3, t4, t5 = q
    p3 = t2 + 90.0 + t3
    p4 = p3 + t4
    r1, r2, r3, r4, r5 = t1 * _DEG, t2 * _DEG, p3 * _DEG, p4 * _DEG, t5 * _DEG
    s1, c1 = _sincos_snapped(r1)
    s2, c2 = _sincos_snapped(r2)
    s3, c3 = _sincos_snapped(r3)
    s4, c4 = _sincos_snapped(r4)
    s5, c5 = _sincos_snapped(r5)
    r = a.a2 * s2 + a.a3 * s3 + a.a4 * s4  # reach in the arm's plane
    z = a.a1 + a.a2 * c2 + a.a3 * c3 + a.a4 * c4
    c4c5, c4s5 = c4 * c5, c4 * s5
    # a writable array straight from the packed doubles (faster than np.array of a tuple)
    return np.frombuffer(bytearray(_pack16(
        c1 * c4c5 - s1 * s5, -c1 * c4s5 - s1 * c5, c1 * s4, c1 * r,
        s1 * c4c5 + c1 * s5, -s1 * c4s5 + c1 * c5, s1 * s4, s1 * r,
        -s4 * c5, s4 * s5, c4, z,
        0.0, 0.0, 0.0, 1.0,
    ))).reshape((4, 4))  # fmt: skip


def _plane_angles(q: np.ndarray) -> tuple[np.ndarray, ...]:
    t1, t2, t3, t4, t5 = q.T
    p3 = t2 + 90.0 + t3
    return t1, t2, p3, p3 + t4, t5


def _fk_many(q: np.ndarray, a: Lengths) -> np.ndarray:
    # the same closed form on columns: the angles go into a (5, N) block so that one sin and
    # one cos call serve all five, each entry of M4_0 is written into a contiguous row of a
    # (16, N) buffer, and one transposing copy gives the (N, 4, 4) result
    n = q.shape[0]
    qt = q.T
    angles = np.empty((5, n))
    angles[0], angles[1], angles[4] = qt[0], qt[1], qt[4]
    np.add(qt[1], qt[2], out=angles[2])
    angles[2] += 90.0  # φ3 = θ2 + 90 + θ3
    np.add(angles[2], qt[3], out=angles[3])  # φ4 = φ3 + θ4
    (s1, s2, s3, s4, s5), (c1, c2, c3, c4, c5) = _sincosd_array(angles)
    r = a.a2 * s2 + a.a3 * s3 + a.a4 * s4  # reach in the arm's plane
    c4c5, c4s5 = c4 * c5, c4 * s5
    m = np.empty((16, n))
    np.multiply(c1, c4c5, out=m[0])
    m[0] -= s1 * s5
    np.multiply(c1, c4s5, out=m[1])
    m[1] += s1 * c5
    np.negative(m[1], out=m[1])
    np.multiply(c1, s4, out=m[2])
    np.multiply(c1, r, out=m[3])
    np.multiply(s1, c4c5, out=m[4])
    m[4] += c1 * s5
    np.multiply(c1, c5, out=m[5])
    m[5] -= s1 * c4s5
    np.multiply(s1, s4, out=m[6])
    np.multiply(s1, r, out=m[7])
    np.multiply(s4, c5, out=m[8])
    np.negative(m[8], out=m[8])
    np.multiply(s4, s5, out=m[9])
    m[10] = c4
    m[11] = a.a1 + a.a2 * c2 + a.a3 * c3 + a.a4 * c4
    m[12:15] = 0.0
    m[15] = 1.0
    return np.ascontiguousarray(m.T).reshape(n, 4, 4)


def fk(q: Any, lengths: Sequence[float] | None = None) -> np.ndarray:
    """Forward kinematics: the tool frame M4_0 (eq. 5) for joint angles ``q`` in degrees.

    ``q`` is (5,) or (N, 5); the result is (4, 4) or (N, 4, 4) with the tool position in mm
    in the first three rows of the last column.

    >>> fk([0, 0, 0, 0, 0])[:3, 3].tolist()      # the rest pose
    [280.0, 0.0, 208.0]
    >>> fk([90, 0, 0, 0, 0])[:3, 3].tolist()     # base turned a quarter: the tool swings to +y
    [0.0, 280.0, 208.0]
    """
    a = _lengths(lengths)
    one = _scalar_args(q, 5, MAX_ANGLE_DEG)
    if one is not None:
        return _fk_one(one, a)
    q = _as_array(q, "q", 5, "joint angles in degrees", MAX_ANGLE_DEG)
    return _fk_one(q.tolist(), a) if q.ndim == 1 else _fk_many(q, a)


def joint_positions(q: Any, lengths: Sequence[float] | None = None) -> np.ndarray:
    """Origins of the base, shoulder, elbow, wrist and tool frames in mm: (5, 3) or (N, 5, 3).

    >>> joint_positions([0, 0, 0, 0, 0]).tolist()
    [[0.0, 0.0, 0.0], [0.0, 0.0, 63.0], [0.0, 0.0, 208.0], [170.0, 0.0, 208.0], [280.0, 0.0, 208.0]]
    """
    a1, a2, a3, a4 = _lengths(lengths)
    q = _as_array(q, "q", 5, "joint angles in degrees", MAX_ANGLE_DEG)
    one = q.ndim == 1
    t1, p2, p3, p4, _ = _plane_angles(np.atleast_2d(q))
    s1, c1 = _sincosd_array(t1)
    # planar coordinates (reach r, height z) of each origin along the chain
    r = np.zeros((len(t1), 5))
    z = np.zeros((len(t1), 5))
    z[:, 1] = a1
    for i, (length, phi) in enumerate(((a2, p2), (a3, p3), (a4, p4)), start=2):
        s, c = _sincosd_array(phi)
        r[:, i] = r[:, i - 1] + length * s
        z[:, i] = z[:, i - 1] + length * c
    out = np.stack((c1[:, None] * r, s1[:, None] * r, z), axis=-1)
    return out[0] if one else out


# ---- inverse kinematics (section 2.1.2) --------------------------------------------------------
def _triangle(k: Any, a2: float, a3: float) -> tuple[Any, Any, Any]:
    """For the side-view triangle (a2, a3, k): 16·area², and the numerators of eqs. 1.7 and 1.8.

    Heron's product is grouped so that the factors that vanish at full stretch (a2 + a3 − k)
    and fully folded (k − |a3 − a2|) are differences of k and an exact constant: no
    cancellation, so the angles stay accurate right up to the reach limits.  Works on floats
    and on arrays alike.
    """
    span, diff = a2 + a3, a3 - a2
    area16 = (span + k) * (span - k) * (k + diff) * (k - diff)
    return area16, a2 * a2 + k * k - a3 * a3, a2 * a2 + a3 * a3 - k * k


def branch_name(reach: str, elbow: str, tool: str = "forward") -> str:
    """The name of one IK branch: ``"reach/elbow/tool"``, e.g. ``"front/up/forward"``.

    >>> branch_name("back", "down", "backward")
    'back/down/backward'
    """
    return f"{reach}/{elbow}/{tool}"


def branch_words(name: str) -> str:
    """A branch name in words, as the CLI and the errors print it.

    >>> branch_words("front/up/backward")
    'front, elbow up, tool backward'
    """
    reach, elbow, tool = _split_branch(name)
    return f"{reach}, elbow {elbow}, tool {tool}"


def _split_branch(name: str) -> tuple[str, str, str]:
    parts = name.split("/") if isinstance(name, str) else []
    if len(parts) == 2:  # the old names, before the tool direction: the paper's tool forward
        parts.append("forward")
    if (len(parts) != 3 or parts[0] not in REACHES or parts[1] not in ELBOWS
            or parts[2] not in TOOLS):
        raise InvalidInput(
            f"branch must be 'reach/elbow/tool' with reach in {REACHES}, elbow in {ELBOWS} "
            f"and tool in {TOOLS}, e.g. 'front/up/forward'; got {_describe(name)}"
        )
    return parts[0], parts[1], parts[2]


#: Every branch, in the order :func:`ik_branches` lists them.
BRANCHES: tuple[str, ...] = tuple(
    branch_name(r, e, t) for r in ("front", "back") for t in ("forward", "backward")
    for e in ("up", "down")
)


def _wrist_w(r: float, reach: str, tool: str, a4: float, c_pitch: float = 1.0) -> float:
    """The wrist's coordinate along the arm's plane, from the tool's reach r from the base axis.

    Turned to the front the tool sits at +r in the arm's plane, turned back over the base at −r;
    a4 points forward (+) or backward (−) along the plane, so the wrist is a4 behind it (a4·cos
    of the tool pitch, when a4 is tipped by a pitch: eq. 1.1 generalised).
    """
    rp = r if reach == "front" else -r
    return rp - a4 * c_pitch if tool == "forward" else rp + a4 * c_pitch


def _pitch_error_text(pitch: float) -> str:
    return f" with a4 pitched {pitch:g}° below the bench" if pitch else ""


def _reach_error(
    p: Sequence[float], k: float, a2: float, a3: float, reach: str = "front",
    tool: str = "forward", pitch: float = 0.0,
) -> Unreachable:
    x, y, z = p
    where = f"({x:g}, {y:g}, {z:g}) mm"
    if reach == "back":
        where += " leaning back over the base"
    if tool == "backward":
        where += " with the tool pointing backward"
    where += _pitch_error_text(pitch)
    if k > a2 + a3:
        return Unreachable(
            f"point {where} is out of reach: the wrist would be {k:.3f} mm from the shoulder, "
            f"{k - (a2 + a3):.3f} mm beyond the arm's longest reach a2 + a3 = {a2 + a3:g} mm"
        )
    return Unreachable(
        f"point {where} is out of reach: the wrist would be {k:.3f} mm from the shoulder, "
        f"{abs(a2 - a3) - k:.3f} mm inside the arm's shortest reach |a2 - a3| = {abs(a2 - a3):g} mm"
    )


def _reaches(k: float, a2: float, a3: float) -> bool:
    return abs(a2 - a3) - _REACH_TOL_MM <= k <= a2 + a3 + _REACH_TOL_MM


def _axis_theta1(near: Any) -> float:
    """θ1 for a point on the base axis, where any base angle reaches it: ``near``'s, else 0."""
    if near is None:
        return 0.0
    q = as_pose(near, "near")
    return float(wrap180(q[0]) + 0.0)


def _ik_one(
    p: list[float], a: Lengths, elbow: str, reach: str, tool: str, theta5: float,
    axis_t1: float = 0.0, pitch: float = 0.0,
) -> np.ndarray:
    x, y, z = p
    a1, a2, a3, a4 = a
    sp, cp = _sincosd(pitch)  # a4 tipped `pitch` below the bench: the wrist a4·sin above the tool
    r = math.hypot(x, y)
    if r <= _AXIS_TOL_MM:  # on the base axis: every θ1 reaches it (and atan2(0, -0.0) is 180)
        r, phi = 0.0, axis_t1
    else:
        phi = wrap180(math.atan2(y, x) * _RAD)  # eq. 1.2 with atan2: every quadrant, x = 0 too
    t1 = phi if reach == "front" else wrap180(phi + 180.0)  # back: the base half a turn round
    w = _wrist_w(r, reach, tool, a4, cp)  # eq. 1.1 (front, tool forward, level: w = r − a4)
    h = z + a4 * sp - a1 if sp else z - a1  # the wrist's height above the shoulder
    k = math.hypot(w, h)  # eq. 1.3
    if not _reaches(k, a2, a3):
        raise _reach_error(p, k, a2, a3, reach, tool, pitch)
    alpha = math.atan2(h, w) * _RAD  # eq. 1.6 with atan2
    area16, num_g, num_b = _triangle(k, a2, a3)
    area4 = math.sqrt(area16) if area16 > 0.0 else 0.0
    gamma = math.atan2(area4, num_g) * _RAD  # eq. 1.7, as atan2(sin, cos)
    beta = math.atan2(area4, num_b) * _RAD  # eq. 1.8, as atan2(sin, cos)
    if elbow == "up":
        t2, t3 = 90.0 - alpha - gamma, 90.0 - beta  # eqs. 1.4, 1.5
    else:
        t2, t3 = 90.0 - alpha + gamma, 90.0 + beta  # the mirror triangle
    t2, t3 = wrap180(t2), wrap180(t3)
    # eq. 1.9: θ4 = −θ2 − θ3 keeps a4 level pointing forward (φ4 = 90°); −180 − θ2 − θ3 keeps
    # it level pointing backward (φ4 = −90°); a pitch ψ tips it down: φ4 = ±(90° + ψ)
    t4 = wrap180((pitch if tool == "forward" else -180.0 - pitch) - t2 - t3)
    return np.array([t1 + 0.0, t2 + 0.0, t3 + 0.0, t4 + 0.0, theta5])


def _ik_many(
    p: np.ndarray, a: Lengths, elbow: str, reach: str, tool: str, theta5: float,
    axis_t1: float = 0.0, pitch: float = 0.0,
) -> np.ndarray:
    a1, a2, a3, a4 = a
    sp, cp = _sincosd(pitch)
    x, y, z = p.T
    r = np.hypot(x, y)
    axis = r <= _AXIS_TOL_MM
    r = np.where(axis, 0.0, r)
    phi = np.where(axis, axis_t1, wrap180(np.degrees(np.arctan2(y, x))))  # eq. 1.2 with atan2
    t1 = phi if reach == "front" else wrap180(phi + 180.0)
    rp = r if reach == "front" else -r
    w = rp - a4 * cp if tool == "forward" else rp + a4 * cp  # eq. 1.1
    h = z + a4 * sp - a1 if sp else z - a1
    k = np.hypot(w, h)  # eq. 1.3
    ok = (k <= a2 + a3 + _REACH_TOL_MM) & (k >= abs(a2 - a3) - _REACH_TOL_MM)
    alpha = np.degrees(np.arctan2(h, w))  # eq. 1.6 with atan2
    area16, num_g, num_b = _triangle(k, a2, a3)
    area4 = np.sqrt(np.maximum(area16, 0.0))
    gamma = np.degrees(np.arctan2(area4, num_g))  # eq. 1.7
    beta = np.degrees(np.arctan2(area4, num_b))  # eq. 1.8
    if elbow == "up":
        t2, t3 = 90.0 - alpha - gamma, 90.0 - beta  # eqs. 1.4, 1.5
    else:
        t2, t3 = 90.0 - alpha + gamma, 90.0 + beta
    t2, t3 = wrap180(t2), wrap180(t3)
    t4 = wrap180((pitch if tool == "forward" else -180.0 - pitch) - t2 - t3)  # eq. 1.9
    out = np.stack((t1, t2, t3, t4, np.full_like(k, theta5)), axis=-1) + 0.0
    out[~ok] = np.nan
    return out


def reaching_branches(
    p: Any, lengths: Sequence[float] | None = None, *, pitch: float = 0.0
) -> list[str]:
    """The names of the branches that reach one point (geometry only, no validator).

    ``pitch``: a4's angle below the bench in degrees (0, level, by default; see :func:`ik`).

    >>> reaching_branches([200, 0, 150])
    ['front/up/forward', 'front/down/forward', 'back/up/backward', 'back/down/backward']
    """
    x, y, z = as_point(p)
    a = _lengths(lengths)
    pitch = _check_number(pitch, "pitch", "an angle in degrees")
    sp, cp = _sincosd(pitch)
    r = math.hypot(x, y)
    r = 0.0 if r <= _AXIS_TOL_MM else r
    zw = z + a.a4 * sp - a.a1 if sp else z - a.a1
    out = []
    for name in BRANCHES:
        reach, _, tool = name.split("/")
        if _reaches(math.hypot(_wrist_w(r, reach, tool, a.a4, cp), zw), a.a2, a.a3):
            out.append(name)
    return out


def ik(
    p: Any,
    lengths: Sequence[float] | None = None,
    *,
    elbow: str = "up",
    reach: str = "front",
    tool: str = "forward",
    theta5: float = 0.0,
    near: Any = None,
    pitch: float = 0.0,
) -> np.ndarray:
    """Inverse kinematics from the paper's triangles (eqs. 1.1–1.9), with a4 parallel to the bench.

    ``p`` is (3,) or (N, 3) mm; returns (5,) or (N, 5) degrees, each in (−180°, 180°].
    Three choices pick one of up to eight solutions:

    * ``reach``: ``"front"`` (θ1 faces the point) or ``"back"`` (the base half a turn round,
      leaning back over it);
    * ``elbow``: ``"up"`` (the paper's solution) or ``"down"`` (the mirror triangle);
    * ``tool``: ``"forward"`` (the paper's θ4 = −θ2 − θ3: a4 points the way the base faces) or
      ``"backward"`` (θ4 = −180 − θ2 − θ3: a4 points back along the arm's plane).

    On the base axis (x = y = 0) every θ1 reaches the point: θ1 is taken from the pose
    ``near`` (its θ1; front, or half a turn from it for back), else 0.  θ5, the gripper, is
    passed through.  One unreachable point raises :class:`~jerimun.errors.Unreachable`, naming
    the branches that do reach it; for N points the unreachable rows are NaN.

    ``pitch`` (degrees, 0 by default: the paper's level a4) tips a4 that many degrees below the
    bench (90: the tool points straight down; negative: up): the wrist is then found a4·cos ψ
    behind the tool and a4·sin ψ above it, and θ4 = ψ − θ2 − θ3 (tool forward) or
    −180 − ψ − θ2 − θ3 (tool backward).  :func:`tool_pitch` reads it back from a pose.

    >>> ik([280, 0, 208]).round(9).tolist()           # the rest pose comes back
    [0.0, 0.0, 0.0, 0.0, 0.0]
    >>> ik([0, 200, 150]).round(3).tolist()           # x = 0: atan(y/x) would divide by zero
    [90.0, -31.631, 44.015, -12.384, 0.0]
    >>> ik([60, 0, 250], tool="backward").round(3).tolist()    # a4 level, pointing back
    [0.0, 2.093, -16.43, -165.663, 0.0]
    >>> float(ik([0, 0, 300], near=[40, 0, 0, 0, 0])[0])   # on the base axis θ1 is near's
    40.0
    >>> ik([200, 0, 50], pitch=90).round(3).tolist()     # the tool pointing straight down
    [0.0, 14.241, 0.6, 75.159, 0.0]
    >>> ik([500, 0, 100])
    Traceback (most recent call last):
    ...
    jerimun.errors.Unreachable: point (500, 0, 100) mm is out of reach: the wrist would be \
391.751 mm from the shoulder, 76.751 mm beyond the arm's longest reach a2 + a3 = 315 mm
    """
    a = _lengths(lengths)
    _check_choice(elbow, "elbow", ELBOWS)
    _check_choice(reach, "reach", REACHES)
    _check_choice(tool, "tool", TOOLS)
    theta5 = _check_number(theta5, "theta5", "an angle in degrees")
    pitch = _check_number(pitch, "pitch", "an angle in degrees")
    axis_t1 = _axis_theta1(near)
    one = _scalar_args(p, 3)
    if one is None:
        arr = _as_array(p, "p", 3, "tool coordinates in mm")
        if arr.ndim != 1:
            return _ik_many(arr, a, elbow, reach, tool, theta5, axis_t1, pitch)
        one = arr.tolist()
    try:
        return _ik_one(one, a, elbow, reach, tool, theta5, axis_t1, pitch)
    except Unreachable as exc:
        others = reaching_branches(one, a, pitch=pitch)
        if not others:
            raise
        raise Unreachable(f"{exc}; the point is reached by the branches "
                          f"{', '.join(others)} (reach/elbow/tool)") from None


def _same_pose(q1: np.ndarray, q2: np.ndarray) -> bool:
    return bool(np.all(np.abs(wrap180(q1 - q2)) < 1e-9))


class Branches(dict):
    """IK solutions by branch name (``"reach/elbow/tool"``).

    The names from before the tool direction (``"front/up"``, ``"back/down"``, ...) still look
    up the paper's tool-forward branches.
    """

    def _key(self, key: Any) -> Any:
        if isinstance(key, str) and key.count("/") == 1:
            return key + "/forward"
        return key

    def __getitem__(self, key: Any) -> np.ndarray:
        return super().__getitem__(self._key(key))

    def __contains__(self, key: object) -> bool:
        return super().__contains__(self._key(key))

    def get(self, key: Any, default: Any = None) -> Any:
        return super().get(self._key(key), default)


def ik_branches(
    p: Any, lengths: Sequence[float] | None = None, *, theta5: float = 0.0, near: Any = None,
    pitch: float = 0.0,
) -> Branches:
    """Every IK solution for one point with a4 level (or at ``pitch``), by branch name (up to 8).

    Names are ``"reach/elbow/tool"`` (see :func:`ik`), in the order of :data:`BRANCHES`:
    front/up/forward, front/down/forward, front/up/backward, front/down/backward, then the
    same four with reach back.  Branches that cannot reach the point are left out, and one
    that coincides with an earlier one (a straight elbow makes up and down the same) is listed
    once (so does a tool pointing straight down, ``pitch=90``: forward and backward meet).  On
    the base axis θ1 is ``near``'s, else 0.  ``pitch``: a4's angle below the bench (see
    :func:`ik`).  Raises :class:`~jerimun.errors.Unreachable` when no branch reaches the point.

    >>> {name: q.round(3).tolist() for name, q in ik_branches([200, 0, 150]).items()}
    {'front/up/forward': [0.0, -31.631, 44.015, -12.384, 0.0], 'front/down/forward': [0.0, \
123.573, 135.985, 100.442, 0.0], 'back/up/backward': [180.0, -123.573, 44.015, -100.442, 0.0], \
'back/down/backward': [180.0, 31.631, 135.985, 12.384, 0.0]}
    >>> float(ik_branches([200, 0, 150])["front/down"][1].round(3))   # old two-part names work
    123.573
    """
    one = _scalar_args(p, 3)
    if one is None:
        arr = _as_array(p, "p", 3, "tool coordinates in mm")
        if arr.ndim != 1:
            raise InvalidInput(f"p must be one point of shape (3,) here; got shape {arr.shape}")
        one = arr.tolist()
    a = _lengths(lengths)
    theta5 = _check_number(theta5, "theta5", "an angle in degrees")
    pitch = _check_number(pitch, "pitch", "an angle in degrees")
    axis_t1 = _axis_theta1(near)
    solutions = Branches()
    first_error: Unreachable | None = None
    for name in BRANCHES:
        reach, elbow, tool = name.split("/")
        try:
            q = _ik_one(one, a, elbow, reach, tool, theta5, axis_t1, pitch)
        except Unreachable as exc:
            first_error = first_error or exc
            continue
        if not any(_same_pose(q, s) for s in solutions.values()):
            solutions[name] = q
    if not solutions:
        assert first_error is not None
        raise first_error
    return solutions


def ik_all(
    p: Any, lengths: Sequence[float] | None = None, *, theta5: float = 0.0, near: Any = None,
    pitch: float = 0.0,
) -> list[np.ndarray]:
    """Every IK solution for one point, a4 parallel to the bench: up to eight (5,) arrays.

    The values of :func:`ik_branches`, in its order; on the base axis θ1 is ``near``'s, else 0.
    ``pitch`` tips a4 that many degrees below the bench (see :func:`ik`).

    >>> len(ik_all([0, 0, 300])), len(ik_all([200, 0, 150])), len(ik_all([60, 0, 250]))
    (8, 4, 8)
    >>> len(ik_all([200, 0, 50], pitch=90))      # pointing down: forward and backward meet
    4
    """
    return list(ik_branches(p, lengths, theta5=theta5, near=near, pitch=pitch).values())


# ---- validation of the calculations (section 2.1.3) ---------------------------------------------
class RoundTrip(NamedTuple):
    """The §2.1.3 check for one pose: FK -> IK (every branch) -> FK again."""

    point: np.ndarray  # FK(q), mm
    solutions: list[np.ndarray]  # every IK solution for that point, degrees
    errors_mm: list[float]  # |FK(solution) - point| for each solution
    max_error_mm: float


def round_trip(q: Any, lengths: Sequence[float] | None = None) -> RoundTrip:
    """Section 2.1.3: feed FK's point to IK and IK's angles back to FK; the point must come back.

    The angles need not come back: several sets of angles reach the same point.

    >>> rt = round_trip([30, 10, 20, -30, 0])
    >>> len(rt.solutions), rt.max_error_mm < 1e-9
    (4, True)
    """
    point = fk(q, lengths)[:3, 3]
    solutions = ik_all(point, lengths)
    errors = [float(np.linalg.norm(fk(s, lengths)[:3, 3] - point)) for s in solutions]
    return RoundTrip(point, solutions, errors, max(errors))


def round_trip_error(
    q: Any,
    lengths: Sequence[float] | None = None,
    *,
    elbow: str = "up",
    reach: str = "front",
    tool: str = "forward",
) -> Any:
    """Position error in mm of FK(IK(FK(q))) against FK(q) on one branch; vectorized over (N, 5).

    A branch that cannot reach the point gives NaN for that row (one pose: raises Unreachable).

    >>> float(round_trip_error([0, 20, -10, -10, 0])) < 1e-9
    True
    """
    point = fk(q, lengths)[..., :3, 3]
    back = ik(point, lengths, elbow=elbow, reach=reach, tool=tool)
    if back.ndim == 1:
        return float(np.linalg.norm(fk(back, lengths)[:3, 3] - point))
    err = np.full(len(point), np.nan)
    ok = ~np.isnan(back[:, 0])
    err[ok] = np.linalg.norm(fk(back[ok], lengths)[:, :3, 3] - point[ok], axis=-1)
    return err


# ---- the same chain as a standard Denavit–Hartenberg table ---------------------------------------
def dh_table(lengths: Sequence[float] | None = None) -> list[dict[str, float]]:
    """Standard DH parameters equivalent to the paper's chain: one row per joint.

    Each row gives ``offset`` (added to the paper's θi), ``d``, ``a`` and ``alpha`` (degrees);
    link i is Rz(θi + offset) · Tz(d) · Tx(a) · Rx(alpha).  A test holds :func:`fk_dh`
    equal to :func:`fk` for any pose.

    >>> [(r["offset"], r["d"], r["a"], r["alpha"]) for r in dh_table()]
    [(0.0, 63.0, 0.0, -90.0), (-90.0, 0.0, 145.0, 0.0), (90.0, 0.0, 170.0, 0.0), \
(90.0, 0.0, 0.0, 90.0), (0.0, 110.0, 0.0, 0.0)]
    """
    a1, a2, a3, a4 = _lengths(lengths)
    rows = [
        (0.0, a1, 0.0, -90.0),  # base: up a1, then turn z onto the shoulder axis (local y)
        (-90.0, 0.0, a2, 0.0),  # shoulder: θ2 = 0 points a2 straight up
        (90.0, 0.0, a3, 0.0),  # elbow: the paper's Ry(90 + θ3)
        (90.0, 0.0, 0.0, 90.0),  # wrist: turn z onto the tool axis (along a4)
        (0.0, a4, 0.0, 0.0),  # gripper: out a4 along the tool axis, turn θ5 about it
    ]
    return [dict(offset=o, d=d, a=a, alpha=al) for o, d, a, al in rows]


def fk_dh(q: Any, lengths: Sequence[float] | None = None) -> np.ndarray:
    """FK through the standard DH table: the product of Rz(θ+offset)·Tz(d)·Tx(a)·Rx(alpha).

    >>> fk_dh([0, 0, 0, 0, 0])[:3, 3].round(9).tolist()
    [280.0, 0.0, 208.0]
    """
    q = _as_array(q, "q", 5, "joint angles in degrees", MAX_ANGLE_DEG)
    t = np.moveaxis(q, -1, 0)
    m = _homogeneous(q.shape[:-1])
    for theta, row in zip(t, dh_table(lengths), strict=True):
        m = m @ rot_z(theta + row["offset"]) @ trans(0, 0, row["d"]) @ trans(row["a"], 0, 0)
        m = m @ rot_x(np.full_like(theta, row["alpha"]))
    return m


# ---- velocity kinematics: the geometric Jacobian ------------------------------------------------
# Units follow the kit's rule (angles in degrees, lengths in mm): joint rates are in °/s, the tool's
# linear velocity in mm/s and its angular velocity in °/s, so the top three rows of J are mm per
# degree and the bottom three degrees per degree.  (Radians would make the top rows mm per rad:
# 180/π ≈ 57.3 times larger.)
def _tool_axis_and_points(q: np.ndarray, a: Lengths) -> tuple[np.ndarray, np.ndarray]:
    p = joint_positions(q, a)  # (N, 5, 3): base, shoulder, elbow, wrist, tool
    _, _, _, p4, _ = _plane_angles(q)
    s1, c1 = _sincosd_array(q[:, 0])
    s4, c4 = _sincosd_array(p4)
    return p, np.stack((c1 * s4, s1 * s4, c4), axis=-1)


def joint_axes(q: Any, lengths: Sequence[float] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Each joint's axis z_i (unit vector) and a point p_i on it, in the base frame (eq. J.1).

    Read from the chain of eq. 5: θ1 turns about the base's z through the origin (Rz(θ1));
    θ2, θ3 and θ4 about the arm's y axis (−sin θ1, cos θ1, 0) (Ry in M1_0, M2_1, M3_2) through
    the shoulder, the elbow and the wrist; θ5 about the tool axis (the third column of M4_0,
    Rz(θ5) in M4_3) through the tool point.  Returns (axes, points), each (5, 3) or (N, 5, 3).

    >>> z, p = joint_axes([0, 0, 0, 0, 0])
    >>> z.tolist(), p[1:4].tolist()
    ([[0.0, 0.0, 1.0], [-0.0, 1.0, 0.0], [-0.0, 1.0, 0.0], [-0.0, 1.0, 0.0], [1.0, 0.0, 0.0]], \
[[0.0, 0.0, 63.0], [0.0, 0.0, 208.0], [170.0, 0.0, 208.0]])
    """
    a = _lengths(lengths)
    qa = _as_array(q, "q", 5, "joint angles in degrees", MAX_ANGLE_DEG)
    q2 = np.atleast_2d(qa)
    p, tool_axis = _tool_axis_and_points(q2, a)
    s1, c1 = _sincosd_array(q2[:, 0])
    y_arm = np.stack((-s1, c1, np.zeros_like(s1)), axis=-1)
    axes = np.stack((np.broadcast_to([0.0, 0.0, 1.0], y_arm.shape), y_arm, y_arm, y_arm,
                     tool_axis), axis=1)
    points = np.stack((p[:, 0], p[:, 1], p[:, 2], p[:, 3], p[:, 4]), axis=1)
    if qa.ndim == 1:
        return axes[0], points[0]
    return axes, points


def jacobian(q: Any, lengths: Sequence[float] | None = None) -> np.ndarray:
    """The geometric Jacobian J(q), 6×5: (tool velocity, angular velocity) = J · q̇.

    Column i, for a revolute joint with axis z_i through p_i (:func:`joint_axes`, eq. J.1):

    * linear part  J_v,i = z_i × (p_tool − p_i) · π/180   (eq. J.2, mm per degree)
    * angular part J_ω,i = z_i                          (eq. J.3, degrees per degree)

    Joint rates in °/s give the tool's velocity in mm/s and its angular velocity in °/s.  The
    gripper's column (θ5) has no linear part: it turns about the tool axis, through the tool.
    ``q`` (5,) or (N, 5) degrees; the result (6, 5) or (N, 6, 5).  A test holds it equal to
    central differences of :func:`fk` to 1e-9 on 1e4 poses.

    Worked example, the rest pose (tool at (280, 0, 208)): turning the base moves the tool
    sideways by 280·π/180 = 4.887 mm per degree; the shoulder (axis y through (0, 0, 63)) moves
    it by y × (280, 0, 145) · π/180 = (145, 0, −280) · π/180.

    >>> J = jacobian([0, 0, 0, 0, 0])
    >>> J[:3].round(3).tolist()
    [[0.0, 2.531, 0.0, 0.0, 0.0], [4.887, 0.0, 0.0, 0.0, 0.0], [0.0, -4.887, -4.887, -1.92, 0.0]]
    >>> J[3:].round(3).tolist()
    [[0.0, 0.0, 0.0, 0.0, 1.0], [0.0, 1.0, 1.0, 1.0, 0.0], [1.0, 0.0, 0.0, 0.0, 0.0]]
    """
    axes, points = joint_axes(q, lengths)
    tool = points[..., 4:5, :]  # p_tool, broadcast over the five columns
    lin = np.cross(axes, tool - points) * _DEG  # eq. J.2
    return np.concatenate((np.swapaxes(lin, -1, -2), np.swapaxes(axes, -1, -2)), axis=-2) + 0.0


def tool_pitch(q: Any, tool: str = "forward") -> Any:
    """a4's angle below the bench in degrees, the ``pitch`` that :func:`ik` takes.

    Tool forward: θ2 + θ3 + θ4 (0: level, the paper's eq. 1.9; 90: straight down).  Tool
    backward (a4 pointing back along the arm's plane): −180 − (θ2 + θ3 + θ4).  Wrapped to
    (−180, 180]; (5,) gives a float, (N, 5) an array.

    >>> tool_pitch([0, 10, 20, -30, 0]), round(tool_pitch(ik([200, 0, 50], pitch=35)), 9)
    (0.0, 35.0)
    """
    _check_choice(tool, "tool", TOOLS)
    qa = _as_array(q, "q", 5, "joint angles in degrees", MAX_ANGLE_DEG)
    s = qa[..., 1] + qa[..., 2] + qa[..., 3]
    out = wrap180(s if tool == "forward" else -180.0 - s) + 0.0
    return float(out) if qa.ndim == 1 else out


def pitch_jacobian(q: Any, lengths: Sequence[float] | None = None) -> np.ndarray:
    """The 4×4 Jacobian of (x, y, z, pitch) in θ1 … θ4: the task the pitch IK solves (eq. J.4).

    Rows 0–2 are J_v's first four columns (mm/°); row 3 is the pitch rate, ψ̇ = θ̇2 + θ̇3 + θ̇4
    (the angular velocity about the arm's y axis: y · J_ω).  It is singular exactly where the
    arm loses a direction while a4 keeps its pitch: a straight or folded elbow (θ3 = −90° or
    90°: a2 and a3 in one line) and the tool point on the base axis (θ1 then moves nothing).

    >>> pitch_jacobian([0, 0, 0, 0, 0])[3].tolist()
    [0.0, 1.0, 1.0, 1.0]
    """
    J = jacobian(q, lengths)
    axes, _ = joint_axes(q, lengths)
    y_arm = axes[..., 1, :]
    pitch_row = np.einsum("...k,...kj->...j", y_arm, J[..., 3:, :4])
    return np.concatenate((J[..., :3, :4], pitch_row[..., None, :]), axis=-2) + 0.0


def manipulability(q: Any, lengths: Sequence[float] | None = None) -> Any:
    """Yoshikawa's manipulability w = sqrt(det(J Jᵀ)) = |det J| of :func:`pitch_jacobian` (eq. J.5).

    In mm³ per degree³ (three rows of mm/°, one of °/°).  Zero at the arm's singularities with a4's
    pitch held: a straight or folded elbow, and the tool point on the base axis; it grows with
    the reach (the base's column is r·π/180).  (N, 5) gives (N,).

    >>> round(float(manipulability([0, 0, 0, 0, 0])), 3)
    36.695
    >>> float(manipulability([0, 0, -90, 90, 0]))      # the elbow straight
    0.0
    """
    w = np.abs(np.linalg.det(pitch_jacobian(q, lengths)))
    w = np.where(w < 1e-9, 0.0, w)  # rounding left of an exact zero
    return float(w) if np.ndim(w) == 0 else w


def velocity_ellipsoid(
    q: Any, lengths: Sequence[float] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The tool's velocity ellipsoid with a4's pitch held: radii (mm/°) and axes (columns).

    The tool velocities v = J_v q̇ reached by joint rates of norm 1 °/s that keep the pitch
    (θ̇2 + θ̇3 + θ̇4 = 0): with N an orthonormal basis of those rates, the ellipsoid's axes are
    the left singular vectors of J_v N and its radii the singular values, largest first.  A
    radius 0 is a direction the tool cannot move in: a singularity (see :func:`pitch_jacobian`).

    >>> radii, axes = velocity_ellipsoid([0, 0, -90, 90, 0])
    >>> float(radii[-1].round(9)), axes[:, -1].round(6).tolist()    # straight elbow: not along it
    (0.0, [0.0, 0.0, 1.0])
    """
    qa = _as_array(q, "q", 5, "joint angles in degrees", MAX_ANGLE_DEG)
    if qa.ndim != 1:
        raise InvalidInput(f"q must be one pose of shape (5,) here; got shape {qa.shape}")
    Jv = jacobian(qa, lengths)[:3, :4]
    # rates that hold the pitch: orthonormal basis of the null space of [0, 1, 1, 1]
    null = np.array([[1.0, 0.0, 0.0], [0.0, 1 / math.sqrt(2), 1 / math.sqrt(6)],
                     [0.0, -1 / math.sqrt(2), 1 / math.sqrt(6)], [0.0, 0.0, -2 / math.sqrt(6)]])
    u, sv, _ = np.linalg.svd(Jv @ null)
    return sv + 0.0, u


# ---- orientation: roll-pitch-yaw and axis-angle --------------------------------------------------
def _rotation_part(m: Any, name: str = "R") -> np.ndarray:
    if isinstance(m, (str, bytes)) or _has_bool(m):
        raise InvalidInput(f"{name} must be a 3×3 rotation (or a 4×4 frame); got {_describe(m)}")
    try:
        arr = np.asarray(m, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInput(f"{name} must be a 3×3 rotation (or a 4×4 frame) of numbers; "
                           f"got {_describe(m)}") from None
    if arr.shape not in ((3, 3), (4, 4)):
        raise InvalidInput(f"{name} must be a 3×3 rotation (or a 4×4 frame); got shape "
                           f"{arr.shape}")
    r = arr[:3, :3]
    if not np.isfinite(r).all():
        raise InvalidInput(f"{name} must hold finite numbers; got {_describe(m)}")
    if np.abs(r.T @ r - np.eye(3)).max() > 1e-6 or np.linalg.det(r) < 0:
        raise InvalidInput(f"{name} is not a rotation (RᵀR = I and det R = +1 within 1e-6); "
                           f"got {_describe(r.round(6).tolist())}")
    return r


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """The rotation R = Rz(yaw) · Ry(pitch) · Rx(roll) (eq. O.1), 3×3, angles in degrees.

    Roll about x, then pitch about y, then yaw about z, each about the fixed base axes (the
    same as z-y′-x″ about the turning ones).  Note Ry's sign (section 2.1.1): +pitch turns z
    towards +x, so the kit's tool pitch below the bench is not this pitch.

    >>> rpy_matrix(0, 0, 90).round(12).tolist()
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    r = _check_number(roll, "roll", "an angle in degrees")
    p = _check_number(pitch, "pitch", "an angle in degrees")
    y = _check_number(yaw, "yaw", "an angle in degrees")
    return (rot_z(y) @ rot_y(p) @ rot_x(r))[:3, :3]


def rpy(m: Any) -> tuple[float, float, float]:
    """(roll, pitch, yaw) in degrees of a rotation (or a frame's): :func:`rpy_matrix` undone.

    pitch = atan2(−r31, √(r11² + r21²)) in [−90, 90], yaw = atan2(r21, r11), roll =
    atan2(r32, r33) (eq. O.2), each in (−180, 180].  At pitch ±90° (gimbal lock) only yaw ∓
    roll is defined: roll is taken as 0 and yaw carries it, so rpy_matrix(*rpy(R)) is R
    everywhere, and rpy(rpy_matrix(r, p, y)) is (r, p, y) whenever |p| < 90.

    >>> [round(a, 9) for a in rpy(rpy_matrix(10, -20, 30))]
    [10.0, -20.0, 30.0]
    >>> [round(a, 9) + 0.0 for a in rpy(rpy_matrix(10, 90, 30))]     # gimbal lock: yaw − roll
    [0.0, 90.0, 20.0]
    """
    r = _rotation_part(m)
    cp = math.hypot(r[0, 0], r[1, 0])
    pitch = math.degrees(math.atan2(-r[2, 0], cp))
    if cp > 1e-9:
        yaw = math.degrees(math.atan2(r[1, 0], r[0, 0]))
        roll = math.degrees(math.atan2(r[2, 1], r[2, 2]))
    else:  # gimbal lock: R = Rz(yaw)·Ry(±90)·Rx(roll) depends on yaw ∓ roll only
        roll = 0.0
        yaw = math.degrees(math.atan2(-r[0, 1], r[1, 1]))
        pitch = 90.0 if r[2, 0] < 0 else -90.0
    return wrap180(roll) + 0.0, pitch + 0.0, wrap180(yaw) + 0.0


def axis_angle_matrix(axis: Any, angle: float) -> np.ndarray:
    """Rodrigues' formula (eq. O.3): R = I + sin θ K + (1 − cos θ) K², K = [k]×, θ in degrees.

    ``axis`` need not be unit length (it is normalised), but not zero.

    >>> axis_angle_matrix([0, 0, 2], 90).round(12).tolist()
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    k = np.asarray(as_point(axis, "axis"))
    n = float(np.linalg.norm(k))
    if n < 1e-12:
        raise InvalidInput(f"axis must not be zero (it has no direction); got {k.tolist()}")
    k = k / n
    s, c = _sincosd(_check_number(angle, "angle", "an angle in degrees"))
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + s * K + (1.0 - c) * (K @ K) + 0.0


def axis_angle(m: Any) -> tuple[np.ndarray, float]:
    """(unit axis, angle in degrees, 0 to 180) of a rotation: the inverse of Rodrigues (eq. O.4).

    θ = atan2(|v| / 2, (tr R − 1) / 2) with v = (r32 − r23, r13 − r31, r21 − r12), and the axis
    v / |v|; near 180°, where v vanishes, from the symmetric part (R + Rᵀ)/2 − cos θ·I = (1 − cos θ)
    k kᵀ instead (its sign then is free: the first nonzero component positive).  At θ = 0
    every axis is right: (0, 0, 1) is returned.

    >>> k, a = axis_angle(axis_angle_matrix([1, 1, 0], 60))
    >>> k.round(9).tolist(), round(a, 9)
    ([0.707106781, 0.707106781, 0.0], 60.0)
    """
    r = _rotation_part(m)
    v = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    sin2 = float(np.linalg.norm(v))  # 2 sin θ
    cos_ = (float(np.trace(r)) - 1.0) / 2.0
    angle = math.degrees(math.atan2(sin2 / 2.0, cos_))
    if sin2 < 1e-12 and cos_ > 0:
        return np.array([0.0, 0.0, 1.0]), 0.0
    if cos_ > -0.5:
        k = v / sin2
    else:  # near 180°: v is small and inaccurate; the symmetric part gives k kᵀ
        b = (r + r.T) / 2.0 - cos_ * np.eye(3)
        i = int(np.argmax(np.diag(b)))
        k = b[:, i] / math.sqrt(b[i, i])
        if float(k @ v) < 0 or (sin2 < 1e-12 and k[np.flatnonzero(np.abs(k) > 1e-12)[0]] < 0):
            k = -k
        k = k / np.linalg.norm(k)
    return k + 0.0, angle + 0.0
