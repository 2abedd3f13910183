"""Something to move in labs 8 and 9: the velocity ellipsoid under joint sliders, a trajectory
played pose by pose.

* :func:`ellipsoid_sliders` (lab 8): the arm under four joint sliders with its tool's velocity
  ellipsoid (a4's pitch held, :func:`jerimun.arm.kinematics.velocity_ellipsoid`) drawn at the tool,
  in the figure and in 3D in the browser; it flattens to a disc at a singularity;
* :func:`trajectory_player` (lab 9): a trajectory (N poses) played pose by pose, every pose
  checked, the first refused one marked (a red ghost in 3D).

Both return a :class:`jerimun.views.interactive.Interactive` (show it as a cell's last expression;
``set(...)`` moves a control from code).

>>> view = ellipsoid_sliders(view3d=False)
>>> view.set(elbow=-90)                    # a2 and a3 in one line
>>> "singular" in view.caption.value
True
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from typing import Any

import ipywidgets as W
import numpy as np

from jerimun.arm import kinematics as kin
from jerimun.i18n import translate
from jerimun.views import figures
from jerimun.views.interactive import JOINTS, Interactive, _slider, _view3d, played_path

__all__ = ["ellipsoid_points", "ellipsoid_sliders", "trajectory_player", "EllipsoidFigure"]

#: The ellipsoid is drawn this many times its size in mm/°: the tool's motion for 15° of joint
#: motion (of unit norm), a size that shows beside a 500 mm arm.
SCALE_DEG = 15.0
#: Below this manipulability (mm³/°³) the caption calls the pose singular.
SINGULAR_BELOW = 0.5


def ellipsoid_points(q: Sequence[float], arm: Any = None, scale: float = SCALE_DEG,
                     n: int = 24) -> np.ndarray:
    """Points (mm) on the velocity ellipsoid's surface, centred on the tool: (n·n, 3).

    >>> pts = ellipsoid_points([0, 0, 0, 0, 0], n=8)
    >>> pts.shape, bool(np.allclose(pts.mean(axis=0), [280, 0, 208], atol=1e-9))
    ((64, 3), True)
    """
    arm = figures._arm(arm)
    radii, axes = kin.velocity_ellipsoid(q, arm.lengths)
    u = np.linspace(0, 2 * np.pi, n, endpoint=False)
    v = (np.arange(n) + 0.5) / n * np.pi
    sphere = np.stack([np.outer(np.cos(u), np.sin(v)).ravel(),
                       np.outer(np.sin(u), np.sin(v)).ravel(),
                       np.outer(np.ones_like(u), np.cos(v)).ravel()], axis=1)
    tool = kin.fk(q, arm.lengths)[:3, 3]
    return tool + (sphere * (radii * scale)) @ axes.T


class EllipsoidFigure:
    """The arm (:class:`jerimun.views.plot.ArmPlot`) and its velocity ellipsoid as a wireframe."""

    def __init__(self, q: Sequence[float], arm: Any = None) -> None:
        from jerimun.views.plot import ArmPlot

        self.arm = figures._arm(arm)
        self.plot = ArmPlot(self.arm, q, figsize=(5.0, 4.2), frame="box")
        self.fig = self.plot.fig
        self._wire: Any = None
        self.update(q, redraw=False)

    def update(self, q: Sequence[float], redraw: bool = True) -> None:
        self.q = np.asarray(kin.as_pose(q))
        self.plot.update(self.q, ok=bool(self.arm.check(self.q)), redraw=False)
        n = 16
        pts = ellipsoid_points(self.q, self.arm, n=n).reshape(n, n, 3)
        if self._wire is not None:
            self._wire.remove()
        self._wire = self.plot.ax.plot_wireframe(pts[..., 0], pts[..., 1], pts[..., 2],
                                                 color="#2ca02c", linewidth=0.5, alpha=0.6)
        self.radii, self.axes = kin.velocity_ellipsoid(self.q, self.arm.lengths)
        self.w = kin.manipulability(self.q, self.arm.lengths)
        if redraw:
            self.fig.canvas.draw_idle()


def ellipsoid_sliders(q: Sequence[float] = (0, 20, -40, 20, 0), arm: Any = None,
                      view3d: bool | None = None) -> Interactive:
    """Four joint sliders (base … wrist), the arm and its tool's velocity ellipsoid with a4's
    pitch held (each slider turns a whole turn; a pose the validator refuses is red); the
    caption gives the radii (mm/°) and the manipulability, and says
    "singular" when it is about 0.  In 3D the ellipsoid is a cloud of points at the tool."""
    arm = figures._arm(arm)
    pose = kin.as_pose(q)
    view = EllipsoidFigure(pose, arm)
    # the whole turn, not the servo limits: the singularities lie beyond them (a refused pose
    # is drawn red)
    controls = {name: _slider(name, -180.0, 180.0, float(kin.wrap180(v)))
                for name, v in zip(JOINTS[:4], pose[:4], strict=True)}

    def current() -> list[float]:
        return [controls[n].value for n in JOINTS[:4]] + [pose[4]]

    def draw() -> str:
        view.update(current(), redraw=False)
        r = ", ".join(f"{v:.2f}" for v in view.radii)
        text = translate(f"radii {r} mm/° (drawn ×{SCALE_DEG:g}); manipulability "
                         f"{view.w:.2f} mm³/°³")
        if view.w < SINGULAR_BELOW:
            text += " — <b style='color:#d62728'>" + html.escape(translate("singular")) + "</b>"
        return text

    v3 = _view3d(arm, view3d, title=translate("the tool's velocity ellipsoid, a4's pitch held"))

    def draw3d() -> None:
        v3.show(view.q)
        v3.show_cloud(ellipsoid_points(view.q, arm, n=20), color="#2ca02c", size=3.0)

    return Interactive(view, controls, draw, v3, draw3d if v3 is not None else None)


class TrajectoryFigure:
    """A trajectory's tool path seen from the side, the pose drawn, and the first refused pose.

    ``poses``: (N, 5) degrees; ``ok``: the validator's verdict per pose (``arm.check``) and
    every step between two poses (``arm.check_path``); ``first_refused``: the index of the
    first pose refused, or whose step from the previous one is refused, else None.
    """

    def __init__(self, poses: Any, arm: Any = None) -> None:
        from jerimun.views.plot import ArmPlot

        self.arm = figures._arm(arm)
        q = np.asarray(poses, dtype=float)
        if q.ndim != 2 or q.shape[1] != 5 or len(q) < 2:
            from jerimun.errors import InvalidInput

            raise InvalidInput(f"poses must be an (N, 5) array of joint angles, N >= 2; got "
                               f"shape {q.shape}")
        self.poses = q
        ok = np.asarray(self.arm.check(q).ok, dtype=bool)
        for i in range(1, len(q)):
            if ok[i] and ok[i - 1] and not self.arm.check_path(q[i - 1], q[i]):
                ok[i] = False
        self.ok = ok
        bad = np.flatnonzero(~ok)
        self.first_refused = int(bad[0]) if len(bad) else None
        self.plot = ArmPlot(self.arm, q[0], figsize=(5.0, 4.2), frame="box")
        self.fig = self.plot.fig
        tool = kin.fk(q, self.arm.lengths)[:, :3, 3]
        ax = self.plot.ax
        ax.plot(tool[:, 0], tool[:, 1], tool[:, 2], color="#2ca02c", linewidth=1.2)
        if self.first_refused is not None:
            x, y, z = tool[self.first_refused]
            ax.plot([x], [y], [z], "x", color="#d62728", markersize=10, markeredgewidth=2)
        self.show(0, redraw=False)

    def show(self, i: int, redraw: bool = True) -> None:
        self.i = int(i)
        self.plot.update(self.poses[self.i], ok=bool(self.ok[self.i]), redraw=redraw)


def trajectory_player(poses: Any, arm: Any = None, interval_ms: int = 60,
                      view3d: bool | None = None) -> Interactive:
    """A trajectory played pose by pose (a Play button and a slider); the tool's path in green,
    the first refused pose (or refused step) marked with a red cross, and in 3D a red ghost.

    >>> q = np.linspace([0, 0, 0, 0, 0], [0, 60, 30, 0, 0], 11)
    >>> view = trajectory_player(q, view3d=False)
    >>> bool(view.view.ok[0]), view.view.first_refused
    (True, 5)
    >>> view.set(pose=5)
    >>> "refused</b>" in view.caption.value
    True
    """
    arm = figures._arm(arm)
    view = TrajectoryFigure(poses, arm)
    n = len(view.poses) - 1
    controls = {"pose": W.IntSlider(value=0, min=0, max=n, description="pose",
                                    continuous_update=True)}
    play = W.Play(min=0, max=n, step=1, interval=int(interval_ms), value=0)
    W.jslink((play, "value"), (controls["pose"], "value"))

    def draw() -> str:
        i = controls["pose"].value
        view.show(i, redraw=False)
        angles = ", ".join(f"{v:.1f}" for v in view.poses[i])
        if view.ok[i]:
            state = translate("valid")
        else:
            c = arm.check(view.poses[i])
            why = c.reasons[:1] if not c else arm.check_path(view.poses[i - 1],
                                                              view.poses[i]).reasons[:1]
            state = (f"<b style='color:#d62728'>{translate('refused')}</b>: "
                     + html.escape("; ".join(translate(r) for r in why)))
        first = (translate("no pose on this path is refused") if view.first_refused is None
                 else translate(f"the first refused pose is number {view.first_refused}"))
        return translate(f"pose {i} of {n}: ({angles})°") + f" — {state}<br>{first}"

    return played_path(view, controls, draw, play, arm, view3d)
