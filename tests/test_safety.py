"""The validator (premise 5) against an independent check written here.

The independent check reads arm.json and calibration.json itself, takes the joint origins from
``arm.joint_positions`` (3-D, the kinematics' own tests pin those to the paper), samples points
densely along every capsule's segment and measures distances between those points with numpy:
none of the validator's planar geometry, segment-distance algebra or torque weights is reused.
"""

from __future__ import annotations

import copy
import json
import math
import os
import tempfile
from importlib import resources

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jerimun import Arm, InvalidInput, NoSafeSolution, Rejected, Unreachable, safety
from jerimun.cli import main

ARM = Arm()
DATA = json.loads(resources.files("jerimun").joinpath("data/arm.json").read_text())
CAL = json.loads(resources.files("jerimun").joinpath("data/calibration.json").read_text())
COL, STAT = DATA["collision"], DATA["statics"]
POINTS = ["base", "shoulder", "elbow", "wrist", "tool"]
JOINTS = ["base", "shoulder", "elbow", "wrist", "gripper"]
CLEAR = COL["clearance_mm"]
# The servos' whole travel (0-180°, the elbow 0-150°): the default calibration stays 10° inside it
# until an arm is calibrated; the collision tests below need poses out there.
WIDE_CAL = copy.deepcopy(CAL)
for _name, _j in WIDE_CAL["joints"].items():
    _j["servo_min_deg"], _j["servo_max_deg"] = 0.0, 150.0 if _name == "elbow" else 180.0
_fd, WIDE_PATH = tempfile.mkstemp(suffix=".json", prefix="jerimun-wide-cal-")
with os.fdopen(_fd, "w") as _f:
    json.dump(WIDE_CAL, _f)
WIDE = Arm(calibration=WIDE_PATH)
T = np.linspace(0.0, 1.0, 201)  # dense samples along each segment (ends included)
SAMPLING_TOL = 1.0  # mm: 201 samples on a segment <= 170 mm are <= 0.85 mm apart


def independent(q, payload=0.0, cal=CAL):
    """Every rule, recomputed from the data files and 3-D joint positions: name -> margin."""
    q = np.asarray(q, dtype=float)
    p = ARM.joint_positions(q)
    out = {}
    for i, name in enumerate(JOINTS):
        j = cal["joints"][name]
        servo = j["zero_deg"] + j["direction"] * q[i]
        out[f"{name} limit"] = min(servo - j["servo_min_deg"], j["servo_max_deg"] - servo)
    pts, rad = {}, {}
    for name, c in COL["capsules"].items():
        a, b = p[POINTS.index(c["from"])], p[POINTS.index(c["to"])]
        pts[name] = a + T[:, None] * (b - a)
        rad[name] = c["radius_mm"]
        if not c.get("fixed"):
            out[f"{name} bench"] = pts[name][:, 2].min() - COL["bench_z_mm"] - rad[name] - CLEAR
    for x, y in COL["pairs"]:
        d = np.sqrt(((pts[x][:, None, :] - pts[y][None, :, :]) ** 2).sum(-1)).min()
        out[f"{x}-{y}"] = d - rad[x] - rad[y] - CLEAR
    g = np.array([0.0, 0.0, -1.0])
    for k, joint in ((1, "shoulder"), (2, "elbow"), (3, "wrist")):
        tau = np.zeros(3)  # kg·mm, as a 3-D moment about the joint's origin
        for m in STAT["masses"]:
            c = COL["capsules"][m["link"]]
            a, b = POINTS.index(c["from"]), POINTS.index(c["to"])
            if a >= k:
                at = p[a] + m["at"] * (p[b] - p[a])
                tau += np.cross(at - p[k], m["kg"] * g)
        tau += np.cross(p[4] - p[k], payload * g)
        hold = STAT["servo_stall_torque_kgf_cm"] * STAT["hold_fraction"]
        out[f"{joint} torque"] = hold - np.linalg.norm(tau) / 10.0
    return out


