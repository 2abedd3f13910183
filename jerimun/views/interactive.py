"""Something to move in every lab: the figures of :mod:`jerimun.views.figures` under sliders and
players.

* :func:`turn_frame` (lab 1): a frame turning about x, y or z under a slider, with its matrix;
* :func:`chain_sliders` (lab 2): the chain with five joint sliders, every link's frame drawn;
* :func:`ik_target` (lab 3): a target moved by x, y, z sliders, every IK branch drawn, the ones
  the validator refuses marked;
* :func:`round_trip_player` (lab 4): the round trip played step by step (pose, point, each
  IK solution), for a choice of poses;
* :func:`path_player` (lab 5): a motion played pose by pose, the first refused pose marked.

Each returns an :class:`Interactive`: show it as a cell's last expression. The picture is the
figure rendered to a PNG in an ``ipywidgets.Image`` after each change (no ``Output`` widget, so
under nbval, where no browser moves anything, the cell runs, shows a text and checks nothing).
``set(name=value)`` moves a control from code, for a lesson or a test.

Beside the figure, each also draws its scene in 3D in the browser (:class:`jerimun.views.view3d.
ArmView`, when anywidget is installed; ``view3d=False`` leaves it out): the turning frame, the
chain with its frames, every IK branch around a target the mouse can drag, the pose on the
path with the first refused one.  Orbit and zoom it with the mouse; it follows the controls.

>>> view = chain_sliders()
>>> view.set(shoulder=30)
>>> view.view.origins[4].round(1).tolist()
[315.0, 0.0, 48.6]

This module imports ipywidgets and matplotlib; ``import jerimun`` does not import it.
"""

from __future__ import annotations

import html
import io
from collections.abc import Callable, Sequence
from typing import Any

import ipywidgets as W
import numpy as np

from jerimun.arm import kinematics as kin
from jerimun.errors import InvalidInput
from jerimun.i18n import gettext, translate
from jerimun.views import figures

__all__ = ["Interactive", "chain_sliders", "ik_target", "path_player", "round_trip_player",
           "turn_frame"]

JOINTS = ("base", "shoulder", "elbow", "wrist", "gripper")


def _png(fig: Any) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=fig.dpi)
    return buf.getvalue()


class Interactive:
    """A figure, its controls and a caption, redrawn on every change of a control.

    ``view``: the figure object (:class:`~jerimun.views.figures.IKViews`, ...); ``controls``: name
    -> widget; ``image``: the picture; ``caption``: an HTML line under it; ``widget``: the whole
    box; ``redraws``: how many times the picture was rendered.
    """

    def __init__(self, view: Any, controls: dict[str, Any], draw: Callable[[], str],
                 view3d: Any = None, draw3d: Callable[[], None] | None = None) -> None:
        self.view = view
        self.controls = controls
        self._draw = draw
        self.view3d = view3d  # the 3D scene in the browser (an ArmView), or None
        self._draw3d = draw3d
        self.image = W.Image(format="png")
        self.caption = W.HTML()
        self.redraws = 0
        self._holding = False
        rows = [W.HBox(list(controls.values())[i:i + 3]) for i in range(0, len(controls), 3)]
        pictures = [self.image] if view3d is None else [self.image, view3d]
        self.widget = W.VBox([*rows, *pictures, self.caption])
        for control in controls.values():
            control.observe(lambda _change: self._changed(), names="value")
        self.redraw()

    def _changed(self) -> None:
        if not self._holding:
            self.redraw()

    def redraw(self) -> None:
        """Apply the controls to the figure and render it; the 3D view first (it is cheap, and
        the browser draws it while the PNG is rendered)."""
        caption = self._draw()
        if self._draw3d is not None:
            self._draw3d()
        self.caption.value = caption
        self.image.value = _png(self.view.fig)
        self.redraws += 1

    def set(self, **values: Any) -> None:
        """Move controls from code: ``set(shoulder=30)``; several at once redraw once."""
        unknown = sorted(set(values) - set(self.controls))
        if unknown:
            raise InvalidInput(f"no control {', '.join(unknown)}; the controls are "
                               f"{', '.join(self.controls)}")
        before = [c.value for c in self.controls.values()]
        self._holding = True
        try:
            for name, value in values.items():
                self.controls[name].value = value
        finally:
            self._holding = False
        if [c.value for c in self.controls.values()] != before:
            self.redraw()

    def _ipython_display_(self) -> None:
        from IPython.display import display

        display(self.widget)

    def __repr__(self) -> str:
        values = ", ".join(f"{k}={getattr(c, 'value', '')!r}" for k, c in self.controls.items())
        return f"<{type(self.view).__name__} under {values}>"


