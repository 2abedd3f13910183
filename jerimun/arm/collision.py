"""The arm's collision model: capsules for the base, the links and the gripper; the bench a plane.

Each part is a *capsule*: the segment between two joint origins (base, shoulder, elbow, wrist,
tool) swollen by a radius.  The bench is the plane z = 0.  Sizes come from
``jerimun/data/arm.json`` (key ``collision``), beside the paper's link lengths; the kit's
defaults and why are in ``docs/safety.md``.

Every joint but the base turns about a horizontal axis, so the whole chain lies in one vertical
plane through the base axis: the arm's plane.  The base capsule lies on the base axis, inside
that plane too.  So distances between capsules are distances between segments in that plane,
with points given as (reach r, height z) — the same numbers as the 3-D distance.

The rules are written ONCE, over a tiny namespace ``xp`` (``minimum``, ``sqrt``,
``clip_ratio``) that is either :data:`SCALAR` (pure ``math``, for one pose in a few
microseconds) or :data:`VECTOR` (numpy, for N poses at once); a test holds the two equal.

>>> segment_distance(SCALAR, 0, 0, 10, 0, 5, 3, 5, 9)     # a T: 3 mm apart
3.0
>>> g = load_geometry()
>>> [c.name for c in g.capsules], g.clearance_mm
(['base', 'upper_arm', 'forearm', 'gripper'], 2.0)
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from types import SimpleNamespace
from typing import Any

import numpy as np

from jerimun.errors import CalibrationError

__all__ = [
    "POINTS",
    "Capsule",
    "Mass",
    "Geometry",
    "load_geometry",
    "SCALAR",
    "VECTOR",
    "segment_distance",
    "capsule_margins",
    "display",
]

#: A clearance short by less than this (mm) is rounding, not a collision: IK then FK can land
#: a point 1e-14 mm below the height it was solved for.
SURFACE_TOL_MM = 1e-10

#: The joint origins a capsule runs between, in the order of ``arm.joint_positions``.
POINTS = ("base", "shoulder", "elbow", "wrist", "tool")


def display(name: str) -> str:
    """A capsule's name as a student reads it: ``upper_arm`` -> ``upper arm``."""
    return name.replace("_", " ")


# ---- the two namespaces the rules run on ------------------------------------------------------
def _clip_ratio(num: float, den: float, floor: float) -> float:
    """num / den clamped to [0, 1]; 0 when den <= floor (parallel or degenerate segments)."""
    if den <= floor:
        return 0.0
    x = num / den
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


def _clip_ratio_v(num: Any, den: Any, floor: Any) -> Any:
    x = np.divide(num, den, out=np.zeros(np.shape(num)), where=den > floor)
    return np.clip(x, 0.0, 1.0, out=x)


#: pure-math operations for one pose
SCALAR = SimpleNamespace(minimum=min, sqrt=math.sqrt, clip_ratio=_clip_ratio)
#: the same operations on numpy arrays, one element per pose
VECTOR = SimpleNamespace(minimum=np.minimum, sqrt=np.sqrt, clip_ratio=_clip_ratio_v)


def segment_distance(
    xp: Any, ax: Any, az: Any, bx: Any, bz: Any, cx: Any, cz: Any, dx: Any, dz: Any
) -> Any:
    """Shortest distance between segments AB and CD in a plane (Ericson, *Real-Time Collision
    Detection*, 5.1.9): minimise |A + s·(B−A) − C − t·(D−C)| over s, t in [0, 1].

    Parallel segments (and a degenerate one) are handled; every division is guarded, so the
    numpy version never warns.

    >>> segment_distance(SCALAR, 0, 0, 10, 0, 0, 4, 10, 4)    # parallel
    4.0
    >>> round(segment_distance(SCALAR, 0, 0, 1, 1, 3, 0, 2, 0), 6)   # end to end: (1,1)-(2,0)
    1.414214
    """
    ux, uz = bx - ax, bz - az
    vx, vz = dx - cx, dz - cz
    wx, wz = ax - cx, az - cz
    a = ux * ux + uz * uz
    b = ux * vx + uz * vz
    e = vx * vx + vz * vz
    c = ux * wx + uz * wz
    f = vx * wx + vz * wz
    clip_ratio = xp.clip_ratio
    tiny = 1e-12 * (a * e) + 1e-300
    s = clip_ratio(b * f - c * e, a * e - b * b, tiny)  # both free; 0 if parallel
    t = clip_ratio(b * s + f, e, 1e-300)  # best t for that s, clamped
    s = clip_ratio(b * t - c, a, 1e-300)  # best s for the clamped t
    px, pz = wx + s * ux - t * vx, wz + s * uz - t * vz
    return xp.sqrt(px * px + pz * pz)


