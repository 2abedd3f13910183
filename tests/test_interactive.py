"""jerimun.interactive: every control moves its figure to what the kinematics say."""

from __future__ import annotations

import numpy as np
import pytest

from jerimun import Arm, InvalidInput
from jerimun import kinematics as kin
from jerimun.interactive import (
    ROUND_TRIP_POSES,
    chain_sliders,
    ik_target,
    path_player,
    round_trip_player,
    turn_frame,
)


def test_the_frame_turns_with_the_slider_and_the_axis():
    view = turn_frame("z", 0)
    before = view.image.value
    view.set(angle=90)
    np.testing.assert_allclose(view.view.tips, kin.rot_z(90)[:3, :3].T, atol=1e-12)
    view.set(axis="x")
    np.testing.assert_allclose(view.view.tips, kin.rot_x(90)[:3, :3].T, atol=1e-12)
    assert view.image.value != before and view.redraws == 3
    assert "+1.000" in view.caption.value  # the matrix is shown


def test_the_joint_sliders_move_every_frame_to_fk():
    arm = Arm(a4=90)
    view = chain_sliders(arm)
    view.set(base=40, shoulder=20, elbow=-30, wrist=10, gripper=45)
    q = [40, 20, -30, 10, 45]
    np.testing.assert_allclose(view.view.origins, arm.joint_positions(q), atol=1e-9)
    x, y, z = arm.fk(q)[:3, 3]
    assert f"({x:.1f}, {y:.1f}, {z:.1f}) mm" in view.caption.value
    lims = arm.calibration
    assert view.controls["elbow"].max == lims.joint_max_deg[2]


def test_the_ik_target_follows_its_sliders_and_names_each_branch():
    view = ik_target((200, 0, 150))
    assert "front/up/forward</b>: valid" in view.caption.value
    assert "front/down/forward</b>: <span style='color:#d62728'>refused" in view.caption.value
    view.set(x=0, y=0, z=300)
    assert view.view.p == (0.0, 0.0, 300.0)
    assert set(view.view.chains) == set(kin.ik_branches((0, 0, 300)))
    view.set(x=420, z=300)
    assert "out of reach" in view.caption.value


def test_the_round_trip_plays_pose_point_then_each_solution():
    view = round_trip_player()
    view.set(step=1)
    visible = [n for n, line in view.view.lines.items() if line.get_visible()]
    assert visible == ["start"] and not view.view.marker.get_visible()
    view.set(step=2)
    assert view.view.marker.get_visible() and "FK(q)" in view.caption.value
    view.set(step=6)
    shown = {n for n, line in view.view.lines.items() if line.get_visible()}
    assert shown == set(view.view.poses)
    assert view.caption.value.count("mm from p") == len(view.view.poses) - 1
    view.set(pose="(-60, 15, 0, 10, 0)")
    np.testing.assert_allclose(view.view.q, [-60, 15, 0, 10, 0])
    assert view.play.max == view.controls["step"].max


def test_the_round_trip_plays_all_eight_solutions_of_a_point_with_eight():
    view = round_trip_player()
    view.set(pose="(0, -20, 55, -35, 0), eight solutions", step=view.controls["step"].max)
    assert set(view.view.poses) == {"start", *kin.BRANCHES}
    shown = {n for n, line in view.view.lines.items() if line.get_visible()}
    assert shown == set(view.view.poses)
    assert view.caption.value.count("mm from p") == 8
    view.set(step=view.controls["step"].max - 1)
    assert view.caption.value.count("mm from p") == 7


def test_the_round_trip_start_poses_are_ones_the_arm_may_take():
    arm = Arm()
    for label, q in ROUND_TRIP_POSES.items():
        assert arm.check(q), (label, arm.check(q).reasons)


def test_the_path_player_shows_each_pose_and_the_first_refused():
    arm = Arm()
    view = path_player([0, 35, 35, -75, 0], [0, 10, 15, 75, 0], arm, n=20)
    first = view.view.first_refused
    assert first is not None and f"first refused pose is number {first}" in view.caption.value
    view.set(pose=first)
    assert "refused" in view.caption.value
    np.testing.assert_allclose(np.column_stack(view.view.line.get_data()),
                               view.view._chain(view.view.poses[first]))
    view.set(pose=0)
    assert "— valid" in view.caption.value


def test_an_unknown_control_is_refused_by_name():
    with pytest.raises(InvalidInput, match="the controls are base, shoulder"):
        chain_sliders().set(knee=3)


# ---- the same scenes drawn in the browser (jerimun.view3d.ArmView) ----------------------------
pytest.importorskip("anywidget")
from jerimun.interactive import _view3d  # noqa: E402  (after the skip: ArmView needs anywidget)
from jerimun.view3d import ArmView  # noqa: E402


