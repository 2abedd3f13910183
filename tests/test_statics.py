"""Statics (premise 2): gravity torque per servo, the rating rule, and the largest payload."""

from __future__ import annotations

import json
from importlib import resources

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jerimun import Arm
from jerimun.statics import gravity_torque, max_payload

ARM = Arm()
DATA = json.loads(resources.files("jerimun").joinpath("data/arm.json").read_text())
MASSES = {m["what"]: m["kg"] for m in DATA["statics"]["masses"]}
STALL = DATA["statics"]["servo_stall_torque_kgf_cm"]
RATING = STALL * DATA["statics"]["hold_fraction"]  # what a servo may hold continuously


def test_rest_pose_by_hand():
    # rest: a2 vertical (elbow straight above the shoulder), a3 and a4 level, reaching +x.
    # levers from the shoulder axis (cm): forearm middle 8.5, wrist servo 17, gripper middle 22.5
    m = MASSES
    arm_only = (
        m["forearm (printed link)"] * 8.5
        + m["wrist servo (MG995, 55 g)"] * 17.0
        + m["gripper with its servo"] * 22.5
    )
    t = gravity_torque(ARM, [0, 0, 0, 0, 0])
    assert t[1] == pytest.approx(arm_only) and t[2] == pytest.approx(arm_only)  # elbow above
    assert t[3] == pytest.approx(m["gripper with its servo"] * 5.5)
    assert t[0] == 0.0 and t[4] == 0.0
    t1 = gravity_torque(ARM, [0, 0, 0, 0, 0], payload=1.0)
    assert t1[1] == pytest.approx(arm_only + 28.0) and t1[3] == pytest.approx(t[3] + 11.0)


def test_hanging_straight_up_loads_nothing():
    q = [0, 0, -90, 0, 0]  # a2, a3, a4 in one vertical line
    assert gravity_torque(ARM, q, payload=1.0) == pytest.approx(np.zeros(5), abs=1e-9)
    assert max_payload(ARM, q) == np.inf
    # the elbow at -90° is past the default's conservative limit (-80°), but no torque rule
    assert not [r for r in ARM.check(q, payload=5.0).reasons if "must hold" in r]


def test_torque_does_not_depend_on_the_base_angle():
    q = np.array([0.0, 30.0, 20.0, -50.0, 0.0])
    ref = gravity_torque(ARM, q, payload=0.3)
    for t1 in (-90, -20, 45, 90):
        q[0] = t1
        np.testing.assert_allclose(gravity_torque(ARM, q, payload=0.3), ref, atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(-90, 60), min_size=5, max_size=5), st.floats(0, 2))
def test_batch_equals_one_by_one_and_torque_is_linear_in_the_payload(q, kg):
    qs = np.array([q, [0, 0, 0, 0, 0]], dtype=float)
    batch = gravity_torque(ARM, qs, payload=kg)
    np.testing.assert_allclose(batch[0], gravity_torque(ARM, q, payload=kg), atol=1e-12)
    # the payload's part is its weight times the horizontal distance from each joint to the tool
    p = ARM.joint_positions(q)
    tool = p[4]
    t0 = gravity_torque(ARM, q)
    for j in (1, 2, 3):
        lever_cm = np.hypot(*(tool[:2] - p[j][:2])) / 10
        assert abs(batch[0][j] - t0[j]) <= kg * lever_cm + 1e-9


def test_holding_torque_past_the_rating_is_refused_with_joint_torque_and_rating():
    c = ARM.check([0, 0, 0, 0, 0], payload=1.0)
    assert not c
    assert (
        "shoulder must hold 31.8 kgf·cm with a 1 kg payload, more than the 5.1 kgf·cm an MG995 "
        "may hold (60% of its 8.5 kgf·cm stall torque)" in c.reasons
    )
    assert any(r.startswith("wrist must hold 11.6 kgf·cm") for r in c.reasons)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-90, 60), min_size=5, max_size=5))
def test_max_payload_is_the_torque_boundary(q):
    kg = max_payload(ARM, q)
    torque_ok = lambda m: all(  # noqa: E731
        v >= 0 for k, v in ARM.check(q, payload=m).margins.items() if "torque" in k
    )
    if kg == np.inf:
        assert torque_ok(100.0)
    elif kg == 0.0:
        assert not torque_ok(1e-6)
    else:
        assert torque_ok(kg * (1 - 1e-9)) and not torque_ok(kg * (1 + 1e-6) + 1e-9)