def assert_agrees(q, payload=0.0):
    """The validator's margins equal the independent ones (pairs within the sampling
    tolerance, and never more generous), and its verdict follows from them."""
    mine = ARM.check(q, payload=payload)
    ref = independent(q, payload)
    got = list(mine.margins.values())
    want = list(ref.values())
    assert len(got) == len(want) == len(safety.model(ARM).labels)
    for label, g, w in zip(ref, got, want, strict=True):
        if "-" in label:  # a pair: sampled distance >= true distance, by < SAMPLING_TOL
            assert w - SAMPLING_TOL - 1e-9 <= g <= w + 1e-9, (label, q, g, w)
        else:
            assert g == pytest.approx(w, abs=1e-9), (label, q, g, w)
    if mine:
        assert min(want) >= -1e-9, (q, ref)  # accepted -> the independent check passes too
        assert mine.reasons == ()
    else:
        assert min(got) < 0 and mine.reasons
    if min(want) < -SAMPLING_TOL:  # a clear violation is always refused
        assert not mine


# ---- property tests -------------------------------------------------------------------------
angles = st.floats(-100.0, 100.0, allow_nan=False)
poses = st.lists(angles, min_size=5, max_size=5)


@settings(max_examples=300, deadline=None)
@given(poses)
def test_accepts_only_what_the_independent_check_accepts(q):
    assert_agrees(q)


@settings(max_examples=100, deadline=None)
@given(poses, st.floats(0.0, 1.5))
def test_torque_rule_with_a_payload_agrees(q, payload):
    assert_agrees(q, payload)


def test_random_poses_both_ways_and_clear_violations_refused():
    rng = np.random.default_rng(7)
    qs = rng.uniform(-95, 95, size=(300, 5))
    verdicts = [bool(ARM.check(q)) for q in qs]
    assert 30 < sum(verdicts) < 270  # the sample really has both kinds
    for q in qs:
        assert_agrees(q)


def test_scalar_and_vector_paths_are_the_same_rules():
    rng = np.random.default_rng(11)
    qs = rng.uniform(-100, 100, size=(4000, 5))
    qs[:50] = np.round(qs[:50])  # whole degrees hit the exact sin/cos branches
    for payload in (0.0, 0.4):
        batch = ARM.check(qs, payload=payload)
        one = [ARM.check(q.tolist(), payload=payload) for q in qs]
        assert batch.ok.tolist() == [bool(c) for c in one]
        want = np.array([list(c.margins.values()) for c in one])
        np.testing.assert_allclose(batch.margins, want, rtol=0, atol=1e-9)
        bad = np.flatnonzero(~batch.ok)[:200]
        assert [batch.reasons[i] for i in bad] == [one[i].reasons for i in bad]


def test_one_pose_geometry_equals_the_kinematics():
    m = safety.model(ARM)
    rng = np.random.default_rng(3)
    qs = rng.uniform(-180, 180, (550, 5))
    qs[500:] = np.round(qs[500:])
    for q in qs:
        r, z = safety.planar_one(m, q.tolist())
        p = ARM.joint_positions(q)
        az = math.radians(q[0])
        np.testing.assert_allclose(np.hypot(p[:, 0], p[:, 1]), np.abs(r), atol=1e-9)
        np.testing.assert_allclose(p[:, 0], np.array(r) * math.cos(az), atol=1e-9)
        np.testing.assert_allclose(p[:, 1], np.array(r) * math.sin(az), atol=1e-9)
        np.testing.assert_allclose(p[:, 2], z, atol=1e-9)


def test_turning_the_base_changes_no_clearance():
    # the reason check_path may leave θ1 out of its step count
    q = np.array([0.0, 20.0, 30.0, -40.0, 10.0])
    ref = list(ARM.check(q).margins.values())[1:]
    for t1 in (-90.0, -33.3, 45.0, 90.0):
        q[0] = t1
        assert list(ARM.check(q).margins.values())[1:] == pytest.approx(ref, abs=1e-9)


