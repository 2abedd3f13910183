"""Lab 5's map of the workspace: the valid tool points of :func:`jerimun.arm.workspace.sample`,
drawn in a side view (reach and height, in the arm's plane) and a top view.

The old path ``jerimun.workspace`` (last term's labs: ``workspace.sample(...)`` then
``workspace.plot(ws)``) names this module, which holds the drawing and the arm's sampling
both: the sampling is pure math (:mod:`jerimun.arm.workspace`), the drawing imports matplotlib.

>>> import matplotlib
>>> matplotlib.use("Agg")
>>> from jerimun import Arm
>>> fig = plot(sample(Arm(), 500, seed=1), kg=1.0)
>>> [a.get_title() for a in fig.axes]
['side view', 'top view']
"""

from __future__ import annotations

from typing import Any

import numpy as np

from jerimun.arm.workspace import Workspace, sample
from jerimun.i18n import translate

__all__ = ["Workspace", "plot", "sample"]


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
