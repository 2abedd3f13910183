"""Statics: the gravity torque each servo must hold in a pose (the paper's premise 2).

The shoulder, elbow and wrist turn about horizontal axes, so gravity loads them; the base turns
about the vertical axis and the gripper about the tool axis, so gravity does not (their torque
is 0 here).  The torque on a joint is the sum, over every mass beyond it, of mass × horizontal
lever arm; with masses in kg and levers in cm it comes out directly in kgf·cm, the unit of the
MG995's rating (8.5 kgf·cm at 5 V, from the paper).  Link and servo masses are the kit's
estimates in ``jerimun/data/arm.json`` (key ``statics``); the payload sits at the tool point.

>>> from jerimun import Arm
>>> gravity_torque(Arm(), [0, 0, 0, 0, 0]).round(2).tolist()       # rest: a3, a4 stretched out
[0.0, 3.81, 3.81, 0.58, 0.0]
>>> gravity_torque(Arm(), [0, 0, 0, 0, 0], payload=1.0).round(2).tolist()
[0.0, 31.81, 31.81, 11.58, 0.0]
>>> round(max_payload(Arm(), [0, 0, 0, 0, 0]), 3)                # kg it can hold at rest
0.168

A 1 kg payload at the paper's rest pose needs 32 kgf·cm at the shoulder: almost four MG995s.
Where the arm can hold 1 kg at all is worked out in ``docs/safety.md``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .collision import POINTS, Geometry

__all__ = ["TORQUE_JOINTS", "torques", "gravity_torque", "max_payload"]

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


def _planar(arm: Any, q: Any) -> tuple[np.ndarray, bool]:
    from .safety import planar_many, validate_q

    one, arr = validate_q(q)
    if one is not None:
        arr = np.array([one])
    r, _ = planar_many(arm, arr)
    return r, one is not None


def gravity_torque(arm: Any, q: Any, *, payload: float = 0.0) -> np.ndarray:
    """Holding torque magnitude (kgf·cm) on each of the five servos: (5,) or (N, 5).

    Base and gripper are 0 (gravity does not turn them); see the module doc.
    """
    from .safety import validate_payload

    payload = validate_payload(payload)
    r, one = _planar(arm, q)
    g = arm_geometry(arm)
    t = torques(g, list(r), payload)
    out = np.zeros((r.shape[1], 5))
    for (_, j), tau in zip(TORQUE_JOINTS, t, strict=True):
        out[:, j] = np.abs(tau)
    return out[0] if one else out


def max_payload(arm: Any, q: Any) -> Any:
    """The largest payload (kg) the pose can hold with no servo above its rating.

    0 when the arm cannot even hold itself; ``inf`` when the payload hangs under every
    loaded joint (no lever arm).  (5,) gives a float, (N, 5) an array.
    """
    r, one = _planar(arm, q)
    g = arm_geometry(arm)
    rows = list(r)
    self_t = torques(g, rows, 0.0)
    unit = [t1 - t0 for t1, t0 in zip(torques(g, rows, 1.0), self_t, strict=True)]  # kgf·cm per kg
    best = np.full(r.shape[1], np.inf)
    for t0, u in zip(self_t, unit, strict=True):
        # |t0 + m u| <= rating  ->  m <= (rating - t0 sign(u)) / |u|
        with np.errstate(divide="ignore", invalid="ignore"):
            lim = np.where(
                np.abs(u) > 1e-12, (g.servo_torque_kgf_cm - t0 * np.sign(u)) / np.abs(u), np.inf
            )
        lim = np.where(np.abs(t0) > g.servo_torque_kgf_cm, 0.0, lim)
        best = np.minimum(best, np.maximum(lim, 0.0))
    return float(best[0]) if one else best


def arm_geometry(arm: Any) -> Geometry:
    from .safety import model

    return model(arm).geometry