def capsule_margins(xp: Any, g: Geometry, r: Any, z: Any) -> list[Any]:
    """Clearance margins in mm (>= 0 means clear) for the bench, then each pair in ``g.pairs``.

    ``r`` and ``z`` hold the five joint origins' reach and height in the arm's plane (floats for
    one pose, arrays for many).  The bench margin of a capsule is its lowest end's height minus
    (bench + radius + clearance); a pair's is the segments' distance minus (both radii +
    clearance).
    """
    out = [xp.minimum(z[a], z[b]) - need for a, b, need in g.bench_spec]
    for a, b, c, d, need in g.pair_spec:
        dist = segment_distance(xp, r[a], z[a], r[b], z[b], r[c], z[c], r[d], z[d])
        out.append(dist - need)
    return out


# ---- the geometry file ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Capsule:
    """A segment from joint origin ``a`` to ``b`` (indices into :data:`POINTS`) and a radius."""

    name: str
    a: int
    b: int
    radius_mm: float
    fixed: bool = False  # sits on the bench (the base): not checked against it


@dataclass(frozen=True)
class Mass:
    """A point mass ``kg`` on capsule ``link``, at fraction ``at`` of the way from a to b."""

    what: str
    kg: float
    link: int
    at: float


@dataclass(frozen=True)
class Geometry:
    """The collision and statics data of ``arm.json``, validated."""

    capsules: tuple[Capsule, ...]
    pairs: tuple[tuple[int, int], ...]
    bench_z_mm: float
    clearance_mm: float
    path_step_mm: float
    servo_model: str
    servo_stall_torque_kgf_cm: float
    masses: tuple[Mass, ...]
    source: str = "<default>"
    hold_fraction: float = 0.6

    @property
    def hold_torque_kgf_cm(self) -> float:
        """The most torque (kgf·cm) the validator lets a servo hold: ``hold_fraction`` × stall."""
        return self.servo_stall_torque_kgf_cm * self.hold_fraction

    @property
    def servo_torque_kgf_cm(self) -> float:
        """The torque limit of the holding rule (kgf·cm): :attr:`hold_torque_kgf_cm`.  The name
        from before the derating, kept for code (the labs, the firmware header) that reads it."""
        return self.hold_torque_kgf_cm

    def __post_init__(self) -> None:
        # the rules' inputs as plain tuples (what the one-pose path and the firmware header read);
        # within SURFACE_TOL_MM of a surface counts as on it (FK of an IK pose lands 1e-14 off)
        caps, c = self.capsules, self.clearance_mm - SURFACE_TOL_MM
        bench = tuple((k.a, k.b, self.bench_z_mm + k.radius_mm + c) for k in caps if not k.fixed)
        pairs = tuple(
            (caps[i].a, caps[i].b, caps[j].a, caps[j].b, caps[i].radius_mm + caps[j].radius_mm + c)
            for i, j in self.pairs
        )
        object.__setattr__(self, "bench_spec", bench)
        object.__setattr__(self, "pair_spec", pairs)

    bench_spec: tuple[tuple[int, int, float], ...] = field(init=False, repr=False, compare=False)
    pair_spec: tuple[tuple[int, int, int, int, float], ...] = field(
        init=False, repr=False, compare=False
    )

    @property
    def bench_capsules(self) -> tuple[int, ...]:
        """Indices of the capsules that must stay above the bench (all but the fixed base)."""
        return tuple(i for i, c in enumerate(self.capsules) if not c.fixed)

    def capsule(self, name: str) -> Capsule:
        for c in self.capsules:
            if c.name == name:
                return c
        raise KeyError(name)


def _fail(source: str, key: str, message: str) -> CalibrationError:
    return CalibrationError(f"{source}: {key} {message}")


