"""Per-arm calibration: conversions, round trips, the default, and malformed files."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jerimun import Arm, CalibrationError, InvalidInput
from jerimun import calibration as calmod
from jerimun.calibration import JOINTS, JointCalibration, load

DEFAULT = json.loads(open(calmod.default_path(), encoding="utf-8").read())


def write(tmp_path, data, name="cal.json"):
    path = tmp_path / name
    path.write_text(json.dumps(data) if not isinstance(data, str) else data, encoding="utf-8")
    return str(path)


# ---- the default --------------------------------------------------------------------------------
def test_default_puts_the_rest_pose_at_servo_90():
    cal = load(None)
    assert cal.joint_to_servo([0, 0, 0, 0, 0]).tolist() == [90.0] * 5
    assert cal.joint_to_pulse([0, 0, 0, 0, 0]).tolist() == [1500.0] * 5
    assert cal.names == JOINTS
    assert [cal[n].channel for n in JOINTS] == [0, 1, 2, 3, 4]


def test_default_is_the_arms_calibration():
    assert Arm().calibration is load(None)
    # conservative until calibrated: 10° inside the servos' travel (611-2389 µs)
    assert Arm().calibration.joint_max_deg.tolist() == [80.0, 80.0, 60.0, 80.0, 80.0]
    assert Arm().calibration.joint_min_deg.tolist() == [-80.0] * 5
    cal = load(None)
    lo = cal.joint_to_pulse(cal.joint_min_deg)
    hi = cal.joint_to_pulse(cal.joint_max_deg)
    assert lo.min() == pytest.approx(611.111, abs=1e-3)
    assert hi.max() == pytest.approx(2388.889, abs=1e-3)


def test_pulse_ends_are_servo_0_and_180():
    j = load(None)["base"]  # the mapping is the servo's full travel; the limits stay inside it
    assert j.pulse_to_servo(500.0) == 0.0 and j.pulse_to_servo(2500.0) == 180.0
    assert j.servo_to_pulse(45.0) == 1000.0 and j.pulse_to_servo(1000.0) == 45.0
    with pytest.raises(InvalidInput, match=r"outside its limits \[10°, 170°\]"):
        j.servo_to_pulse(0.0)


# ---- conversions ---------------------------------------------------------------------------------
joint_cals = st.builds(
    lambda zero, d, lo, span, p0, pspan: JointCalibration(
        "elbow", 2, zero, d, lo, min(lo + span, 180.0), 100.0, p0, p0 + pspan
    ),
    st.floats(0, 180),
    st.sampled_from([1, -1]),
    st.floats(0, 170),
    st.floats(5, 180),
    st.floats(400, 1200),
    st.floats(500, 1500),
)


@settings(max_examples=300, deadline=None)
@given(joint_cals, st.floats(0, 1))
def test_joint_pulse_joint_round_trip(j, frac):
    servo = j.servo_min_deg + frac * (j.servo_max_deg - j.servo_min_deg)
    joint = j.servo_to_joint(servo)
    assert j.joint_min_deg - 1e-9 <= joint <= j.joint_max_deg + 1e-9
    pulse = j.joint_to_pulse(joint)
    assert j.pulse_min_us - 1e-9 <= pulse <= j.pulse_max_us + 1e-9
    assert j.pulse_to_joint(pulse) == pytest.approx(joint, abs=1e-9)
    assert j.joint_to_servo(j.servo_to_joint(servo)) == pytest.approx(servo, abs=1e-12)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(-90, 90), min_size=5, max_size=5))
def test_five_joint_round_trip_on_the_default(q):
    cal = load(None)
    q = np.clip(q, cal.joint_min_deg, cal.joint_max_deg)
    np.testing.assert_allclose(cal.pulse_to_joint(cal.joint_to_pulse(q)), q, atol=1e-9)
    np.testing.assert_allclose(cal.servo_to_joint(cal.joint_to_servo(q)), q, atol=1e-12)


def test_direction_and_offset_map_the_limits():
    j = JointCalibration("wrist", 3, 100.0, -1, 20.0, 170.0, 90.0, 500.0, 2500.0)
    assert j.joint_to_servo(30.0) == 70.0
    assert (j.joint_min_deg, j.joint_max_deg) == (-70.0, 80.0)
    assert j.joint_to_pulse(-70.0) == pytest.approx(500 + 2000 * 170 / 180)


def test_no_pulse_past_the_servo_limits():
    cal = load(None)
    with pytest.raises(
        InvalidInput, match=r"elbow servo angle 151° is outside its limits \[10°, 150°\]"
    ):
        cal.joint_to_pulse([0, 0, 61, 0, 0])
    with pytest.raises(InvalidInput):
        cal["base"].servo_to_pulse(9.5)


def test_batch_conversions_keep_shape():
    cal = load(None)
    q = np.array([[0, 0, 0, 0, 0], [10, -20, 30, -40, 50]], dtype=float)
    assert cal.joint_to_pulse(q).shape == (2, 5)
    np.testing.assert_allclose(cal.pulse_to_joint(cal.joint_to_pulse(q)), q, atol=1e-9)


def test_min_duration_uses_each_joints_max_speed():
    cal = load(None)
    # shoulder 60° at 120°/s = 0.5 s; base 90° at 180°/s = 0.5 s; elbow 90° at 120°/s = 0.75 s
    assert cal.min_duration([0, 0, -30, 0, 0], [90, 60, 60, 0, 0]) == pytest.approx(0.75)


# ---- files -------------------------------------------------------------------------------------
def test_save_and_load_round_trip(tmp_path):
    cal = load(None)
    path = tmp_path / "mine.json"
    cal.save(path)
    back = load(path)
    assert back.joints == cal.joints and back.name == cal.name and back.source == str(path)


def test_an_arm_with_its_own_calibration(tmp_path):
    data = copy.deepcopy(DEFAULT)
    data["joints"]["elbow"].update(zero_deg=80.0, direction=-1, servo_min_deg=20.0)
    arm = Arm(calibration=write(tmp_path, data))
    assert arm.calibration["elbow"].joint_to_servo(0.0) == 80.0
    assert arm.calibration.joint_max_deg[2] == 60.0  # (80 - 20) · 1
    ok = [0.0, -20.0, 55.0, -20.0, 0.0]
    assert arm.check(ok)
    bad = [0.0, -20.0, 61.0, -20.0, 0.0]
    assert not Arm().check([0, -20, 61, -20, 0])  # default: elbow max 60 too
    c = arm.check(bad)
    assert not c and c.reasons[0].startswith("elbow 1.0° past its joint range (")


def test_an_optional_wrist_roll_channel(tmp_path):
    data = copy.deepcopy(DEFAULT)
    data["joints"]["wrist_roll"] = dict(data["joints"]["wrist"], channel=5)
    cal = load(write(tmp_path, data))
    assert cal.names == JOINTS + ("wrist_roll",)
    assert cal["wrist_roll"].joint_to_pulse(0.0) == 1500.0
    assert cal.joint_to_servo([0, 0, 0, 0, 0]).shape == (5,)  # q stays five joints


def test_a_dict_and_a_calibration_are_accepted():
    cal = load(DEFAULT)
    assert cal.joints == load(None).joints and cal.source == "<dict>"
    assert load(cal) is cal


def _broken(change):
    data = copy.deepcopy(DEFAULT)
    change(data)
    return data


BROKEN = [
    (lambda d: d["joints"]["elbow"].update(direction=2), "joints.elbow.direction", "1 or -1"),
    (lambda d: d["joints"]["base"].pop("channel"), "joints.base.channel", "is missing"),
    (lambda d: d["joints"].pop("wrist"), "joints.wrist", "base, shoulder, elbow, wrist, gripper"),
    (lambda d: d["joints"]["wrist"].update(zero=90), "joints.wrist.zero", "allowed: channel"),
    (lambda d: d["joints"].update(elbw={}), "joints.elbw", "is not a joint name"),
    (lambda d: d["joints"]["base"].update(servo_max_deg=200), "servo_max_deg", "0 to 180"),
    (
        lambda d: d["joints"]["base"].update(servo_min_deg=170, servo_max_deg=10),
        "servo_max_deg",
        "greater than servo_min_deg",
    ),
    (lambda d: d["joints"]["base"].update(pulse_min_us=100), "pulse_min_us", "400 to 2700"),
    (lambda d: d["joints"]["base"].update(pulse_max_us="2500"), "pulse_max_us", "must be a number"),
    (lambda d: d["joints"]["base"].update(max_speed_dps=0), "max_speed_dps", "above 0"),
    (lambda d: d["joints"]["base"].update(channel=True), "joints.base.channel", "whole number"),
    (lambda d: d["joints"]["elbow"].update(channel=0), "joints.elbow.channel", "already base's"),
    (lambda d: d["joints"]["base"].update(zero_deg=float("nan")), "zero_deg", "must be"),
    (lambda d: d.update(joints=[]), "joints", "one entry per joint"),
    (lambda d: d.update(colour="red"), "colour", "allowed: name, joints"),
]


@pytest.mark.parametrize("change, key, allowed", BROKEN)
def test_malformed_files_name_the_file_the_key_and_what_is_allowed(tmp_path, change, key, allowed):
    path = write(tmp_path, _broken(change))
    with pytest.raises(CalibrationError) as err:
        load(path)
    text = str(err.value)
    assert text.startswith(path + ": ") and key in text and allowed in text
    assert isinstance(err.value, ValueError)


def test_unreadable_and_non_json_files(tmp_path):
    with pytest.raises(CalibrationError, match="cannot read the calibration file"):
        load(tmp_path / "missing.json")
    path = write(tmp_path, "{ not json")
    with pytest.raises(CalibrationError, match=r"cal.json: not valid JSON .* line 1"):
        load(path)
    with pytest.raises(CalibrationError, match="the top level"):
        load(write(tmp_path, "[1, 2]"))
    with pytest.raises(CalibrationError, match="a file path, a dict or a Calibration"):
        load(42)


def test_a_bad_calibration_surfaces_when_the_arm_first_needs_it(tmp_path):
    arm = Arm(
        calibration=write(tmp_path, _broken(lambda d: d["joints"]["base"].update(direction=0)))
    )
    with pytest.raises(CalibrationError, match="joints.base.direction"):
        arm.check([0, 0, 0, 0, 0])


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.floats(30, 150), st.sampled_from([1, -1])), min_size=5, max_size=5),
    st.lists(st.floats(-120, 120), min_size=5, max_size=5),
)
def test_the_validator_applies_any_calibrations_limits(joints, q):
    data = copy.deepcopy(DEFAULT)
    for name, (zero, d) in zip(JOINTS, joints, strict=True):
        data["joints"][name].update(
            zero_deg=zero, direction=d, servo_min_deg=10.0, servo_max_deg=170.0
        )
    arm = Arm(calibration=data)
    c = arm.check(q)
    for i, (name, (zero, d)) in enumerate(zip(JOINTS, joints, strict=True)):
        servo = zero + d * q[i]
        want = min(servo - 10.0, 170.0 - servo)
        assert c.margins[f"{name} servo limit"] == pytest.approx(want, abs=1e-9)
        named = any(r.startswith(f"{name} ") and "joint range" in r for r in c.reasons)
        assert named == (want < -1e-9)
