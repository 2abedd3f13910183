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