def _col(R: list[float], j: int) -> list[float]:
    """Column j of a row-major 3x3 as the view sends it."""
    return [R[j], R[3 + j], R[6 + j]]


def _from_browser(widget, **state) -> None:
    """A change the browser sends (a dragged target), handled as ipywidgets does."""
    data = {"method": "update", "state": state, "buffer_paths": []}
    widget._handle_msg({"content": {"data": data}, "buffers": []})


@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_the_3d_frame_turns_as_the_paper_s_rotation_about_each_axis(axis):
    rot = {"x": kin.rot_x, "y": kin.rot_y, "z": kin.rot_z}[axis]
    view = turn_frame(axis, 0)
    v3 = view.view3d
    assert isinstance(v3, ArmView) and v3 in view.widget.children and v3.show_arm is False
    for angle in (-135.0, -30.0, 0.0, 47.0, 90.0, 180.0):
        view.set(angle=angle)
        world, turned = v3.frames
        np.testing.assert_allclose(np.reshape(world["R"], (3, 3)), np.eye(3))
        np.testing.assert_allclose(np.reshape(turned["R"], (3, 3)), rot(angle)[:3, :3],
                                   atol=1e-4)
        assert turned["label"] == f"R{axis}({angle:.0f}°)" and turned["p"] == world["p"]
        assert world["size"] < turned["size"]  # the world's axes are the short ones
    # the turned frame's axes are R's columns, not its rows (the transpose, a turn the other
    # way): about x and y at 90° the two readings differ, and the view sends the columns
    view.set(angle=90.0)
    if axis != "z":
        z_axis = _col(v3.frames[1]["R"], 2)
        assert z_axis == pytest.approx(list(rot(90)[:3, 2]), abs=1e-4)
        assert z_axis != pytest.approx(list(rot(90)[2, :3]), abs=1e-3)


def test_the_3d_chain_draws_fk_s_origins_and_frames_and_a_refusal_in_red():
    arm = Arm()
    view = chain_sliders(arm)
    v3 = view.view3d
    q = [20.0, 10.0, -20.0, 10.0, 30.0]
    assert arm.check(q)
    view.set(base=q[0], shoulder=q[1], elbow=q[2], wrist=q[3], gripper=q[4])
    np.testing.assert_allclose(np.reshape(v3.pose["p"], (5, 3)), arm.joint_positions(q),
                               atol=0.006)
    frames = figures_chain(q, arm)
    np.testing.assert_allclose([f["p"] for f in v3.frames], [f[:3, 3] for f in frames],
                               atol=0.01)
    np.testing.assert_allclose([f["R"] for f in v3.frames],
                               [f[:3, :3].ravel() for f in frames], atol=1e-4)
    assert [f["label"] for f in v3.frames] == ["0", "1", "2", "3", "4"]
    assert v3.ok is True and v3.pose["reasons"] == []
    view.set(shoulder=80, elbow=60)  # folded into the bench
    assert v3.ok is False and v3.pose["reasons"] == list(arm.check(view.view.q).reasons)


def figures_chain(q, arm):
    from jerimun.figures import chain_frames

    return chain_frames(np.array(q, dtype=float), arm)


def test_the_3d_ik_target_draws_every_branch_checked_and_follows_a_drag():
    arm = Arm()
    view = ik_target((200, 0, 150), arm)
    v3 = view.view3d
    assert v3.target == [200.0, 0.0, 150.0] and v3.target_draggable is True

    def agrees():
        ghosts = {g["label"]: g for g in v3.ghosts}
        assert set(ghosts) == set(view.view.solutions)
        for name, q in view.view.solutions.items():
            assert ghosts[name]["q"] == pytest.approx(list(q), abs=1e-3), name
            assert ghosts[name]["ok"] is bool(arm.check(q)), name
            assert ghosts[name]["ok"] is (not view.view.refused[name]), name
        valid = [n for n in view.view.solutions if not view.view.refused[n]]
        assert v3.show_arm is bool(valid)
        if valid:  # the solid arm is the first valid branch, and it reaches the target
            np.testing.assert_allclose(v3.q, view.view.solutions[valid[0]])
            np.testing.assert_allclose(arm.fk(v3.q)[:3, 3], view.view.p, atol=1e-6)
        return valid

    assert agrees()
    # the mouse drags the target: the sliders, the 2D views, the caption and the 3D view follow,
    # with one render of the PNG for the three sliders, not three
    redraws, png = view.redraws, view.image.value
    _from_browser(v3, target=[150.0, 120.0, 220.0])
    assert [view.controls[c].value for c in "xyz"] == [150.0, 120.0, 220.0]
    assert view.view.p == (150.0, 120.0, 220.0) and view.redraws == redraws + 1
    assert view.image.value != png and v3.target == [150.0, 120.0, 220.0]
    agrees()
    # dragged beyond a slider's range: the slider's end, shown as such
    _from_browser(v3, target=[150.0, 120.0, 5000.0])
    assert view.controls["z"].value == view.controls["z"].max
    # out of reach: no branch, no arm, and the title says so
    view.set(x=420, y=0, z=300)
    assert v3.ghosts == [] and v3.show_arm is False and "out of reach" in v3.title
    # behind the base: the first branch is refused (a red ghost), the solid arm is the one
    # valid branch, not the first
    view.set(x=-260, y=0, z=320)
    assert agrees() == ["back/up/backward"] and v3.ghosts[0]["ok"] is False
    # a point every branch reaches but the validator refuses: red ghosts, none solid
    view.set(x=330, y=0, z=60)
    assert agrees() == [] and v3.ghosts and not any(g["ok"] for g in v3.ghosts)


