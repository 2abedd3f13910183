"""The servo rail, sensed by the slave in simavr (issue 26, item 1): the e-stop that stays stopped.

The e-stop switch cuts the servos' supply. The slave used to read nothing but its UART: the
Timer1 pulses went on into the unpowered servos (back-feeding them through their signal pins),
a move in progress carried on and reported ``@DONE``, and twisting the switch back re-energised
all five servos at once onto the setpoint, at full speed. Now the slave senses the rail on A0
(the harness's ``adc 0 <mV>``: 3000 mV is a 6 V rail through the 1:2 divider, 0 the switch
pressed): cut, every channel is detached from the Timer1 interrupt within two 20 ms frames,
state OFF, ``@RAIL 0``, and the motion cut gets no ``@DONE``; back, ``@RAIL 1`` and nothing
else: no pulse until an ENABLE (the soft start), which is refused ``DISABLED RAIL`` while the
rail is cut.
"""

from __future__ import annotations

import time

import test_firmware as tf
from test_firmware import Raw, words

from jerimun.protocol import encode_command

board, firmware = tf.board, tf.firmware  # the fixtures of test_firmware.py

CUT, BACK = "adc 0 0", "adc 0 3000"
#: from the cut to the last pulse: two frames to be sure (the rail is sampled once a frame),
#: the frame under way, and the pulse in progress
STOP_WITHIN_S = 0.065


def pulses_after(b, t: float) -> list:
    return [p for p in b.records()[0] if p.t > t]


def cut_and_check(b, raw: Raw) -> float:
    """Cut the rail: @RAIL 0, OFF, no pulse after STOP_WITHIN_S. Returns the cut's time."""
    b.command(CUT)
    raw.wait_event(b"RAIL 0", timeout=10, ping_every=None)
    (t_cut,) = b.ran(CUT)[-1:]
    b.wait_sim(t_cut + 0.3)
    late = pulses_after(b, t_cut + STOP_WITHIN_S)
    assert not late, f"pulses into the unpowered servos {late[0].t - t_cut:.3f} s after the cut"
    assert pulses_after(b, t_cut - 0.05), "the servos were driven before the cut"
    assert words(raw.cmd("PING"))[1] == "OFF"
    return t_cut


def restore_and_check(b, raw: Raw) -> None:
    """Restore the rail: @RAIL 1, and nothing moves by itself, not even after a while."""
    b.command(BACK)
    raw.wait_event(b"RAIL 1", timeout=10, ping_every=None)
    (t_back,) = b.ran(BACK)[-1:]
    b.wait_sim(t_back + 0.6)
    assert not pulses_after(b, t_back - 0.2), "a servo was driven when the rail came back"
    assert words(raw.cmd("PING"))[1] == "OFF"


def enable(raw: Raw) -> None:
    r = words(raw.cmd("ENABLE"))
    assert r[:2] == ("OK", "1000"), r  # from OFF: the soft start, one joint every 200 ms
    raw.wait_event(b"DONE", timeout=20)


def test_a_cut_rail_detaches_every_servo_and_only_enable_restarts(board):
    b = board()
    raw = Raw(b.pty)
    try:
        raw.hello()
        # idle: limp, refused until the rail is back, and not restarted when it comes back
        enable(raw)
        cut_and_check(b, raw)
        assert words(raw.cmd("ENABLE")) == ("ERR", "DISABLED", "RAIL")
        assert words(raw.cmd("M", 100, 0, 0, 0, 0, 500)) == ("ERR", "DISABLED", "OFF")
        restore_and_check(b, raw)
        t = b.sim_time()
        enable(raw)  # a confirmed ENABLE: the soft start drives them again
        assert pulses_after(b, t), "ENABLE drives the servos again"

        # mid-move: the move is cut short and never reported done
        r = words(raw.cmd("M", 500, -300, 400, -200, 300, 2000))
        assert r[0] == "OK", r
        seq = raw.seq
        t = b.sim_time()
        while b.sim_time() < t + 0.5:
            raw.cmd("PING")
            time.sleep(0.05)
        cut_and_check(b, raw)
        b.wait_sim(t + 2.5)  # past the move's end
        ping = words(raw.cmd("PING"))
        assert ping[1] == "OFF"
        assert not [e for e in raw.events if e.startswith(b"@DONE %d*" % seq)], raw.events
        pose = [int(v) for v in ping[3:8]]
        assert pose != [500, -300, 400, -200, 300], "the cut move never reached its target"
        restore_and_check(b, raw)
        enable(raw)

        # mid-stream
        for k in range(6):
            raw.send(encode_command(60 + k, "S", 600, -300, 200, 300, -400))
            time.sleep(0.05)
        assert words(raw.cmd("PING"))[1] == "STREAM"
        cut_and_check(b, raw)
        assert words(raw.cmd("S", 0, 0, 0, 0, 0)) == ("ERR", "DISABLED", "OFF")
        restore_and_check(b, raw)
    finally:
        raw.close()


def test_an_arm_powered_up_without_its_rail_refuses_enable(board):
    b = board()
    b.command(CUT)
    raw = Raw(b.pty)
    try:
        raw.hello()  # (its @RAIL 0 came before: HELLO's answer had to be waited for)
        assert words(raw.cmd("ENABLE")) == ("ERR", "DISABLED", "RAIL")
        b.command(BACK)
        raw.wait_event(b"RAIL 1", timeout=10, ping_every=None)
        enable(raw)
    finally:
        raw.close()
    assert b.records()[0], "pulses once ENABLE came"
