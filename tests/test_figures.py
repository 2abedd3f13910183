"""jerimun.figures: each picture holds the numbers the kinematics compute (geometry, not pixels)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from jerimun import Arm, InvalidInput
from jerimun import kinematics as kin
from jerimun.figures import (
    REFUSED_COLOR,
    branch_color,
    chain_frames,
    find_branch,
    frame_figure,
    ik_views,
    link_frames,
    path_figure,
    round_trip_figure,
)

POSES = [[0, 0, 0, 0, 0], [30, 25, -50, 25, 45], [-75, -40, 50, -10, -90], [120, 60, -80, 20, 9]]
ARMS = [Arm(), Arm(a1=80, a2=120, a3=200, a4=90)]


def test_the_plot_module_re_exports_the_figures():
    from jerimun import plot

    assert plot.ik_views is ik_views and plot.link_frames is link_frames
    assert plot.round_trip_figure is round_trip_figure and plot.path_figure is path_figure


@pytest.mark.parametrize("m", [np.eye(4), kin.rot_z(90), kin.trans(1, 2, 3) @ kin.rot_y(-40)])
def test_a_frame_is_drawn_along_its_rotation_columns_at_its_origin(m):
    view = frame_figure(m, length=2.0)
    np.testing.assert_allclose(view.tips, m[:3, 3] + 2.0 * m[:3, :3].T, atol=1e-12)
    view.update(kin.rot_x(30))
    np.testing.assert_allclose(view.tips, 2.0 * kin.rot_x(30)[:3, :3].T, atol=1e-12)


def test_a_frame_that_is_not_a_transform_is_refused_by_name():
    with pytest.raises(InvalidInput, match="4x4"):
        frame_figure(np.eye(3))


@pytest.mark.parametrize("arm", ARMS, ids=["paper", "other-build"])
@pytest.mark.parametrize("q", POSES)
def test_link_frames_sit_on_the_joint_positions_fk_gives(arm, q):
    view = link_frames(q, arm)
    np.testing.assert_allclose(view.origins, arm.joint_positions(q), atol=1e-9)
    # each frame's x, y, z are the columns of that partial product's rotation
    m = np.eye(4)
    for i, link in enumerate([np.eye(4), *kin.link_matrices(q, arm.lengths)]):
        m = m @ link
        for axis in range(3):
            seg = np.asarray(view.axes[i][axis].get_data_3d(), dtype=float).T
            np.testing.assert_allclose(seg[1] - seg[0], view.length * m[:3, axis], atol=1e-9)
    assert len(chain_frames(q, arm)) == 5


def test_link_frames_update_moves_the_same_artists():
    view = link_frames()
    lines = list(view.ax.lines)
    view.update([10, 20, 30, -40, 50], redraw=False)
    assert list(view.ax.lines) == lines
    np.testing.assert_allclose(view.origins, kin.joint_positions([10, 20, 30, -40, 50]))


def paper_triangle(p, a1, a2, a3, a4):
    """eqs. 1.1-1.8 written out again, independently of the figure's code."""
    x, y, z = p
    w = math.sqrt(x * x + y * y) - a4
    k = math.sqrt(w * w + (z - a1) ** 2)
    alpha = math.degrees(math.atan2(z - a1, w))
    gamma = math.degrees(math.acos((a2 * a2 + k * k - a3 * a3) / (2 * a2 * k)))
    beta = math.degrees(math.acos((a2 * a2 + a3 * a3 - k * k) / (2 * a2 * a3)))
    return w, k, alpha, beta, gamma


TARGETS = [(200, 0, 150), (0, 200, 150), (-150, 120, 300), (250, -100, 40), (120, 30, 330),
           (60, 0, 330)]  # the last: the wrist behind the shoulder (w < 0)


@pytest.mark.parametrize("arm", ARMS, ids=["paper", "other-build"])
@pytest.mark.parametrize("p", TARGETS)
def test_the_labelled_triangle_is_the_papers_and_matches_ik(arm, p):
    view = ik_views(p, arm)
    w, k, alpha, beta, gamma = paper_triangle(p, *arm.lengths)
    assert view.label("k") == f"k = {k:.1f} mm"
    assert view.label("alpha") == f"α = {alpha:.1f}°"
    assert view.label("w") == f"w = {w:.1f} mm"
    assert view.label("a4") == f"a4 = {arm.a4:g} mm"
    assert view.label("theta1") == f"θ1 = {math.degrees(math.atan2(p[1], p[0])):.1f}°"
    # the drawn k runs from the shoulder to the wrist point and is k long
    seg = np.asarray(view.artist("k").get_xydata(), dtype=float)
    np.testing.assert_allclose(seg[0], [0.0, arm.a1], atol=1e-9)
    assert math.isclose(float(np.linalg.norm(seg[1] - seg[0])), k, abs_tol=1e-9)
    # the same angles IK turns into theta2, theta3 (eqs. 1.4, 1.5 and the elbow-down mirror)
    up = kin.ik(p, arm.lengths, elbow="up")
    down = kin.ik(p, arm.lengths, elbow="down")
    # one triangle is labelled (γ and β once: the first valid elbow, else up), both are drawn
    labelled = [e for e in ("up", "down") if any(t.get_gid() == f"gamma-{e}-label"
                                                 for t in view.side.texts)]
    assert len(labelled) == 1
    assert view.label(f"gamma-{labelled[0]}") == f"γ = {gamma:.1f}°"
    assert view.label(f"beta-{labelled[0]}") == f"β = {beta:.1f}°"
    for elbow, q, sign in (("up", up, 1), ("down", down, -1)):
        assert abs(kin.wrap180(90 - alpha - sign * gamma - q[1])) < 1e-6
        assert abs(kin.wrap180(90 - sign * beta - q[2])) < 1e-6
        chain = find_branch(view.chains, "front", elbow)
        # the elbow lies a2 from the shoulder and a3 from the wrist; the chain ends on the target
        assert math.isclose(np.linalg.norm(chain[2] - chain[1]), arm.a2, abs_tol=1e-9)
        assert math.isclose(np.linalg.norm(chain[3] - chain[2]), arm.a3, abs_tol=1e-9)
        np.testing.assert_allclose(chain[3], [w, p[2]], atol=1e-9)
        np.testing.assert_allclose(chain[4], [math.hypot(p[0], p[1]), p[2]], atol=1e-9)
        # gamma's arc spans from alpha to alpha ± gamma about the shoulder
        arc = np.asarray(view.artist(f"gamma-{elbow}").get_xydata(), dtype=float)
        ends = np.degrees(np.arctan2(arc[[0, -1], 1] - arm.a1, arc[[0, -1], 0]))
        np.testing.assert_allclose(ends, [alpha, alpha + sign * gamma], atol=1e-9)