def test_the_3d_path_shows_each_pose_and_the_first_refused_as_a_red_ghost():
    arm = Arm()
    view = path_player([0, 35, 35, -75, 0], [0, 10, 15, 75, 0], arm, n=20)
    v3 = view.view3d
    first = view.view.first_refused
    assert [g["label"] for g in v3.ghosts] == [f"first refused: {first}"]
    assert v3.ghosts[0]["ok"] is False
    assert v3.ghosts[0]["q"] == pytest.approx(list(view.view.poses[first]), abs=1e-3)
    for i in (0, first - 1, first, 20):
        view.set(pose=i)
        np.testing.assert_allclose(v3.q, view.view.poses[i])
        assert v3.ok is bool(view.view.ok[i])


def test_the_3d_round_trip_marks_the_point_and_adds_a_ghost_per_solution_shown():
    view = round_trip_player()
    v3 = view.view3d
    view.set(step=1)
    assert v3.target == [] and v3.ghosts == []
    view.set(step=2)
    assert v3.target == pytest.approx(list(view.view.point), abs=0.05) and v3.ghosts == []
    for step in range(3, view.controls["step"].max + 1):
        view.set(step=step)
        names = [n for n in view.view.poses if n != "start"][: step - 2]
        assert [g["label"] for g in v3.ghosts] == names
    np.testing.assert_allclose(v3.q, view.view.q)


@pytest.mark.parametrize("make", [lambda v: turn_frame("z", 0, view3d=v),
                                  lambda v: chain_sliders(view3d=v),
                                  lambda v: ik_target(view3d=v),
                                  lambda v: round_trip_player(view3d=v),
                                  lambda v: path_player([0] * 5, [10] * 5, view3d=v)])
def test_view3d_false_leaves_the_3d_view_out_and_true_insists(make):
    off = make(False)
    assert off.view3d is None
    assert not any(isinstance(c, ArmView) for c in off.widget.children)
    on = make(True)
    assert isinstance(on.view3d, ArmView) and on.view3d in on.widget.children
    with pytest.raises(InvalidInput, match="view3d must be True, False or None; got 'yes'"):
        make("yes")


def test_view3d_true_without_anywidget_says_so(monkeypatch):
    import builtins

    real = builtins.__import__

    def no_anywidget(name, *args, **kwargs):
        if name.endswith("view3d") or name == "anywidget":
            raise ImportError("No module named 'anywidget'")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_anywidget)
    assert _view3d(Arm(), None) is None  # by default: the PNG alone
    with pytest.raises(ImportError, match="anywidget"):
        _view3d(Arm(), True)


def test_several_controls_set_at_once_render_once():
    view = chain_sliders()
    before = view.redraws
    view.set(base=10, shoulder=5, elbow=-5)
    assert view.redraws == before + 1
    view.set(base=10)  # nothing changed: nothing rendered
    assert view.redraws == before + 1


def test_in_portuguese_the_captions_and_the_3d_titles_are_portuguese():
    from jerimun import i18n

    i18n.set_language("pt-BR")
    try:
        view = ik_target((200, 0, 150))
        assert "ramos válidos" in view.view3d.title and "sólido: front/up/forward" in (
            view.view3d.title)
        assert ("front/down/forward</b>: <span style='color:#d62728'>recusada: ombro 43,6° além"
                in view.caption.value) and "refused" not in view.caption.value
        view.set(x=420, z=300)
        assert "fora de alcance" in view.caption.value and "nenhum ramo" in view.view3d.title
        path = path_player([0, 35, 35, -75, 0], [0, 10, 15, 75, 0], n=20)
        assert "primeira pose recusada é a de número" in path.caption.value
        assert path.view3d.ghosts[0]["label"].startswith("primeira recusada: ")
        assert "referencial girado" in turn_frame().view3d.title
    finally:
        i18n.set_language(None)
    view = ik_target((200, 0, 150))  # and English again
    assert "branches valid" in view.view3d.title and "valid" in view.caption.value
