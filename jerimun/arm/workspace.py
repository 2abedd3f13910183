"""The valid, reachable workspace: where the tool can go in poses the validator accepts.

:func:`sample` draws joint angles uniformly within the calibrated limits, checks them all at
once (vectorized) and keeps the tool points of the valid ones.  :func:`plot` draws them (side
view in the arm's plane, and top view); matplotlib is imported only there.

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
from jerimun.i18n import translate

__all__ = ["Workspace", "sample", "plot"]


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


def plot(ws: Workspace, *, kg: float | None = 1.0, ax: Any = None) -> Any:
    """Side view (reach vs height) and top view of the sampled workspace.

    Points that can hold ``kg`` at the tool are drawn in a second colour.  Returns the figure.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        fig, (side, top) = plt.subplots(1, 2, figsize=(10, 4.5))
    else:
        side, top = ax
        fig = side.figure
    p = ws.points
    reach = np.hypot(p[:, 0], p[:, 1]) * np.sign(p[:, 0] + (p[:, 0] == 0))
    side.scatter(reach, p[:, 2], s=1, alpha=0.3, label=translate("valid tool points"))
    top.scatter(p[:, 0], p[:, 1], s=1, alpha=0.3)
    if kg is not None:
        strong = ws.max_payload >= kg
        if strong.any():
            side.scatter(reach[strong], p[strong, 2], s=3, color="C3",
                         label=translate(f"can hold {kg:g} kg"))
            top.scatter(p[strong, 0], p[strong, 1], s=3, color="C3")
    side.axhline(0.0, color="k", lw=1)
    side.set(xlabel=translate("reach (mm, negative = behind the base)"), ylabel="z (mm)",
             title=translate("side view"))
    top.set(xlabel="x (mm)", ylabel="y (mm)", title=translate("top view"))
    for a in (side, top):
        a.set_aspect("equal")
    side.legend(loc="upper right", fontsize="small", markerscale=4)
    return fig
