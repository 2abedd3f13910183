"""The valid, reachable workspace: where the tool can go in poses the validator accepts.

:func:`sample` draws joint angles uniformly within the calibrated limits, checks them all at
once (vectorized) and keeps the tool points of the valid ones. Drawing them is a view:
:func:`jerimun.views.workspace_map.plot` (which the old path ``jerimun.workspace.plot`` names).

>>> from jerimun import Arm
>>> ws = sample(Arm(), 2000, seed=1)
>>> ws.points.shape[1], 0 < ws.fraction_valid < 1
(3, True)
>>> bool((ws.points[:, 2] > 0).all())        # every kept tool point is above the bench
True
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from jerimun.errors import InvalidInput

__all__ = ["Workspace", "sample"]


@dataclass(frozen=True)
class Workspace:
    """Sampled valid poses: ``q`` (M, 5) degrees, ``points`` (M, 3) mm tool positions,
    ``max_payload`` (M,) kg each pose can hold, ``tried`` how many poses were drawn."""

    q: np.ndarray
    points: np.ndarray
    max_payload: np.ndarray
    tried: int
    payload: float

    @property
    def fraction_valid(self) -> float:
        """The share of the joint-space box (within the limits) the validator accepts."""
        return len(self.q) / self.tried if self.tried else 0.0

    def holding(self, kg: float) -> np.ndarray:
        """Tool points (mm) of the sampled valid poses that can hold ``kg`` at the tool."""
        return self.points[self.max_payload >= kg]


def sample(arm: Any, n: int = 20000, *, payload: float = 0.0, seed: int | None = 0) -> Workspace:
    """Draw ``n`` poses uniformly within the joint limits; keep the valid ones (with ``payload``).

    θ5 (the gripper) is held at 0: it moves no part of the collision model.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise InvalidInput(f"n must be a whole number of poses, 1 or more; got {n!r}")
    from jerimun.arm.statics import max_payload

    cal = arm.calibration
    rng = np.random.default_rng(seed)
    lo, hi = cal.joint_min_deg, cal.joint_max_deg
    q = rng.uniform(lo, hi, size=(int(n), 5))
    q[:, 4] = 0.0
    ok = arm.check(q, payload=payload).ok
    q = q[ok]
    pts = arm.fk(q)[:, :3, 3] if len(q) else np.zeros((0, 3))
    cap = max_payload(arm, q) if len(q) else np.zeros(0)
    return Workspace(q, pts, np.asarray(cap), int(n), float(payload))