def _view3d(arm: Any, wanted: bool | None, **kwargs: Any) -> Any:
    """An :class:`~jerimun.views.view3d.ArmView` of ``arm``: always with ``wanted=True`` (anywidget
    must be installed), never with False, and with None when anywidget is installed."""
    if wanted is False:
        return None
    if wanted is not None and wanted is not True:
        raise InvalidInput(f"view3d must be True, False or None; got {wanted!r}")
    try:
        from jerimun.views.view3d import ArmView
    except ImportError:
        if wanted:
            raise
        return None
    return ArmView(arm, height=340, **kwargs)


def _slider(description: str, lo: float, hi: float, value: float, step: float = 1.0) -> Any:
    return W.FloatSlider(value=value, min=lo, max=hi, step=step, description=description,
                         continuous_update=False, readout_format=".0f",
                         layout=W.Layout(width="300px"))


def _matrix_html(m: np.ndarray) -> str:
    rows = "".join("<tr>" + "".join(f"<td style='padding:0 6px'>{v:+.3f}</td>" for v in r)
                   + "</tr>" for r in m)
    return f"<table style='font-family:monospace'>{rows}</table>"


# ---- lab 1 --------------------------------------------------------------------------------------
def turn_frame(axis: str = "z", angle: float = 30.0, view3d: bool | None = None) -> Interactive:
    """A frame turning under a slider (degrees) about the chosen axis, with its rotation matrix;
    in 3D the turned frame over the world frame (the arm hidden).

    >>> view = turn_frame("y", 90)
    >>> view.view.tips.round(6)[2].tolist()       # +θ about y turns z onto x (the paper's Ry)
    [1.0, 0.0, 0.0]
    >>> R = view.view3d.frames[1]["R"]            # the same frame in the 3D view (row-major)
    >>> [R[2], R[5], R[8]]                        # its z axis
    [1.0, 0.0, 0.0]
    """
    rotations = {"x": kin.rot_x, "y": kin.rot_y, "z": kin.rot_z}
    if axis not in rotations:
        raise InvalidInput(f"axis must be 'x', 'y' or 'z'; got {axis!r}")
    view = figures.frame_figure(rotations[axis](angle))
    controls = {"axis": W.ToggleButtons(options=["x", "y", "z"], value=axis,
                                         description=gettext("about")),
                "angle": _slider("θ (°)", -180, 180, angle)}

    def draw() -> str:
        m = rotations[controls["axis"].value](controls["angle"].value)
        view.update(m, redraw=False)
        return (f"R{controls['axis'].value}({controls['angle'].value:.0f}°) ="
                + _matrix_html(m[:3, :3]))

    v3 = _view3d(None, view3d, title=translate("the turned frame (long axes) over the world frame"))
    if v3 is not None:
        v3.show_arm = False
        v3.camera = {"azim": 35, "elev": 25, "dist": 520, "center": [0, 0, 60]}

    def draw3d() -> None:  # after draw(): view.m is the frame just drawn
        turned, world = np.array(view.m, dtype=float), np.eye(4)
        turned[:3, 3] = world[:3, 3] = (0.0, 0.0, 60.0)  # above the bench, where it is seen
        axis, angle = controls["axis"].value, controls["angle"].value
        v3.show_frames([world, turned], labels=["", f"R{axis}({angle:.0f}°)"], size=[90, 150])

    return Interactive(view, controls, draw, v3, draw3d if v3 is not None else None)


# ---- lab 2 --------------------------------------------------------------------------------------
def _limits(arm: Any) -> list[tuple[float, float]]:
    try:
        cal = arm.calibration
        return [(float(lo), float(hi)) for lo, hi in zip(cal.joint_min_deg, cal.joint_max_deg,
                                                          strict=True)]
    except Exception:  # an arm without a calibration: the servo's half turns
        return [(-90.0, 90.0)] * 5


def chain_sliders(arm: Any = None, q: Sequence[float] = (0, 0, 0, 0, 0),
                  view3d: bool | None = None) -> Interactive:
    """The chain with a slider per joint: each link's frame moves with it; in 3D the arm with
    the same frames (red, with the validator's reasons, where a pose is refused).

    >>> view = chain_sliders()
    >>> view.set(shoulder=30)
    >>> view.view3d.pose["p"][12:]                  # the tool's origin, drawn in the browser
    [315.0, 0.0, 48.6]
    """
    arm = figures._arm(arm)
    pose = kin.as_pose(q)
    view = figures.link_frames(pose, arm)
    controls = {name: _slider(name, lo, hi, float(np.clip(v, lo, hi)))
                for name, (lo, hi), v in zip(JOINTS, _limits(arm), pose, strict=True)}

    def draw() -> str:
        view.update([controls[n].value for n in JOINTS], redraw=False)
        x, y, z = view.origins[4]
        return translate(f"tool at ({x:.1f}, {y:.1f}, {z:.1f}) mm")

    v3 = _view3d(arm, view3d, title=translate("the chain and its frames 0..4"))

    def draw3d() -> None:
        v3.show(view.q)
        v3.show_frames(view.frames, labels=[n.split()[0] for n in figures.LinkFrames.NAMES],
                       size=50)

    return Interactive(view, controls, draw, v3, draw3d if v3 is not None else None)


