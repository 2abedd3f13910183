"""The paper's kinematics: FK as printed, IK on every branch, the round trip, the DH table."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jerimun import Arm, InvalidInput, Unreachable
from jerimun import kinematics as kin

A1, A2, A3, A4 = 63.0, 145.0, 170.0, 110.0
angle = st.floats(-180, 180, allow_nan=False)


def pose(t1, t2, t3, t5=0.0):
    """A pose with a4 parallel to the bench (θ4 = −θ2 − θ3), the only kind IK returns."""
    return [t1, t2, t3, -t2 - t3, t5]


def ry(deg):
    """Rotation about y written out independently of the library."""
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1]])


def rz(deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def tz(d):
    m = np.eye(4)
    m[2, 3] = d
    return m


def paper_fk(q):
    """Section 2.1.1 typed in from the paper, matrix by matrix, with numpy only."""
    t1, t2, t3, t4, t5 = q
    return (tz(A1) @ rz(t1) @ ry(t2)) @ (tz(A2) @ ry(90 + t3)) @ (tz(A3) @ ry(t4)) @ (
        tz(A4) @ rz(t5)
    )


# ---- elementary transforms ---------------------------------------------------------------------
@pytest.mark.parametrize("rot", [kin.rot_x, kin.rot_y, kin.rot_z])
@given(theta=angle)
def test_rotations_are_proper_orthonormal(rot, theta):
    r = rot(theta)[:3, :3]
    assert np.allclose(r @ r.T, np.eye(3), atol=1e-15)
    assert np.isclose(np.linalg.det(r), 1.0, atol=1e-15)
    assert np.allclose(np.linalg.inv(rot(theta)), rot(-theta), atol=1e-15)


def test_rotation_signs_match_the_paper():
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    assert np.allclose(kin.rot_y(30)[:3, :3], [[c, 0, s], [0, 1, 0], [-s, 0, c]])
    assert np.allclose(kin.rot_x(30)[:3, :3], [[1, 0, 0], [0, c, -s], [0, s, c]])
    assert np.allclose(kin.rot_z(30)[:3, :3], [[c, -s, 0], [s, c, 0], [0, 0, 1]])
    assert kin.trans(1, 2, 3)[:3, 3].tolist() == [1, 2, 3]


def test_multiples_of_90_are_exact():
    assert kin.rot_y(90)[:3, :3].tolist() == [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]
    assert kin.rot_z(180)[:2, :2].tolist() == [[-1, 0], [0, -1]]
    assert kin.rot_x([0, 90, 270]).shape == (3, 4, 4)


# ---- forward kinematics --------------------------------------------------------------------------
def test_rest_pose_is_exact():
    m = kin.fk([0, 0, 0, 0, 0])
    assert m[:3, 3].tolist() == [280.0, 0.0, 208.0]
    assert Arm().fk(np.zeros(5))[:3, 3].tolist() == [280.0, 0.0, 208.0]
    assert kin.fk(np.zeros((3, 5)))[:, :3, 3].tolist() == [[280.0, 0.0, 208.0]] * 3


def test_link_matrices_as_printed():
    m10, m21, m32, m43 = kin.link_matrices([0, 0, 0, 0, 0])
    assert m10.tolist() == tz(A1).tolist()
    assert m21.tolist() == [[0, 0, 1, 0], [0, 1, 0, 0], [-1, 0, 0, A2], [0, 0, 0, 1]]  # Ry(90)
    assert m32.tolist() == tz(A3).tolist()
    assert m43.tolist() == tz(A4).tolist()


@settings(max_examples=300)
@given(q=st.lists(st.floats(-400, 400, allow_nan=False), min_size=5, max_size=5))
def test_fk_closed_form_equals_the_papers_product(q):
    expected = paper_fk(q)
    assert np.allclose(kin.fk(q), expected, atol=1e-9, rtol=0)
    assert np.allclose(kin.fk_product(q), expected, atol=1e-9, rtol=0)
    assert np.allclose(kin.fk_dh(q), expected, atol=1e-9, rtol=0)


def test_batch_fk_equals_one_at_a_time():
    q = np.random.default_rng(1).uniform(-180, 180, (50, 5))
    batch = kin.fk(q)
    assert batch.shape == (50, 4, 4)
    for row, m in zip(q, batch, strict=True):
        assert np.allclose(kin.fk(row.tolist()), m, atol=1e-12, rtol=0)
    assert np.allclose(kin.fk_dh(q), batch, atol=1e-9)


def test_theta5_turns_the_gripper_but_never_moves_the_tool_point():
    a, b = kin.fk([10, 20, 30, 40, 0]), kin.fk([10, 20, 30, 40, 77])
    assert np.allclose(a[:3, 3], b[:3, 3], atol=1e-12)
    assert not np.allclose(a[:3, 0], b[:3, 0])


def test_joint_positions_walk_the_chain():
    q = np.random.default_rng(2).uniform(-180, 180, (20, 5))
    pts = kin.joint_positions(q)
    assert pts.shape == (20, 5, 3)
    assert np.allclose(pts[:, 0], 0) and np.allclose(pts[:, 1], [0, 0, A1])
    for i, length in ((2, A2), (3, A3), (4, A4)):
        assert np.allclose(np.linalg.norm(pts[:, i] - pts[:, i - 1], axis=1), length)
    assert np.allclose(pts[:, 4], kin.fk(q)[:, :3, 3])
    assert kin.joint_positions([0, 0, 0, 0, 0])[2].tolist() == [0, 0, 208]


def test_other_geometry():
    arm = Arm(a1=50, a2=100, a3=120, a4=80)
    assert arm.fk([0, 0, 0, 0, 0])[:3, 3].tolist() == [200.0, 0.0, 150.0]
    q = arm.ik([150, 40, 90])
    assert np.allclose(arm.fk(q)[:3, 3], [150, 40, 90], atol=1e-9)
    with pytest.raises(InvalidInput, match="a2 must be a positive"):
        Arm(a2=-5)


# ---- inverse kinematics --------------------------------------------------------------------------
def test_rest_point_gives_the_rest_pose():
    assert np.allclose(kin.ik([280, 0, 208]), 0, atol=1e-12)


@pytest.mark.parametrize(
    "x, y, expected_theta1",
    [(200, 0, 0), (0, 200, 90), (-200, 0, 180), (0, -200, -90), (-150, 150, 135),
     (-150, -150, -135), (150, -150, -45)],
)
def test_theta1_in_every_quadrant(x, y, expected_theta1):
    q = kin.ik([x, y, 150])
    assert q[0] == pytest.approx(expected_theta1, abs=1e-12)
    assert np.allclose(kin.fk(q)[:3, 3], [x, y, 150], atol=1e-9)


def test_the_papers_atan_loses_the_quadrant():
    # what eq. 1.2 as printed would give for a point behind the arm: the wrong side
    x, y = -150.0, -150.0
    assert math.degrees(math.atan(y / x)) == pytest.approx(45)
    assert kin.ik([x, y, 150])[0] == pytest.approx(-135)


def test_elbow_down_is_the_mirror_triangle():
    up, down = kin.ik([200, 0, 150]), kin.ik([200, 0, 150], elbow="down")
    elbow_up = kin.joint_positions(up)[2]
    elbow_down = kin.joint_positions(down)[2]
    wrist = kin.joint_positions(up)[3]
    assert np.allclose(wrist, kin.joint_positions(down)[3], atol=1e-9)
    # the elbow sits above the shoulder-wrist line on one branch, below it on the other
    line = wrist - np.array([0, 0, A1])
    normal = np.array([-line[2], 0, line[0]])
    assert np.dot(elbow_up - [0, 0, A1], normal) > 0 > np.dot(elbow_down - [0, 0, A1], normal)


def test_theta4_keeps_a4_parallel_to_the_bench():
    branches = kin.ik_branches([60, -20, 250])
    assert len(branches) == 8
    for name, q in branches.items():
        level = 0.0 if name.endswith("/forward") else -180.0  # eq. 1.9, and the tool turned back
        assert q[3] == pytest.approx(kin.wrap180(level - q[1] - q[2]), abs=1e-9)
        pts = kin.joint_positions(q)
        assert pts[4, 2] == pytest.approx(pts[3, 2], abs=1e-9)
        # forward: a4 points the way the base faces; backward: the other way
        facing = np.array([math.cos(math.radians(q[0])), math.sin(math.radians(q[0])), 0.0])
        along = np.dot(pts[4] - pts[3], facing)
        assert along == pytest.approx(A4 if name.endswith("/forward") else -A4, abs=1e-9)


@settings(max_examples=400)
@given(t1=angle, t2=angle, t3=angle, t5=angle, backward=st.booleans())
def test_round_trip_on_every_branch(t1, t2, t3, t5, backward):
    q = pose(t1, t2, t3, t5)
    if backward:
        q[3] -= 180.0
    p = kin.fk(q)[:3, 3]
    solutions = kin.ik_all(p, theta5=t5, near=q)
    for s in solutions:
        assert np.linalg.norm(kin.fk(s)[:3, 3] - p) < 1e-9
        assert all(-180 < v <= 180 for v in s[:4])
    # the pose we started from is one of the solutions (angles equal modulo 360°); at a straight
    # or folded elbow the angles are only sqrt(eps)-conditioned, hence 1e-5° and not 1e-12°
    assert any(np.all(np.abs(kin.wrap180(np.asarray(q) - s)) < 1e-5) for s in solutions)


def test_round_trip_vectorized_on_each_branch():
    rng = np.random.default_rng(3)
    t = rng.uniform(-180, 180, (20000, 4))
    q = np.column_stack([t[:, 0], t[:, 1], t[:, 2], -t[:, 1] - t[:, 2], t[:, 3]])
    q[::2, 3] -= 180.0  # half of them with the tool pointing backward
    for name in kin.BRANCHES:
        reach, elbow, tool = name.split("/")
        err = kin.round_trip_error(q, elbow=elbow, reach=reach, tool=tool)
        reachable = ~np.isnan(err)
        assert reachable.mean() > 0.2, name
        assert np.nanmax(err) < 1e-9


def test_round_trip_report():
    rt = Arm().round_trip([25, -10, 40, 5, 0])
    assert rt.max_error_mm < 1e-9
    assert len(rt.solutions) == len(rt.errors_mm) >= 1
    assert np.allclose(rt.point, kin.fk([25, -10, 40, 5, 0])[:3, 3])


def test_full_stretch_and_fully_folded_are_reached_exactly():
    straight = pose(30, 20, -90)  # a2 and a3 in line: k = a2 + a3
    p = kin.fk(straight)[:3, 3]
    front = [s for s in kin.ik_all(p) if abs(kin.wrap180(s[0] - 30)) < 1e-9]
    assert len(front) == 1  # up and down coincide
    assert np.linalg.norm(kin.fk(front[0])[:3, 3] - p) < 1e-9
    folded = pose(0, -40, 90)  # a3 folded back onto a2: k = |a3 - a2|
    p = kin.fk(folded)[:3, 3]
    assert max(np.linalg.norm(kin.fk(s)[:3, 3] - p) for s in kin.ik_all(p)) < 1e-9


def test_point_on_the_base_axis():
    solutions = kin.ik_all([0, 0, 300])
    assert len(solutions) == 8
    for s in solutions:
        assert np.allclose(kin.fk(s)[:3, 3], [0, 0, 300], atol=1e-9)
    # θ1 is free there: near's (half a turn from it for the back branches), else 0
    t1 = sorted({float(s[0]) for s in kin.ik_all([0, 0, 300], near=[-130, 0, 0, 0, 0])})
    assert t1 == [-130.0, 50.0]
    assert sorted({float(s[0]) for s in solutions}) == [0.0, 180.0]
    # x = -0.0 is on the axis too: atan2(0, -0.0) is 180°, which is not what "no turn" means
    assert kin.ik([-0.0, 0.0, 300])[0] == 0.0 and kin.ik([-0.0, -0.0, 300])[0] == 0.0
    assert kin.ik([0, 0, 300], near=[370, 0, 0, 0, 0])[0] == 10.0  # near's θ1, wrapped
    batch = kin.ik([[0, 0, 300], [-0.0, 0, 250]], near=[25, 0, 0, 0, 0], tool="backward")
    assert batch[:, 0].tolist() == [25.0, 25.0]


def test_batch_ik_marks_unreachable_rows_nan():
    q = kin.ik([[200, 0, 150], [900, 0, 0], [0, 250, 100]])
    assert q.shape == (3, 5)
    assert np.isnan(q[1]).all() and not np.isnan(q[[0, 2]]).any()
    assert np.allclose(q[0], kin.ik([200, 0, 150]))


# ---- errors ---------------------------------------------------------------------------------
def test_unreachable_says_by_how_much():
    # wrist 400 mm straight out from the shoulder: 85 mm past a2 + a3 = 315
    with pytest.raises(Unreachable, match=r"85\.000 mm beyond the arm's longest reach a2 \+ a3"):
        kin.ik([A4 + 400, 0, A1])
    # wrist on the shoulder itself: 25 mm inside |a2 - a3|
    with pytest.raises(Unreachable, match=r"25\.000 mm inside the arm's shortest reach"):
        kin.ik([A4, 0, A1])
    with pytest.raises(ValueError):  # Unreachable is a ValueError
        Arm().ik_all([1000, 1000, 1000])


@pytest.mark.parametrize(
    "bad, message",
    [
        ([0, 0, float("nan"), 0, 0], r"q\[2\] is nan"),
        ([0, 0, 0, float("inf"), 0], r"q\[3\] is inf"),
        ([0, 0, 0, 0], r"shape \(5,\) or \(N, 5\).*got shape \(4,\)"),
        ("0 0 0 0 0", "got the text"),
        (["a", 0, 0, 0, 0], "numbers"),
        ([[0, 0, 0, 0, 0], [1, 1, 1, 1, float("nan")]], r"q\[1, 4\] is nan"),
        ([None] * 5, r"numbers\); got \[None"),
        (None, "got None"),
        ([1j, 0, 0, 0, 0], "numbers"),
        ([[1, 2], [3]], "numbers"),
    ],
)
def test_bad_joint_angles_are_explained(bad, message):
    with pytest.raises(InvalidInput, match=message):
        kin.fk(bad)


def test_bad_points_and_options_are_explained():
    with pytest.raises(InvalidInput, match=r"p\[0\] is nan"):
        kin.ik([float("nan"), 0, 0])
    with pytest.raises(InvalidInput, match="shape"):
        kin.ik([1, 2])
    with pytest.raises(InvalidInput, match="elbow must be 'up' or 'down'; got 'sideways'"):
        kin.ik([200, 0, 150], elbow="sideways")
    with pytest.raises(InvalidInput, match="reach must be"):
        kin.ik([200, 0, 150], reach="left")
    with pytest.raises(InvalidInput, match="theta5"):
        kin.ik([200, 0, 150], theta5=float("nan"))


def test_wrap180():
    assert kin.wrap180(540.0) == 180.0 and kin.wrap180(-190.0) == 170.0
    assert kin.wrap180(np.array([-180.0, 181.0, 0.0])).tolist() == [180.0, -179.0, 0.0]


def test_dh_table_has_five_rows_with_the_paper_lengths():
    rows = kin.dh_table()
    assert [r["d"] for r in rows] == [A1, 0, 0, 0, A4]
    assert [r["a"] for r in rows] == [0, A2, A3, 0, 0]