def _num(source: str, key: str, value: Any, lo: float, hi: float, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise _fail(source, key, f"must be a number ({what}); got {value!r}")
    if not lo <= value <= hi:
        raise _fail(source, key, f"must be {what}; got {value!r}")
    return float(value)


def geometry_from_dict(data: Any, source: str = "<dict>") -> Geometry:
    """Validate the ``collision`` and ``statics`` parts of an arm.json object."""
    if not isinstance(data, Mapping):
        raise _fail(source, "the top level", "must be a JSON object")
    col = data.get("collision")
    if not isinstance(col, Mapping):
        raise _fail(source, "collision", "must be an object (capsules, pairs, clearance_mm, ...)")
    caps_in = col.get("capsules")
    if not isinstance(caps_in, Mapping) or not caps_in:
        raise _fail(
            source, "collision.capsules", "must be an object: name -> {from, to, radius_mm}"
        )
    points = ", ".join(POINTS)
    capsules = []
    for name, c in caps_in.items():
        if str(name).startswith("_"):
            continue
        key = f"collision.capsules.{name}"
        if not isinstance(c, Mapping):
            raise _fail(source, key, "must be an object with from, to, radius_mm (and fixed)")
        for end in ("from", "to"):
            if c.get(end) not in POINTS:
                raise _fail(source, f"{key}.{end}", f"must be one of {points}; got {c.get(end)!r}")
        a, b = POINTS.index(c["from"]), POINTS.index(c["to"])
        if a == b:
            raise _fail(source, f"{key}.to", "must differ from 'from'")
        radius = _num(source, f"{key}.radius_mm", c.get("radius_mm"), 0.0, 500.0, "0 to 500 mm")
        fixed = c.get("fixed", False)
        if not isinstance(fixed, bool):
            raise _fail(source, f"{key}.fixed", f"must be true or false; got {fixed!r}")
        capsules.append(Capsule(str(name), min(a, b), max(a, b), radius, fixed))
    names = [c.name for c in capsules]
    pairs = []
    for k, pair in enumerate(col.get("pairs", [])):
        key = f"collision.pairs[{k}]"
        if not (isinstance(pair, list) and len(pair) == 2 and all(p in names for p in pair)):
            raise _fail(
                source, key, f"must be two capsule names from {', '.join(names)}; got {pair!r}"
            )
        i, j = names.index(pair[0]), names.index(pair[1])
        ci, cj = capsules[i], capsules[j]
        if {ci.a, ci.b} & {cj.a, cj.b}:
            raise _fail(
                source,
                key,
                f"joins adjacent capsules ({pair[0]}, {pair[1]} share a joint): "
                "only capsules that share no joint can be checked against each other",
            )
        pairs.append((i, j))
    bench = _num(source, "collision.bench_z_mm", col.get("bench_z_mm", 0.0), -1e3, 1e3, "a height")
    clearance = _num(
        source, "collision.clearance_mm", col.get("clearance_mm"), 0.0, 50.0, "0 to 50 mm"
    )
    step = _num(
        source,
        "collision.path_step_mm",
        col.get("path_step_mm"),
        0.05,
        50.0,
        "0.05 to 50 mm, and at most clearance_mm",
    )
    if step > clearance:
        raise _fail(
            source,
            "collision.path_step_mm",
            f"must be at most clearance_mm ({clearance:g} mm) "
            f"so a motion cannot pass between two checked poses into a part; got {step:g}",
        )
    st = data.get("statics")
    if not isinstance(st, Mapping):
        raise _fail(source, "statics", "must be an object (servo_stall_torque_kgf_cm, masses)")
    # an arm.json from before the derating names the stall torque servo_torque_kgf_cm
    key = "servo_stall_torque_kgf_cm"
    if key not in st and "servo_torque_kgf_cm" in st:
        key = "servo_torque_kgf_cm"
    rating = _num(
        source,
        f"statics.{key}",
        st.get(key),
        0.01,
        1000.0,
        "a torque in kgf·cm above 0",
    )
    hold = _num(
        source,
        "statics.hold_fraction",
        st.get("hold_fraction", 0.6),
        0.01,
        1.0,
        "a fraction of the stall torque, above 0 and at most 1",
    )
    model = st.get("servo_model", "servo")
    if not isinstance(model, str):
        raise _fail(source, "statics.servo_model", f"must be a string; got {model!r}")
    masses = []
    for k, m in enumerate(st.get("masses", [])):
        key = f"statics.masses[{k}]"
        if not isinstance(m, Mapping) or m.get("link") not in names:
            raise _fail(source, f"{key}.link", f"must name a capsule ({', '.join(names)})")
        kg = _num(source, f"{key}.kg", m.get("kg"), 0.0, 100.0, "a mass in kg, 0 to 100")
        at = _num(source, f"{key}.at", m.get("at"), 0.0, 1.0, "a fraction 0 to 1 along the link")
        masses.append(Mass(str(m.get("what", m["link"])), kg, names.index(m["link"]), at))
    return Geometry(
        tuple(capsules), tuple(pairs), bench, clearance, step, model, rating, tuple(masses), source,
        hold,
    )


_CACHE: dict[str, Geometry] = {}


def load_geometry(path: str | os.PathLike[str] | None = None) -> Geometry:
    """The collision and statics data of an arm.json file (None: the kit's own), validated.

    A malformed file raises :class:`~jerimun.errors.CalibrationError` naming the file and key.
    """
    if path is None:
        path = str(resources.files("jerimun").joinpath("data/arm.json"))
    path = os.fspath(path)
    if path not in _CACHE:
        try:
            with open(path, encoding="utf-8") as fh:
                data = json.load(fh)
        except OSError as exc:
            raise CalibrationError(
                f"{path}: cannot read the geometry file ({exc.strerror})"
            ) from None
        except json.JSONDecodeError as exc:
            raise CalibrationError(
                f"{path}: not valid JSON ({exc.msg} at line {exc.lineno}, column {exc.colno})"
            ) from None
        _CACHE[path] = geometry_from_dict(data, source=path)
    return _CACHE[path]
