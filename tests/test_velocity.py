"""The geometric Jacobian against finite differences of FK, the arm's singularities, and the
orientation conversions (roll-pitch-yaw, axis-angle) with their round trips."""

from __future__ import annotations

import numpy as np
import pytest

from jerimun import Arm, InvalidInput
from jerimun import kinematics as kin

RNG_SEED = 28


def poses(n, seed=RNG_SEED):
    return np.random.default_rng(seed).uniform(-180, 180, (n, 5))


def fd_jacobian(q, h=1e-2):
    """A 5-point stencil of FK in degrees (error ~h⁴, rounding ~1e-11): positions, and the
    angular velocity from dR/dθ·Rᵀ = [ω]× (in degrees per degree)."""
    n = len(q)
    out = np.zeros((n, 6, 5))
    for i in range(5):
        d = np.zeros(5)
        d[i] = h
        f = [kin.fk(q + k * d) for k in (-2, -1, 1, 2)]
        dm = (f[0] - 8 * f[1] + 8 * f[2] - f[3]) / (12 * h)  # d(M4_0)/dθ_i, per degree
        out[:, :3, i] = dm[:, :3, 3]
        w = dm[:, :3, :3] @ np.swapaxes(kin.fk(q)[:, :3, :3], 1, 2)  # [ω]× per degree (rad)
        out[:, 3:, i] = np.stack((w[:, 2, 1], w[:, 0, 2], w[:, 1, 0]), axis=-1) * 180 / np.pi
    return out


def test_jacobian_matches_finite_differences_on_ten_thousand_poses():
    q = poses(10_000)
    J = kin.jacobian(q)
    assert J.shape == (10_000, 6, 5)
    err = np.abs(J - fd_jacobian(q)).max()
    assert err < 1e-9, err
    # one pose gives the same as the batch
    assert np.array_equal(kin.jacobian(q[7]), J[7])


def test_jacobian_columns_from_the_chain_at_rest():
    J = kin.jacobian([0, 0, 0, 0, 0])
    d = np.pi / 180
    # p_tool − p_i: base (280, 0, 208), shoulder (280, 0, 145), elbow (280, 0, 0), wrist
    # (110, 0, 0); z × (x, y, z) = (−y, x, 0) and y × (x, 0, z) = (z, 0, −x)
    want = np.array([[0, 145 * d, 0, 0, 0], [280 * d, 0, 0, 0, 0],
                     [0, -280 * d, -280 * d, -110 * d, 0]])
    assert np.allclose(J[:3], want, atol=1e-12)
    assert np.allclose(J[3:], [[0, 0, 0, 0, 1], [0, 1, 1, 1, 0], [1, 0, 0, 0, 0]], atol=0)
    assert np.array_equal(Arm().jacobian([0, 0, 0, 0, 0]), J)


def test_a_longer_arm_has_its_own_jacobian():
    q = poses(200, seed=3)
    lengths = (70.0, 150.0, 160.0, 90.0)
    J = kin.jacobian(q, lengths)
    h = 1e-2
    for i in range(4):
        d = np.zeros(5)
        d[i] = h
        f = [kin.fk(q + k * d, lengths)[:, :3, 3] for k in (-2, -1, 1, 2)]
        assert np.abs((f[0] - 8 * f[1] + 8 * f[2] - f[3]) / (12 * h) - J[:, :3, i]).max() < 1e-9


def test_the_jacobian_refuses_bad_poses_by_name():
    with pytest.raises(InvalidInput, match="q must have shape"):
        kin.jacobian([0, 0, 0])
    with pytest.raises(InvalidInput, match="finite"):
        kin.jacobian([0, 0, np.nan, 0, 0])


def test_singularities_straight_or_folded_elbow_and_tool_on_the_base_axis():
    q = poses(2000, seed=5)
    w = kin.manipulability(q)
    assert (w > 0).all()
    for t3 in (-90.0, 90.0):  # a2 and a3 in one line
        qs = q.copy()
        qs[:, 2] = t3
        assert np.all(kin.manipulability(qs) == 0.0)
        assert np.all(np.linalg.matrix_rank(kin.jacobian(qs), tol=1e-9) == 4)  # the 6×5 too
    # the tool point on the base axis, a4 at any pitch: the base moves nothing
    for pitch in (0.0, 30.0, -45.0):
        for qq in kin.ik_all([0, 0, 250], pitch=pitch):  # every branch, forward and backward
            assert kin.manipulability(qq) == 0.0
            assert np.allclose(kin.jacobian(qq)[:3, 0], 0, atol=1e-12)
    # a4 along the base axis (wrist and tool over it, pointing down): base and gripper turn about
    # one line, and the full 6×5 Jacobian loses a rank
    q_down = kin.ik([0, 0, 120], pitch=90)
    assert np.linalg.matrix_rank(kin.jacobian(q_down), tol=1e-9) == 4
    assert np.linalg.matrix_rank(kin.jacobian([10, 20, 30, 40, 0]), tol=1e-9) == 5


