"""Statics: the gravity torque each servo must hold in a pose (the paper's premise 2).

The shoulder, elbow and wrist turn about horizontal axes, so gravity loads them; the base turns
about the vertical axis and the gripper about the tool axis, so gravity does not (their torque
is 0 here).  The torque on a joint is the sum, over every mass beyond it, of mass × horizontal
lever arm; with masses in kg and levers in cm it comes out directly in kgf·cm, the unit of the
MG995's rating (8.5 kgf·cm at 5 V, from the paper: a stall torque).  Holding a pose is a
continuous stall, so the validator allows a servo only ``hold_fraction`` (0.6) of it: 5.1
kgf·cm (``jerimun/data/arm.json``, key ``statics``; ``docs/safety.md`` says why).  Link and
servo masses are the kit's estimates there too; the payload sits at the tool point.

>>> from jerimun import Arm
>>> gravity_torque(Arm(), [0, 0, 0, 0, 0]).round(2).tolist()       # rest: a3, a4 stretched out
[0.0, 3.81, 3.81, 0.58, 0.0]
>>> gravity_torque(Arm(), [0, 0, 0, 0, 0], payload=1.0).round(2).tolist()
[0.0, 31.81, 31.81, 11.58, 0.0]
>>> round(max_payload(Arm(), [0, 0, 0, 0, 0]), 3)                # kg it can hold at rest
0.046

A 1 kg payload at the paper's rest pose needs 32 kgf·cm at the shoulder: almost four MG995s at
stall, six held continuously.  Where the arm can hold 1 kg at all is worked out in
``docs/safety.md``.

This module depends on the kinematics and the geometry only; the validator
(:mod:`jerimun.arm.safety`) builds its torque rule on it, never the other way round.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from jerimun.arm.collision import POINTS, Geometry, load_geometry
from jerimun.arm.kinematics import MAX_ANGLE_DEG, _as_array, _sincosd_array
from jerimun.errors import InvalidInput

__all__ = [
    "TORQUE_JOINTS",
    "torques",
    "gravity_torque",
    "max_payload",
    "hold_limit",
    "validate_payload",
]

#: (joint name, index of its origin in joint_positions) of the joints gravity loads
TORQUE_JOINTS = (("shoulder", 1), ("elbow", 2), ("wrist", 3))


def torque_weights(g: Geometry) -> tuple[tuple[int, tuple[float, ...]], ...]:
    """Per loaded joint: (its point index, kg weight of each joint origin's reach).

    A mass ``kg`` at fraction ``at`` along capsule a->b, beyond the joint j, adds
    ``kg·((1−at)·r_a + at·r_b − r_j)`` to the joint's torque: linear in the reaches, so each
    joint's torque is one weighted sum  Σ_i w_i · r_i  (plus the payload's).
    """
    out = []
    for _, j in TORQUE_JOINTS:
        w = [0.0] * len(POINTS)
        for m in g.masses:
            cap = g.capsules[m.link]
            if not cap.fixed and cap.a >= j:  # the mass is beyond joint j
                w[cap.a] += m.kg * (1.0 - m.at)
                w[cap.b] += m.kg * m.at
                w[j] -= m.kg
        out.append((j, tuple(w)))
    return tuple(out)


def torques(g: Geometry, r: Any, payload: Any) -> list[Any]:
    """Signed gravity torque (kgf·cm) on the shoulder, elbow and wrist, in that order.

    ``r`` is the reach (mm) of the five joint origins in the arm's plane (floats for one pose,
    arrays for many); positive means the load pulls the far side down.  Plain arithmetic, so
    one definition serves one pose and N poses.
    """
    out = []
    tool = len(POINTS) - 1
    for j, terms in _weights(g):
        tau = payload * (r[tool] - r[j])
        for i, w in terms:
            tau = tau + w * r[i]
        out.append(tau * 0.1)  # kg·mm -> kgf·cm
    return out


_W: dict[int, tuple[Geometry, Any]] = {}


def _weights(g: Geometry) -> Any:
    hit = _W.get(id(g))
    if hit is None or hit[0] is not g:
        # keep only the non-zero weights: (joint, ((point, weight), ...))
        sparse = tuple(
            (j, tuple((i, w) for i, w in enumerate(ws) if w)) for j, ws in torque_weights(g)
        )
        hit = _W[id(g)] = (g, sparse)
    return hit[1]


def validate_payload(payload: Any) -> float:
    """A payload in kg: a finite number, 0 or more (True/False and text are refused).

    >>> validate_payload(0.25)
    0.25
    """
    if (
        isinstance(payload, (bool, np.bool_))
        or not isinstance(payload, (int, float, np.number))
        or not -1.0 < payload < 1e9  # NaN, inf, an int too large for a float
        or payload < 0
    ):
        text = repr(payload)
        text = text if len(text) <= 60 else text[:57] + "..."
        raise InvalidInput(f"payload must be a mass in kg, 0 or more; got {text}")
    return float(payload)


def _planar(arm: Any, q: Any) -> tuple[np.ndarray, bool]:
    """Reach (mm) of the five joint origins in the arm's plane: a (5, N) array, and whether
    ``q`` was one pose."""
    arr = _as_array(q, "q", 5, "joint angles in degrees", MAX_ANGLE_DEG)
    one = arr.ndim == 1
    arr = np.atleast_2d(arr)
    p = arm.joint_positions(arr)  # (N, 5, 3)
    s1, c1 = _sincosd_array(arr[:, 0].copy())
    r = p[:, :, 0] * c1[:, None] + p[:, :, 1] * s1[:, None]
    return np.ascontiguousarray(r.T), one


def hold_limit(g: Geometry) -> float:
    """The most torque (kgf·cm) a servo may hold: ``hold_fraction`` × the stall torque.

    >>> hold_limit(load_geometry())      # 0.6 × the MG995's 8.5 kgf·cm
    5.1
    """
    return g.hold_torque_kgf_cm


def gravity_torque(arm: Any, q: Any, *, payload: float = 0.0) -> np.ndarray:
    """Holding torque magnitude (kgf·cm) on each of the five servos: (5,) or (N, 5).

    Base and gripper are 0 (gravity does not turn them); see the module doc.
    """
    payload = validate_payload(payload)
    r, one = _planar(arm, q)
    g = arm_geometry(arm)
    t = torques(g, list(r), payload)
    out = np.zeros((r.shape[1], 5))
    for (_, j), tau in zip(TORQUE_JOINTS, t, strict=True):
        out[:, j] = np.abs(tau)
    return out[0] if one else out


def max_payload(arm: Any, q: Any) -> Any:
    """The largest payload (kg) the pose can hold with no servo above its holding limit.

    0 when the arm cannot even hold itself; ``inf`` when the payload hangs under every
    loaded joint (no lever arm).  (5,) gives a float, (N, 5) an array.
    """
    r, one = _planar(arm, q)
    g = arm_geometry(arm)
    rows = list(r)
    limit = hold_limit(g)
    self_t = torques(g, rows, 0.0)
    unit = [t1 - t0 for t1, t0 in zip(torques(g, rows, 1.0), self_t, strict=True)]  # kgf·cm per kg
    best = np.full(r.shape[1], np.inf)
    for t0, u in zip(self_t, unit, strict=True):
        # |t0 + m u| <= rating  ->  m <= (rating - t0 sign(u)) / |u|
        with np.errstate(divide="ignore", invalid="ignore"):
            lim = np.where(
                np.abs(u) > 1e-12, (limit - t0 * np.sign(u)) / np.abs(u), np.inf
            )
        lim = np.where(np.abs(t0) > limit, 0.0, lim)
        best = np.minimum(best, np.maximum(lim, 0.0))
    return float(best[0]) if one else best


def arm_geometry(arm: Any) -> Geometry:
    """The arm's collision and statics data: its ``geometry_source`` (an arm.json), else the
    kit's (read once and kept by :func:`jerimun.arm.collision.load_geometry`)."""
    return load_geometry(getattr(arm, "geometry_source", None))
