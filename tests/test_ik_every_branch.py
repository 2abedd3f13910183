"""Every IK solution with a4 level, against an IK enumerated here from the geometry alone.

The enumeration below does not call the kit's IK: it turns the base to face the point or half a
turn away, points a4 level forward or backward along the arm's plane, and intersects the circle
of radius a2 about the shoulder with the circle of radius a3 about the wrist.  The kit's
``ik_all`` must find every solution it finds and no other, on random points and on the singular
ones; and wherever one of those poses is valid, ``ik(valid_only=True)`` must find a valid pose.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from jerimun import Arm, NoSafeSolution, Unreachable
from jerimun import kinematics as kin

A1, A2, A3, A4 = 63.0, 145.0, 170.0, 110.0
ARM = Arm()


def wrap(deg):
    """Degrees to (−180, 180]."""
    return 180.0 - (180.0 - np.asarray(deg, dtype=float)) % 360.0


def independent_ik(p, base_if_on_axis=0.0, tol=1e-9):
    """Every joint vector with a4 level whose tool point is p: circle intersections in the plane."""
    x, y, z = (float(v) for v in p)
    r = math.hypot(x, y)
    facing = math.degrees(math.atan2(y, x)) if r > 1e-12 else base_if_on_axis
    out = []
    for t1, u in ((facing, r), (facing + 180.0, -r)):  # u: the tool along the plane t1 faces
        for phi4, along in ((90.0, 1.0), (-90.0, -1.0)):  # a4 level, pointing +u or -u
            wu, wz = u - along * A4, z  # the wrist
            du, dz = wu, wz - A1  # shoulder -> wrist
            d = math.hypot(du, dz)
            if d > A2 + A3 + tol or d < abs(A2 - A3) - tol or d == 0.0:
                continue
            a = (A2 * A2 - A3 * A3 + d * d) / (2 * d)  # shoulder to the chord's foot
            h = math.sqrt(max(A2 * A2 - a * a, 0.0))
            for side in (1.0, -1.0):
                eu = a * du / d - side * h * dz / d  # the elbow
                ez = A1 + a * dz / d + side * h * du / d
                phi2 = math.degrees(math.atan2(eu, ez - A1))  # links' angles from the vertical
                phi3 = math.degrees(math.atan2(wu - eu, wz - ez))
                out.append(wrap([t1, phi2, phi3 - phi2 - 90.0, phi4 - phi3, 0.0]))
    return distinct(out, 1e-7)


def distinct(qs, tol):
    kept = []
    for q in qs:
        if not any(np.all(np.abs(wrap(q - k)) < tol) for k in kept):
            kept.append(np.asarray(q, dtype=float))
    return kept


def matched(a, b, tol):
    """Every pose in a has one in b within tol degrees (modulo 360)."""
    return all(any(np.all(np.abs(wrap(q - s)) < tol) for s in b) for q in a)


def kit_solutions(p, near=None):
    try:
        return kin.ik_all(p, near=near)
    except Unreachable:
        return []


def assert_same_solutions(p, tol=1e-6, near=None):
    mine = independent_ik(p, 0.0 if near is None else near[0])
    kit = kit_solutions(p, near)
    assert matched(mine, kit, tol), f"kit misses a solution for {p}: {mine} vs {kit}"
    assert matched(kit, mine, tol), f"kit gives a spurious solution for {p}: {kit} vs {mine}"
    for q in kit:  # and each one really puts the tool there with a4 level
        pts = kin.joint_positions(q)
        assert np.allclose(pts[4], p, atol=1e-9) and abs(pts[4, 2] - pts[3, 2]) < 1e-9
        assert all(-180.0 < v <= 180.0 for v in q[:4])
    return mine, kit


def test_random_points_every_solution_and_none_spurious():
    rng = np.random.default_rng(14)
    counts = {}
    for p in rng.uniform([-460, -460, -300], [460, 460, 560], (3000, 3)):
        mine, kit = assert_same_solutions(p)
        assert len(kit) == len(mine)  # away from the singular points the solutions are distinct
        counts[len(kit)] = counts.get(len(kit), 0) + 1
    assert counts.get(8, 0) > 50 and counts.get(4, 0) > 50 and counts.get(0, 0) > 50


def test_eight_solutions_named_by_branch():
    branches = kin.ik_branches([60, 30, 250])
    assert list(branches) == list(kin.BRANCHES) and len(set(kin.BRANCHES)) == 8
    for name, q in branches.items():
        assert np.allclose(q, kin.ik([60, 30, 250], **dict(zip(
            ("reach", "elbow", "tool"), name.split("/"), strict=True))), atol=0)
    # the old two-part names still find the paper's (tool forward) branches
    assert branches["back/down"] is branches["back/down/forward"] and "front/up" in branches
    assert kin.ik([60, 30, 250], tool="backward")[3] == pytest.approx(
        wrap(-180 - branches["front/up/backward"][1] - branches["front/up/backward"][2]))


@pytest.mark.parametrize("t1", [0.0, 35.0, -120.0, 180.0])
@pytest.mark.parametrize("t2", [-70.0, 0.0, 25.0, 140.0])
@pytest.mark.parametrize("tool", [0.0, -180.0])
def test_straight_and_folded_elbow(t1, t2, tool):
    for t3 in (-90.0, 90.0):  # a3 in line with a2 (full stretch), a3 folded back onto it
        q = [t1, t2, t3, tool - t2 - t3, 0.0]
        p = kin.fk(q)[:3, 3]
        _, kit = assert_same_solutions(p, tol=1e-4, near=q)
        assert matched([wrap(q)], kit, 1e-4)


@pytest.mark.parametrize("z", [-200.0, 0.0, 63.0, 150.0, 300.0, 420.0])
@pytest.mark.parametrize("x", [0.0, -0.0])
def test_on_the_base_axis(x, z):
    for near in (None, [40.0, 0, 0, 0, 0], [-180.0, 0, 0, 0, 0]):
        mine, kit = assert_same_solutions([x, 0.0, z], near=near)
        assert len(kit) == len(mine)
        t1 = 0.0 if near is None else wrap(near[0])
        assert {float(s[0]) for s in kit} <= {float(t1), float(wrap(t1 + 180.0))}


@pytest.mark.parametrize("reach, along", [("front", 1.0), ("back", -1.0)])
@pytest.mark.parametrize("tool, sign", [("forward", 1.0), ("backward", -1.0)])
def test_at_the_reach_limits(reach, along, tool, sign):
    """Wrist exactly a2 + a3 or |a2 − a3| from the shoulder on one branch, then just past it."""
    flip = {"front": "back", "back": "front"}
    for k in (A2 + A3, A3 - A2):
        for elev in (-60.0, 10.0, 80.0, 170.0):
            for eps in (0.0, 1e-6, -1e-6):
                kk = k + eps
                u = kk * math.cos(math.radians(elev)) + sign * A4  # the tool along the plane
                r = along * u  # its signed distance from the base axis, at azimuth 0.3 rad
                p = [r * math.cos(0.3), r * math.sin(0.3), A1 + kk * math.sin(math.radians(elev))]
                assert_same_solutions(p, tol=1e-3)
                # r < 0: the same θ1 then faces away from the point (the other reach)
                rch = reach if r > 0 else flip[reach]
                names = list(kit_branches(p))
                on = f"{rch}/up/{tool}" in names or f"{rch}/down/{tool}" in names
                inside = (eps <= 0) if k == A2 + A3 else (eps >= 0)
                assert on == inside, (p, names, eps, k)


def kit_branches(p):
    try:
        return kin.ik_branches(p)
    except Unreachable:
        return {}


def test_batch_ik_equals_one_point_at_a_time_on_every_branch():
    rng = np.random.default_rng(5)
    pts = rng.uniform([-400, -400, -200], [400, 400, 500], (400, 3))
    pts[:5, :2] = 0.0  # on the base axis
    for name in kin.BRANCHES:
        reach, elbow, tool = name.split("/")
        batch = kin.ik(pts, reach=reach, elbow=elbow, tool=tool, near=[20, 0, 0, 0, 0])
        for p, row in zip(pts, batch, strict=True):
            try:
                one = kin.ik(p, reach=reach, elbow=elbow, tool=tool, near=[20, 0, 0, 0, 0])
            except Unreachable:
                assert np.isnan(row).all()
                continue
            assert np.allclose(row, one, atol=1e-9)


def test_unreachable_on_one_branch_names_the_branches_that_reach():
    p = ARM.fk([0, -55, -45, -80, 0])[:3, 3]  # behind the base, tool pointing back
    with pytest.raises(Unreachable, match=r"reached by the branches .*back/up/backward"):
        kin.ik(p, reach="back", tool="forward")
    with pytest.raises(Unreachable) as err:  # no branch at all: nothing to name
        kin.ik([900, 0, 0])
    assert "reached by" not in str(err.value)


# ---- the validator's choice searches all eight -----------------------------------------------
def valid_poses_of_every_family(n, seed):
    """Random poses with a4 level, within the joint limits, both tool directions; the valid ones,
    with the kit's branch name for each."""
    rng = np.random.default_rng(seed)
    cal = ARM.calibration
    lo, hi = cal.joint_min_deg, cal.joint_max_deg
    t = rng.uniform(lo[:3], hi[:3], (n, 3))
    level = np.where(rng.integers(0, 2, n) == 0, 0.0, -180.0)
    q = np.column_stack([t, wrap(level - t[:, 1] - t[:, 2]), np.zeros(n)])
    q = q[ARM.check(q).ok]
    out = []
    for row in q:
        p = ARM.fk(row)[:3, 3]
        names = [k for k, s in kin.ik_branches(p, near=row).items()
                 if np.all(np.abs(wrap(s - row)) < 1e-6)]
        out.append((names[0], row, p))
    return out


