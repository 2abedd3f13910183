"""jerimun.sim_hardware: the simulated servos and pots behave as the real ones would."""

from __future__ import annotations

import numpy as np
import pytest
import serial

import jerimun
from jerimun import Arm, InvalidInput, calibration
from jerimun.sim_hardware import ADC_MAX, Hardware, hand_motion

FAST = "sim://?baud=0&time_scale=20"


def test_a_perfect_arm_is_where_it_is_commanded():
    hw = Hardware()
    q = [10, -20, 30, -40, 50]
    np.testing.assert_allclose(hw.physical_pose(q), q)
    assert hw.true_calibration().to_dict()["joints"] == calibration.load(None).to_dict()["joints"]


def test_a_horn_off_and_a_reversed_servo_move_the_joint_as_a_real_one_would():
    hw = Hardware(zero_error_deg=(2, -3, 0, 5, 0), flipped=(False, False, True, False, False))
    # servo = 90 + q (the default file); joint = (servo - (90 + err)) * dir
    np.testing.assert_allclose(hw.physical_pose([10, 10, 10, 10, 10]), [8, 13, -10, 5, 10])
    # the true calibration undoes it: commanding through it puts the joints where asked
    truth = hw.true_calibration()
    np.testing.assert_allclose(hw.physical_pose([10, 10, 10, 10, 10], truth), [10] * 5)


def test_backlash_stops_a_joint_short_on_the_side_it_came_from():
    hw = Hardware(backlash_deg=1.0, flipped=(False, True, False, False, False))
    up = hw.physical_pose([0, 0, 0, 0, 0], approach=[1, 1, 0, 0, 0])
    down = hw.physical_pose([0, 0, 0, 0, 0], approach=[-1, -1, 0, 0, 0])
    np.testing.assert_allclose(up[:2], [-0.5, 0.5])  # the flipped servo turns its joint back
    np.testing.assert_allclose(down[:2], [0.5, -0.5])


def test_the_same_seed_gives_the_same_arm_and_another_seed_another():
    a, b, c = Hardware.miscalibrated(7), Hardware.miscalibrated(7), Hardware.miscalibrated(8)
    assert a.zero_error_deg == b.zero_error_deg and a.flipped == b.flipped
    assert a.zero_error_deg != c.zero_error_deg
    for seed in range(20):
        hw = Hardware.miscalibrated(seed)
        assert all(1.5 <= abs(e) <= 8.0 for e in hw.zero_error_deg)
        assert sum(hw.flipped) == 1 and not hw.flipped[4]


def test_the_url_gives_the_port_its_hardware_and_reading_follows_the_arm():
    with jerimun.connect(FAST + "&miscal=7") as link:
        hw = link.port.hardware
        assert hw.zero_error_deg == Hardware.miscalibrated(7).zero_error_deg
        link.enable()
        link.move([0, 20, 0, 0, 0], duration=0.3)
        true = hw.physical_pose([0, 20, 0, 0, 0], approach=hw._approach(link.port.sim,
                                                                        calibration.load(None)))
        np.testing.assert_allclose(hw.joints(link), true)
        reading = hw.read_scale(link, "shoulder")
        assert reading % 0.5 == 0 and abs(reading - true[1]) <= 0.3 + 0.25
        np.testing.assert_allclose(hw.tool_position(link), Arm().fk(true)[:3, 3])


def test_a_link_with_the_true_calibration_drives_the_miscalibrated_arm_right():
    hw = Hardware.miscalibrated(3)
    with jerimun.connect(FAST + "&miscal=3", arm=Arm(calibration=hw.true_calibration())) as link:
        link.enable()
        link.move([20, 10, -20, 10, 0], duration=0.3)
        np.testing.assert_allclose(link.port.hardware.joints(link), [20, 10, -20, 10, 0],
                                   atol=0.2 + 1e-9)  # within the backlash


@pytest.mark.parametrize("url, says", [("sim://?miscal=x", "miscal"),
                                       ("sim://?pot_noise=-1", "pot_noise"),
                                       ("sim://?pot_noise=2.5", "pot_noise")])
def test_bad_hardware_options_are_refused_by_name(url, says):
    from jerimun.transports import register

    register()
    with pytest.raises(serial.SerialException, match=says):
        serial.serial_for_url(url)


def test_pots_span_each_joints_range_with_bounded_noise():
    cal = calibration.load(None)
    ends = Hardware().pot_counts(np.vstack([cal.joint_min_deg, cal.joint_max_deg]))
    assert ends.tolist() == [[0] * 5, [ADC_MAX] * 5]
    noisy = Hardware(pot_noise=3, seed=5).pot_counts(np.zeros((500, 5)))
    ideal = Hardware().pot_counts(np.zeros(5))
    assert noisy.dtype.kind == "i" and np.abs(noisy - ideal).max() == 3
    again = Hardware(pot_noise=3, seed=5).pot_counts(np.zeros((500, 5)))
    assert (noisy == again).all()


def test_a_hand_turns_one_knob_smoothly_and_stops():
    m = hand_motion(90, joint=3, to_deg=-40)
    assert (m[:, [0, 1, 2, 4]] == 0).all() and m[0, 3] == 0 and m[-1, 3] == -40
    assert (np.diff(m[:, 3]) <= 0).all()


def test_a_real_port_has_no_simulated_hardware_to_read():
    with pytest.raises(InvalidInput, match="simulated arm"):
        Hardware().joints(object())


@pytest.mark.parametrize("kwargs", [{"zero_error_deg": (1, 2)}, {"backlash_deg": -1},
                                    {"pot_noise": 1.5}, {"scale_noise_deg": float("nan")}])
def test_bad_hardware_is_refused(kwargs):
    with pytest.raises(InvalidInput):
        Hardware(**kwargs)
