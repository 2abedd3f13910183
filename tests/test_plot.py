"""jerimun.plot: the drawn arm follows the kinematics, and an update only moves artists."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure

from jerimun import Arm, InvalidInput
from jerimun.plot import (
    FINGER_LENGTH,
    ArmPlot,
    draw_arm,
    gripper_points,
    workspace_edge,
)

POSES = [
    [0, 0, 0, 0, 0],
    [30, 20, -10, -10, 45],
    [-75, -40, 50, -10, -90],
    [120, 60, -80, 20, 90],
]


def drawn(view: ArmPlot) -> np.ndarray:
    return np.asarray(view.links.get_data_3d(), dtype=float).T


@pytest.mark.parametrize("q", POSES)
def test_links_pass_through_the_joint_origins_and_fingertips_meet_the_tool(q):
    arm = Arm()
    view = ArmPlot(arm)
    view.update(q)
    pts = arm.joint_positions(q)
    np.testing.assert_allclose(drawn(view)[:4], pts[:4], atol=1e-9)  # base..wrist
    np.testing.assert_allclose(view.tool, pts[4], atol=1e-9)  # the tool point IK aims at
    # a4 is drawn up to the palm, FINGER_LENGTH short of the tool point, along a4
    np.testing.assert_allclose(np.linalg.norm(drawn(view)[4] - pts[3]), arm.a4 - FINGER_LENGTH)
    np.testing.assert_allclose(drawn(view)[:4].T, np.asarray(view.joints.get_data_3d()))


def test_another_build_is_drawn_with_its_own_lengths():
    view = ArmPlot(Arm(a4=90))
    np.testing.assert_allclose(view.tool, [260.0, 0.0, 208.0], atol=1e-9)


def test_update_changes_only_the_artists_data_and_asks_draw_idle():
    view = ArmPlot()
    lines_before = list(view.ax.lines)
    collections_before = list(view.ax.collections)
    calls = {"idle": 0}

    def no_sync_draw(*a, **k):
        raise AssertionError("update() must not draw synchronously")

    view.fig.canvas.draw = no_sync_draw
    view.fig.canvas.draw_idle = lambda *a, **k: calls.__setitem__("idle", calls["idle"] + 1)
    before = drawn(view).copy()
    view.update([40, 10, 10, -20, 0])
    assert calls["idle"] == 1
    assert list(view.ax.lines) == lines_before
    assert list(view.ax.collections) == collections_before
    assert not np.allclose(drawn(view), before)
    view.update([0, 0, 0, 0, 0], redraw=False)
    assert calls["idle"] == 1


def test_a_refused_pose_is_red_and_a_valid_one_blue_again():
    view = ArmPlot()
    assert view.color == ArmPlot.VALID_COLOR
    view.update([0, 80, 60, -40, 0], ok=False)
    assert view.color == ArmPlot.INVALID_COLOR
    assert view.joints.get_markeredgecolor() == ArmPlot.INVALID_COLOR
    view.update([0, 0, 0, 0, 0], ok=True)
    assert view.color == ArmPlot.VALID_COLOR


def test_the_gripper_opens_with_the_fifth_angle_and_keeps_its_plane():
    view = ArmPlot(gripper_range=(-90, 90))

    def gap(g):
        view.update([10, 0, 0, 0, g])
        tips = np.asarray(view.gripper.get_data_3d()).T[[0, 3]]
        return float(np.linalg.norm(tips[0] - tips[1])), tips

    closed, tips_closed = gap(-90)
    half, _ = gap(0)
    opened, tips_open = gap(90)
    assert closed < half < opened
    # fingers open sideways (the tool frame's y axis), never along the approach direction
    np.testing.assert_allclose(tips_closed.mean(axis=0), tips_open.mean(axis=0), atol=1e-9)


def test_gripper_points_are_a_u_around_the_tool_point():
    frame = np.eye(4)
    frame[:3, 3] = [100.0, 0.0, 50.0]
    pts = gripper_points(frame, 1.0)
    assert pts.shape == (4, 3)
    np.testing.assert_allclose((pts[0] + pts[3]) / 2, [100.0, 0.0, 50.0])
    np.testing.assert_allclose(pts[1, 2], 50.0 - FINGER_LENGTH)


def test_workspace_edge_is_the_reach_with_a4_level():
    arm = Arm(a2=100, a3=120, a4=50)
    view = ArmPlot(arm, workspace=True)
    assert len(view.workspace_lines) == len(workspace_edge(arm))
    rim = workspace_edge(arm)[-2]  # the rim at shoulder height
    np.testing.assert_allclose(np.hypot(rim[:, 0], rim[:, 1]), 100 + 120 + 50)
    np.testing.assert_allclose(rim[:, 2], arm.a1)
    assert all(
        np.nanmin(line[:, 2]) >= -1e-9 for line in workspace_edge(arm)
    )  # not below the bench


def test_draws_in_a_given_axes_and_shows_a_target():
    fig = Figure()
    ax = fig.add_subplot(projection="3d")
    view = draw_arm([0, 20, 0, -20, 0], ax=ax)
    assert view.ax is ax and view.fig is fig
    assert not view.target.get_visible()
    view.show_target([200, 50, 100])
    assert view.target.get_visible()
    np.testing.assert_allclose(np.asarray(view.target.get_data_3d()).ravel(), [200, 50, 100])
    view.show_target(None)
    assert not view.target.get_visible()


def test_png_renders_a_picture():
    png = ArmPlot().png()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5000


@pytest.mark.parametrize(
    "q, words",
    [
        ([0, 0, 0, 0], "5 joint angles"),
        ([0, 0, np.nan, 0, 0], "finite"),
        ([[0, 0, 0, 0, 0]], "5 joint angles"),
    ],
)
def test_bad_poses_are_refused_with_a_clear_message(q, words):
    view = ArmPlot()
    before = drawn(view).copy()
    with pytest.raises(InvalidInput, match=words):
        view.update(q)
    np.testing.assert_array_equal(drawn(view), before)


def test_a_bad_gripper_range_is_refused():
    with pytest.raises(InvalidInput, match="open > closed"):
        ArmPlot(gripper_range=(90, 0))


def test_the_figure_says_where_the_tool_is():
    view = ArmPlot()
    assert view.label.get_text() == "tool at (280, 0, 208) mm"
    view.update([90, 0, 0, 0, 0])
    assert view.label.get_text() == "tool at (0, 280, 208) mm"


def test_frames_bench_and_box():
    bench = ArmPlot()
    assert bench.ax.get_xlabel() == ""  # the quick frame: no matplotlib axis labels or ticks
    box = ArmPlot(frame="box")
    assert box.ax.get_xlabel() == "x (mm)"
    with pytest.raises(InvalidInput, match="bench"):
        ArmPlot(frame="cube")