def test_valid_search_finds_a_valid_pose_for_every_family():
    families = {}
    for name, q, p in valid_poses_of_every_family(4000, 7):
        families[name] = families.get(name, 0) + 1
        got = ARM.ik(p, valid_only=True)
        assert ARM.check(got), (name, q, got)
        assert np.allclose(ARM.fk(got)[:3, 3], p, atol=1e-9)
        near = ARM.ik(p, near=q)  # near a valid pose: that pose itself comes back
        assert np.allclose(wrap(near - q), 0.0, atol=1e-6)
    # the family the paper's IK never gave is among them (behind the base, the tool pointing back)
    assert families.get("back/up/backward", 0) > 10 and families.get("front/up/forward", 0) > 200
    assert len(families) >= 2, families


def test_valid_search_wherever_a_valid_pose_exists():
    """On random points: when any pose of the independent enumeration is valid, the kit finds
    one; when none is, it says so (NoSafeSolution, or Unreachable when none reaches)."""
    rng = np.random.default_rng(41)
    found = 0
    for p in rng.uniform([-420, -420, -50], [420, 420, 500], (2500, 3)):
        poses = independent_ik(p)
        valid = [q for q in poses if ARM.check(q.tolist())]
        if valid:
            got = ARM.ik(p, valid_only=True)
            assert ARM.check(got) and np.allclose(ARM.fk(got)[:3, 3], p, atol=1e-9)
            found += 1
        elif poses:
            with pytest.raises(NoSafeSolution):
                ARM.ik(p, valid_only=True)
        else:
            with pytest.raises(Unreachable):
                ARM.ik(p, valid_only=True)
    assert found > 150


