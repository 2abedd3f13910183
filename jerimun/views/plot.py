"""Draw the arm in a matplotlib 3D axes, and move it by changing only the artists' data.

The drawing is made once (:class:`ArmPlot`): the links as one polyline through the
joint origins that :meth:`Arm.joint_positions` returns, the joints as markers, the
gripper as two fingers, the bench as a grey plate at z = 0, and optionally the
outer edge of the workspace.  :meth:`ArmPlot.update` then moves the same artists
with ``set_data_3d`` and asks the canvas for a redraw with ``draw_idle`` (never a
synchronous ``draw()``: under ipympl that leaves a figure blank when it runs before
the browser has made the figure's view).  A pose the validator refuses is drawn in
red.

Angles are degrees, lengths millimetres, as everywhere in the kit.

>>> from jerimun.plot import ArmPlot
>>> view = ArmPlot()                              # a new figure, the arm at rest
>>> view.tool.round(6).tolist()                   # the paper's rest point
[280.0, 0.0, 208.0]
>>> view.update([30, 20, -10, -10, 45], ok=False)
>>> view.color == ArmPlot.INVALID_COLOR
True
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the 3d projection)
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from jerimun.i18n import translate
from jerimun.views.figures import (
    frame_figure,
    ik_views,
    link_frames,
    path_figure,
    round_trip_figure,
)

# (the labs import the figures from here too: ``from jerimun.plot import ik_views``)
__all__ = ["ArmPlot", "draw_arm", "workspace_edge", "gripper_points", "frame_figure", "ik_views",
           "link_frames", "path_figure", "round_trip_figure"]

# How much of the gripper's range the fingers open: half the gap between the fingers, mm.
FINGER_LENGTH = 38.0
HALF_GAP_CLOSED = 6.0
HALF_GAP_OPEN = 28.0

# The bench plate and the view box, mm (the arm stands at the origin, facing +x).
BENCH_X = (-180.0, 460.0)
BENCH_Y = (-320.0, 320.0)
VIEW_Z = (0.0, 420.0)


def _default_arm() -> Any:
    from jerimun.arm.model import Arm

    return Arm()


def _as_pose(q: Sequence[float] | np.ndarray) -> np.ndarray:
    from jerimun.errors import InvalidInput

    a = np.asarray(q, dtype=float)
    if a.shape != (5,):
        raise InvalidInput(
            f"a pose is 5 joint angles in degrees (base, shoulder, elbow, wrist, gripper); "
            f"got shape {a.shape}"
        )
    if not np.all(np.isfinite(a)):
        raise InvalidInput(f"joint angles must be finite numbers (degrees); got {a.tolist()}")
    return a


def gripper_points(frame: np.ndarray, opening: float, length: float = FINGER_LENGTH) -> np.ndarray:
    """The gripper as one U-shaped polyline: a finger, the palm, the other finger.

    ``frame`` is the tool frame (4x4, mm) with the gripper channel at zero, so the
    fingers' plane does not spin with the gripper angle; ``opening`` is 0 (closed) to
    1 (open).  The fingertips meet the tool point, which is what IK aims at.

    >>> import numpy as np
    >>> pts = gripper_points(np.eye(4), 0.0)
    >>> pts.shape
    (4, 3)
    >>> pts[0].tolist(), pts[3].tolist()     # the two fingertips, closed, about the tool point
    ([0.0, -6.0, 0.0], [0.0, 6.0, 0.0])
    """
    frac = min(1.0, max(0.0, float(opening)))
    h = HALF_GAP_CLOSED + (HALF_GAP_OPEN - HALF_GAP_CLOSED) * frac
    p = frame[:3, 3]
    side = frame[:3, 1]
    palm = p - length * frame[:3, 2]
    return np.array([p - h * side, palm - h * side, palm + h * side, p + h * side])


def workspace_edge(arm: Any, n: int = 48, meridians: int = 8) -> list[np.ndarray]:
    """The outer edge of where the tool can go with a4 level: polylines (each (m, 3), mm).

    With a4 kept parallel to the bench, the wrist lies within a2 + a3 of the shoulder, so
    the tool's reach in the vertical plane through the base is a circle of radius
    a2 + a3 about (a4, a1), turned about the base axis.  Only the part above the bench
    is drawn.

    >>> from types import SimpleNamespace
    >>> arm = SimpleNamespace(a1=63.0, a2=145.0, a3=170.0, a4=110.0)
    >>> lines = workspace_edge(arm, n=5, meridians=4)
    >>> len(lines)
    6
    >>> rim = lines[4]                      # the rim at shoulder height: a2 + a3 + a4 out
    >>> float(np.hypot(rim[0, 0], rim[0, 1])), float(rim[0, 2])
    (425.0, 63.0)
    """
    a1, a2, a3, a4 = (float(arm.a1), float(arm.a2), float(arm.a3), float(arm.a4))
    R = a2 + a3
    t = np.linspace(-np.arcsin(min(a1 / R, 1.0)), np.pi / 2, n)  # from the bench up
    r = a4 + R * np.cos(t)
    z = a1 + R * np.sin(t)
    lines = []
    for phi in np.linspace(0.0, 2 * np.pi, meridians, endpoint=False):
        lines.append(np.column_stack([r * np.cos(phi), r * np.sin(phi), z]))
    circle = np.linspace(0.0, 2 * np.pi, 4 * n)
    for tt in (0.0, np.pi / 4):  # the rim at shoulder height and one higher
        rr, zz = a4 + R * np.cos(tt), a1 + R * np.sin(tt)
        lines.append(
            np.column_stack([rr * np.cos(circle), rr * np.sin(circle), np.full_like(circle, zz)])
        )
    return lines


class ArmPlot:
    """The arm drawn in a 3D axes; :meth:`update` moves it in place.

    ``arm``: an :class:`jerimun.Arm` (the paper's geometry by default).  ``ax``: an
    existing 3D axes to draw in; by default a new :class:`~matplotlib.figure.Figure`
    (not registered with pyplot, so it is never shown twice) on the Agg canvas; pass
    ``figure=`` to draw on a figure that already has its canvas (the panel gives
    ipympl's).  ``workspace=True`` adds the outer edge of the reach.
    ``gripper_range``: the gripper angles (deg) that mean closed and fully open.
    ``frame``: ``"bench"`` (a 100 mm grid on the bench and the base's axes: quick to
    render, so the live view keeps up with a slider) or ``"box"`` (matplotlib's 3D box with
    ticks in mm).

    Attributes: ``fig``, ``ax``, ``links`` (Line3D through the joint origins, to the palm),
    ``joints`` (markers), ``gripper`` (Line3D), ``target`` (a marker for an XYZ
    goal; hidden until :meth:`show_target`), ``q`` (the pose drawn), ``ok``.
    """

    VALID_COLOR = "#1f4e79"
    INVALID_COLOR = "#d62728"
    JOINT_FACE = "#ffffff"
    BENCH_COLOR = "#c8c3b8"

    def __init__(
        self,
        arm: Any = None,
        q: Sequence[float] | np.ndarray | None = None,
        *,
        ax: Any = None,
        figure: Figure | None = None,
        figsize: tuple[float, float] = (5.4, 4.4),
        workspace: bool = False,
        gripper_range: tuple[float, float] = (0.0, 90.0),
        title: str | None = None,
        frame: str = "bench",
    ) -> None:
        from jerimun.errors import InvalidInput

        if frame not in ("bench", "box"):
            raise InvalidInput(f"frame must be 'bench' or 'box'; got {frame!r}")
        self.frame = frame
        self.arm = _default_arm() if arm is None else arm
        lo, hi = (float(gripper_range[0]), float(gripper_range[1]))
        if not hi > lo:
            from jerimun.errors import InvalidInput

            raise InvalidInput(
                f"gripper_range must be (closed, open) with open > closed; got {gripper_range}"
            )
        self.gripper_range = (lo, hi)
        if ax is None:
            if figure is None:
                figure = Figure(figsize=figsize, dpi=100)
                from matplotlib.backends.backend_agg import FigureCanvasAgg

                FigureCanvasAgg(figure)
            ax = figure.add_subplot(projection="3d")
        self.ax = ax
        self.fig = ax.figure
        self._setup_axes(title)
        self.q = np.zeros(5) if q is None else _as_pose(q)
        self.ok = True
        pts, grip = self._geometry(self.q)
        c = self.VALID_COLOR
        (self.links,) = ax.plot(*pts.T, color=c, lw=6, solid_capstyle="round", zorder=3)
        (self.joints,) = ax.plot(
            *pts[:4].T, ls="none", marker="o", ms=8, mfc=self.JOINT_FACE, mec=c, mew=2, zorder=4
        )
        (self.gripper,) = ax.plot(*grip.T, color="#3b3b3b", lw=3, zorder=4)
        (self.target,) = ax.plot(
            [np.nan], [np.nan], [np.nan], ls="none", marker="x", ms=10, mew=2.5, color="#2ca02c"
        )
        self.target.set_visible(False)
        # where the tool is, written in the figure: no extra message to the browser per move
        self.label = self.fig.text(0.02, 0.955, "", fontsize=9, color="#444")
        self._label()
        self.workspace_lines: list[Any] = []
        if workspace:
            for line in workspace_edge(self.arm):
                (art,) = ax.plot(*line.T, color="#7f7f7f", lw=0.6, alpha=0.45, zorder=1)
                self.workspace_lines.append(art)

    # ---- drawing ---------------------------------------------------------------------
    def _setup_axes(self, title: str | None) -> None:
        ax = self.ax
        (x0, x1), (y0, y1), (z0, z1) = BENCH_X, BENCH_Y, VIEW_Z
        bench = Poly3DCollection(
            [[(x0, y0, 0.0), (x1, y0, 0.0), (x1, y1, 0.0), (x0, y1, 0.0)]],
            facecolor=self.BENCH_COLOR,
            edgecolor="#8a857a",
            alpha=0.55,
        )
        ax.add_collection3d(bench)
        self.bench = bench
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_zlim(z0, z1)
        ax.set_box_aspect((x1 - x0, y1 - y0, z1 - z0))
        ax.view_init(elev=22, azim=-58)
        if self.frame == "box":  # matplotlib's axes box: ticks and labels (slower to render)
            ax.set_xlabel("x (mm)")
            ax.set_ylabel("y (mm)")
            ax.set_zlabel("z (mm)")
            ax.tick_params(labelsize=7)
            ax.set_position((-0.07, -0.05, 1.04, 1.12))  # a 3D axes leaves wide margins
        else:  # "bench": a 100 mm grid on the bench and the base's x, y, z axes
            ax.set_axis_off()
            grid = []
            nan = (np.nan, np.nan, np.nan)
            for x in np.arange(np.ceil(x0 / 100) * 100, x1 + 1e-9, 100.0):
                grid += [(x, y0, 0.0), (x, y1, 0.0), nan]
            for y in np.arange(np.ceil(y0 / 100) * 100, y1 + 1e-9, 100.0):
                grid += [(x0, y, 0.0), (x1, y, 0.0), nan]
            g = np.array(grid)
            ax.plot(g[:, 0], g[:, 1], g[:, 2], color="#9d978a", lw=0.5, zorder=1)
            # the world axes, drawn at a corner of the bench (parallel to the base's)
            o = np.array([x0 + 40.0, y0 + 40.0, 0.0])
            colors = ("#c0392b", "#27ae60", "#2c6fbb")
            for name, axis, color in zip("xyz", np.eye(3) * 90.0, colors, strict=True):
                ax.plot(*np.array([o, o + axis]).T, color=color, lw=1.8, zorder=2)
                ax.text(*(o + axis * 1.3), name, color=color, fontsize=9, ha="center", va="center")
            self.fig.text(0.02, 0.02, translate("bench grid: 100 mm"), fontsize=8, color="#777")
            ax.set_position((-0.1, -0.06, 1.2, 1.2))  # no ticks to make room for
        if title:
            ax.set_title(title)

    def _label(self) -> None:
        x, y, z = self._tool
        self.label.set_text(translate(f"tool at ({x:.0f}, {y:.0f}, {z:.0f}) mm"))

    def _opening(self, g: float) -> float:
        lo, hi = self.gripper_range
        return (g - lo) / (hi - lo)

    def _geometry(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        pts = np.asarray(self.arm.joint_positions(q), dtype=float)  # (5, 3): base..tool
        level = q.copy()
        level[4] = 0.0  # the fingers' plane does not turn with the gripper channel
        frame = np.asarray(self.arm.fk(level), dtype=float)
        grip = gripper_points(frame, self._opening(float(q[4])))
        self._tool = frame[:3, 3].copy()
        pts = pts.copy()
        pts[4] = frame[:3, 3] - FINGER_LENGTH * frame[:3, 2]  # a4 ends at the palm
        return pts, grip

    @property
    def tool(self) -> np.ndarray:
        """Where the drawn tool point is, mm: between the fingertips."""
        return self._tool.copy()

    @property
    def color(self) -> str:
        """The links' colour: :attr:`VALID_COLOR` or :attr:`INVALID_COLOR`."""
        return self.links.get_color()

    def update(self, q: Sequence[float] | np.ndarray, ok: bool = True, redraw: bool = True) -> None:
        """Draw pose ``q`` (degrees); red when ``ok`` is false.  Changes only the artists' data.

        ``redraw=False`` leaves the canvas alone (for several changes, then :meth:`redraw`).
        """
        qa = _as_pose(q)
        pts, grip = self._geometry(qa)
        self.links.set_data_3d(pts[:, 0], pts[:, 1], pts[:, 2])
        self.joints.set_data_3d(pts[:4, 0], pts[:4, 1], pts[:4, 2])
        self.gripper.set_data_3d(grip[:, 0], grip[:, 1], grip[:, 2])
        ok = bool(ok)
        if ok != self.ok:
            c = self.VALID_COLOR if ok else self.INVALID_COLOR
            self.links.set_color(c)
            self.joints.set_markeredgecolor(c)
            self.ok = ok
        self.q = qa
        self._label()
        if redraw:
            self.redraw()

    def show_target(self, xyz: Sequence[float] | None) -> None:
        """Mark an XYZ goal (mm) with a cross, or hide the mark with ``None``."""
        if xyz is None:
            self.target.set_visible(False)
        else:
            x, y, z = (float(v) for v in xyz)
            self.target.set_data_3d([x], [y], [z])
            self.target.set_visible(True)

    def redraw(self) -> None:
        """Ask the canvas to redraw when it is next idle (never a synchronous draw)."""
        self.fig.canvas.draw_idle()

    def png(self, dpi: float | None = None) -> bytes:
        """The figure as PNG bytes (renders now, on the Agg renderer: for the inline view)."""
        import io

        buf = io.BytesIO()
        self.fig.savefig(buf, format="png", dpi=dpi or self.fig.dpi)
        return buf.getvalue()


def draw_arm(
    q: Sequence[float] | np.ndarray | None = None, arm: Any = None, **kwargs: Any
) -> ArmPlot:
    """Draw ``q`` (degrees; the rest pose by default) and return the :class:`ArmPlot`.

    In a notebook the figure shows as a picture when the result's ``.fig`` is the
    cell's last expression.

    >>> view = draw_arm([0, 30, -20, -10, 0])
    >>> view.joints.get_data_3d()[0].shape     # base, shoulder, elbow, wrist
    (4,)
    """
    return ArmPlot(arm, q, **kwargs)
