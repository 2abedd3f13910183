"""``ArmPanel``: sliders that move the plotted arm, and the arm itself over a link.

The classroom demo and the way students first meet the arm::

    from jerimun.widgets import ArmPanel
    panel = ArmPanel()                  # the simulated arm ("sim://")
    panel = ArmPanel(link="/dev/rfcomm0")   # the real arm over Bluetooth (or "COM5", ...)
    panel                               # show it (last expression of a cell)

What it holds:

- five joint sliders in degrees (the fifth is the gripper), or, in XYZ mode, x, y, z
  sliders in mm solved through IK with a choice of elbow (up/down);
- a validity light with the validator's reasons: a pose :meth:`Arm.check` refuses is
  drawn in red and never sent; the last valid pose stays commanded;
- the live 3D arm, drawn in the browser (:class:`jerimun.views.view3d.ArmView`: the kernel sends
  a few hundred bytes a change, the browser draws the validator's capsules; orbit, zoom and
  pan with the mouse).  ``view="matplotlib"`` keeps the ipympl plot (only the artists' data
  change, then ``draw_idle``), ``view="inline"`` a PNG picture redrawn on each change (for
  exported notebooks and PDFs);
- a connection box (port list, connect/disconnect, status, what the arm reports);
  every valid pose goes out with ``link.stream(q)``, which keeps only the newest;
- presets (rest, reach, pick) and :meth:`ArmPanel.set_joints` / :meth:`ArmPanel.set_target`
  for lessons and tests.

>>> panel = ArmPanel(link=False)        # no link: the plot and the validator only
>>> bool(panel.set_joints([20, 10, -20, 10, 30]))
True
>>> [round(v) for v in panel.commanded]
[20, 10, -20, 10, 30]

This module imports ipywidgets and matplotlib; ``import jerimun`` does not import it.
"""

from __future__ import annotations

import html
import math
import threading
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

import ipywidgets as W
import numpy as np
from matplotlib.figure import Figure
from traitlets import CInt

from jerimun.arm.kinematics import as_point, as_pose
from jerimun.errors import ArmFault, InvalidInput, JerimunError, LinkError, NotConfirmed, Rejected
from jerimun.i18n import gettext, translate
from jerimun.views.plot import ArmPlot

__all__ = ["ArmPanel", "PRESETS", "port_choices"]

JOINT_LABELS = ("θ1 base", "θ2 shoulder", "θ3 elbow", "θ4 wrist", "θ5 gripper")
# Used only when the arm carries no calibration with joint limits (degrees).
FALLBACK_LIMITS = ((-90.0, 90.0), (-90.0, 90.0), (-90.0, 90.0), (-90.0, 90.0), (0.0, 90.0))
# The reach of the XYZ sliders, mm.
XYZ_RANGE = ((-300.0, 425.0), (-425.0, 425.0), (0.0, 420.0))

# Named poses, degrees: the rest pose, reaching out, and bending down to pick from the bench.
PRESETS: dict[str, tuple[float, ...]] = {
    "rest": (0.0, 0.0, 0.0, 0.0, 0.0),
    "reach": (0.0, 15.0, -30.0, 15.0, 60.0),  # far out, yet within the 5.1 kgf·cm holding limit
    "pick": (25.0, 35.0, 25.0, -60.0, 10.0),
}

GREEN, RED, GREY = "#2ca02c", "#d62728", "#7f7f7f"
VIEWS = ("auto", "browser", "matplotlib", "ipympl", "inline")


def _joint_limits(arm: Any) -> tuple[tuple[float, float], ...]:
    """(lo, hi) in degrees per joint, from the arm's calibration (its servo limits mapped back).

    >>> from jerimun import Arm
    >>> _joint_limits(Arm())[2]          # the default calibration's elbow range
    (-80.0, 60.0)
    """
    try:
        cal = arm.calibration
        lo = np.asarray(cal.joint_min_deg, dtype=float).ravel()
        hi = np.asarray(cal.joint_max_deg, dtype=float).ravel()
    except Exception:  # an arm object without a calibration: the sliders use the fallback
        return FALLBACK_LIMITS
    if lo.size < 5 or hi.size < 5 or not np.all(hi[:5] > lo[:5]):
        return FALLBACK_LIMITS
    return tuple((float(a), float(b)) for a, b in zip(lo[:5], hi[:5], strict=True))


