"""Joint and Cartesian trajectories (lab 9): cubic and quintic polynomials, via points, a straight
tool line through IK on one branch, the servos' speed limit and the validator along the way.

Times in seconds, angles in degrees, lengths in mm.  A trajectory is sampled as an (N, 5) array
of poses at N times; :func:`first_refused` runs the validator's path check
(:meth:`jerimun.Arm.check_path`) over every step of it.

>>> q = cubic([0, 0, 0, 0, 0], [90, 30, 0, 0, 0], 2.0, [0.0, 1.0, 2.0])
>>> q[:, :2].tolist()                        # rest to rest: half way at half time
[[0.0, 0.0], [45.0, 15.0], [90.0, 30.0]]
>>> round(min_time([0, 0, 0, 0, 0], [60, 0, 0, 0, 0]), 3)   # 60° at the MG995's 300 °/s peak
0.3
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from jerimun.arm import kinematics as kin
from jerimun.errors import InvalidInput

__all__ = [
    "MG995_DPS",
    "CUBIC_PEAK",
    "QUINTIC_PEAK",
    "cubic",
    "quintic",
    "via_velocities",
    "via_cubic",
    "branch_of",
    "line_poses",
    "min_time",
    "speeds",
    "first_refused",
]

#: The MG995's no-load speed at 6 V: about 0.2 s per 60°, 300 °/s (its datasheet; slower loaded
#: and at 4.8 V: 0.17–0.2 s per 60° are the figures quoted).  The kit's calibration drives each
#: joint slower than this (``max_speed_dps``, 120–180 °/s by default).
MG995_DPS = 60.0 / 0.2
#: Peak speed over average speed of a rest-to-rest cubic (at half time: 6Δ/4T ÷ Δ/T).
CUBIC_PEAK = 1.5
#: Peak speed over average speed of a rest-to-rest quintic (30Δ/16T ÷ Δ/T).
QUINTIC_PEAK = 1.875


def _vectors(q0: Any, q1: Any) -> tuple[np.ndarray, np.ndarray]:
    a = np.asarray(q0, dtype=float)
    b = np.asarray(q1, dtype=float)
    if a.ndim != 1 or a.shape != b.shape or not (np.isfinite(a).all() and np.isfinite(b).all()):
        raise InvalidInput(f"q0 and q1 must be two vectors of finite angles of one length; got "
                           f"shapes {a.shape} and {b.shape}")
    return a, b


def _time(T: Any, t: Any) -> tuple[float, np.ndarray]:
    T = float(T)
    if not T > 0 or not np.isfinite(T):
        raise InvalidInput(f"T must be a duration in seconds above 0; got {T!r}")
    return T, np.asarray(t, dtype=float)[..., None]


def cubic(q0: Any, q1: Any, T: float, t: Any, v0: Any = 0.0, v1: Any = 0.0) -> np.ndarray:
    """The cubic q(t) from q0 (speed v0) at t = 0 to q1 (speed v1) at t = T (eq. T.1).

    In s = t/T: q = q0 + V0 s + (3Δ − 2V0 − V1) s² + (−2Δ + V0 + V1) s³ with Δ = q1 − q0 and
    V = v·T (speeds in °/s).  ``t`` a number or an array of times; the result has shape
    ``np.shape(t) + (len(q0),)``.  Times outside [0, T] extrapolate the polynomial.

    >>> cubic([0], [10], 1.0, 0.5, v0=10).tolist()
    [6.25]
    """
    a, b = _vectors(q0, q1)
    T, s = _time(T, t)
    s = s / T
    V0 = np.broadcast_to(np.asarray(v0, dtype=float), a.shape) * T
    V1 = np.broadcast_to(np.asarray(v1, dtype=float), a.shape) * T
    d = b - a
    return a + V0 * s + (3 * d - 2 * V0 - V1) * s**2 + (-2 * d + V0 + V1) * s**3


def quintic(q0: Any, q1: Any, T: float, t: Any) -> np.ndarray:
    """The rest-to-rest quintic: speed and acceleration 0 at both ends (eq. T.2).

    q = q0 + Δ (10 s³ − 15 s⁴ + 6 s⁵), s = t/T: no jump in acceleration when it starts or
    stops (the cubic's acceleration jumps to 6Δ/T² at t = 0).

    >>> quintic([0], [10], 2.0, [0.0, 1.0, 2.0]).ravel().tolist()
    [0.0, 5.0, 10.0]
    """
    a, b = _vectors(q0, q1)
    T, s = _time(T, t)
    s = s / T
    return a + (b - a) * (10 * s**3 - 15 * s**4 + 6 * s**5)


def _via(points: Any, times: Any) -> tuple[np.ndarray, np.ndarray]:
    q = np.asarray(points, dtype=float)
    t = np.asarray(times, dtype=float)
    if q.ndim != 2 or len(q) < 2 or t.shape != (len(q),):
        raise InvalidInput(f"points must be (K, n) with K >= 2 and times (K,); got shapes "
                           f"{q.shape} and {t.shape}")
    if not (np.diff(t) > 0).all():
        raise InvalidInput(f"times must increase; got {t.tolist()}")
    return q, t


def via_velocities(points: Any, times: Any) -> np.ndarray:
    """Speeds at the via points (Craig's heuristic, eq. T.3): 0 at the first and last points;
    at an inner point, the mean of the slopes of the segments on either side, or 0 where the
    joint turns back there (the slopes differ in sign, or one is 0).  (K, n) °/s.

    >>> via_velocities([[0], [10], [30], [20]], [0, 1, 2, 3]).ravel().tolist()
    [0.0, 15.0, 0.0, 0.0]
    """
    q, t = _via(points, times)
    slope = np.diff(q, axis=0) / np.diff(t)[:, None]
    v = np.zeros_like(q)
    same = np.sign(slope[:-1]) * np.sign(slope[1:]) > 0
    v[1:-1] = np.where(same, (slope[:-1] + slope[1:]) / 2, 0.0)
    return v


def via_cubic(points: Any, times: Any, t: Any, velocities: Any = None) -> np.ndarray:
    """The piecewise cubic through via points at their times, with the speeds of
    :func:`via_velocities` (or ``velocities``): continuous in position and speed.

    >>> via_cubic([[0], [10], [30]], [0, 1, 2], [0.0, 1.0, 1.5, 2.0]).ravel().tolist()
    [0.0, 10.0, 21.875, 30.0]
    """
    q, tv = _via(points, times)
    v = via_velocities(q, tv) if velocities is None else np.asarray(velocities, dtype=float)
    tt = np.atleast_1d(np.asarray(t, dtype=float))
    k = np.clip(np.searchsorted(tv, tt, side="right") - 1, 0, len(tv) - 2)
    out = np.empty((len(tt), q.shape[1]))
    for seg in np.unique(k):
        m = k == seg
        out[m] = cubic(q[seg], q[seg + 1], tv[seg + 1] - tv[seg], tt[m] - tv[seg], v[seg],
                       v[seg + 1])
    return out if np.ndim(t) else out[0]


def branch_of(q: Sequence[float], lengths: Sequence[float] | None = None) -> tuple[str, float]:
    """The IK branch (``"reach/elbow/tool"``) and the tool pitch that give pose ``q`` back.

    >>> branch_of(kin.ik([200, 0, 150], elbow="down", pitch=20))
    ('front/down/forward', 20.0)
    """
    qa = np.asarray(kin.as_pose(q))
    p = kin.fk(qa, lengths)[:3, 3]
    for tool in kin.TOOLS:
        pitch = round(kin.tool_pitch(qa, tool), 9) + 0.0
        for name, s in kin.ik_branches(p, lengths, pitch=pitch, near=qa).items():
            if name.endswith(tool) and np.allclose(kin.wrap180(s[:4] - qa[:4]), 0, atol=1e-6):
                return name, pitch
    raise InvalidInput(f"no IK branch gives the pose {qa.tolist()} back")  # pragma: no cover


def line_poses(q0: Sequence[float], p1: Sequence[float], n: int,
               lengths: Sequence[float] | None = None) -> np.ndarray:
    """n + 1 poses moving the tool along the straight line from FK(q0) to p1 (eq. T.4), each
    by IK on q0's own branch and at q0's tool pitch, θ5 kept: (n + 1, 5).  A point of the line
    out of that branch's reach raises :class:`~jerimun.errors.Unreachable`.

    >>> q = line_poses(kin.ik([200, 0, 150]), [200, 100, 150], 4)
    >>> kin.fk(q)[:, :3, 3][:, 1].round(9).tolist()
    [0.0, 25.0, 50.0, 75.0, 100.0]
    """
    qa = np.asarray(kin.as_pose(q0))
    reach, elbow, tool = branch_of(qa, lengths)[0].split("/")
    pitch = kin.tool_pitch(qa, tool)
    p0 = kin.fk(qa, lengths)[:3, 3]
    s = np.linspace(0.0, 1.0, int(n) + 1)[:, None]
    points = p0 + (np.asarray(kin.as_point(p1, "p1")) - p0) * s
    out = [qa]
    for p in points[1:]:
        q = kin.ik(p, lengths, reach=reach, elbow=elbow, tool=tool, theta5=qa[4], pitch=pitch,
                   near=out[-1])
        out.append(out[-1] + kin.wrap180(q - out[-1]))  # no 360° jump between two samples
    return np.array(out)


def min_time(q0: Any, q1: Any, speed: float = MG995_DPS, peak: float = CUBIC_PEAK) -> float:
    """The shortest T for a rest-to-rest move q0 → q1 whose peak joint speed (``peak`` times
    the average: 1.5 for a cubic, 1.875 for a quintic) stays within ``speed`` °/s (eq. T.5).

    >>> round(min_time([0, 0, 0, 0, 0], [30, -90, 0, 0, 0], peak=QUINTIC_PEAK), 4)
    0.5625
    """
    a, b = _vectors(q0, q1)
    return float(peak * np.max(np.abs(b - a)) / float(speed))


def speeds(poses: Any, times: Any) -> np.ndarray:
    """Each joint's speed (°/s) over each step of a sampled trajectory: (N − 1, n)."""
    q = np.asarray(poses, dtype=float)
    t = np.asarray(times, dtype=float)
    return np.abs(np.diff(q, axis=0)) / np.diff(t)[:, None]


def first_refused(arm: Any, poses: Any) -> int | None:
    """The index of the first pose of a sampled trajectory the validator refuses, itself or on
    the joint-space step to it from the one before (:meth:`jerimun.Arm.check_path`); None when
    every step is valid.

    >>> from jerimun import Arm
    >>> first_refused(Arm(), np.linspace([0, 0, 0, 0, 0], [0, 60, 30, 0, 0], 11))
    5
    """
    q = np.asarray(poses, dtype=float)
    if not arm.check(q[0]):
        return 0
    for i in range(1, len(q)):
        if not arm.check_path(q[i - 1], q[i]):
            return i
    return None