def test_premise_2_one_kilogram_only_close_over_the_shoulder():
    """The honest answer documented in docs/safety.md: 1 kg is held only by poses with the tool
    within a few cm of the vertical through the wrist, elbow and shoulder; never with the
    gripper level (the paper's IK) since the wrist then needs 11 kgf·cm."""
    from jerimun.workspace import sample

    ws = sample(ARM, 40000, seed=2)
    can = ws.max_payload >= 1.0
    assert 0 < can.sum() < 0.05 * len(can)
    # level gripper (θ2 + θ3 + θ4 = 0): the wrist lever is a4 = 11 cm -> 11 kgf·cm > 8.5
    level = ARM.ik([200, 0, 150])
    assert max_payload(ARM, level) < 0.75
    assert not ARM.check(level, payload=1.0)


# ---- holding is derated: 60 % of the stall torque -----------------------------------------------
def test_the_holding_limit_is_60_percent_of_the_stall_torque():
    from jerimun.collision import load_geometry
    from jerimun.statics import hold_limit

    g = load_geometry()
    assert STALL == 8.5 and DATA["statics"]["hold_fraction"] == 0.6
    assert hold_limit(g) == pytest.approx(5.1) and g.servo_torque_kgf_cm == hold_limit(g)
    assert "_hold" in DATA["statics"] and "overheat" in DATA["statics"]["_hold"]
    # the stretched-out arm needs 8.2 kgf·cm at the shoulder: under the stall torque, but far
    # more than a servo may hold for minutes, so it is refused now
    stretched = [0, 90, -90, 0, 0]
    t = gravity_torque(ARM, stretched)[1]
    assert hold_limit(g) < t < STALL
    c = ARM.check(stretched)  # (its shoulder and elbow are past the conservative limits too)
    assert not c and c.reasons[-1] == (
        f"shoulder must hold {t:.1f} kgf·cm, more than the 5.1 kgf·cm an MG995 may hold "
        "(60% of its 8.5 kgf·cm stall torque)"
    )
    level = [0, 15, -15, 0, 0]  # the farthest the arm holds itself at this height: 5.0 kgf·cm
    assert ARM.check(level) and 4.9 < gravity_torque(ARM, level)[1] < 5.1
    # the paper's rest pose still holds itself, and max_payload is the 5.1 boundary
    assert ARM.check([0, 0, 0, 0, 0])
    kg = max_payload(ARM, [0, 0, 0, 0, 0])
    assert np.max(gravity_torque(ARM, [0, 0, 0, 0, 0], payload=kg)) == pytest.approx(5.1)


def test_an_arm_json_may_set_its_own_fraction_and_an_old_one_is_derated(tmp_path):
    from jerimun.collision import geometry_from_dict

    data = json.loads(json.dumps(DATA))
    data["statics"]["hold_fraction"] = 1.0  # a builder who measured a servo that holds stall
    assert geometry_from_dict(data).servo_torque_kgf_cm == 8.5
    old = json.loads(json.dumps(DATA))
    del old["statics"]["servo_stall_torque_kgf_cm"], old["statics"]["hold_fraction"]
    old["statics"]["servo_torque_kgf_cm"] = 8.5  # the key before the derating: the stall figure
    assert geometry_from_dict(old).servo_torque_kgf_cm == pytest.approx(5.1)
    bad = json.loads(json.dumps(DATA))
    bad["statics"]["hold_fraction"] = 1.5
    with pytest.raises(ValueError, match=r"statics\.hold_fraction must be a fraction"):
        geometry_from_dict(bad)


def test_statics_does_not_import_the_validator():
    import subprocess
    import sys

    code = ("import sys, jerimun.statics as s; from jerimun import Arm; "
            "s.gravity_torque(Arm(), [0, 0, 0, 0, 0]); s.max_payload(Arm(), [0, 0, 0, 0, 0]); "
            "print('jerimun.safety' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
    src = (resources.files("jerimun") / "arm" / "statics.py").read_text()
    assert "from .safety" not in src and "import safety" not in src