# ---- named cases, boundaries --------------------------------------------------------------------
def test_rest_pose_is_valid():
    c = ARM.check([0, 0, 0, 0, 0])
    assert c and c.ok is True and c.reasons == ()


@pytest.mark.parametrize("i", range(5))
def test_each_joint_limit_is_inclusive_and_named(i):
    m = safety.model(ARM)
    for side, limit in (("min", m.joint_min[i]), ("max", m.joint_max[i])):
        q = [0.0, -20.0, 30.0, -10.0, 0.0]  # a pose clear of everything else
        q[i] = limit
        assert ARM.check(q).margins[f"{JOINTS[i]} servo limit"] == pytest.approx(0.0, abs=1e-9)
        assert not any("servo limit" in r for r in ARM.check(q).reasons)
        q[i] = limit + (1e-6 if side == "max" else -1e-6)
        c = ARM.check(q)
        assert not c
        start = f"{JOINTS[i]} 0.0° past its joint range ({m.joint_min[i]:g}° to"
        assert any(r.startswith(start) for r in c.reasons)


def test_limit_reason_names_the_joint_the_amount_and_the_limit():
    c = ARM.check([0, -20, 67, -20, 0])
    # joint degrees only: the elbow's servo max (150°) is joint +60°
    assert c.reasons[0] == "elbow 7.0° past its joint range (-80° to 60°)"


def test_bench_boundary_for_the_gripper():
    # hand level at the height where capsule radius + clearance just touch the bench
    need = COL["capsules"]["gripper"]["radius_mm"] + CLEAR
    assert ARM.check(ARM.ik([220, 0, need]))  # on the boundary (within rounding): valid
    c = ARM.check(ARM.ik([220, 0, need - 0.01]))
    assert not c
    want = "gripper 0.0 mm too close to the bench (wrist 22.0 mm above it, needs 22 mm)"
    assert want in c.reasons


def test_point_below_the_bench_is_named_with_its_depth():
    q = [0, 60, 30, 0, 0]
    p = ARM.joint_positions(q)
    c = ARM.check(q)
    assert not c
    assert f"wrist {-p[3, 2]:.1f} mm below the bench" in c.reasons
    assert f"tool {-p[4, 2]:.1f} mm below the bench" in c.reasons


def test_self_collision_with_the_base_is_refused_with_its_overlap():
    q = [0.0, -50.0, 53.0, 89.0, 0.0]  # past the default's conservative limits: the full travel
    ref = independent(q, cal=WIDE_CAL)
    assert ref["base-gripper"] < -3 and min(v for k, v in ref.items() if k != "base-gripper") >= 0
    assert "wrist 9.0° past its joint range" in ARM.check(q).reasons[0]
    c = WIDE.check(q)
    assert not c and len(c.reasons) == 1 and c.reasons[0].startswith("gripper hits the base (")


def test_clear_violations_are_refused():
    for q in (
        [0, 90, 90, 0, 0],  # folded into the bench
        [0, 0, 0, 0, 100],  # gripper past its servo
        [120, 0, 0, 0, 0],  # base past its servo
        [0, 60, 30, 0, 0],  # reaching into the bench
        [0, -72, 55, 89, 0],  # gripper into the base column
    ):
        assert not ARM.check(q), q


# ---- batches ------------------------------------------------------------------------------------
def test_batch_gives_one_flag_per_pose_and_reasons_on_request():
    qs = np.array([[0, 0, 0, 0, 0], [0, -20, 67, -20, 0], [0, 60, 30, 0, 0]], dtype=float)
    c = ARM.check(qs, reasons=True)
    assert c.ok.dtype == bool and c.ok.tolist() == [True, False, False]
    assert len(c) == 3 and not c and np.asarray(c).tolist() == [True, False, False]
    assert c.reasons[0] == () and c.reasons[1] == ARM.check(qs[1]).reasons
    assert [bool(x) for x in c] == [True, False, False]
    assert c[2].reasons == ARM.check(qs[2]).reasons
    assert ARM.check(qs[:1])  # every pose valid -> truthy
    assert c.margins.shape == (3, len(c.labels))


