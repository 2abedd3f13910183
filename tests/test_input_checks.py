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