def test_every_branch_is_drawn_and_the_refused_ones_are_marked():
    arm = Arm()
    p = (150, 0, 200)  # all eight branches reach; the validator refuses all but front/up/forward
    view = ik_views(p, arm)
    assert set(view.chains) == set(kin.ik_branches(p))
    for name in view.chains:
        refused = not arm.check(view.solutions[name])
        line = view.artist("chain-" + name)
        assert (line.get_color() == REFUSED_COLOR) is refused, name
        assert ("refused" in line.get_label()) is refused
        assert bool(view.refused[name]) is refused
    assert len(view.chains) == 8
    assert [n for n, why in view.refused.items() if not why] == ["front/up/forward"]
    assert len({line.get_color() for line in view.side.lines
                if line.get_gid() and line.get_gid().startswith("chain-")}) == 2  # valid, red
    front = ik_views(p, arm, branches=False)  # the paper's two: in front, tool forward
    assert set(front.chains) == {"front/up/forward", "front/down/forward"}


def test_every_branch_has_its_own_colour_and_the_old_names_mean_tool_forward():
    assert len({branch_color(b) for b in kin.BRANCHES}) == len(kin.BRANCHES)
    for reach in ("front", "back"):
        for elbow in ("up", "down"):
            assert branch_color(f"{reach}/{elbow}") == branch_color(f"{reach}/{elbow}/forward")


def test_an_unreachable_target_says_so_and_draws_no_triangle():
    view = ik_views((500, 0, 100))
    assert not view.reachable and not view.chains
    assert "out of reach" in view.artist("unreachable").get_text()
    with pytest.raises(KeyError):
        view.artist("gamma-up")
    view.update((200, 0, 150), redraw=False)  # the student drags it back in reach
    assert view.reachable and "front/up/forward" in view.chains


@pytest.mark.parametrize("q", [[30, 10, 20, -30, 0], [0, -20, 40, -20, 0], [-60, 15, 0, 10, 0],
                               [0, -20, 55, -35, 0]])
def test_the_round_trip_chains_all_end_at_the_fk_point(q):
    arm = Arm()
    view = round_trip_figure(q, arm)
    p = arm.fk(q)[:3, 3]
    np.testing.assert_allclose(view.point, p, atol=1e-12)
    marker = np.array([view.marker.get_xdata()[0], view.marker.get_ydata()[0]])
    for name, chain in view.chains.items():
        np.testing.assert_allclose(chain[4], marker, atol=1e-9, err_msg=name)
        drawn = np.column_stack(view.lines[name].get_data())
        np.testing.assert_allclose(drawn, chain)
    assert set(view.poses) == {"start", *kin.ik_branches(p)}
    np.testing.assert_allclose(view.poses["start"], q)
    hidden = [n for n, line in view.lines.items() if not line.get_visible()]
    assert set(hidden) == set(view.lines) - set(view.poses)


def test_the_path_figure_marks_the_first_pose_the_validator_refuses():
    arm = Arm()
    q0, q1 = np.array([0.0, 35, 35, -75, 0]), np.array([0.0, 10, 15, 75, 0])
    view = path_figure(q0, q1, arm, n=40)
    verdicts = [bool(arm.check(q0 + s * (q1 - q0))) for s in np.linspace(0, 1, 41)]
    assert verdicts[0] and verdicts[-1]  # both ends are valid: only the path is not
    assert view.first_refused == verdicts.index(False)
    assert view.reasons == tuple(arm.check(view.poses[view.first_refused]).reasons)
    assert not arm.check_path(q0, q1)
    view.show(view.first_refused)
    assert view.line.get_color() == REFUSED_COLOR
    view.show(0)
    assert view.line.get_color() != REFUSED_COLOR
    with pytest.raises(InvalidInput):
        view.show(41)


def test_a_valid_path_has_no_refused_pose():
    view = path_figure([0, 0, 0, 0, 0], [30, 10, -10, 0, 0], n=10)
    assert view.first_refused is None and view.ok.all()