def test_empty_batch():
    c = ARM.check(np.zeros((0, 5)))
    assert len(c) == 0 and c.ok.shape == (0,)


# ---- bad input ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "q, words",
    [
        ([0, 0, float("nan"), 0, 0], "q[2] is nan"),
        ([0, 0, 0, float("inf"), 0], "q[3] is inf"),
        (np.array([[0, 0, 0, 0, 0], [0, 0, 0, 0, np.nan]]), "q[1, 4] is nan"),
        ([0, 0, 0, 0], "shape (5,) or (N, 5)"),
        (np.zeros((2, 2, 5)), "got shape (2, 2, 5)"),
        ("0 0 0 0 0", "the text"),
        ([0, 0, "a", 0, 0], "numbers"),
        ([0, 0, 10**400, 0, 0], "numbers"),
    ],
)
def test_bad_poses_raise_invalid_input_naming_q(q, words):
    with pytest.raises(InvalidInput) as err:
        ARM.check(q)
    assert isinstance(err.value, ValueError) and words in str(err.value)


@pytest.mark.parametrize("payload", [-1.0, float("nan"), "1", True])
def test_bad_payload(payload):
    with pytest.raises(InvalidInput, match="payload must be a mass in kg"):
        ARM.check([0, 0, 0, 0, 0], payload=payload)


# ---- motions ------------------------------------------------------------------------------------
SWEEP = ([0.0, 21.0, 43.0, -52.0, 0.0], [0.0, 25.0, -7.0, 86.0, 0.0])


def test_a_motion_between_valid_poses_that_sweeps_through_the_bench_is_refused():
    q0, q1 = map(np.array, SWEEP)  # the wrist at 86°: the servo's full travel
    ok = [min(independent(q, cal=WIDE_CAL).values()) >= 0 for q in (q0, q1)]
    assert ok == [True, True]
    mid = ARM.joint_positions((q0 + q1) / 2)
    assert mid[4, 2] < -5  # the tool really goes through the bench half way
    assert WIDE.check(q0) and WIDE.check(q1)
    c = WIDE.check_path(q0, q1)
    assert not c and c.pose is not None
    assert "of the way: " in c.reasons[0] and "bench" in c.reasons[0]
    assert not WIDE.check(c.pose)
    assert WIDE.check_path(q0, q0) and WIDE.check_path(q1, q1)


def test_a_motion_with_an_invalid_end_is_refused():
    c = ARM.check_path([0, 0, 0, 0, 0], [0, 60, 30, 0, 0])
    assert not c and c.reasons[0].startswith("end pose: ")
    c = ARM.check_path([0, 0, 70, 0, 0], [0, 0, 0, 0, 0])
    assert not c and c.reasons[0].startswith("start pose: elbow")
    c = ARM.check_path([0, 0, 70, 0, 0], [0, 60, 30, 0, 0])  # both ends: both reported
    assert c.pose.tolist() == [0, 0, 70, 0, 0]
    assert c.reasons[0].startswith("start pose: ") and c.reasons[-1].startswith("end pose: ")


@settings(max_examples=60, deadline=None)
@given(poses, poses)
def test_no_point_moves_more_than_the_step_between_checked_poses(a, b):
    a[0] = b[0]  # the base turns the arm rigidly about its axis: left out by design
    n = safety.path_samples(ARM, a, b)
    s = np.linspace(0, 1, n + 1)[:, None]
    qs = np.array(a) + s * (np.array(b) - np.array(a))
    p = ARM.joint_positions(qs)
    step = np.linalg.norm(np.diff(p, axis=0), axis=-1).max()
    assert step <= COL["path_step_mm"] + 1e-9


