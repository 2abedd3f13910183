"""The emergency stop in every state, on the real AVR build in simavr (see test_firmware.py).

A ``!`` that came while the arm was OFF used to leave the servo driver frozen for good: ENABLE
answered OK, moves answered OK, MOVING and @DONE, PING reported the new pose, and the pulses
never changed (then a RELAX saved that fictional pose to EEPROM). Here ``!`` comes in OFF, in
IDLE, mid-move and mid-stream; each is followed by ENABLE and a move whose pulses must change
to the commanded widths, and after every stop the pose the arm reports is the pose its pulses
hold.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
import test_firmware as tf
from test_firmware import TOL_US, Raw, expected_us, settled, words

board, firmware = tf.board, tf.firmware  # the fixtures of test_firmware.py


def _pose(ping_words: tuple[str, ...]) -> list[float]:
    return [int(v) / 10 for v in ping_words[3:8]]


def _held(b, after: float = 0.15) -> np.ndarray:
    """The widths the servos hold now (the frames of the next ``after`` simulated seconds)."""
    t = b.sim_time()
    b.wait_sim(t + after)
    return settled(b.frames(), t + 0.02)


def _stop(raw: Raw) -> None:
    raw.send(b"!")
    end = time.monotonic() + 5
    while time.monotonic() < end:
        line = raw.line(0.1)
        if line == b"@ESTOP*35\n":
            return
        if line and line.startswith(b"@"):
            raw.events.append(line)
    raise AssertionError("no @ESTOP after '!'")


def _enable_and_move(b, raw: Raw, q: list[float], *, from_off: bool) -> None:
    """ENABLE (it must recover), then a move to ``q``: the pulses must become q's widths."""
    r = words(raw.cmd("ENABLE"))
    assert r[0] == "OK", r
    if from_off:
        assert r[1] == "1000", r  # the soft start
    raw.wait_event(b"DONE", timeout=20)
    before = _held(b)
    r = words(raw.cmd("M", *[round(v * 10) for v in q], 400))
    assert r[0] == "OK", r  # (lengthened to the speed limits where it must be)
    raw.wait_event(b"DONE", timeout=20)
    got = _held(b)
    want = expected_us(q)
    assert np.abs(before - want).max() > 50, "the move must change the pulses to be a test"
    assert got == pytest.approx(want, abs=TOL_US), f"the servos did not follow: {got} != {want}"
    ping = words(raw.cmd("PING"))
    assert ping[1] == "IDLE" and _pose(ping) == pytest.approx(q, abs=0.05), ping


def _reported_pose_is_held(b, raw: Raw) -> None:
    ping = words(raw.cmd("PING"))
    assert ping[1] == "ESTOP", ping
    assert _held(b) == pytest.approx(expected_us(_pose(ping)), abs=TOL_US), ping


def test_an_estop_in_every_state_is_recoverable_and_never_leaves_the_pose_untrue(board):
    b = board()
    raw = Raw(b.pty)
    try:
        raw.hello()
        # OFF: reported, nothing to freeze; ENABLE's soft start and the next move drive the servos
        _stop(raw)
        assert words(raw.cmd("PING"))[1] == "OFF"
        _enable_and_move(b, raw, [30, -15, 20, -5, 10], from_off=True)

        # IDLE: frozen where it stands
        _stop(raw)
        _reported_pose_is_held(b, raw)
        _enable_and_move(b, raw, [-40, -10, 30, -20, -30], from_off=False)

        # mid-move
        r = words(raw.cmd("M", 500, -300, 400, -200, 300, 2000))
        assert r[0] == "OK", r
        t = b.sim_time()
        while b.sim_time() < t + 0.8:
            raw.cmd("PING")
            time.sleep(0.05)
        _stop(raw)
        _reported_pose_is_held(b, raw)
        _enable_and_move(b, raw, [0, -20, 40, -10, 0], from_off=False)

        # mid-stream: S frames towards a far target, then '!' while it follows
        from jerimun.protocol import encode_command

        target = [600, -300, 200, 300, -400]
        for k in range(8):
            raw.send(encode_command(60 + k, "S", *target))
            time.sleep(0.05)
        assert words(raw.cmd("PING"))[1] == "STREAM"
        _stop(raw)
        _reported_pose_is_held(b, raw)
        _enable_and_move(b, raw, [10, 0, 0, 0, 20], from_off=False)

        # RELAX, then '!' in OFF again: the pose kept is the one the servos held
        raw.cmd("RELAX")
        _stop(raw)
        _enable_and_move(b, raw, [-20, 5, 10, 0, 0], from_off=True)
    finally:
        raw.close()
