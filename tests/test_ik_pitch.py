"""IK for a chosen tool pitch, against two enumerations written here without the kit's IK.

1. Geometry: the base faces the point or half a turn away, a4 points forward or backward along
   the arm's plane tipped ψ below the bench, and the circles of radius a2 about the shoulder and
   a3 about the wrist are intersected.
2. Brute force: Newton's method on (x, y, z, pitch)(θ1 … θ4) from many random starts, with a
   finite-difference Jacobian; every distinct pose it converges to must be one of the kit's.

Every branch must be found, each exact (FK returns the point within 1e-9 mm, with the pitch
asked for), and the validator's search must cover all of them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_ik_every_branch import distinct, wrap

from jerimun import Arm, NoSafeSolution, Unreachable
from jerimun import kinematics as kin

A1, A2, A3, A4 = 63.0, 145.0, 170.0, 110.0
ARM = Arm()


def matched(a, b, tol):
    return all(any(np.all(np.abs(wrap(q[:4] - s[:4])) < tol) for s in b) for q in a)


def geometric_ik(p, psi, tol=1e-9):
    x, y, z = (float(v) for v in p)
    r = math.hypot(x, y)
    facing = math.degrees(math.atan2(y, x)) if r > 1e-12 else 0.0
    c, s = math.cos(math.radians(psi)), math.sin(math.radians(psi))
    out = []
    for t1, u in ((facing, r), (facing + 180.0, -r)):
        for phi4, du_tool in ((90.0 + psi, c), (-90.0 - psi, -c)):  # a4's angle from the vertical
            wu, wz = u - A4 * du_tool, z + A4 * s  # the wrist
            du, dz = wu, wz - A1
            d = math.hypot(du, dz)
            if d > A2 + A3 + tol or d < abs(A2 - A3) - tol or d == 0.0:
                continue
            a = (A2 * A2 - A3 * A3 + d * d) / (2 * d)
            h = math.sqrt(max(A2 * A2 - a * a, 0.0))
            for side in (1.0, -1.0):
                eu = a * du / d - side * h * dz / d
                ez = A1 + a * dz / d + side * h * du / d
                phi2 = math.degrees(math.atan2(eu, ez - A1))
                phi3 = math.degrees(math.atan2(wu - eu, wz - ez))
                out.append(wrap([t1, phi2, phi3 - phi2 - 90.0, phi4 - phi3, 0.0]))
    return distinct(out, 1e-7)


def task(q):
    """(x, y, z, a4's angle below the bench measured as φ4 − 90) for (N, 5) poses."""
    p = kin.fk(q)[:, :3, 3]
    return np.concatenate((p, (q[:, 1] + q[:, 2] + q[:, 3])[:, None]), axis=1)


def newton_ik(p, psi, starts=400, seed=0):
    """Brute force: Newton from random starts; poses with a4 pointing back are found with the
    pitch −180 − ψ (the same line, the other way)."""
    rng = np.random.default_rng(seed)
    found = []
    for target_pitch in (psi, -180.0 - psi):
        want = np.array([*p, target_pitch])
        q = np.zeros((starts, 5))
        q[:, :4] = rng.uniform(-180, 180, (starts, 4))
        for _ in range(60):
            f = task(q)
            e = want - f
            e[:, 3] = wrap(e[:, 3])
            J = np.zeros((starts, 4, 4))
            for i in range(4):
                d = np.zeros(5)
                d[i] = 1e-6
                J[:, :, i] = (task(q + d) - task(q - d)) / 2e-6
            J[:, 3] = [0, 1, 1, 1]
            ok = np.abs(np.linalg.det(J)) > 1e-9
            step = np.zeros((starts, 4))
            step[ok] = np.linalg.solve(J[ok], e[ok][:, :, None])[:, :, 0]
            q[:, :4] = wrap(q[:, :4] + np.clip(step, -20, 20))
        f = task(q)
        err = np.abs(f[:, :3] - p).max(axis=1) + np.abs(wrap(f[:, 3] - target_pitch))
        found += [qq for qq, e in zip(q, err, strict=True) if e < 1e-8]
    return distinct(found, 1e-5)


def kit(p, psi):
    try:
        return kin.ik_all(p, pitch=psi)
    except Unreachable:
        return []


def assert_exact(qs, p, psi):
    for q in qs:
        assert np.abs(kin.fk(q)[:3, 3] - p).max() < 1e-9, (q, p, psi)
        pf, pb = kin.tool_pitch(q), kin.tool_pitch(q, "backward")
        assert min(abs(wrap(pf - psi)), abs(wrap(pb - psi))) < 1e-9, (q, psi)
        assert all(-180.0 < v <= 180.0 for v in q[:4])


def test_random_points_and_pitches_every_branch_and_none_spurious():
    rng = np.random.default_rng(28)
    counts = {}
    pts = rng.uniform([-460, -460, -300], [460, 460, 560], (2000, 3))
    pitches = rng.uniform(-90, 90, 2000)
    for p, psi in zip(pts, pitches, strict=True):
        mine, got = geometric_ik(p, psi), kit(p, psi)
        assert matched(mine, got, 1e-6) and matched(got, mine, 1e-6), (p, psi, mine, got)
        assert len(mine) == len(got)
        assert_exact(got, p, psi)
        counts[len(got)] = counts.get(len(got), 0) + 1
    assert counts.get(8, 0) > 30 and counts.get(4, 0) > 30 and counts.get(0, 0) > 30


def test_poses_come_back_at_their_own_pitch():
    """Any pose is one of the solutions for its own tool point at its own pitch."""
    q = np.random.default_rng(6).uniform(-180, 180, (3000, 5))
    q[:, 4] = 0.0
    for qq in q:
        p, psi = kin.fk(qq)[:3, 3], kin.tool_pitch(qq)
        got = kin.ik_all(p, pitch=psi)
        assert matched([qq], got, 1e-6), (qq, got)
        assert_exact(got, p, psi)


@pytest.mark.parametrize("p, psi", [((200, 0, 60), 90.0), ((180, 120, 200), 30.0),
                                    ((-150, -90, 260), -40.0), ((60, 0, 250), 15.0),
                                    ((250, 40, 100), 60.0)])
def test_brute_force_newton_finds_nothing_the_kit_misses(p, psi):
    brute, got = newton_ik(np.asarray(p, float), psi), kit(p, psi)
    assert brute, "Newton found nothing: the test would prove nothing"
    assert matched(brute, got, 1e-5) and matched(got, brute, 1e-5), (brute, got)


def test_level_is_the_default_and_unchanged():
    rng = np.random.default_rng(1)
    for p in rng.uniform([-400, -400, -100], [400, 400, 450], (500, 3)):
        for name in kin.BRANCHES:
            reach, elbow, tool = name.split("/")
            try:
                a = kin.ik(p, reach=reach, elbow=elbow, tool=tool)
            except Unreachable:
                with pytest.raises(Unreachable):
                    kin.ik(p, reach=reach, elbow=elbow, tool=tool, pitch=0.0)
                continue
            assert np.array_equal(a, kin.ik(p, reach=reach, elbow=elbow, tool=tool, pitch=0))
    many = rng.uniform([-400, -400, -100], [400, 400, 450], (300, 3))
    assert np.array_equal(kin.ik(many), kin.ik(many, pitch=0.0), equal_nan=True)


def test_batch_ik_at_a_pitch_equals_one_point_at_a_time():
    pts = np.random.default_rng(2).uniform([-300, -300, 0], [300, 300, 400], (400, 3))
    batch = kin.ik(pts, elbow="down", tool="backward", pitch=35.0)
    for p, row in zip(pts, batch, strict=True):
        try:
            one = kin.ik(p, elbow="down", tool="backward", pitch=35.0)
        except Unreachable:
            assert np.isnan(row).all()
            continue
        assert np.allclose(one, row, atol=1e-9)


def test_unreachable_says_by_how_many_mm():
    with pytest.raises(Unreachable, match=r"pitched 30° below the bench is out of reach.*"
                       r"93\.064 mm beyond"):
        kin.ik([500, 0, 60], pitch=30)
    # a4 tipped 90° down to (0, 0, −30): the wrist 17 mm above the shoulder, 8 mm too close
    with pytest.raises(Unreachable, match=r"pitched 90° below.* would be 17\.000 mm from the "
                       r"shoulder, 8\.000 mm inside"):
        kin.ik([0, 0, -30], pitch=90)
    with pytest.raises(Unreachable, match=r"18\.000 mm inside the arm's shortest reach"):
        kin.ik([110, 0, 70])


def test_the_validator_searches_every_branch_at_the_pitch():
    rng = np.random.default_rng(7)
    hits = refused = 0
    for p, psi in zip(rng.uniform([-350, -350, -50], [350, 350, 450], (600, 3)),
                      rng.uniform(-80, 90, 600), strict=True):
        valid = [q for q in geometric_ik(p, psi) if ARM.check(q)]
        try:
            q = ARM.ik(p, pitch=psi, valid_only=True)
        except NoSafeSolution:
            assert not valid and geometric_ik(p, psi), (p, psi)
            refused += 1
            continue
        except Unreachable:
            assert not geometric_ik(p, psi)
            continue
        assert valid and ARM.check(q) and matched([q], valid, 1e-6)
        assert_exact([q], p, psi)
        hits += 1
    assert hits > 50 and refused > 20


def test_the_cli_takes_a_pitch(capsys):
    import json

    from jerimun.cli import main

    assert main(["ik", "200", "0", "60", "--pitch", "90", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    q = data["solutions_deg"]["front/up/forward"]
    assert data["pitch_deg"] == 90 and kin.tool_pitch(q) == pytest.approx(90, abs=1e-9)
    assert np.allclose(kin.fk(q)[:3, 3], [200, 0, 60], atol=1e-9)
    assert main(["ik", "200", "0", "60", "--pitch", "90", "--valid"]) == 0
    assert "front, elbow up, tool forward" in capsys.readouterr().out