# ---- lab 3 --------------------------------------------------------------------------------------
def ik_target(p: Sequence[float] = (200, 0, 150), arm: Any = None,
              view3d: bool | None = None) -> Interactive:
    """The top and side views for a target moved by sliders: every branch, valid ones marked.
    In 3D every branch is drawn around the target (refused ones red, faint), the first valid
    one solid; drag the target with the mouse (shift-drag: up and down) and the sliders, the
    views and the caption follow.

    >>> view = ik_target((200, 0, 150))
    >>> view.set(z=250)
    >>> view.view.p
    (200.0, 0.0, 250.0)
    >>> view.view3d.target, [g["label"] for g in view.view3d.ghosts][:2]
    ([200.0, 0.0, 250.0], ['front/up/forward', 'front/down/forward'])
    """
    arm = figures._arm(arm)
    x, y, z = kin.as_point(p)
    view = figures.ik_views((x, y, z), arm)
    reach = arm.a2 + arm.a3 + arm.a4
    controls = {"x": _slider("x (mm)", -reach, reach, x), "y": _slider("y (mm)", -reach, reach, y),
                "z": _slider("z (mm)", 0, arm.a1 + arm.a2 + arm.a3, z)}

    def draw() -> str:
        view.update([controls[c].value for c in "xyz"], redraw=False)
        if not view.solutions:
            return (f"<b style='color:#d62728'>{translate('out of reach')}</b>: "
                    + translate("no branch gets there"))
        parts = []
        for name in view.solutions:
            why = view.refused[name]
            parts.append(f"<b>{name}</b>: " + (translate("valid") if not why else
                         "<span style='color:#d62728'>" + translate("refused") + ": "
                         + html.escape(translate(why[0]))
                         + "</span>"))
        return " · ".join(parts)

    v3 = _view3d(arm, view3d, title=translate("every IK branch; drag the target"))
    out: Interactive

    def draw3d() -> None:
        v3.show_target([controls[c].value for c in "xyz"], draggable=True)
        names = list(view.solutions)
        if not names:
            v3.show_ghosts([])
            v3.show_arm = False
            v3.title = translate("out of reach") + ": " + translate("no branch gets there")
            return
        valid = [n for n in names if not view.refused[n]]
        v3.show_arm = bool(valid)
        if valid:
            v3.show(view.solutions[valid[0]])
        v3.show_ghosts([view.solutions[n] for n in names], labels=names)
        v3.title = (translate(f"{len(valid)} of {len(names)} branches valid")
                    + ("; " + translate(f"solid: {valid[0]}") if valid else ""))

    def dragged(xyz: list[float]) -> None:
        """The target was dragged in the browser: move the sliders there (within range)."""
        values = {c: min(controls[c].max, max(controls[c].min, float(v)))
                  for c, v in zip("xyz", xyz, strict=True)}
        if any(controls[c].value != v for c, v in values.items()):
            out.set(**values)

    out = Interactive(view, controls, draw, v3, draw3d if v3 is not None else None)
    if v3 is not None:
        v3.on_target(dragged)
    return out


# ---- lab 4 --------------------------------------------------------------------------------------
ROUND_TRIP_POSES = {
    "(30, 10, 20, -30, 0)": (30.0, 10.0, 20.0, -30.0, 0.0),
    "(0, -20, 40, -20, 0)": (0.0, -20.0, 40.0, -20.0, 0.0),
    "(-60, 15, 0, 10, 0)": (-60.0, 15.0, 0.0, 10.0, 0.0),
    "(0, -20, 55, -35, 0), eight solutions": (0.0, -20.0, 55.0, -35.0, 0.0),
}


