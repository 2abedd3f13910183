"""jerimun.trajectory: boundary conditions by differentiation, via points joined smoothly, the
tool's straight line on one branch, the speed limit and the validator along a trajectory."""

from __future__ import annotations

import numpy as np
import pytest

from jerimun import Arm, InvalidInput, Unreachable
from jerimun import kinematics as kin
from jerimun import trajectory as traj

RNG = np.random.default_rng(9)


def d(f, t, h=1e-5):
    return (f(t + h) - f(t - h)) / (2 * h)


def test_the_cubic_meets_its_four_conditions():
    for _ in range(50):
        q0, q1, v0, v1 = (RNG.uniform(-180, 180, 5) for _ in range(4))
        T = float(RNG.uniform(0.1, 5))
        def f(t, q0=q0, q1=q1, T=T, v0=v0, v1=v1):
            return traj.cubic(q0, q1, T, t, v0, v1)

        assert np.allclose(f(0.0), q0) and np.allclose(f(T), q1)
        assert np.allclose(d(f, 0.0), v0, atol=1e-4) and np.allclose(d(f, T), v1, atol=1e-4)


def test_the_quintic_starts_and_stops_without_speed_or_acceleration():
    q0, q1, T = RNG.uniform(-180, 180, 5), RNG.uniform(-180, 180, 5), 1.7
    f = lambda t: traj.quintic(q0, q1, T, t)  # noqa: E731
    for t in (0.0, T):
        assert np.allclose(d(f, t), 0, atol=1e-6)
        assert np.allclose(d(lambda u: d(f, u), t, 1e-3), 0, atol=1e-2)
    t = np.linspace(0, T, 2001)
    v = np.abs(np.gradient(f(t), t, axis=0)).max(axis=0)
    assert np.allclose(v, traj.QUINTIC_PEAK * np.abs(q1 - q0) / T, rtol=1e-4)


def test_via_points_are_passed_at_their_times_with_continuous_speed():
    pts = RNG.uniform(-90, 90, (6, 5))
    times = np.cumsum(RNG.uniform(0.2, 1.0, 6))
    assert np.allclose(traj.via_cubic(pts, times, times), pts)
    v = traj.via_velocities(pts, times)
    f = lambda t: traj.via_cubic(pts, times, t)  # noqa: E731
    for k in range(1, 5):  # the speed just before and just after an inner via point
        left = (f(times[k] - 1e-7) - f(times[k] - 2e-7)) / 1e-7
        right = (f(times[k] + 2e-7) - f(times[k] + 1e-7)) / 1e-7
        assert np.allclose(left, v[k], atol=1e-3) and np.allclose(right, v[k], atol=1e-3)
    with pytest.raises(InvalidInput, match="times must increase"):
        traj.via_velocities(pts, times[::-1])


def test_the_line_is_straight_on_one_branch_at_one_pitch():
    arm = Arm()
    for name in kin.BRANCHES:
        reach, elbow, tool = name.split("/")
        try:
            q0 = kin.ik([180, 60, 160], reach=reach, elbow=elbow, tool=tool, pitch=25, theta5=30)
            q = traj.line_poses(q0, [220, -40, 120], 10)
        except Unreachable:
            continue
        tool_pts = arm.fk(q)[:, :3, 3]
        want = np.linspace(tool_pts[0], [220, -40, 120], 11)
        assert np.allclose(tool_pts, want, atol=1e-9), name
        assert np.allclose(kin.wrap180(kin.tool_pitch(q, tool) - 25), 0, atol=1e-9)
        assert traj.branch_of(q[-1])[0].split("/")[:2] == traj.branch_of(q0)[0].split("/")[:2]
        assert np.all(q[:, 4] == 30) and np.abs(np.diff(q, axis=0)).max() < 30
    with pytest.raises(Unreachable):
        traj.line_poses(kin.ik([200, 0, 150]), [600, 0, 150], 5)


def test_min_time_keeps_the_peak_speed_at_the_limit():
    q0, q1 = RNG.uniform(-180, 180, 5), RNG.uniform(-180, 180, 5)
    T = traj.min_time(q0, q1)
    t = np.linspace(0, T, 4001)
    peak = traj.speeds(traj.cubic(q0, q1, T, t), t).max()
    assert peak == pytest.approx(traj.MG995_DPS, rel=1e-4)
    assert traj.MG995_DPS == 300.0 and traj.min_time(q0, q0) == 0.0


def test_first_refused_is_the_path_checks_first_refusal():
    arm = Arm()
    q = np.linspace([0, 0, 0, 0, 0], [0, 60, 30, 0, 0], 11)
    i = traj.first_refused(arm, q)
    assert i == 5 and not arm.check_path(q[4], q[5]) and arm.check_path(q[3], q[4])
    assert traj.first_refused(arm, np.linspace([0, 0, 0, 0, 0], [30, 10, 0, 0, 0], 5)) is None
