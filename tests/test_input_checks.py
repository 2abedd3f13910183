"""Bad input is refused by name at every public door: the kinematics, the validator, the link."""

from __future__ import annotations

import numpy as np
import pytest

import jerimun
from jerimun import Arm, ArmFault, InvalidInput, Unreachable
from jerimun import kinematics as kin


def test_as_pose_and_as_point():
    assert kin.as_pose(np.arange(5)) == [0.0, 1.0, 2.0, 3.0, 4.0]
    assert kin.as_point((1, 2, 3)) == [1.0, 2.0, 3.0]
    with pytest.raises(InvalidInput, match="got the text"):
        kin.as_pose("0 0 0 0 0")
    with pytest.raises(InvalidInput, match=r"shape \(5,\); got .* of shape \(2, 5\)"):
        kin.as_pose(np.zeros((2, 5)))
    with pytest.raises(InvalidInput, match=r"p\[1\] is inf"):
        kin.as_point([0, float("inf"), 0])


def test_theta5_takes_numpy_numbers_but_not_text():
    assert kin.ik([200, 0, 150], theta5=np.float64(12.5))[4] == 12.5
    with pytest.raises(InvalidInput, match="theta5"):
        kin.ik([200, 0, 150], theta5="1")
    with pytest.raises(InvalidInput, match="theta5"):
        kin.ik([200, 0, 150], theta5=True)


def test_an_unreachable_branch_is_named():
    with pytest.raises(Unreachable, match="leaning back over the base is out of reach"):
        kin.ik([200, 0, 150], reach="back")
    assert np.allclose(kin.fk(kin.ik([200, 0, 150]))[:3, 3], [200, 0, 150])


def test_the_validators_ik_refuses_text_like_plain_ik():
    arm = Arm()
    with pytest.raises(InvalidInput, match="numbers"):
        arm.ik(["200", 0, 150], valid_only=True)
    with pytest.raises(InvalidInput, match="theta5"):
        arm.ik([200, 0, 150], valid_only=True, theta5="3")


@pytest.mark.parametrize(
    "settings, words",
    [
        ({"timeout": -1}, "timeout must be a number of seconds above 0"),
        ({"baud": 0}, "baud must be a positive whole number"),
        ({"baud": "9600"}, "baud must be"),
        ({"retries": -3}, "retries must be a whole number"),
        ({"keepalive": float("nan")}, "keepalive"),
        ({"hello_timeout": 0}, "hello_timeout"),
    ],
)
def test_connect_refuses_settings_that_cannot_work(settings, words):
    with pytest.raises(InvalidInput, match=words):
        jerimun.connect("sim://", **settings)


def test_the_link_refuses_bad_poses_and_says_how_to_enable():
    with jerimun.connect("sim://") as link:
        with pytest.raises(InvalidInput, match="got the text"):
            link.move("0 0 0 0 0")
        with pytest.raises(InvalidInput, match=r"q\[2\] is nan"):
            link.move([0, 0, float("nan"), 0, 0])
        with pytest.raises(InvalidInput, match="duration must be a number of seconds"):
            link.move([0, 0, 0, 0, 0], duration="1")
        with pytest.raises(InvalidInput, match="got the text"):
            link.stream("abc")
        with pytest.raises(ArmFault, match=r"call link\.enable\(\) first"):
            link.move([10, 0, 0, 0, 0])
        link.enable()
        link.move([10, 0, 0, 0, 0], duration=0.1)
        assert link.state().pose[0] == pytest.approx(10)