def round_trip_player(poses: dict[str, Sequence[float]] | None = None,
                      arm: Any = None, view3d: bool | None = None) -> Interactive:
    """§2.1.3 played: the pose, then the point FK gives, then each IK solution for it; in 3D
    the start pose solid, the point marked, and the solutions shown so far as ghosts.

    >>> view = round_trip_player()
    >>> view.set(step=1)
    >>> [name for name, line in view.view.lines.items() if line.get_visible()]
    ['start']
    """
    arm = figures._arm(arm)
    choices = dict(poses or ROUND_TRIP_POSES)
    if not choices:
        raise InvalidInput("poses must name at least one pose")
    first = next(iter(choices.values()))
    view = figures.round_trip_figure(first, arm)
    steps = 2 + len(kin.BRANCHES)  # the pose; the point; up to eight solutions
    # the student's language on the labels; the values stay the poses' own names
    controls = {"pose": W.Dropdown(options=[(gettext(k), k) for k in choices], description="q"),
                "step": W.IntSlider(value=steps, min=1, max=steps, description=gettext("step"),
                                    continuous_update=False)}
    play = W.Play(min=1, max=steps, step=1, interval=900, value=steps)
    W.jslink((play, "value"), (controls["step"], "value"))

    def draw() -> str:
        view.update(choices[controls["pose"].value], redraw=False)
        step = controls["step"].value
        shown = ["start", *[n for n in view.poses if n != "start"][: max(0, step - 2)]]
        for name, line in view.lines.items():
            line.set_visible(name in shown and name in view.chains)
        view.marker.set_visible(step >= 2)
        if step == 1:
            return translate("the start pose q")
        if step == 2:
            return translate("FK(q): the point p (green)")
        rows = []
        for name in shown[1:]:
            back = arm.fk(view.poses[name])[:3, 3]
            err = float(np.linalg.norm(back - view.point))
            angles = ", ".join(f"{v:.1f}" for v in view.poses[name])
            rows.append(translate(f"IK {name}: ({angles})°, FK of it is {err:.1e} mm from p"))
        return "<br>".join(rows)

    v3 = _view3d(arm, view3d,
                 title=translate("start pose (solid), p, and the IK solutions (ghosts)"))

    def draw3d() -> None:
        step = controls["step"].value
        v3.show(view.q)
        v3.show_target(view.point if step >= 2 else None)
        names = [n for n in view.poses if n != "start"][: max(0, step - 2)]
        v3.show_ghosts([view.poses[n] for n in names], labels=names)

    out = Interactive(view, controls, draw, v3, draw3d if v3 is not None else None)
    out.widget.children = (play, *out.widget.children)
    out.play = play
    return out


# ---- lab 5 --------------------------------------------------------------------------------------
def path_player(q0: Sequence[float], q1: Sequence[float], arm: Any = None,
                n: int = 40, view3d: bool | None = None) -> Interactive:
    """A joint-space motion played pose by pose; the first pose the validator refuses is marked.

    In 3D: the pose on the path, the first refused pose as a red ghost.

    >>> view = path_player([0, 35, 35, -75, 0], [0, 10, 15, 75, 0], n=20)
    >>> view.set(pose=view.view.first_refused)
    >>> "refused" in view.caption.value, view.view3d.ok
    (True, False)
    """
    arm = figures._arm(arm)
    view = figures.path_figure(q0, q1, arm, n=n)
    controls = {"pose": W.IntSlider(value=0, min=0, max=n, description="pose",
                                    continuous_update=True)}
    play = W.Play(min=0, max=n, step=1, interval=120, value=0)
    W.jslink((play, "value"), (controls["pose"], "value"))

    def draw() -> str:
        i = controls["pose"].value
        view.show(i, redraw=False)
        angles = ", ".join(f"{v:.1f}" for v in view.poses[i])
        reasons = [translate(r) for r in arm.check(view.poses[i]).reasons[:2]]
        state = (translate("valid") if view.ok[i] else
                 f"<b style='color:#d62728'>{translate('refused')}</b>: "
                 + html.escape("; ".join(reasons)))
        first = (translate("no pose on this path is refused") if view.first_refused is None
                 else translate(f"the first refused pose is number {view.first_refused}"))
        if view.worst is not None and view.worst != view.first_refused:
            first += "; " + translate(f"the worst is number {view.worst}")
        return translate(f"pose {i} of {n}: ({angles})°") + f" — {state}<br>{first}"

    return played_path(view, controls, draw, play, arm, view3d)


def played_path(view: Any, controls: dict[str, Any], draw: Callable[[], str], play: Any,
                arm: Any, view3d: bool | None) -> Interactive:
    """The :class:`Interactive` of a path played pose by pose (``view.poses``, ``.first_refused``
    and a ``"pose"`` slider linked to ``play``), with the pose in 3D and the first refused pose as
    a red ghost; :func:`path_player` and :func:`jerimun.views.motion_views.trajectory_player` share
    it.
    """
    v3 = _view3d(arm, view3d,
                 title=translate("the pose on the path; red ghost: the first refused one"))
    bad = view.first_refused
    if v3 is not None and bad is not None:
        v3.show_ghosts([view.poses[bad]], labels=[translate(f"first refused: {bad}")])

    def draw3d() -> None:
        v3.show(view.poses[controls["pose"].value])

    out = Interactive(view, controls, draw, v3, draw3d if v3 is not None else None)
    out.widget.children = (play, *out.widget.children)
    out.play = play
    return out
