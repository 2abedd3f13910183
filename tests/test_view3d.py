"""ArmView: the state the kernel sends the browser, checked against the kinematics and the
validator it stands for (the drawing itself is checked in tests/test_browser.py)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from jerimun import Arm, InvalidInput
from jerimun.collision import load_geometry
from jerimun.view3d import ArmView

ROOT = Path(__file__).resolve().parent.parent
VALID = [20.0, 10.0, -20.0, 10.0, 30.0]
INTO_THE_BENCH = [0.0, 80.0, 60.0, -40.0, 0.0]


def test_the_scene_carries_the_validators_capsules_with_their_radii():
    view = ArmView()
    caps = view.scene["capsules"]
    g = load_geometry()
    assert [(c["name"], c["a"], c["b"], c["r"], c["fixed"]) for c in caps] == [
        (c.name, c.a, c.b, c.radius_mm, c.fixed) for c in g.capsules
    ]
    assert view.scene["bench"]["z"] == g.bench_z_mm
    assert caps[0]["fixed"] and not any(c["fixed"] for c in caps[1:])  # the base sits on it


def test_the_scene_follows_an_arm_json_with_other_radii(tmp_path):
    data = json.loads((ROOT / "jerimun" / "data" / "arm.json").read_text())
    data["collision"]["capsules"]["forearm"]["radius_mm"] = 31.0
    path = tmp_path / "arm.json"
    path.write_text(json.dumps(data))
    arm = Arm()
    arm.geometry_source = str(path)
    radii = {c["name"]: c["r"] for c in ArmView(arm).scene["capsules"]}
    assert radii["forearm"] == 31.0 and radii["upper_arm"] == 22.0


@pytest.mark.parametrize("q", [VALID, INTO_THE_BENCH, [-60, 30, 20, -50, 90]])
def test_a_pose_is_sent_as_joint_origins_tool_frame_opening_and_verdict(q):
    arm = Arm()
    view = ArmView(arm)
    result = view.show(q)
    s = view.pose
    np.testing.assert_allclose(np.reshape(s["p"], (5, 3)), arm.joint_positions(q), atol=0.005)
    level = list(q[:4]) + [0.0]
    np.testing.assert_allclose(np.reshape(s["R"], (3, 3)), arm.fk(level)[:3, :3], atol=5e-5)
    assert s["g"] == pytest.approx(q[4] / 90.0, abs=1e-3)
    assert s["q"] == pytest.approx(q)
    assert s["ok"] is bool(arm.check(q)) is bool(result)
    assert s["reasons"] == list(arm.check(q, reasons=True).reasons)
    assert view.color == (ArmView.VALID_COLOR if s["ok"] else ArmView.INVALID_COLOR)


def test_each_pose_gets_a_new_sequence_number_and_stays_small():
    view = ArmView()
    view.show(VALID)
    first = view.pose["seq"]
    view.show(INTO_THE_BENCH)
    assert view.pose["seq"] == first + 1
    assert len(json.dumps(view.pose)) < 600  # reasons included


def test_the_gripper_opening_follows_the_gripper_range():
    view = ArmView(gripper_range=(10.0, 70.0))
    view.show([0, 0, 0, 0, 40])
    assert view.pose["g"] == pytest.approx(0.5)
    view.show([0, 0, 0, 0, 90])  # past "open": drawn fully open, not wider
    assert view.pose["g"] == 1.0
    with pytest.raises(InvalidInput, match="gripper_range"):
        ArmView(gripper_range=(50, 10))


def test_play_checks_every_pose_and_marks_the_first_refused():
    arm = Arm()
    a, b = np.array([0.0, 0, 0, 0, 0]), np.array(INTO_THE_BENCH)
    poses = [a + t * (b - a) for t in np.linspace(0, 1, 40)]
    ok = [bool(arm.check(q)) for q in poses]
    want = ok.index(False)
    assert 0 < want < 39  # the path starts valid and ends refused
    view = ArmView(arm)
    assert view.play(poses, fps=24) == want
    anim = view.animation
    assert anim["first_refused"] == want and anim["fps"] == 24.0 and view.playing
    assert [f["ok"] for f in anim["frames"]] == ok
    assert anim["frames"][want]["reasons"] == list(arm.check(poses[want], reasons=True).reasons)
    last = np.reshape(anim["frames"][-1]["p"], (5, 3))
    np.testing.assert_allclose(last, arm.joint_positions(b), atol=0.005)
    view.stop()
    assert view.animation == {} and not view.playing


def test_a_valid_path_has_no_refused_pose_and_sweep_is_the_joint_line():
    view = ArmView()
    assert view.play([[0, 0, 0, 0, 0], VALID]) is None
    first = view.sweep([0, 0, 0, 0, 0], INTO_THE_BENCH, n=40)
    assert first == ArmView().play([np.array(INTO_THE_BENCH) * t for t in np.linspace(0, 1, 40)])
    assert len(view.animation["frames"]) == 40


@pytest.mark.parametrize(
    "call, words",
    [
        (lambda v: v.play([]), "empty"),
        (lambda v: v.play(5), "list of poses"),
        (lambda v: v.play([[0, 0, 0]]), r"shape \(5,\)"),
        (lambda v: v.play([[0, 0, 0, 0, 0]], fps=0), "fps"),
        (lambda v: v.play([[0, 0, 0, 0, 0]], fps=True), "fps"),
        (lambda v: v.sweep([0] * 5, [1] * 5, n=1), "n must be"),
        (lambda v: v.show([0, 0, float("nan"), 0, 0]), "nan"),
        (lambda v: v.show_frames([np.eye(3)]), "4x4"),
        (lambda v: v.show_frames([np.eye(4)] * 2, size=[60]), r"one per frame \(2\); got \[60\]"),
        (lambda v: v.show_frames([np.eye(4)], size=-5), "size must be a length in mm"),
        (lambda v: v.show_frames([np.eye(4)], size=True), "got True"),
        (lambda v: v.show_markers([[1, 2]]), r"points\[0\]"),
        (lambda v: v.show_markers([[1, 2, 3]], color="red"), "colour"),
        (lambda v: v.show_cloud(np.zeros((4, 2))), r"\(N, 3\)"),
        (lambda v: v.show_cloud([[0, 0, float("inf")]]), "finite"),
        (lambda v: v.show_target("x"), "target"),
        (lambda v: ArmView(height=5), "height"),
    ],
)
def test_bad_input_is_refused_by_name(call, words):
    with pytest.raises(InvalidInput, match=words):
        call(ArmView())


def test_frames_markers_and_ghosts_are_sent_for_the_labs():
    arm = Arm()
    view = ArmView(arm)
    T = arm.fk(VALID)
    view.show_frames([np.eye(4), T], labels=["base", "tool"], size=40)
    assert [f["label"] for f in view.frames] == ["base", "tool"]
    np.testing.assert_allclose(view.frames[1]["p"], T[:3, 3], atol=0.005)
    np.testing.assert_allclose(np.reshape(view.frames[1]["R"], (3, 3)), T[:3, :3], atol=5e-5)
    view.show_markers([[100, 0, 50]], labels=["p"])
    assert view.markers[0]["p"] == [100.0, 0.0, 50.0] and view.markers[0]["label"] == "p"
    branches = arm.ik_all([250.0, 0.0, 60.0])
    checks = view.show_ghosts(branches, labels=[f"branch {i}" for i in range(len(branches))])
    assert len(view.ghosts) == len(branches) >= 2
    assert [g["ok"] for g in view.ghosts] == [bool(arm.check(q)) for q in branches]
    assert list(checks.ok) == [g["ok"] for g in view.ghosts]
    view.show_ghosts([])
    assert view.ghosts == []


def test_a_point_cloud_goes_as_float32_bytes():
    pts = np.array([[1.5, -2.0, 3.25], [400.0, 0.0, 10.0]])
    view = ArmView()
    assert view.show_cloud(pts, color="#1f77b4") == 2
    back = np.frombuffer(view.clouds[0]["points"], dtype="<f4").reshape(-1, 3)
    np.testing.assert_array_equal(back, pts.astype(np.float32))
    n = view.show_workspace(500)
    assert len(view.clouds) == 1 and 0 < n < 500  # only the valid poses' tool points
    view.show_cloud(pts, add=True)
    assert len(view.clouds) == 2
    view.clear()
    assert view.clouds == [] and view.ghosts == [] and view.animation == {}


def test_the_target_calls_back_when_moved_and_only_then():
    view = ArmView()
    got = []
    view.on_target(got.append)
    view.show_target([250, 0, 150], draggable=True)
    assert view.target_draggable and got == [[250.0, 0.0, 150.0]]
    view.target = [240.0, 10.0, 150.0]  # as a drag in the browser sets it
    assert got[-1] == [240.0, 10.0, 150.0]
    view.show_target(None)
    assert view.target == [] and len(got) == 2  # hiding it is no new target
    view.on_target(got.append, remove=True)
    view.target = [1.0, 2.0, 3.0]
    assert len(got) == 2


def test_the_widget_ships_its_own_script_and_no_network_address():
    js = ROOT / "jerimun" / "views" / "static" / "arm_view.js"
    text = js.read_text()
    assert "export default" in text and str(ArmView._esm) == text
    assert "http" not in text and "import " not in text  # nothing fetched, one module
    line = [
        x for x in (ROOT / "pyproject.toml").read_text().splitlines() if x.startswith("jerimun = [")
    ]
    assert len(line) == 1 and '"views/static/*.js"' in line[0]  # package-data ships it


def test_the_browsers_fk_draws_the_same_pose_as_the_kernels(tmp_path):
    """The browser draws a slider's pose at once with its own fk(); the kernel's answer then
    replaces it.  The two must agree, or the arm would jump when the answer lands."""
    import shutil
    import subprocess

    node = shutil.which("node")
    if node is None:
        pytest.skip("no node to run the view's script (the browser test still checks it)")
    module = tmp_path / "arm_view.mjs"
    shutil.copyfile(ROOT / "jerimun" / "views" / "static" / "arm_view.js", module)
    rng = np.random.default_rng(7)
    poses = rng.uniform(-120, 120, size=(40, 5)).round(3).tolist() + [[0, 0, 0, 0, 0]]
    for lengths in ([63.0, 145.0, 170.0, 110.0], [50.0, 120.0, 150.0, 90.0]):
        script = (
            f"import {{ fk }} from {json.dumps(str(module))};"
            f"console.log(JSON.stringify({json.dumps(poses)}.map((q) => fk(q, {lengths}))));"
        )
        out = subprocess.run(
            [node, "--input-type=module", "-e", script], capture_output=True, text=True, timeout=60
        )
        assert out.returncode == 0, out.stderr
        got = json.loads(out.stdout)
        arm = Arm(a1=lengths[0], a2=lengths[1], a3=lengths[2], a4=lengths[3])
        for q, js in zip(poses, got, strict=True):
            np.testing.assert_allclose(js["p"], arm.joint_positions(q)[:5], atol=1e-9)
            level = [*q[:4], 0.0]
            np.testing.assert_allclose(
                np.reshape(js["R"], (3, 3)), arm.fk(level)[:3, :3], atol=1e-12
            )


def test_follow_takes_the_five_joint_sliders():
    import ipywidgets as W

    view = ArmView()
    sliders = [W.IntSlider() for _ in range(5)]
    view.follow(sliders)
    assert view.sliders == sliders and view.predict
    state = view.get_state()
    assert state["sliders"] == [f"IPY_MODEL_{s.model_id}" for s in sliders]  # references
    with pytest.raises(InvalidInput, match="5 joint sliders"):
        view.follow(sliders[:3])
    view.follow(None)
    assert view.sliders == [] and not view.predict


def test_play_frames_animates_triads_and_refuses_what_is_not_a_transform():
    def rz(deg):
        t = np.radians(deg)
        T = np.eye(4)
        T[:2, :2] = [[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]]
        return T

    view = ArmView()
    assert view.play_frames([rz(a) for a in range(0, 360, 10)], fps=12, labels=["F"]) == 36
    steps = view.animation["frames"]
    assert view.playing and view.animation["loop"] and len(steps) == 36
    np.testing.assert_allclose(
        np.reshape(steps[9]["triads"][0]["R"], (3, 3)), rz(90)[:3, :3], atol=1e-5
    )
    assert steps[0]["triads"][0]["label"] == "F" and "p" not in steps[0]  # no arm in the steps
    assert view.play_frames([[np.eye(4), rz(45)]]) == 1  # several frames a step
    assert len(view.animation["frames"][0]["triads"]) == 2
    with pytest.raises(InvalidInput, match="4x4"):
        view.play_frames([np.eye(3)])
    with pytest.raises(InvalidInput, match=r"steps\[0\]"):
        view.play_frames([["a"]])
    with pytest.raises(InvalidInput, match="1 to"):
        view.play_frames([])