def test_manipulability_is_the_volume_of_the_pitch_held_ellipsoid():
    for q in poses(50, seed=9):
        radii, axes = kin.velocity_ellipsoid(q)
        # |det| of the 4×4 task Jacobian = the product of the 3 radii (rates that hold the pitch)
        # times the pitch row's norm √3 (the rates that change it)
        assert np.prod(radii) * np.sqrt(3) == pytest.approx(kin.manipulability(q), rel=1e-9)
        assert np.allclose(axes.T @ axes, np.eye(3), atol=1e-12)
    radii, axes = kin.velocity_ellipsoid([0, 0, -90, 90, 0])  # straight elbow, a4 level
    assert radii[-1] < 1e-9 and abs(axes[2, -1]) == pytest.approx(1.0)  # no vertical motion


def test_tool_pitch_reads_back_the_pitch_ik_was_asked_for():
    q = poses(500, seed=11)
    assert np.allclose(kin.tool_pitch(q), kin.wrap180(q[:, 1] + q[:, 2] + q[:, 3]))
    assert np.allclose(kin.wrap180(kin.tool_pitch(q, "backward") + kin.tool_pitch(q) + 180), 0)
    with pytest.raises(InvalidInput, match="tool must be"):
        kin.tool_pitch([0, 0, 0, 0, 0], "sideways")


# ---- orientation ------------------------------------------------------------------------------
def rotations(n, seed):
    rng = np.random.default_rng(seed)
    out = []
    for v in rng.normal(size=(n, 4)):
        w, x, y, z = v / np.linalg.norm(v)  # a uniform random unit quaternion
        out.append(np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]))
    return out


def test_rpy_round_trips():
    for r in rotations(2000, 1):
        assert np.abs(kin.rpy_matrix(*kin.rpy(r)) - r).max() < 1e-12
    rng = np.random.default_rng(2)
    for roll, pitch, yaw in rng.uniform([-180, -89.9, -180], [180, 89.9, 180], (2000, 3)):
        got = kin.rpy(kin.rpy_matrix(roll, pitch, yaw))
        assert np.abs(kin.wrap180(np.subtract(got, (roll, pitch, yaw)))).max() < 1e-9
    # R = Rz(yaw)·Ry(pitch)·Rx(roll), as the kit's elementary rotations compose it
    assert np.allclose(kin.rpy_matrix(10, 20, 30),
                       (kin.rot_z(30) @ kin.rot_y(20) @ kin.rot_x(10))[:3, :3], atol=1e-15)


@pytest.mark.parametrize("pitch", [90.0, -90.0])
def test_rpy_at_gimbal_lock(pitch):
    rng = np.random.default_rng(3)
    for roll, yaw in rng.uniform(-180, 180, (200, 2)):
        m = kin.rpy_matrix(roll, pitch, yaw)
        r, p, y = kin.rpy(m)
        assert r == 0.0 and p == pitch
        assert np.abs(kin.rpy_matrix(r, p, y) - m).max() < 1e-12


def test_axis_angle_round_trips_including_0_and_180_degrees():
    for r in rotations(2000, 4):
        k, a = kin.axis_angle(r)
        assert 0 <= a <= 180 and np.linalg.norm(k) == pytest.approx(1, abs=1e-12)
        assert np.abs(kin.axis_angle_matrix(k, a) - r).max() < 1e-12
    rng = np.random.default_rng(5)
    for axis in rng.normal(size=(500, 3)):
        unit = axis / np.linalg.norm(axis)
        for angle in (0.0, 1e-9, 37.0, 179.999999, 180.0):
            m = kin.axis_angle_matrix(axis, angle)
            k, a = kin.axis_angle(m)
            assert np.abs(kin.axis_angle_matrix(k, a) - m).max() < 1e-12
            if 1e-6 < angle < 180:
                assert a == pytest.approx(angle, abs=1e-9) and np.allclose(k, unit, atol=1e-9)
            if angle == 180.0:  # the axis up to its sign
                assert a == pytest.approx(180.0) and abs(abs(k @ unit) - 1) < 1e-12
    assert kin.axis_angle(np.eye(4))[1] == 0.0
    assert np.allclose(kin.axis_angle_matrix([0, 0, 1], 90), kin.rot_z(90)[:3, :3], atol=1e-15)


def test_orientation_refuses_what_is_not_a_rotation():
    with pytest.raises(InvalidInput, match="not a rotation"):
        kin.rpy(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(InvalidInput, match="shape"):
        kin.axis_angle(np.eye(2))
    with pytest.raises(InvalidInput, match="axis must not be zero"):
        kin.axis_angle_matrix([0, 0, 0], 30)
    with pytest.raises(InvalidInput, match="roll"):
        kin.rpy_matrix(float("nan"), 0, 0)


def test_a_tool_frame_has_the_pitch_in_its_rpy():
    """With the base and the gripper at 0, a4 tipped ψ below the bench is the frame Ry(90 + ψ)."""
    for psi in (-60.0, 0.0, 25.0, 80.0):
        q = kin.ik([220, 0, 120], pitch=psi)
        r, p, y = kin.rpy(kin.fk(q))
        assert np.allclose(kin.rpy_matrix(r, p, y), kin.rot_y(90 + psi)[:3, :3], atol=1e-12)