def _arm_name(name: str | None) -> str | None:
    """The panel's arm name: ``name``, else ``$JERIMUN_ARM_NAME`` (set by ``jerimun lab
    --name``), else None (any arm); checked by the protocol's rule."""
    import os

    from jerimun.link.protocol import check_name

    name = name if name is not None else (os.environ.get("JERIMUN_ARM_NAME") or None)
    return check_name(name) if name is not None else None


def port_choices() -> list[str]:
    """``"sim://"`` first, then the serial ports that may lead to the arm (Bluetooth first).

    >>> port_choices()[0]
    'sim://'
    """
    try:
        from jerimun.link.ports import candidates

        found = [c.device for c in candidates()]
    except Exception:  # no pyserial, or the OS refused to list ports: the simulator still works
        found = []
    return ["sim://"] + [p for p in found if p != "sim://"]


def _state_angles(state: Any) -> np.ndarray | None:
    """The joint angles (degrees) in whatever ``link.state()`` returned, or None."""
    for name in ("pose", "q", "joints", "angles"):
        value = state.get(name) if isinstance(state, dict) else getattr(state, name, None)
        if value is not None:
            a = np.asarray(value, dtype=float).ravel()
            if a.size >= 5 and np.all(np.isfinite(a[:5])):
                return a[:5]
    try:
        a = np.asarray(state, dtype=float).ravel()
    except (TypeError, ValueError):
        return None
    return a[:5] if a.size >= 5 else None


def _heard(link: Any) -> Any:
    """What the link last heard from the arm, without asking it again when the link can say."""
    try:
        return link.state(refresh=False)
    except TypeError:  # a link whose state() takes no arguments
        return link.state()


def _fmt_q(q: Sequence[float]) -> str:
    return ", ".join(f"{v:.1f}" for v in q)


class PanelSlider(W.IntSlider):
    """An ``IntSlider`` whose moves from the browser are not echoed back.

    ipywidgets 8 answers every value a browser sends with an ``echo_update`` message (so
    that a second view of the same widget follows); in a drag that is one message more per
    step, on the kernel's output channel and in the browser, behind the one that matters
    (the pose and its verdict).  A value set from Python is still sent as usual, and the
    browser's own view already shows what it sent.  The cost: a second browser tab showing
    the same panel does not follow a drag in the first one.

    >>> s = PanelSlider(value=5, min=-10, max=10)
    >>> s.set_state({"value": 30}); s.value        # the bounds still hold
    10
    >>> s.trait_metadata("value", "echo_update")
    False
    """

    value = CInt(0, help="Int value").tag(sync=True, echo_update=False)


class _Watcher(threading.Thread):
    """Polls ``link.state()`` a few times a second and hands changes to ``on_state``."""

    def __init__(self, link: Any, on_state: Callable[[Any], None], on_error: Callable, period=0.2):
        super().__init__(name="jerimun-panel-watcher", daemon=True)
        self.link, self.on_state, self.on_error, self.period = link, on_state, on_error, period
        self.halt = threading.Event()

    def run(self) -> None:
        while not self.halt.wait(self.period):
            try:
                state = _heard(self.link)
            except Exception as exc:  # the panel shows it; the watcher stops
                if not self.halt.is_set():
                    self.on_error(exc)
                return
            if not self.halt.is_set():
                self.on_state(state)