def test_accepted_motions_never_enter_the_clearance_by_more_than_a_step():
    rng = np.random.default_rng(5)
    qs = rng.uniform(-90, 90, size=(6000, 5))
    qs = qs[ARM.check(qs).ok]
    checked = 0
    for k in range(0, len(qs) - 1, 2):
        a, b = qs[k], qs[k + 1]
        c = ARM.check_path(a, b)
        if not c:  # refused: the pose it names is on the way and really breaks a rule
            t = (c.pose - a) @ (b - a) / ((b - a) @ (b - a))
            np.testing.assert_allclose(a + t * (b - a), c.pose, atol=1e-9)
            assert min(independent(c.pose).values()) < SAMPLING_TOL
            continue
        checked += 1
        n = safety.path_samples(ARM, a, b)
        fine = a + np.linspace(0, 1, 4 * n + 1)[:, None] * (b - a)
        p = ARM.joint_positions(fine)
        for c in COL["capsules"].values():  # bench, independently: the lower end of each capsule
            if not c.get("fixed"):
                low = np.minimum(p[:, POINTS.index(c["from"]), 2], p[:, POINTS.index(c["to"]), 2])
                # at most half a step into the clearance between two checked poses
                assert (low - c["radius_mm"] - CLEAR >= -COL["path_step_mm"] / 2 - 1e-9).all()
        checks = ARM.check(fine)
        cols = [i for i, label in enumerate(checks.labels) if " clear of the " in label]
        assert len(cols) == len(COL["pairs"])
        pairs = checks.margins[:, cols]  # self-collision (held equal to the independent one)
        assert (pairs >= -COL["path_step_mm"] - 1e-9).all()
        if checked >= 60:
            break
    assert checked >= 30


def test_path_step_count_follows_the_lever_arms():
    # shoulder 90°: the gripper's far edge is a2 + a3 + a4 + 20 mm = 445 mm from its axis
    assert safety.path_samples(ARM, [0] * 5, [0, 90, 0, 0, 0]) == math.ceil(445 * math.pi / 2 / 2)
    assert safety.path_samples(ARM, [0] * 5, [90, 0, 0, 0, 90]) == 1  # base and gripper only


def test_check_path_wants_one_pose_each():
    with pytest.raises(InvalidInput, match="q0"):
        ARM.check_path([0, 0, float("nan"), 0, 0], [0] * 5)
    with pytest.raises(InvalidInput, match="one pose each"):
        ARM.check_path(np.zeros((2, 5)), [0] * 5)


# ---- choosing among IK branches ----------------------------------------------------------------
def test_valid_only_returns_the_valid_solution():
    q = ARM.ik([200, 0, 150], valid_only=True)
    assert ARM.check(q)
    np.testing.assert_allclose(ARM.fk(q)[:3, 3], [200, 0, 150], atol=1e-9)


def test_near_picks_the_closer_of_two_valid_solutions():
    p = [0, 20, 270]
    both = [q for q in WIDE.ik_all(p) if WIDE.check(q)]
    assert len(both) == 2
    for target in both:
        got = WIDE.ik(p, near=target + np.array([3.0, -2.0, 1.0, 2.0, 0.0]))
        np.testing.assert_allclose(got, target, atol=1e-12)


def test_theta5_is_kept_from_near():
    assert ARM.ik([200, 0, 150], near=[0, 0, 0, 0, 30])[4] == 30.0  # the gripper stays as is
    assert ARM.ik([200, 0, 150], near=[0, 0, 0, 0, 30], theta5=-10)[4] == -10.0
    assert ARM.ik([200, 0, 150], valid_only=True)[4] == 0.0