# ---- exactness and the edges of input (issue 14, point 3) ------------------------------------
def test_one_pose_fk_is_exact_at_multiples_of_90_as_the_batch_is():
    assert kin.fk([0, 90, 0, 0, 0])[:3, 3].tolist() == [145.0, 0.0, -217.0]
    grid = np.array(np.meshgrid(*[[-180.0, -90.0, 0.0, 90.0, 270.0]] * 4)).reshape(4, -1).T
    q = np.column_stack([grid, np.zeros(len(grid))])
    batch = kin.fk(q)
    for row, m in zip(q.tolist(), batch, strict=True):
        one = kin.fk(row)
        assert one.tolist() == m.tolist(), row  # bit for bit, not approximately
        # and the position is a sum of whole link lengths
        assert all(float(v).is_integer() for v in one[:3, 3]), (row, one[:3, 3])


@pytest.mark.parametrize(
    "call",
    [
        lambda v: kin.fk([v, 0, 0, 0, 0]),
        lambda v: kin.fk([[0, 0, 0, 0, 0], [0, 0, 0, v, 0]]),
        lambda v: kin.joint_positions([0, v, 0, 0, 0]),
        lambda v: kin.as_pose([0, 0, v, 0, 0]),
        lambda v: kin.ik([200, 0, 150], theta5=v),
        lambda v: Arm().check([0, 0, 0, v, 0]),
        lambda v: Arm().check([[0, 0, 0, 0, 0], [0, 0, 0, v, 0]]),
        lambda v: Arm().ik([200, 0, 150], near=[v, 0, 0, 0, 0]),
        lambda v: Arm().calibration.joint_to_pulse([0, v, 0, 0, 0]),
        lambda v: Arm().check_path([0, 0, 0, 0, 0], [0, v, 0, 0, 0]),
    ],
)
@pytest.mark.parametrize("value", [True, False, np.True_, 10**400, -(10**400), 1e300, 2e9])
def test_booleans_and_huge_angles_are_refused_by_name(call, value):
    with pytest.raises(InvalidInput) as err:
        call(value)
    text = str(err.value)
    if isinstance(value, (bool, np.bool_)):
        assert "True/False" in text
    else:
        assert "too large" in text or "1e+09" in text, text


def test_booleans_as_a_point_and_a_numpy_bool_array():
    with pytest.raises(InvalidInput, match="True/False"):
        kin.ik([True, 0, 150])
    with pytest.raises(InvalidInput, match="True/False"):
        kin.fk(np.zeros(5, dtype=bool))
    with pytest.raises(InvalidInput, match="True/False"):
        Arm().check(np.zeros((2, 5), dtype=bool))
    with pytest.raises(InvalidInput, match="too large"):
        kin.ik([10**400, 0, 150])
    # the largest angle taken still computes; 1 and 0 as ints are angles
    assert kin.fk([1e9, 0, 0, 0, 0]).shape == (4, 4)
    assert kin.fk([1, 0, 0, 0, 0]).tolist() == kin.fk([1.0, 0.0, 0.0, 0.0, 0.0]).tolist()


def test_theta1_is_in_the_half_open_interval_and_minus_zero_is_zero():
    assert kin.ik([-200, -0.0, 150])[0] == 180.0  # atan2(-0.0, -200) is -180°
    assert kin.ik([-200, -0.0, 150], reach="back", tool="backward")[0] == 0.0
    assert kin.ik([-0.0, 0, 300])[0] == 0.0
    batch = kin.ik([[-200, -0.0, 150], [-0.0, -0.0, 300]])
    assert batch[:, 0].tolist() == [180.0, 0.0]
    rng = np.random.default_rng(2)
    for p in rng.uniform(-300, 300, (300, 3)):
        p[1] = rng.choice([p[1], 0.0, -0.0])
        for q in kin.ik_all(p) if kin.reaching_branches(p) else []:
            assert all(-180.0 < v <= 180.0 for v in q[:4])
            assert not any(str(v) == "-0.0" for v in q[:4])


def test_the_link_refuses_booleans_and_huge_angles():
    with jerimun.connect("sim://") as link:
        with pytest.raises(InvalidInput, match="True/False"):
            link.move([True, 0, 0, 0, 0])
        with pytest.raises(InvalidInput, match="too large"):
            link.move([10**400, 0, 0, 0, 0])