class ArmPanel:
    """Sliders, a validity light, the live 3D arm and a connection box in one widget.

    ``arm``: a :class:`jerimun.Arm` (the paper's geometry and default calibration when None).
    ``link``: None connects to the simulated arm ``"sim://"``; a string is a port or URL
    to connect to (``"/dev/rfcomm0"``, ``"COM5"``, any pyserial URL); an open link is used
    as it is; ``False`` means none (plot only).  ``view``: ``"auto"`` (the browser view
    when anywidget is installed, else ipympl, else inline), ``"browser"``, ``"matplotlib"``
    (ipympl's live plot; ``"ipympl"`` is the same), or ``"inline"`` (a PNG each change).
    ``confirm_enable``: an arm that is off is enabled in two steps (:meth:`offer_enable`
    shows the pose it will drive to and a "Confirm: drive to …" button, which calls
    :meth:`enable`); None (default) asks for a real arm and enables ``sim://`` at once.

    Attributes for lessons and tests: ``q`` (the pose shown), ``commanded`` (the last valid
    pose, the one sent), ``result`` (the validator's answer for ``q``), ``link``, ``plot``
    (the :class:`~jerimun.views.view3d.ArmView`, or the :class:`~jerimun.views.plot.ArmPlot` of the
    matplotlib views), ``joint_sliders``, ``xyz_sliders``, ``light``,
    ``status``, ``reported`` (the arm's last reported angles, or None), ``widget``.
    """

    def __init__(
        self,
        arm: Any = None,
        link: Any = None,
        *,
        view: str = "auto",
        workspace: bool = False,
        figsize: tuple[float, float] = (5.4, 4.4),
        poll: float = 0.2,
        name: str | None = None,
        confirm_enable: bool | None = None,
    ) -> None:
        # the arm's name (docs/protocol.md 3.1): a real port answering with another is refused;
        # default $JERIMUN_ARM_NAME, which `jerimun lab --name arm-3` sets
        self.arm_name = _arm_name(name)
        if arm is None:
            from jerimun.arm.model import Arm

            arm = Arm()
        if view not in VIEWS:
            raise InvalidInput(f"view must be one of {', '.join(map(repr, VIEWS))}; got {view!r}")
        self.arm = arm
        self.poll = float(poll)
        self.confirm_enable = confirm_enable
        self._offered: tuple[float, ...] | None = None  # the ENABLE pose the user was shown
        self.limits = _joint_limits(arm)
        self._quiet = False
        self._lock = threading.RLock()
        self.link: Any = None
        self._watcher: _Watcher | None = None
        self.reported: np.ndarray | None = None
        self.sent = 0

        self._build_plot(view, workspace, figsize)
        self._build_controls()
        self.q = np.zeros(5)
        self.target = np.array(self.arm.fk(self.q)[:3, 3], dtype=float)
        self.commanded: np.ndarray | None = None
        self.result: Any = None
        self._apply(self._slider_q())

        if link is None:
            self.connect("sim://")
        elif isinstance(link, str):
            self.connect(link)
        elif link is not False:
            self._attach(link, str(getattr(link, "url", "") or type(link).__name__))

    # ---- building ----------------------------------------------------------------------
    def _build_plot(self, view: str, workspace: bool, figsize: tuple[float, float]) -> None:
        if view in ("auto", "browser"):
            try:
                from jerimun.views.view3d import ArmView
            except ImportError:
                if view == "browser":
                    raise
            else:
                self.view = "browser"
                self.plot: Any = ArmView(
                    self.arm, height=int(figsize[1] * 100), gripper_range=self.limits[4]
                )
                if workspace:
                    self.plot.show_workspace()
                self.figure_widget: W.Widget = self.plot
                self.figure_widget.layout.width = f"{int(figsize[0] * 100)}px"
                self.figure_widget.add_class("jerimun-plot")
                self.plot.target_draggable = True  # in XYZ mode the mouse drags the target
                self.plot.on_target(self._on_dragged_target)
                return
        canvas = None
        if view in ("auto", "ipympl", "matplotlib"):
            try:
                from ipympl.backend_nbagg import Canvas, FigureManager
            except ImportError:
                if view in ("ipympl", "matplotlib"):
                    raise
            else:
                fig = Figure(figsize=figsize, dpi=100)
                canvas = Canvas(fig)
                with warnings.catch_warnings():  # ipympl's own Toolbar trips a traitlets warning
                    warnings.filterwarnings(
                        "ignore", "Passing unrecognized arguments", DeprecationWarning
                    )
                    FigureManager(canvas, 0)
                canvas.header_visible = False
                canvas.footer_visible = False
                canvas.toolbar_visible = False
                canvas.resizable = False
        if canvas is not None:
            self.view = "ipympl"
            self.plot = ArmPlot(
                self.arm, figure=canvas.figure, workspace=workspace, gripper_range=self.limits[4]
            )
            self.figure_widget = canvas
        else:
            self.view = "inline"
            self.plot = ArmPlot(
                self.arm, figsize=figsize, workspace=workspace, gripper_range=self.limits[4]
            )
            self.figure_widget = W.Image(format="png", value=self.plot.png())
        self.figure_widget.add_class("jerimun-plot")

    def _build_controls(self) -> None:
        style = {"description_width": "92px"}

        def wide() -> W.Layout:  # one Layout per slider: changing one must not change the rest
            return W.Layout(width="370px")

        # Integer sliders (1 deg, 1 mm steps): the browser's FloatSlider sends back any value
        # that its percent arithmetic cannot reproduce exactly (25 -> 24.999999999999986),
        # late and stale, as if the user had moved it.  The kernel keeps the exact pose.
        self.joint_sliders = [
            PanelSlider(
                value=int(np.clip(0, math.ceil(lo), math.floor(hi))),
                min=math.ceil(lo),
                max=math.floor(hi),
                step=1,
                description=gettext(label),
                continuous_update=True,
                style=style,
                layout=wide(),
            )
            for label, (lo, hi) in zip(JOINT_LABELS, self.limits, strict=False)
        ]
        rest = self.arm.fk(np.zeros(5))[:3, 3]
        self.xyz_sliders = [
            PanelSlider(
                value=int(round(rest[i])),
                min=int(lo),
                max=int(hi),
                step=1,
                description=f"{n} (mm)",
                continuous_update=True,
                style=style,
                layout=wide(),
            )
            for i, (n, (lo, hi)) in enumerate(zip("xyz", XYZ_RANGE, strict=True))
        ]
        self.elbow = W.ToggleButtons(  # labels in the student's language, values the API's
            options=[(gettext("up"), "up"), (gettext("down"), "down")],
            value="up",
            description=gettext("elbow"),
            style={"description_width": "92px", "button_width": "60px"},
        )
        self.mode = W.ToggleButtons(
            options=[(gettext("joints"), "joints"), ("xyz", "xyz")],
            value="joints",
            style={"button_width": "80px"},
            tooltips=[
                gettext("five joint angles, degrees"),
                gettext("a tool point in mm, solved by IK (a4 level)"),
            ],
        )
        for s in self.joint_sliders:
            s.observe(self._on_joint, names="value")
        for s in self.xyz_sliders:
            s.observe(self._on_xyz, names="value")
        self.elbow.observe(self._on_xyz, names="value")
        self.mode.observe(self._on_mode, names="value")

        self.light = W.HTML(layout=W.Layout(width="370px", min_height="44px"))
        self.light.add_class("jerimun-light")
        self.preset_buttons = []
        for name in PRESETS:
            b = W.Button(
                description=gettext(name),
                layout=W.Layout(width="80px"),
                tooltip=translate(f"the {gettext(name)} pose: {_fmt_q(PRESETS[name])} deg"),
            )
            b.on_click(lambda _b, n=name: self.preset(n))
            self.preset_buttons.append(b)

        self.ports = W.Combobox(
            options=port_choices(),
            value="sim://",
            placeholder=gettext("port or URL"),
            description=gettext("port"),
            ensure_option=False,
            style={"description_width": "40px"},
            layout=W.Layout(width="200px"),
        )
        self.refresh_button = W.Button(
            icon="refresh", tooltip=gettext("list the ports again"), layout=W.Layout(width="36px")
        )
        self.refresh_button.on_click(lambda _b: self.refresh_ports())
        self.connect_button = W.Button(
            description=gettext("connect"), layout=W.Layout(width="96px")
        )
        self.connect_button.on_click(self._on_connect_click)
        self.status = W.HTML(value=self._status_html(GREY, "not connected"))
        self.status.add_class("jerimun-status")
        self.report = W.HTML(value="")
        self.report.add_class("jerimun-report")
        # Enable in two steps (a real arm): the first click says where the arm will drive to.
        self.enable_button = W.Button(
            description=gettext("enable…"), layout=W.Layout(width="96px")
        )
        self.enable_button.on_click(lambda _b: self.offer_enable())
        self.confirm_button = W.Button(button_style="warning", layout=W.Layout(width="auto"))
        self.confirm_button.on_click(lambda _b: self.enable())
        self.confirm_button.layout.display = "none"
        self.enable_note = W.HTML(value="")
        self.enable_note.add_class("jerimun-enable-note")
        self.enable_box = W.VBox(
            [W.HBox([self.enable_button, self.confirm_button]), self.enable_note]
        )
        self.enable_box.layout.display = "none"
        from jerimun.views.panel_recording import RecordButton  # hook: the record button

        self.recorder = RecordButton(self)

        # The joint sliders stay on screen (in XYZ mode, disabled, they show what IK chose).
        # The x, y, z sliders show only in XYZ mode, and get values only while shown: a slider
        # changed while hidden (display:none, no width) is sent back stale by the browser.
        self.joint_box = W.VBox(self.joint_sliders)
        self.xyz_box = W.VBox([*self.xyz_sliders, self.elbow])
        if self.view == "browser":
            self.plot.follow(self.joint_sliders)
        self._enable_mode("joints")
        connection = W.VBox(
            [
                W.HBox([self.ports, self.refresh_button, self.connect_button]),
                self.status,
                self.report,
                self.enable_box,
                self.recorder.widget,
            ],
            layout=W.Layout(border="1px solid #ddd", padding="4px", margin="6px 0 0 0"),
        )
        controls = W.VBox(
            [
                self.mode,
                self.joint_box,
                self.xyz_box,
                self.light,
                W.HBox(self.preset_buttons),
                connection,
            ],
            layout=W.Layout(width="390px"),
        )
        controls.layout.flex = "0 0 auto"
        self.figure_widget.layout.flex = "0 0 auto"
        self.widget = W.HBox([self.figure_widget, controls], layout=W.Layout(flex_flow="row wrap"))
        self.widget.add_class("jerimun-panel")

    def _enable_mode(self, mode: str) -> None:
        xyz = mode == "xyz"
        for s in self.joint_sliders[:4]:
            s.disabled = xyz
        if self.view == "browser":  # joint mode: the browser draws a slider's pose at once
            self.plot.predict = not xyz
        self.xyz_box.layout.display = None if xyz else "none"

    # ---- display -------------------------------------------------------------------------
    def _repr_mimebundle_(self, **kwargs: Any) -> Any:
        return self.widget._repr_mimebundle_(**kwargs)

    def __repr__(self) -> str:
        link = getattr(self.link, "url", None) or ("none" if self.link is None else "open")
        return f"ArmPanel(view={self.view!r}, link={link!r}, q=[{_fmt_q(self.q)}])"

    # ---- the pose ------------------------------------------------------------------------
    @contextmanager
    def _silently(self) -> Iterator[None]:
        was, self._quiet = self._quiet, True
        try:
            yield
        finally:
            self._quiet = was

    def _slider_q(self) -> np.ndarray:
        return np.array([s.value for s in self.joint_sliders], dtype=float)

    @staticmethod
    def _show(sliders: Sequence[W.IntSlider], values: Sequence[float]) -> None:
        """Show values on the integer sliders, rounded; the kernel keeps the exact pose
        (``q``, ``target``), so what is sent is never the rounded display."""
        for s, v in zip(sliders, values, strict=True):
            s.value = min(s.max, max(s.min, round(float(v))))

    def _set_sliders(self, q: Sequence[float]) -> None:
        with self._silently():
            self._show(self.joint_sliders, q)

    def _on_joint(self, change: Any) -> None:
        if self._quiet:
            return
        i = self.joint_sliders.index(change["owner"])
        if self.mode.value == "xyz":
            # θ1..θ4 only show what IK chose; the gripper slider still works
            if i == 4:
                self._solve(gripper=float(change["new"]))
            return
        q = self.q.copy()  # the other joints keep their exact angles
        q[i] = float(change["new"])
        self._apply(q)

    def _on_xyz(self, change: Any) -> None:
        if self._quiet or self.mode.value != "xyz":
            return  # in joint mode the x, y, z sliders only show where the tool is
        if change["owner"] in self.xyz_sliders:
            self.target[self.xyz_sliders.index(change["owner"])] = float(change["new"])
        self._solve()

    def _on_mode(self, change: Any) -> None:
        xyz = change["new"] == "xyz"
        self._enable_mode(change["new"])
        if xyz:
            self.target = np.array(self.arm.fk(self.q)[:3, 3], dtype=float)
            with self._silently():
                self._show(self.xyz_sliders, self.target)
                self.plot.show_target(self.target)
        else:
            with self._silently():
                self.plot.show_target(None)
        self._redraw()

    def _solve(self, gripper: float | None = None) -> Any:
        p = self.target.copy()
        with self._silently():
            self.plot.show_target(p)
        try:
            try:  # the validator's choice among every branch with this elbow, nearest the pose
                q = self.arm.ik(p, self.elbow.value, valid_only=True, near=self.q)
            except Rejected:  # none is valid: show the paper's branch, red, with its reasons
                q = self.arm.ik(p, elbow=self.elbow.value)
            q = np.asarray(q, dtype=float)
        except (JerimunError, ValueError) as exc:
            self.result = None
            self.light.value = self._light_html(RED, "unreachable — not sent", [str(exc)])
            self._redraw()
            return None
        q[4] = self.q[4] if gripper is None else gripper
        self._set_sliders(q)
        return self._apply(q)

    def _apply(self, q: np.ndarray) -> Any:
        """The slider callback: check, draw (red when refused), send only a valid pose."""
        with self._lock:
            result = self.arm.check(q, reasons=True)
            ok = bool(result)
            self.q, self.result = q, result
            self._draw(q, result)
            if ok and self.link is None:
                self.light.value = self._light_html(GREEN, "valid")
                self.commanded = q.copy()
            elif ok:
                before = self.light.value
                if self._send(q):
                    self.light.value = self._light_html(GREEN, "valid — sent")
                    self.commanded = q.copy()
                elif self.light.value == before:  # _send said why on the status line only
                    self.light.value = self._light_html(
                        GREY, "valid — not sent (see the link's status below)"
                    )
            else:
                reasons = list(getattr(result, "reasons", ()) or ())
                kept = (
                    ""
                    if self.commanded is None
                    else translate(f"; the arm keeps [{_fmt_q(self.commanded)}]")
                )
                self.light.value = self._light_html(RED, f"refused — not sent{kept}", reasons)
            return result

    def _draw(self, q: np.ndarray, result: Any) -> None:
        """Draw ``q`` as the validator judged it (red with its reasons when refused)."""
        if self.view == "browser":  # one message of a few hundred bytes; the browser draws
            self.plot.update(q, ok=bool(result), reasons=getattr(result, "reasons", ()) or ())
        else:
            self.plot.update(q, ok=bool(result), redraw=False)
            self._redraw()

    def _redraw(self) -> None:
        if self.view == "browser":
            return  # the browser draws each pose as it arrives
        if self.view == "ipympl":
            self.plot.redraw()  # draw_idle: the browser asks for the picture when it can
        else:
            self.figure_widget.value = self.plot.png()

    def _on_dragged_target(self, xyz: list[float]) -> None:
        """The browser view's target was dragged: aim there (XYZ mode), within the sliders."""
        if self._quiet or self.mode.value != "xyz":
            return
        p = [min(s.max, max(s.min, float(v))) for s, v in zip(self.xyz_sliders, xyz, strict=True)]
        self.target = np.array(p, dtype=float)
        with self._silently():
            self._show(self.xyz_sliders, p)
        self._solve()

    def _send(self, q: np.ndarray) -> bool:
        """Stream ``q`` (newest wins). The link checks the motion from its previous target too."""
        try:
            self.link.stream([float(v) for v in q])
        except Rejected as exc:  # the way there is refused (the end pose passed our check)
            reasons = list(exc.reasons) or [str(exc)]
            self.light.value = self._light_html(
                RED, "the link refused the motion — not sent", reasons
            )
            if self.view == "browser":
                self.plot.update(q, ok=False, reasons=reasons)
            else:
                self.plot.update(q, ok=False)
            return False
        except ArmFault as exc:  # the arm refused an earlier target; the link is still up
            self.status.value = self._status_html(RED, f"the arm said: {exc}")
            return False
        except (LinkError, OSError) as exc:
            self._lost(exc)
            return False
        self.sent += 1
        return True

    # ---- the public calls ------------------------------------------------------------------
    def set_joints(self, q: Sequence[float]) -> Any:
        """Show (and, if valid, send) pose ``q``: 5 angles in degrees. Returns the check result.

        Switches to joint mode.  Angles outside a slider's range raise
        :class:`~jerimun.errors.InvalidInput` (no silent clamp).
        """
        qa = np.array(as_pose(q))  # text, NaN or a wrong length refused by name
        for s, v, label in zip(self.joint_sliders, qa, JOINT_LABELS, strict=True):
            if not s.min <= v <= s.max:
                raise InvalidInput(
                    f"{label} = {v:g} deg is outside its range [{s.min:g}, {s.max:g}]"
                )
        with self._silently():
            self.mode.value = "joints"
        self._on_mode({"new": "joints"})
        self._set_sliders(qa)
        return self._apply(qa)

    def set_target(self, xyz: Sequence[float], elbow: str | None = None) -> Any:
        """Aim the tool at ``xyz`` (mm) through IK (XYZ mode). Returns the check result,
        or None when the point is out of reach (the light says so; nothing is sent)."""
        p = np.array(as_point(xyz, "xyz"))
        for s, v, n in zip(self.xyz_sliders, p, "xyz", strict=True):
            if not s.min <= v <= s.max:
                raise InvalidInput(
                    f"{n} = {v:g} mm is outside the slider's range [{s.min:g}, {s.max:g}]"
                )
        with self._silently():
            if elbow is not None:
                if elbow not in ("up", "down"):
                    raise InvalidInput(f"elbow must be 'up' or 'down'; got {elbow!r}")
                self.elbow.value = elbow
            if self.mode.value != "xyz":
                self.mode.value = "xyz"
                self._on_mode({"new": "xyz"})
            self.target = p.copy()
            self._show(self.xyz_sliders, p)
        return self._solve()

    def preset(self, name: str) -> Any:
        """Go to a named pose: ``"rest"``, ``"reach"`` or ``"pick"`` (see :data:`PRESETS`)."""
        if name not in PRESETS:
            raise InvalidInput(f"no preset {name!r}; the presets are {', '.join(PRESETS)}")
        return self.set_joints(PRESETS[name])

    # ---- the link --------------------------------------------------------------------------
    def refresh_ports(self) -> list[str]:
        """List the ports again (after pairing the HC-05, for example)."""
        self.ports.options = port_choices()
        return list(self.ports.options)

    def connect(self, url: str = "sim://") -> bool:
        """Open the link to ``url`` (shown in the status; no exception). True when connected."""
        self.disconnect()
        self.ports.value = url
        self.status.value = self._status_html(GREY, f"connecting to {url} …")
        try:
            import jerimun

            # validate with this arm's geometry; refuse another arm than the one named (the
            # simulator moves nobody's arm: it needs no name)
            name = None if url.startswith("sim://") else self.arm_name
            link = jerimun.connect(url, arm=self.arm, name=name)
        except Exception as exc:
            self.status.value = self._status_html(RED, f"could not connect to {url}: {exc}")
            return False
        self._attach(link, url)
        return True

    def _attach(self, link: Any, url: str) -> None:
        self.link = link
        self.url = url
        self.connect_button.description = gettext("disconnect")
        self.status.value = self._status_html(GREEN, f"connected to {url}")
        # Start from where the arm is, so the first nudge does not throw it across the bench.
        try:
            state = _heard(link)
            if getattr(state, "state", None) == "OFF" and hasattr(link, "enable"):
                confirm = self.confirm_enable
                if confirm is None:  # the simulator starts at once; a real arm asks first
                    confirm = not url.startswith("sim://")
                if confirm:
                    self.offer_enable()
                else:
                    self.status.value = self._status_html(GREY, f"{url}: soft start …")
                    link.enable(wait=True)  # the arm's soft start at the pose it kept
                    state = _heard(link)
                    self.status.value = self._status_html(GREEN, f"connected to {url}")
        except (LinkError, OSError) as exc:
            self._lost(exc)
            return
        except Exception:
            state = None
        self._start_from(state)
        if self.poll > 0 and hasattr(link, "state"):
            self._watcher = _Watcher(link, self._on_state, self._lost, self.poll)
            self._watcher.start()

    def _start_from(self, state: Any) -> None:
        """Show the pose the arm reports (sliders, view), or send the last valid one."""
        q = None if state is None else _state_angles(state)
        if q is not None and all(
            s.min <= v <= s.max for s, v in zip(self.joint_sliders, q, strict=True)
        ):
            self.reported = q
            self._set_sliders(q)
            self.q = q
            result = self.arm.check(q, reasons=True)
            self.result = result
            self._draw(q, result)
            if result:
                self.commanded = q.copy()
            self._show_report(q)
        elif self.commanded is not None and self.link is not None:
            self._send(self.commanded)

    # ---- enable in two steps -----------------------------------------------------------------
    def enable_target(self) -> np.ndarray | None:
        """The pose (deg) the arm will drive to when enabled: the one it reports keeping (from
        OFF the soft start holds the pose kept in EEPROM), or None if it reports none."""
        if self.link is None:
            return None
        self._offered = None
        try:
            preview = getattr(self.link, "enable_preview", None)
            if preview is not None:  # the link knows: the kept pose, or home if it is refused
                target = preview().target
                self._offered = tuple(target)
                return np.array(target, dtype=float)
            return _state_angles(_heard(self.link))
        except (LinkError, OSError) as exc:
            self._lost(exc)
            return None

    def offer_enable(self) -> np.ndarray | None:
        """Step one: say where the arm will drive to and show "Confirm: drive to …"."""
        self.enable_box.layout.display = None
        q = self.enable_target()
        if self.link is None:
            return None
        where = translate("the pose it reports") if q is None else translate(f"[{_fmt_q(q)}] deg")
        note = html.escape(translate(
            f"The arm is off (servos not driven). On enable it drives to {where}, one joint at "
            "a time: is that pose clear?"
        ))  # fmt: skip
        pose = f"<b class='jerimun-enable-pose'>{html.escape(where)}</b>"
        self.enable_note.value = (
            f"<span style='color:#555'>{note.replace(html.escape(where), pose, 1)}</span>"
        )
        self.confirm_button.description = translate(f"Confirm: drive to {where}")
        self.confirm_button.layout.display = None
        return q

    def enable(self) -> bool:
        """Step two: drive the servos (``link.enable()``) and start from the arm's pose.
        True when the arm is on.  The one place that calls ``link.enable``."""
        link = self.link
        if link is None:
            return False
        url = str(getattr(self, "url", ""))
        self.status.value = self._status_html(GREY, f"{url}: soft start …")
        try:
            offered = getattr(self, "_offered", None)
            if offered is not None:  # the pose the user confirmed, or nothing is sent
                link.enable(wait=True, confirm=offered)
            else:
                link.enable(wait=True)
            state = _heard(link)
        except NotConfirmed as exc:  # the arm's pose changed since the offer: offer again
            self.status.value = self._status_html(RED, f"enable: {exc}")
            self.offer_enable()
            return False
        except ArmFault as exc:  # the arm refused (busy, e-stop): say so, stay offered
            self.status.value = self._status_html(RED, f"enable: {exc}")
            return False
        except (LinkError, OSError) as exc:
            self._lost(exc)
            return False
        self.enable_box.layout.display = "none"
        self.confirm_button.layout.display = "none"
        self.enable_note.value = ""
        self.status.value = self._status_html(GREEN, f"connected to {url}")
        self._start_from(state)
        return True

    def disconnect(self) -> None:
        """Close the link (the plot and sliders keep working)."""
        watcher, self._watcher = self._watcher, None
        if watcher is not None:
            watcher.halt.set()
        self.recorder.stop()  # write the recording before its link closes
        link, self.link = self.link, None
        if link is not None:
            try:
                link.close()
            except Exception:
                pass
            if watcher is not None:
                watcher.join(timeout=2.0)
            self.status.value = self._status_html(GREY, "disconnected")
        self.connect_button.description = gettext("connect")
        self.enable_box.layout.display = "none"

    close = disconnect

    def _on_connect_click(self, _b: Any) -> None:
        if self.link is not None:
            self.disconnect()
        else:
            self.connect((self.ports.value or "sim://").strip())

    def _on_state(self, state: Any) -> None:
        q = _state_angles(state)
        if q is None:
            return
        if self.reported is None or not np.allclose(q, self.reported, atol=0.05):
            self.reported = q
            self._show_report(q)

    def _show_report(self, q: np.ndarray) -> None:
        said, deg = html.escape(gettext("arm reports")), html.escape(gettext("deg"))
        self.report.value = (
            f"<span style='color:#555'>{said}: <b class='jerimun-reported'>[{_fmt_q(q)}]</b>"
            f" {deg}</span>"
        )

    def _lost(self, exc: BaseException) -> None:
        self.status.value = self._status_html(RED, f"link lost: {exc}")
        self.enable_box.layout.display = "none"
        self._watcher = None
        link, self.link = self.link, None
        self.connect_button.description = gettext("connect")
        if link is not None:
            try:
                link.close()
            except Exception:
                pass

    def wait_reported(self, q: Sequence[float], timeout: float = 3.0, atol: float = 0.15) -> bool:
        """Wait until the arm reports pose ``q`` (deg): True if it did within ``timeout`` s."""
        want = np.asarray(q, dtype=float)
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if self.link is not None:
                try:
                    got = _state_angles(self.link.state())
                except Exception:
                    got = None
                if got is not None and np.allclose(got, want, atol=atol):
                    self._on_state(got)
                    return True
            time.sleep(0.02)
        return False

    # ---- html bits -------------------------------------------------------------------------
    @staticmethod
    def _status_html(color: str, text: str) -> str:
        """The status line: ``text`` (plain, English) in the student's language, escaped."""
        return f"<span style='color:{color}'>●</span> {html.escape(translate(text))}"

    @staticmethod
    def _light_html(color: str, headline: str, reasons: Sequence[str] = ()) -> str:
        """The light: ``headline`` (English) in the student's language, then the reasons (the
        validator's, already in it)."""
        headline = translate(headline)
        items = "".join(f"<li>{html.escape(str(r))}</li>" for r in reasons)
        body = (
            f"<ul style='margin:2px 0 0 18px;padding:0;color:{color}'>{items}</ul>" if items else ""
        )
        return (
            f"<div class='jerimun-light-{'ok' if color == GREEN else 'bad'}' "
            "style='line-height:1.3'>"
            f"<span style='color:{color};font-size:20px;vertical-align:middle'>●</span> "
            f"<b style='color:{color}'>{html.escape(headline)}</b>{body}</div>"
        )