def test_the_audits_example_behind_the_base():
    q = [0, -55, -45, -80, 0]  # the audit's (0, -60, -30, -90, 0), within today's wrist limit
    assert ARM.check(q)
    p = ARM.fk(q)[:3, 3]
    got = ARM.ik(p, valid_only=True)
    assert np.allclose(got, q, atol=1e-9)
    with pytest.raises(NoSafeSolution, match=r"valid pose reaches it on the branches "
                                             r"back/up/backward"):
        ARM.ik(p, valid_only=True, tool="forward")  # reached, but past the base's limit
    with pytest.raises(Unreachable, match=r"valid pose reaches it on the branches "
                                          r"back/up/backward"):
        ARM.ik(p, valid_only=True, reach="front", tool="backward")  # not reached at all


# ---- the doors that take a point: the link, `jerimun send --xyz`, the panel's XYZ mode ---------
def test_move_to_and_send_xyz_reach_the_point_behind_the_base(capsys):
    import jerimun
    from jerimun.cli import main

    q = [0, -55, -45, -80, 0]
    p = ARM.fk(q)[:3, 3].tolist()
    with jerimun.connect("sim://") as link:
        link.enable()
        link.move_to(p, duration=0.2)
        assert np.allclose(link.state().pose, q, atol=0.05)
    assert main(["send", "--port", "sim://", "--enable", "--yes", "--duration", "0.2",
                 "--xyz", *map(str, p)]) == 0, capsys.readouterr()


def test_the_panels_xyz_mode_finds_the_valid_pose():
    from jerimun.widgets import ArmPanel

    panel = ArmPanel(poll=0)
    q = [0, -55, -45, -80, 0]
    assert panel.set_target(ARM.fk(q)[:3, 3])
    assert np.allclose(panel.q, q, atol=1e-6) and ARM.check(panel.q.tolist())
    panel.set_target([200, 0, 150], elbow="down")  # no valid elbow-down pose: shown red
    assert not ARM.check(panel.q.tolist())
    assert np.allclose(ARM.fk(panel.q)[:3, 3], [200, 0, 150], atol=1e-9)
