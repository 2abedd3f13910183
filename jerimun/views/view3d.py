"""``ArmView``: the arm in 3D, drawn in the browser (anywidget), moved by a few hundred bytes.

The kernel sends the scene once (the validator's capsules with their real radii, the bench
and its grid, the gripper's fingers), then per change only the pose: five joint origins, the
tool frame, the gripper opening, validity and reasons.  The browser draws the capsules, the
gripper, the bench, the base, the tool's axes, and the arm in red with the reasons when the
validator refuses the pose.  Orbit with the left mouse button, pan with the right one (or
shift-drag), zoom with the wheel; "reset view" (or a double click) goes back.  The drawing
is a small perspective renderer on a 2D canvas shipped in the package
(``jerimun/static/arm_view.js``): no network, no GPU, no third-party code.

For lessons (every call returns at once; the browser does the drawing)::

    from jerimun.view3d import ArmView
    view = ArmView()                         # the paper's arm at rest
    view.show([30, 20, -10, -10, 45])        # a pose: red, with the reasons, if refused
    view.show_frames([arm.fk(q)], labels=["tool"])      # triads (4x4 frames, mm)
    view.show_ghosts(arm.ik_all([250, 0, 150]), labels=["a", "b", ...])  # every IK branch
    view.target = [250, 0, 150]              # a target marker ...
    view.target_draggable = True             # ... that the mouse can drag (shift: up/down)
    view.on_target(lambda xyz: print(xyz))   # called with each new (x, y, z) in mm
    view.show_cloud(points)                  # (N, 3) mm, e.g. the workspace of issue 3
    view.play(poses, fps=30)                 # a path, the first refused pose marked
    view.sweep(q0, q1)                       # the joint-space line check_path checks
    view.play_frames([Rz(a) for a in range(0, 360, 5)], fps=20)  # a rotating frame
    view.show_arm = False                    # frames alone (lab 1)
    view.stop(); view.clear()                # back to the live pose; nothing extra
    view.camera = {"azim": 0, "elev": 10}    # look along the y axis; reset_view() goes back
    view                                     # show it (last expression of a cell)

Without a browser (nbval, a script) every call still works and checks its input; nothing
is rendered but the widget's plain-text line.

>>> view = ArmView()
>>> [c["name"] for c in view.scene["capsules"]]
['base', 'upper_arm', 'forearm', 'gripper']
>>> [c["r"] for c in view.scene["capsules"]]          # radii from arm.json, mm
[40.0, 22.0, 20.0, 20.0]
>>> bool(view.show([0, 15, -30, 15, 60]))
True
>>> view.pose["p"][12:]                               # the tool point, mm
[311.74, 0.0, 247.06]
>>> r = view.show([0, 80, 60, 0, 0])                  # folded into the bench
>>> view.pose["ok"], view.pose["reasons"][0]
(False, 'wrist 21.1 mm below the bench')
>>> view.play([[0, 0, 0, 0, 0], [0, 60, 40, 0, 0], [0, 80, 60, 0, 0]])   # first refused
1
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import anywidget
import numpy as np
import traitlets as T
from ipywidgets import Widget, widget_serialization

from jerimun.arm.kinematics import as_point, as_pose
from jerimun.errors import InvalidInput

__all__ = ["ArmView", "arm_state"]

_STATIC = Path(__file__).with_name("static")

# The bench plate (mm) the view draws, as the matplotlib view does; a 100 mm grid on it.
BENCH_X = (-180.0, 460.0)
BENCH_Y = (-320.0, 320.0)
GRID_MM = 100.0
# The fingers (mm): length, and half the gap closed and fully open (as jerimun.plot draws them).
FINGER_LENGTH, HALF_GAP_CLOSED, HALF_GAP_OPEN = 38.0, 6.0, 28.0
MAX_POSES = 5000  # one play() or show_ghosts(): more is a mistake, not a lesson
MAX_POINTS = 200_000


def _default_arm() -> Any:
    from jerimun.arm.model import Arm

    return Arm()


def _r(values: Any, nd: int = 2) -> list[float]:
    return [round(float(v), nd) for v in values]


def scene_of(arm: Any, gripper_range: tuple[float, float] = (0.0, 90.0)) -> dict[str, Any]:
    """What the browser needs once: the capsules (joint indices, radius mm), the bench, the
    fingers, where the view looks, the link lengths (for drawing a slider's pose before the
    kernel's answer).  Radii come from the arm's safety model."""
    from jerimun.arm.safety import model

    g = model(arm).geometry
    caps = [
        {"name": c.name, "a": c.a, "b": c.b, "r": float(c.radius_mm), "fixed": bool(c.fixed)}
        for c in g.capsules
    ]
    return {
        "capsules": caps,
        "bench": {
            "x": list(BENCH_X),
            "y": list(BENCH_Y),
            "z": float(g.bench_z_mm),
            "grid": GRID_MM,
        },
        "fingers": {"length": FINGER_LENGTH, "closed": HALF_GAP_CLOSED, "open": HALF_GAP_OPEN},
        "center": [130.0, 0.0, 110.0],
        "lengths": [float(arm.a1), float(arm.a2), float(arm.a3), float(arm.a4)],
        "gripper_range": [float(gripper_range[0]), float(gripper_range[1])],
    }


def arm_state(
    arm: Any,
    q: Sequence[float] | np.ndarray,
    ok: bool = True,
    reasons: Sequence[str] = (),
    gripper_range: tuple[float, float] = (0.0, 90.0),
) -> dict[str, Any]:
    """One pose as the browser draws it: ``p`` the five joint origins (base, shoulder, elbow,
    wrist, tool) flat, x, y, z each (mm, to 0.01 mm), ``R`` the tool frame's rotation
    (row-major, gripper channel at zero so the fingers do not spin), ``g`` the gripper
    opening 0..1, ``q`` the angles (deg), ``ok`` and ``reasons``.

    The points are the validator's own (:func:`jerimun.arm.safety.planar_one`, the arm's plane
    turned by θ1), in plain floats: a slider event cannot afford a numpy call per pose.

    >>> s = arm_state(_default_arm(), [0, 0, 0, 0, 45])
    >>> s["p"][12:], s["g"], s["ok"]
    ([280.0, 0.0, 208.0], 0.5, True)
    """
    from jerimun.arm.kinematics import _sincosd
    from jerimun.arm.safety import model, planar_one

    qf = [float(v) for v in q]
    r, z = planar_one(model(arm), qf)
    s1, c1 = _sincosd(qf[0])
    s4, c4 = _sincosd(qf[1] + 90.0 + qf[2] + qf[3])
    p: list[float] = []
    for ri, zi in zip(r, z, strict=True):
        p += (round(c1 * ri, 2) + 0.0, round(s1 * ri, 2) + 0.0, round(zi, 2) + 0.0)
    R = (c1 * c4, -s1, c1 * s4, s1 * c4, c1, s1 * s4, -s4, 0.0, c4)  # fk's, gripper at 0
    lo, hi = gripper_range
    g = min(1.0, max(0.0, (qf[4] - lo) / (hi - lo)))
    return {
        "p": p,
        "R": [round(v, 5) + 0.0 for v in R],
        "g": round(g, 3),
        "q": [round(v, 3) for v in qf],
        "ok": bool(ok),
        "reasons": [str(x) for x in reasons],
    }


def _check_fps(fps: Any) -> None:
    if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not 0.1 <= fps <= 120:
        raise InvalidInput(f"fps must be a number from 0.1 to 120; got {fps!r}")


def _frame(T4: Any, what: str) -> tuple[list[float], list[float]]:
    a = np.asarray(T4, dtype=float)
    if a.shape != (4, 4) or not np.all(np.isfinite(a)):
        raise InvalidInput(
            f"{what} must be a 4x4 homogeneous transform of finite numbers (mm); "
            f"got shape {a.shape}"
        )
    return _r(a[:3, 3]), _r(a[:3, :3].ravel(), 4)


def _color(c: Any, what: str) -> str | None:
    if c is None:
        return None
    if isinstance(c, str) and len(c) == 7 and c[0] == "#":
        try:
            int(c[1:], 16)
            return c
        except ValueError:
            pass
    raise InvalidInput(f"{what} must be a colour like '#2ca02c'; got {c!r}")


def _poses(poses: Any, what: str = "poses") -> np.ndarray:
    try:
        rows = list(poses)
    except TypeError:
        raise InvalidInput(
            f"{what} must be a list of poses (5 angles in degrees each); got {type(poses).__name__}"
        ) from None
    if not rows:
        raise InvalidInput(f"{what} is empty: give at least one pose")
    if len(rows) > MAX_POSES:
        raise InvalidInput(f"{what} has {len(rows)} poses; at most {MAX_POSES}")
    return np.array([as_pose(r) for r in rows], dtype=float)


class ArmView(anywidget.AnyWidget):
    """The arm drawn in the browser; see the module's docstring for a tour.

    ``arm``: a :class:`jerimun.Arm` (default: the paper's).  ``q``: the first pose (rest).
    ``height``: pixels (the width follows the cell).  ``gripper_range``: the gripper angles
    (deg) meaning closed and fully open.

    Python-side attributes (mirrored to the browser): ``pose`` (what is drawn), ``target``
    ([x, y, z] mm or []), ``target_draggable``, ``frames``, ``markers``, ``ghosts``,
    ``clouds``, ``animation``, ``playing``, ``camera`` (``{"azim", "elev", "dist",
    "center"}``; ``{}`` is the starting view), ``show_axes`` (the tool frame's axes),
    ``title``.  Also ``q``, ``ok``, ``result``, ``tool`` (the drawn tool point, mm).
    """

    _esm = _STATIC / "arm_view.js"

    scene = T.Dict().tag(sync=True)
    pose = T.Dict().tag(sync=True)
    target = T.List(T.Float(), default_value=[]).tag(sync=True)
    target_draggable = T.Bool(False).tag(sync=True)
    frames = T.List(T.Dict()).tag(sync=True)
    markers = T.List(T.Dict()).tag(sync=True)
    ghosts = T.List(T.Dict()).tag(sync=True)
    clouds = T.List(T.Dict()).tag(sync=True)
    animation = T.Dict().tag(sync=True)
    playing = T.Bool(False).tag(sync=True)
    camera = T.Dict().tag(sync=True)
    show_axes = T.Bool(True).tag(sync=True)
    show_arm = T.Bool(True).tag(sync=True)
    height = T.Int(440).tag(sync=True)
    title = T.Unicode("").tag(sync=True)
    sliders = T.List(T.Instance(Widget)).tag(sync=True, **widget_serialization)
    predict = T.Bool(False).tag(sync=True)

    VALID_COLOR = "#1f4e79"
    INVALID_COLOR = "#d62728"

    def __init__(
        self,
        arm: Any = None,
        q: Sequence[float] | None = None,
        *,
        height: int = 440,
        gripper_range: tuple[float, float] = (0.0, 90.0),
        title: str = "",
        **kwargs: Any,
    ) -> None:
        self.arm = _default_arm() if arm is None else arm
        lo, hi = float(gripper_range[0]), float(gripper_range[1])
        if not hi > lo:
            raise InvalidInput(
                f"gripper_range must be (closed, open) with open > closed; got {gripper_range}"
            )
        if isinstance(height, bool) or not isinstance(height, int) or not 120 <= height <= 2000:
            raise InvalidInput(
                f"height must be a whole number of pixels, 120 to 2000; got {height!r}"
            )
        self.gripper_range = (lo, hi)
        super().__init__(
            scene=scene_of(self.arm, self.gripper_range), height=height, title=str(title), **kwargs
        )
        self._seq = 0
        self._target_callbacks: list[Callable[[list[float]], Any]] = []
        self.observe(self._on_target_trait, names="target")
        self.q = np.zeros(5)
        self.ok = True
        self.result: Any = None
        self.show(np.zeros(5) if q is None else q)

    # ---- the live pose -------------------------------------------------------------------
    def show(self, q: Sequence[float], result: Any = None) -> Any:
        """Draw pose ``q`` (5 angles, deg), in red with the validator's reasons when
        ``arm.check`` refuses it.  Returns the check result.  ``result``: an answer
        already computed for ``q`` (the panel passes its own)."""
        qa = np.array(as_pose(q), dtype=float)
        if result is None:
            result = self.arm.check(qa, reasons=True)
        self.update(qa, ok=bool(result), reasons=getattr(result, "reasons", ()) or ())
        self.result = result
        return result

    def update(
        self,
        q: Sequence[float] | np.ndarray,
        ok: bool = True,
        redraw: bool = True,
        reasons: Sequence[str] = (),
    ) -> None:
        """Draw ``q`` with the validity given (no check here): the panel's fast path, the same
        call as :meth:`jerimun.views.plot.ArmPlot.update`.  ``redraw`` is accepted for that
        likeness: the browser draws on its next frame anyway."""
        qa = np.asarray(q, dtype=float)
        state = arm_state(self.arm, qa, ok, reasons if not ok else (), self.gripper_range)
        self._seq += 1
        state["seq"] = self._seq
        self.q, self.ok = qa.copy(), bool(ok)
        self.pose = state

    def follow(self, sliders: Sequence[Widget] | None) -> None:
        """Draw the five joint sliders' pose (θ1..θ5, deg) in the browser the moment one moves,
        from the chain's forward kinematics, before the kernel's answer; the kernel's pose
        with the validator's verdict (colour, reasons) replaces it one round trip later
        ("checking…" shows meanwhile; without an answer in 1 s the last checked pose comes
        back).  The sliders' callbacks must still call :meth:`show` or :meth:`update`.
        ``None`` stops it.  ``view.predict = False`` pauses it (the panel does in XYZ mode,
        where IK, not a slider, sets the angles)."""
        if sliders is None:
            self.sliders, self.predict = [], False
            return
        sl = list(sliders)
        if len(sl) != 5 or not all(isinstance(s, Widget) and hasattr(s, "value") for s in sl):
            raise InvalidInput(f"follow() takes the 5 joint sliders (θ1..θ5); got {len(sl)} items")
        self.sliders, self.predict = sl, True

    def redraw(self) -> None:
        """Nothing to do: the browser redraws when the pose arrives (ArmPlot's likeness)."""

    @property
    def tool(self) -> np.ndarray:
        """The drawn tool point, mm."""
        return np.array(self.pose["p"][12:15], dtype=float)

    @property
    def color(self) -> str:
        """:attr:`VALID_COLOR` or :attr:`INVALID_COLOR`, as the browser draws the links."""
        return self.VALID_COLOR if self.ok else self.INVALID_COLOR

    # ---- the target ----------------------------------------------------------------------
    def show_target(self, xyz: Sequence[float] | None, draggable: bool | None = None) -> None:
        """Mark a goal (mm) with a marker, or hide it with ``None``; ``draggable=True`` lets
        the mouse drag it on its horizontal plane (shift-drag: up and down)."""
        self.target = [] if xyz is None else _r(as_point(xyz, "target"), 1)
        if draggable is not None:
            self.target_draggable = bool(draggable)

    def on_target(self, callback: Callable[[list[float]], Any], remove: bool = False) -> None:
        """Call ``callback([x, y, z])`` (mm) whenever the target moves (dragged in the browser
        or set from Python).  ``remove=True`` takes it off again."""
        if remove:
            self._target_callbacks = [c for c in self._target_callbacks if c != callback]
        else:
            self._target_callbacks.append(callback)

    def _on_target_trait(self, change: Any) -> None:
        new = list(change["new"] or [])
        if len(new) != 3 or not all(math.isfinite(v) for v in new):
            return
        for cb in list(self._target_callbacks):
            cb(new)

    # ---- things to show beside the arm -------------------------------------------------------
    def show_frames(
        self,
        frames: Sequence[Any],
        labels: Sequence[str] | None = None,
        size: float | Sequence[float] = 60.0,
    ) -> None:
        """Draw coordinate frames (4x4 transforms, mm) as x/y/z triads (red, green, blue),
        replacing those shown before; ``labels`` names them; ``size`` is the axes' length in
        mm, one for all or one per frame.  ``[]`` clears them.

        >>> view = ArmView()
        >>> view.show_frames([np.eye(4), np.eye(4)], labels=["", "turned"], size=[90, 150])
        >>> [(f["label"], f["size"]) for f in view.frames]
        [('', 90.0), ('turned', 150.0)]
        """
        labels = list(labels or [])
        frames = list(frames)
        sizes = [size] * len(frames) if isinstance(size, (int, float)) else list(size)
        if len(sizes) != len(frames) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and 0 < v < 5000
            for v in sizes
        ):
            raise InvalidInput(
                f"size must be a length in mm (0 to 5000), or one per frame ({len(frames)}); "
                f"got {size!r}"
            )
        out = []
        for i, T4 in enumerate(frames):
            p, R = _frame(T4, f"frames[{i}]")
            out.append(
                {
                    "p": p,
                    "R": R,
                    "size": float(sizes[i]),
                    "label": str(labels[i]) if i < len(labels) else "",
                }
            )
        self.frames = out

    def show_markers(
        self,
        points: Sequence[Sequence[float]],
        labels: Sequence[str] | None = None,
        color: str = "#ff7f0e",
        size: float = 7.0,
    ) -> None:
        """Draw points (mm) as round markers, replacing those shown before."""
        labels = list(labels or [])
        c = _color(color, "color")
        self.markers = [
            {
                "p": _r(as_point(p, f"points[{i}]")),
                "color": c,
                "size": float(size),
                "label": str(labels[i]) if i < len(labels) else "",
            }
            for i, p in enumerate(points)
        ]

    def show_ghosts(
        self,
        poses: Sequence[Sequence[float]],
        labels: Sequence[str] | None = None,
        colors: Sequence[str | None] | None = None,
        alpha: float = 0.35,
    ) -> Any:
        """Draw other arms faintly (IK branches, a start and an end), each checked: a refused
        one is red.  Returns the checks (one per pose).  ``[]`` clears them."""
        if len(poses) == 0:
            self.ghosts = []
            return None
        qs = _poses(poses)
        checks = self.arm.check(qs, reasons=True)
        labels = list(labels or [])
        colors = list(colors or [])
        out = []
        for i, q in enumerate(qs):
            ok = bool(checks.ok[i])
            s = arm_state(self.arm, q, ok, checks.reasons[i], self.gripper_range)
            s["color"] = _color(colors[i], f"colors[{i}]") if i < len(colors) else None
            s["label"] = str(labels[i]) if i < len(labels) else ""
            s["alpha"] = float(alpha)
            out.append(s)
        self.ghosts = out
        return checks

    def show_cloud(
        self,
        points: Any,
        color: str = "#7f7f7f",
        size: float = 2.0,
        alpha: float = 0.45,
        add: bool = False,
    ) -> int:
        """Draw an (N, 3) array of points (mm) as a point cloud (sent as float32 bytes);
        ``add=True`` keeps the clouds shown before.  Returns N."""
        a = np.asarray(points, dtype=float)
        if a.ndim != 2 or a.shape[1] != 3:
            raise InvalidInput(f"points must be an (N, 3) array in mm; got shape {a.shape}")
        if len(a) > MAX_POINTS:
            raise InvalidInput(f"{len(a)} points is too many to draw; at most {MAX_POINTS}")
        if not np.all(np.isfinite(a)):
            raise InvalidInput("points must be finite numbers (mm)")
        cloud = {
            "points": a.astype("<f4").tobytes(),
            "color": _color(color, "color"),
            "size": float(size),
            "alpha": float(alpha),
        }
        self.clouds = [*self.clouds, cloud] if add else [cloud]
        return len(a)

    def show_workspace(self, n: int = 6000, seed: int | None = 0, **kwargs: Any) -> int:
        """The valid, reachable workspace (:func:`jerimun.views.workspace_map.sample`) as a point
        cloud."""
        from jerimun.arm.workspace import sample

        return self.show_cloud(sample(self.arm, n, seed=seed).points, **kwargs)

    def clear(self) -> None:
        """Take away frames, markers, ghosts, clouds, the target and any animation."""
        self.frames, self.markers, self.ghosts, self.clouds, self.target = [], [], [], [], []
        self.stop()

    # ---- motion --------------------------------------------------------------------------
    def play(
        self, poses: Sequence[Sequence[float]], fps: float = 30.0, loop: bool = False
    ) -> int | None:
        """Play a path in the browser at ``fps`` poses a second: every pose is checked, the
        tool's trace is drawn (green, red from the first refused pose on) and the first
        refused pose stays shown as a red ghost with its reasons.  Returns the index of the
        first refused pose, or None when every pose is valid.  The kernel sends the path
        once; :meth:`stop` ends it (the live pose comes back)."""
        _check_fps(fps)
        qs = _poses(poses)
        checks = self.arm.check(qs, reasons=True)
        bad = np.flatnonzero(~np.asarray(checks.ok))
        first = int(bad[0]) if len(bad) else None
        frames = [
            arm_state(self.arm, q, bool(checks.ok[i]), checks.reasons[i], self.gripper_range)
            for i, q in enumerate(qs)
        ]
        self._animate(frames, fps, loop, first)
        self.play_checks = checks
        return first

    def sweep(
        self,
        q0: Sequence[float],
        q1: Sequence[float],
        n: int = 60,
        fps: float = 30.0,
        loop: bool = False,
    ) -> int | None:
        """Play the straight joint-space line from ``q0`` to ``q1`` in ``n`` poses (what
        ``arm.check_path`` checks); returns the first refused pose's index or None."""
        if isinstance(n, bool) or not isinstance(n, int) or not 2 <= n <= MAX_POSES:
            raise InvalidInput(f"n must be a whole number of poses, 2 to {MAX_POSES}; got {n!r}")
        a, b = np.array(as_pose(q0)), np.array(as_pose(q1))
        t = np.linspace(0.0, 1.0, n)[:, None]
        return self.play(a + t * (b - a), fps=fps, loop=loop)

    def play_frames(
        self,
        steps: Sequence[Any],
        fps: float = 30.0,
        loop: bool = True,
        labels: Sequence[str] | None = None,
        size: float = 80.0,
    ) -> int:
        """Animate coordinate frames in the browser (a rotating frame, a chain's frames moving):
        ``steps`` is a list with, per step, one 4x4 transform (mm) or a list of them; the
        arm stays as it is (``view.show_arm = False`` hides it).  Returns the step count."""
        _check_fps(fps)
        rows = list(steps)
        if not rows or len(rows) > MAX_POSES:
            raise InvalidInput(f"steps must hold 1 to {MAX_POSES} steps; got {len(rows)}")
        labels = list(labels or [])
        frames = []
        for i, step in enumerate(rows):
            try:
                many = np.asarray(step, dtype=float)
            except (TypeError, ValueError):
                raise InvalidInput(
                    f"steps[{i}] must be a 4x4 transform or a list of them (mm)"
                ) from None
            many = many[None] if many.ndim == 2 else many
            triads = []
            for j, T4 in enumerate(many):
                p, R = _frame(T4, f"steps[{i}][{j}]" if len(many) > 1 else f"steps[{i}]")
                label = str(labels[j]) if j < len(labels) else ""
                triads.append({"p": p, "R": R, "size": float(size), "label": label})
            frames.append({"triads": triads})
        self._animate(frames, fps, loop, None)
        return len(frames)

    def _animate(self, frames: list[dict], fps: float, loop: bool, first: int | None) -> None:
        """Send an animation: the browser plays ``frames`` at ``fps``."""
        self._seq += 1
        self.animation = {
            "frames": frames,
            "fps": float(fps),
            "loop": bool(loop),
            "first_refused": first,
            "id": self._seq,
        }
        self.playing = True

    def stop(self) -> None:
        """End an animation; the live pose is drawn again."""
        self.animation = {}
        self.playing = False

    def reset_view(self) -> None:
        """Back to the starting camera (as the "reset view" button does)."""
        self.camera = {}

    def __repr__(self) -> str:
        return f"ArmView(q=[{', '.join(f'{v:.1f}' for v in self.q)}], ok={self.ok})"
