"""Labs 8 and 9's figures to move: the velocity ellipsoid follows the sliders in the figure and in
the 3D view and flattens at a singularity; the trajectory player marks the first refused pose."""

from __future__ import annotations

import numpy as np

from jerimun import Arm
from jerimun import kinematics as kin
from jerimun.motion_views import ellipsoid_points, ellipsoid_sliders, trajectory_player


def cloud(view) -> np.ndarray:
    return np.frombuffer(view.view3d.clouds[0]["points"], dtype="<f4").reshape(-1, 3)


def test_the_ellipsoid_in_3d_follows_the_sliders_and_flattens_at_a_straight_elbow():
    view = ellipsoid_sliders([0, 20, -60, 40, 0], view3d=True)
    before = cloud(view).copy()
    view.set(elbow=-30)
    moved = cloud(view)
    assert not np.allclose(before, moved)
    q = [0, 20, -30, 40, 0]
    assert np.allclose(moved.mean(axis=0), kin.fk(q)[:3, 3], atol=1e-2)  # centred on the tool
    view.set(elbow=-90, wrist=70)  # a2 and a3 in one line, a4 level
    flat = cloud(view) - kin.fk([0, 20, -90, 70, 0])[:3, 3]
    radii, axes = kin.velocity_ellipsoid([0, 20, -90, 70, 0])
    assert np.abs(flat @ axes[:, -1]).max() < 1e-3 < np.abs(flat @ axes[:, 0]).max()
    assert "singular" in view.caption.value and view.view.w == 0.0


def test_ellipsoid_points_scale_with_the_radii():
    q = [10, 30, -50, 20, 0]
    radii, axes = kin.velocity_ellipsoid(q)
    pts = ellipsoid_points(q, scale=10.0, n=30) - kin.fk(q)[:3, 3]
    along = np.abs(pts @ axes).max(axis=0)
    assert np.allclose(along, 10.0 * radii, rtol=0.02)


def test_the_player_marks_the_first_pose_the_path_check_refuses():
    q = np.linspace([0, 0, 0, 0, 0], [0, 60, 30, 0, 0], 11)
    view = trajectory_player(q, view3d=False)
    first = view.view.first_refused
    assert first == 5 and not Arm().check_path(q[4], q[5])
    assert view.view.ok[:5].all() and not view.view.ok[first]
    view.set(pose=first)
    assert "refused</b>" in view.caption.value