def test_reachable_only_by_refused_poses_is_no_safe_solution_not_unreachable():
    with pytest.raises(NoSafeSolution) as err:
        ARM.ik([200, 0, 10], valid_only=True)
    exc = err.value
    assert isinstance(exc, Rejected) and not isinstance(exc, Unreachable)
    assert exc.reasons and any("bench" in r for r in exc.reasons)
    assert "within reach" in str(exc)
    with pytest.raises(Unreachable):
        ARM.ik([500, 0, 100], valid_only=True)


def test_choose_ik_restricted_to_a_branch():
    with pytest.raises(NoSafeSolution):  # elbow-down always bends the elbow past its servo
        ARM.ik([200, 0, 150], elbow="down", valid_only=True)


# ---- the command --------------------------------------------------------------------------------
def test_cli_check(capsys):
    assert main(["check", "0", "0", "0", "0", "0"]) == 0
    assert capsys.readouterr().out == "OK\n"
    assert main(["check", "0", "0", "0", "0", "0", "--payload", "1"]) == 1
    out = capsys.readouterr().out
    assert "shoulder must hold 31.8 kgf·cm with a 1 kg payload" in out and "5.1 kgf·cm" in out
    with pytest.raises(SystemExit) as exit_:
        main(["check", "0", "0", "nan", "0", "0"])
    assert exit_.value.code == 2 and "elbow 'nan' is not a finite number" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_:
        main(["check", "0", "0", "0", "0"])
    assert exit_.value.code == 2


def test_raise_if_invalid():
    ARM.check([0, 0, 0, 0, 0]).raise_if_invalid()
    with pytest.raises(Rejected, match="pose refused: wrist 34.5 mm below the bench") as err:
        ARM.check([0, 60, 30, 0, 0]).raise_if_invalid()
    assert err.value.reasons == ARM.check([0, 60, 30, 0, 0]).reasons


def test_the_flattened_one_pose_rules_equal_the_generic_rules():
    m = safety.model(ARM)
    rng = np.random.default_rng(13)
    for q in rng.uniform(-120, 120, size=(2000, 5)).tolist():
        for payload in (0.0, 0.7):
            r, z = safety.planar_one(m, q)
            generic = safety.margins(safety.SCALAR, m, q, r, z, payload)
            assert safety.margins_one(m, q, payload) == pytest.approx(generic, abs=1e-9)


@pytest.mark.parametrize(
    "p, words",
    [
        ([float("nan"), 0, 100], "p[0] is nan"),
        ("abc", "one point (x, y, z)"),
        (["a", "b", "c"], "one point (x, y, z)"),
        ([1, 2], "shape (3,)"),
    ],
)
def test_choose_ik_bad_points(p, words):
    with pytest.raises(InvalidInput) as err:
        ARM.ik(p, valid_only=True)
    assert words in str(err.value)


def test_choose_ik_bad_near_and_branch():
    with pytest.raises(InvalidInput, match="near must"):
        ARM.ik([200, 0, 150], near=[0, 0, 0, 0])
    with pytest.raises(InvalidInput, match="elbow must be 'up' or 'down'"):
        ARM.ik([200, 0, 150], valid_only=True, elbow="sideways")


def test_an_arm_json_of_its_own(tmp_path):
    data = json.loads(json.dumps(DATA))
    data["collision"]["capsules"]["gripper"]["radius_mm"] = 10.0
    path = tmp_path / "arm.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    q = ARM.ik([220, 0, 40])  # gripper level, wrist 40 mm up ...
    q[3] += math.degrees(math.asin(25 / 110))  # ... then tipped down: the tool 15 mm up
    assert ARM.joint_positions(q)[4, 2] == pytest.approx(15.0)
    c = ARM.check(q)
    assert not c and c.reasons == (
        "gripper 7.0 mm too close to the bench (tool 15.0 mm above it, needs 22 mm)",
    )
    arm = Arm()
    arm.geometry_source = str(path)
    assert safety.model(arm).geometry.capsule("gripper").radius_mm == 10.0
    assert arm.check(q)  # a 10 mm gripper needs only 12 mm
