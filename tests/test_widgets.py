"""ArmPanel: what the sliders draw, what they send, and what never reaches the arm.

Most tests use a recording stand-in link (so "nothing was sent" is checked exactly); the
ones marked "sim" drive the real simulated arm through ``jerimun.connect("sim://")``.
Also here: ``jerimun lab`` and the start-here notebook (run under nbval, committed stripped).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import ipywidgets as W
import numpy as np
import pytest

from jerimun import Arm, ArmFault, InvalidInput, LinkLost, Rejected
from jerimun.plot import ArmPlot
from jerimun.widgets import PRESETS, ArmPanel, port_choices

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOK = ROOT / "notebooks" / "00-start-here.ipynb"
VALID = [20.0, 10.0, -20.0, 10.0, 30.0]
INTO_THE_BENCH = [0.0, 80.0, 60.0, -40.0, 0.0]


class RecordingLink:
    """Stands in for a Link: records every streamed pose; can be told to fail."""

    url = "test://"

    def __init__(self, pose=(0.0,) * 5, fail: Exception | None = None):
        self.streamed: list[list[float]] = []
        self.pose = tuple(pose)
        self.fail = fail
        self.closed = False

    def stream(self, q):
        if self.fail is not None:
            raise self.fail
        self.streamed.append([float(v) for v in q])
        self.pose = tuple(q)

    def state(self, refresh=True):
        return {"pose": self.pose}

    def close(self):
        self.closed = True


@pytest.fixture(params=["browser", "matplotlib"])
def rec(request):
    link = RecordingLink()
    panel = ArmPanel(link=link, poll=0, view=request.param)
    assert panel.view == ("browser" if request.param == "browser" else "ipympl")
    yield panel, link
    panel.close()


def drawn(panel):
    """(valid?, tool point mm, reasons) as the panel's view has drawn it, for every view: the
    browser view's from the state it sends (rounded to 0.01 mm), ipympl's from the artists."""
    if panel.view == "browser":
        s = panel.plot.pose
        return s["ok"], np.reshape(s["p"], (5, 3))[4], tuple(s["reasons"])
    assert panel.plot.color == (ArmPlot.VALID_COLOR if panel.plot.ok else ArmPlot.INVALID_COLOR)
    return panel.plot.ok, panel.plot.tool, ()


def assert_drawn(panel, q, ok):
    got_ok, tool, reasons = drawn(panel)
    assert got_ok is ok
    np.testing.assert_allclose(tool, Arm().fk(q)[:3, 3], atol=0.006)
    if panel.view == "browser":  # the reasons travel with the pose; none for a valid one
        assert list(reasons) == list(Arm().check(q, reasons=True).reasons)


def test_five_joint_sliders_take_their_ranges_from_the_calibration():
    panel = ArmPanel(link=False)
    cal = Arm().calibration
    assert len(panel.joint_sliders) == 5
    assert [s.min for s in panel.joint_sliders] == list(cal.joint_min_deg)
    assert [s.max for s in panel.joint_sliders] == list(cal.joint_max_deg)
    assert "gripper" in panel.joint_sliders[4].description


def test_a_valid_pose_is_drawn_blue_and_streamed(rec):
    panel, link = rec
    result = panel.set_joints(VALID)
    assert result and link.streamed[-1] == VALID
    np.testing.assert_allclose(panel.commanded, VALID)
    assert "jerimun-light-ok" in panel.light.value
    assert_drawn(panel, VALID, True)


def test_a_refused_pose_is_red_with_reasons_never_sent_and_the_last_valid_stays(rec):
    panel, link = rec
    panel.set_joints(VALID)
    sent = len(link.streamed)
    result = panel.set_joints(INTO_THE_BENCH)
    assert not result
    assert len(link.streamed) == sent  # nothing reached the arm
    np.testing.assert_allclose(panel.commanded, VALID)
    assert "jerimun-light-bad" in panel.light.value
    reasons = Arm().check(INTO_THE_BENCH, reasons=True).reasons
    assert reasons and all(r in panel.light.value for r in reasons)
    assert_drawn(panel, INTO_THE_BENCH, False)


def test_moving_a_slider_as_the_browser_does_checks_draws_and_sends(rec):
    panel, link = rec
    panel.joint_sliders[0].value = 15.0  # what a key press in the browser does
    assert link.streamed[-1][0] == 15.0
    assert_drawn(panel, panel.q, True)
    panel.joint_sliders[1].value = 80.0
    panel.joint_sliders[2].value = 60.0  # now into the bench: red, and not sent
    assert_drawn(panel, panel.q, False)
    assert link.streamed[-1][2] != 60.0


def test_xyz_mode_solves_ik_for_the_point_and_the_elbow(rec):
    panel, link = rec
    p = [250.0, 60.0, 150.0]
    up = panel.set_target(p)
    q_up = panel.q.copy()
    assert up and panel.mode.value == "xyz"
    np.testing.assert_allclose(Arm().fk(q_up)[:3, 3], p, atol=1e-6)
    np.testing.assert_allclose(link.streamed[-1], q_up)
    panel.set_target(p, elbow="down")
    np.testing.assert_allclose(Arm().fk(panel.q)[:3, 3], p, atol=1e-6)
    assert not np.allclose(panel.q, q_up)  # another branch, same point
    if panel.view == "browser":
        assert panel.plot.target == p
    else:
        assert panel.plot.target.get_visible()
    panel.mode.value = "joints"  # the target goes away in joint mode
    if panel.view == "browser":
        assert panel.plot.target == []
    else:
        assert not panel.plot.target.get_visible()


def test_moving_an_xyz_slider_sends_the_ik_solution(rec):
    panel, link = rec
    panel.set_target([250.0, 0.0, 150.0])
    panel.xyz_sliders[1].value = 40.0
    np.testing.assert_allclose(Arm().fk(link.streamed[-1])[:3, 3], [250, 40, 150], atol=0.05)


def test_in_xyz_mode_the_browsers_rounding_of_the_joint_sliders_is_not_sent(rec):
    panel, link = rec
    panel.set_target([250.0, 60.0, 150.0])
    sent = len(link.streamed)
    panel.joint_sliders[0].value = round(panel.joint_sliders[0].value) + 1.0
    assert len(link.streamed) == sent


def test_sliders_are_integer_sliders_and_the_kernel_keeps_the_exact_pose(rec):
    # The browser's FloatSlider sends back any value its percent arithmetic cannot reproduce
    # (25 -> 24.999999999999986), late and stale, as if the user had moved it: the browser
    # test caught the arm being sent such echoes. Integer sliders round-trip exactly.
    panel, _ = rec
    assert all(isinstance(s, W.IntSlider) for s in panel.joint_sliders + panel.xyz_sliders)
    panel.set_joints([0, 80, 60, -40, 0])  # refused, then a point whose IK angles are not round
    panel.set_target([250.0, 60.3, 150.7])
    np.testing.assert_allclose(Arm().fk(panel.q)[:3, 3], [250.0, 60.3, 150.7], atol=1e-6)
    shown = [s.value for s in panel.joint_sliders]
    np.testing.assert_allclose(shown, np.round(panel.q), atol=0)
    assert not np.allclose(shown, panel.q)  # the display is rounded, the pose is not


def test_a_joint_slider_changes_its_joint_and_keeps_the_others_exact(rec):
    panel, link = rec
    panel.set_target([250.0, 60.0, 150.0])
    exact = panel.q.copy()
    panel.mode.value = "joints"
    panel.joint_sliders[0].value = 20.0
    assert link.streamed[-1][0] == 20.0
    assert link.streamed[-1][1:] == list(exact[1:])


def test_an_unreachable_point_says_so_and_sends_nothing(rec):
    panel, link = rec
    panel.set_joints(VALID)
    sent = len(link.streamed)
    assert panel.set_target([420.0, 0.0, 400.0]) is None
    assert "unreachable" in panel.light.value and "out of reach" in panel.light.value
    assert len(link.streamed) == sent
    np.testing.assert_allclose(panel.commanded, VALID)


@pytest.mark.parametrize("name", list(PRESETS))
def test_every_preset_is_a_valid_pose_and_is_sent(rec, name):
    panel, link = rec
    assert Arm().check(PRESETS[name])
    assert panel.preset(name)
    assert link.streamed[-1] == list(PRESETS[name])


def test_the_presets_differ_and_unknown_names_are_refused(rec):
    panel, _ = rec
    assert len({tuple(v) for v in PRESETS.values()}) == len(PRESETS)
    with pytest.raises(InvalidInput, match="rest"):
        panel.preset("dance")


@pytest.mark.parametrize(
    "q, words",
    [
        ([0, 0, 0], r"shape \(5,\)"),
        ([0, 0, 0, 0, float("nan")], r"q\[4\] is nan"),
        ([0, 0, 75, 0, 0], "elbow"),
    ],
)
def test_set_joints_refuses_bad_input_without_clamping(rec, q, words):
    panel, link = rec
    with pytest.raises(InvalidInput, match=words):
        panel.set_joints(q)
    assert link.streamed == []


def test_set_target_refuses_bad_input(rec):
    panel, _ = rec
    with pytest.raises(InvalidInput, match=r"xyz must be one point \(x, y, z\) in mm, shape \(3,"):
        panel.set_target([1, 2])
    with pytest.raises(InvalidInput, match="elbow"):
        panel.set_target([250, 0, 150], elbow="sideways")


def test_a_motion_the_link_refuses_turns_red_and_keeps_the_last_pose():
    link = RecordingLink()
    panel = ArmPanel(link=link, poll=0)
    panel.set_joints(VALID)
    link.fail = Rejected("refused the stream target", ("forearm sweeps through the bench",))
    panel.set_joints([0, 0, 0, 0, 0])
    assert "forearm sweeps through the bench" in panel.light.value
    np.testing.assert_allclose(panel.commanded, VALID)
    assert panel.link is link  # a refusal is not a lost link


def test_a_lost_link_is_shown_and_dropped():
    link = RecordingLink()
    panel = ArmPanel(link=link, poll=0)
    link.fail = LinkLost("the port went away")
    panel.set_joints(VALID)
    assert panel.link is None and link.closed
    assert "link lost" in panel.status.value and "went away" in panel.status.value
    assert "not sent" in panel.light.value and "— sent" not in panel.light.value
    assert panel.commanded is None or not np.allclose(panel.commanded, VALID)
    panel.set_joints([0, 0, 0, 0, 0])  # the panel goes on working offline
    assert "not sent" not in panel.light.value and "sent" not in panel.light.value


def test_an_arm_fault_leaves_the_pose_valid_but_not_sent():
    link = RecordingLink()
    panel = ArmPanel(link=link, poll=0)
    link.fail = ArmFault("the arm refused S #4: BUSY MOVING", "BUSY", "MOVING")
    panel.set_joints(VALID)
    assert "valid — not sent" in panel.light.value
    assert "BUSY" in panel.status.value


@pytest.mark.parametrize("bad", ["0 0 0 0 0", [0, 0, float("nan"), 0, 0], [1, 2, 3], None])
def test_set_joints_names_bad_input(bad):
    panel = ArmPanel(link=False)
    with pytest.raises(InvalidInput, match="q"):
        panel.set_joints(bad)
    with pytest.raises(InvalidInput, match="xyz"):
        panel.set_target("x")


def test_connecting_to_a_missing_port_reports_and_does_not_raise():
    panel = ArmPanel(link="/dev/no-such-port")
    assert panel.link is None
    assert "could not connect" in panel.status.value and "no-such-port" in panel.status.value
    assert panel.set_joints(VALID)  # still a working plot


def test_the_panel_starts_from_where_the_arm_is():
    link = RecordingLink(pose=(10.0, 5.0, -5.0, 0.0, 20.0))
    panel = ArmPanel(link=link, poll=0)
    assert [s.value for s in panel.joint_sliders] == [10.0, 5.0, -5.0, 0.0, 20.0]
    assert "10.0, 5.0, -5.0, 0.0, 20.0" in panel.report.value


def test_the_ipympl_view_never_draws_synchronously():
    panel = ArmPanel(link=False, view="ipympl")
    canvas = panel.figure_widget
    assert panel.view == "ipympl" and canvas is panel.plot.fig.canvas
    assert canvas in panel.widget.children
    idle = []

    def no_sync_draw(*a, **k):
        raise AssertionError("no synchronous draw before the view exists")

    canvas.draw = no_sync_draw
    canvas.draw_idle = lambda: idle.append(1)
    panel.set_joints(VALID)
    panel.set_target([250, 0, 150])
    assert len(idle) >= 2


def test_the_inline_view_is_a_png_that_changes_with_the_pose():
    panel = ArmPanel(link=False, view="inline")
    assert isinstance(panel.figure_widget, W.Image)
    before = panel.figure_widget.value
    assert before[:4] == b"\x89PNG"
    panel.set_joints(VALID)
    assert panel.figure_widget.value != before


def test_bad_view_is_refused():
    with pytest.raises(InvalidInput, match="inline"):
        ArmPanel(link=False, view="3d-glasses")


def test_the_browser_view_is_the_default_and_sends_only_a_small_pose():
    from jerimun.view3d import ArmView

    panel = ArmPanel(link=False)
    assert panel.view == "browser" and isinstance(panel.plot, ArmView)
    assert panel.plot in panel.widget.children
    sent = []
    panel.plot.observe(lambda c: sent.append(c["name"]), names=list(panel.plot.trait_names()))
    panel.joint_sliders[0].value = 12
    assert sent == ["pose"]  # one trait changes: not the scene, not the rest
    assert len(json.dumps(panel.plot.pose)) < 600
    assert panel.plot.pose["q"][0] == 12.0


def test_dragging_the_target_in_the_browser_view_aims_the_arm_there():
    link = RecordingLink()
    panel = ArmPanel(link=link, poll=0)
    panel.set_target([250.0, 0.0, 150.0])
    assert panel.plot.target_draggable
    panel.plot.target = [260.0, 40.0, 120.0]  # what the browser sends at the end of a drag
    np.testing.assert_allclose(panel.target, [260, 40, 120])
    np.testing.assert_allclose(Arm().fk(link.streamed[-1])[:3, 3], [260, 40, 120], atol=0.05)
    assert [s.value for s in panel.xyz_sliders] == [260, 40, 120]
    panel.plot.target = [9000.0, 0.0, 120.0]  # dragged off the bench: held to the slider's range
    assert panel.target[0] == panel.xyz_sliders[0].max
    panel.mode.value = "joints"
    sent = len(link.streamed)
    panel.plot.target = [250.0, 0.0, 150.0]  # no target in joint mode: nothing happens
    assert len(link.streamed) == sent


def test_port_list_starts_with_the_simulator():
    ports = port_choices()
    assert ports[0] == "sim://" and ports.count("sim://") == 1


# ---- against the real simulated arm ---------------------------------------------------------
def test_sim_the_simulated_arm_receives_valid_poses_and_never_a_refused_one():
    panel = ArmPanel(poll=0.05)  # sim:// by default
    try:
        assert panel.link is not None and "connected to sim://" in panel.status.value
        assert panel.set_joints(VALID)
        assert panel.wait_reported(VALID), panel.report.value
        assert not panel.set_joints(INTO_THE_BENCH)
        time.sleep(0.3)
        assert panel.wait_reported(VALID, timeout=1.0)  # the arm stayed where it was
        panel.joint_sliders[4].value = 45.0  # the gripper alone cannot lift it out: still red
        assert panel.plot.pose["ok"] is False and panel.plot.pose["q"][4] == 45.0
        assert panel.wait_reported(VALID, timeout=0.5)
        panel.preset("reach")
        want = "[0.0, 15.0, -30.0, 15.0, 60.0]"
        deadline = time.monotonic() + 3
        while time.monotonic() < deadline and want not in panel.report.value:
            time.sleep(0.05)  # the watcher thread shows what the arm reports
        assert want in panel.report.value
    finally:
        panel.close()
    assert panel.link is None and "disconnected" in panel.status.value


def test_sim_disconnect_and_connect_again_from_the_box():
    panel = ArmPanel(poll=0)
    try:
        panel.connect_button.click()
        assert panel.link is None and panel.connect_button.description == "connect"
        panel.ports.value = "sim://"
        panel.connect_button.click()
        assert panel.link is not None and panel.connect_button.description == "disconnect"
        assert panel.set_joints(VALID) and panel.wait_reported(VALID)
    finally:
        panel.close()


# ---- import cost, the command, the notebook -------------------------------------------------
def test_import_jerimun_does_not_import_the_widgets():
    code = (
        "import sys, jerimun; jerimun.Arm; "
        "print(any(m in sys.modules for m in ('ipywidgets', 'matplotlib', 'jerimun.widgets')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def lab_args(*argv):
    from jerimun import cli_lab

    p = argparse.ArgumentParser()
    cli_lab.configure(p)
    return cli_lab, p.parse_args(list(argv))


def test_jerimun_lab_opens_the_start_here_notebook_and_allows_root(monkeypatch):
    cli_lab, args = lab_args()
    monkeypatch.setattr("os.geteuid", lambda: 0)
    cmd = cli_lab.command(args)
    assert cmd[1:4] == ["-m", "jupyter", "lab"] and Path(cmd[4]) == NOTEBOOK
    assert "--allow-root" in cmd and f"--ServerApp.root_dir={ROOT}" in cmd
    monkeypatch.setattr("os.geteuid", lambda: 1000)
    assert "--allow-root" not in cli_lab.command(args)


def test_jerimun_lab_voila_and_dry_run(capsys):
    from jerimun.cli import main

    assert main(["lab", "--voila", "--dry-run", "--no-browser"]) == 0
    out = capsys.readouterr().out
    assert "-m voila" in out and "00-start-here.ipynb" in out and "--no-browser" in out
    assert main(["lab", "no/such.ipynb", "--dry-run"]) == 2


def test_the_start_here_notebook_is_committed_stripped_and_clean():
    nb = json.loads(NOTEBOOK.read_text(encoding="utf-8"))
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    assert code and all(c["outputs"] == [] and c["execution_count"] is None for c in code)
    text = NOTEBOOK.read_text(encoding="utf-8")
    assert "/work/" not in text and "/root/" not in text and "/home/" not in text
    assert any('PORT = "sim://"' in "".join(c["source"]) for c in code)  # the one-line switch


def test_the_start_here_notebook_runs_cleanly_under_nbval(tmp_path):
    report = tmp_path / "nbval.xml"
    cmd = [
        sys.executable, "-m", "pytest", "--nbval-lax", "--nbval-current-env",
        "--nbval-cell-timeout=60", "-p", "no:cacheprovider", "-p", "no:xdist", "-o", "addopts=",
        f"--junitxml={report}", str(NOTEBOOK),
    ]  # fmt: skip
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=180)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-2000:]
    ncode = sum(c["cell_type"] == "code" for c in json.loads(NOTEBOOK.read_text())["cells"])
    assert f"{ncode} passed" in proc.stdout


def test_sim_the_link_validates_with_the_panels_own_arm():
    arm = Arm(a2=120, a3=150)
    panel = ArmPanel(arm=arm, poll=0.05)
    try:
        assert panel.link is not None and panel.link.arm is arm
    finally:
        panel.close()


# ---- enable in two steps --------------------------------------------------------------------
class OffLink(RecordingLink):
    """A link to an arm that is off (servos not driven) and keeps ``kept`` as its pose."""

    def __init__(self, kept=(12.0, 20.0, -10.0, 5.0, 30.0), refuse=None):
        super().__init__(pose=kept)
        self.on, self.enables, self.refuse = False, 0, refuse

    def state(self, refresh=True):
        from types import SimpleNamespace

        return SimpleNamespace(state="IDLE" if self.on else "OFF", pose=self.pose)

    def enable(self, wait=True):
        self.enables += 1
        if self.refuse is not None:
            raise self.refuse
        self.on = True

    def stream(self, q):
        if not self.on:
            raise ArmFault("the arm refused S #3: DISABLED OFF", "DISABLED", "OFF")
        super().stream(q)


def test_an_arm_that_is_off_is_enabled_only_after_the_confirmation():
    link = OffLink()
    panel = ArmPanel(link=link, poll=0, confirm_enable=True)
    assert link.enables == 0  # connecting drives nothing
    assert panel.enable_box.layout.display is None  # the offer is shown
    assert "12.0, 20.0, -10.0, 5.0, 30.0" in panel.enable_note.value  # where it will go
    assert (
        panel.confirm_button.description == "Confirm: drive to [12.0, 20.0, -10.0, 5.0, 30.0] deg"
    )
    assert [s.value for s in panel.joint_sliders] == [12, 20, -10, 5, 30]  # the sliders too
    panel.set_joints(VALID)
    assert link.streamed == [] and "not sent" in panel.light.value  # off: nothing moves
    panel.confirm_button.click()
    assert link.enables == 1 and link.on
    assert panel.enable_box.layout.display == "none"
    panel.set_joints(VALID)
    assert link.streamed[-1] == VALID and "— sent" in panel.light.value


def test_a_refused_enable_says_why_and_stays_offered():
    link = OffLink(refuse=ArmFault("the arm refused ENABLE: BUSY MOVING", "BUSY", "MOVING"))
    panel = ArmPanel(link=link, poll=0, confirm_enable=True)
    assert panel.enable() is False
    assert "BUSY" in panel.status.value and panel.link is link  # not a lost link
    assert panel.enable_box.layout.display is None


def test_the_simulator_is_enabled_at_once_unless_asked_to_confirm():
    auto = ArmPanel(poll=0)  # sim://: no confirmation by default
    try:
        assert auto.link.state().enabled and auto.enable_box.layout.display == "none"
    finally:
        auto.close()
    asked = ArmPanel(poll=0.05, confirm_enable=True)
    try:
        assert asked.link.state().state == "OFF"
        assert asked.confirm_button.description.startswith("Confirm: drive to [0.0, 0.0")
        assert asked.enable() and asked.link.state().enabled
        assert asked.set_joints(VALID) and asked.wait_reported(VALID)
    finally:
        asked.close()


class PreviewLink(OffLink):
    """An off arm whose link previews ENABLE (jerimun.link.Link.enable_preview) and refuses a
    confirmation for any other pose, as the real link does."""

    def __init__(self, target, **kw):
        super().__init__(**kw)
        self.target = tuple(target)
        self.confirmed = []

    def enable_preview(self):
        from types import SimpleNamespace

        return SimpleNamespace(target=self.target)

    def enable(self, wait=True, *, confirm=None):
        from jerimun.errors import NotConfirmed

        self.confirmed.append(confirm)
        if confirm is not None and tuple(confirm) != self.target:
            raise NotConfirmed(f"ENABLE not confirmed; nothing sent: it drives to {self.target}")
        return super().enable(wait)


def test_the_panel_confirms_exactly_the_pose_it_showed_and_offers_again_if_it_changed():
    link = PreviewLink((0, 0, 0, 0, 0))  # the kept pose would be refused: the preview says home
    panel = ArmPanel(link=link, poll=0, confirm_enable=True)
    assert panel.confirm_button.description == "Confirm: drive to [0.0, 0.0, 0.0, 0.0, 0.0] deg"
    link.target = (10.0, 0.0, 0.0, 0.0, 0.0)  # the arm's pose changed after the offer
    assert panel.enable() is False and link.enables == 0  # nothing driven
    assert link.confirmed == [(0, 0, 0, 0, 0)]
    assert "not confirmed" in panel.status.value
    assert panel.confirm_button.description == "Confirm: drive to [10.0, 0.0, 0.0, 0.0, 0.0] deg"
    assert panel.enable() is True and link.enables == 1


def _record_comm(widget, monkeypatch) -> list[dict]:
    """Every message ``widget`` sends to the browser, as sent."""
    sent: list[dict] = []
    monkeypatch.setattr(widget.comm, "send", lambda data=None, buffers=None, **_: sent.append(data))
    return sent


def _from_browser(widget, **state) -> None:
    """The message a browser sends when a slider is dragged, handled as ipywidgets does."""
    data = {"method": "update", "state": state, "buffer_paths": []}
    widget._handle_msg({"content": {"data": data}, "buffers": []})


def test_a_drag_is_answered_by_the_pose_alone_not_an_echo_of_the_slider(monkeypatch):
    """ipywidgets 8 echoes every value a browser sends; the panel's sliders do not, so a drag
    step costs one message back (the pose with its verdict), not two.  A plain IntSlider
    handled the same way does echo: the recording would see it."""
    pytest.importorskip("anywidget")
    plain = W.IntSlider(min=-90, max=90)
    plain_sent = _record_comm(plain, monkeypatch)
    _from_browser(plain, value=12)
    assert [m["method"] for m in plain_sent] == ["echo_update"]

    panel = ArmPanel(link=RecordingLink(), view="browser")
    panel.mode.value = "joints"
    for i, slider in enumerate(panel.joint_sliders):
        slider_sent = _record_comm(slider, monkeypatch)
        view_sent = _record_comm(panel.plot, monkeypatch)
        q = list(panel.q)
        q[i] = 7.0 + i
        _from_browser(slider, value=int(q[i]))
        assert slider_sent == [], f"joint slider {i} echoed: {slider_sent}"
        poses = [m["state"]["pose"] for m in view_sent if "pose" in m.get("state", {})]
        assert len(poses) == 1 and poses[0]["q"] == pytest.approx(q), view_sent
        assert poses[0]["ok"] is True
        np.testing.assert_allclose(panel.link.streamed[-1], q)

    # a value set from Python still reaches the browser (an update, not an echo)
    sent = _record_comm(panel.joint_sliders[0], monkeypatch)
    panel.set_joints([20, 10, -20, 10, 30])
    assert {"method": "update", "state": {"value": 20}, "buffer_paths": []} in sent
    # and the bounds hold for a value from the browser
    _from_browser(panel.joint_sliders[1], value=10_000)
    assert panel.joint_sliders[1].value == panel.joint_sliders[1].max
