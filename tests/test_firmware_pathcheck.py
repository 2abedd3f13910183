"""The arm's own path check has a bound: the real AVR build in simavr (see test_firmware.py).

Checking a whole path before answering took up to 1.2 s of soft float on the 328P (330 pose
evaluations for the worst valid path found by search), during which the arm heard nothing and
its watchdog counted from the frame's arrival. Now a motion frame's handling checks both ends
and at most ``kUpfrontEvals`` (6) poses between; the rest is checked as the motion runs, one
pose per main-loop pass, and the setpoint never passes the stretch already proven (an eased
move waits at its edge). The D13 busy light (channel 6 of the harness's log) is high while a
line is handled and while a pose is checked between frames: its longest pulse is the bound.
"""

from __future__ import annotations

import numpy as np
import pytest
import test_firmware as tf
from test_firmware import F_CPU, TOL_US, Raw, expected_us, settled, words

#: the longest a frame's handling (or one check step between frames) may keep the arm busy,
#: in simulated seconds: 4 pose evaluations of 2.3 to 4.1 ms each (soft float, measured 25 Dec
#: 2026), parsing and the reply: the longest measured is 13 ms
BOUND_S = 0.060

#: a long valid path a search of random valid pairs under the default (uncalibrated) limits
#: found (337 pose evaluations: every joint far), a long shoulder/elbow/wrist move to the
#: shoulder's limit (484) and a 60 degree shoulder move, from home
LONG_MOVES = (
    ([-73.3, -32.6, 49.8, 45.5, -77.9], [-32.5, -78.4, 35.8, -62.3, -70.8]),
    ([0, 0, 0, 0, 0], [0, -80, 40, 60, 0]),
    ([0, 0, 0, 0, 0], [0, -60, 0, 0, 0]),
)


board, firmware = tf.board, tf.firmware  # the fixtures of test_firmware.py


def busy_widths(b) -> list[tuple[float, float]]:
    """(start, width) in simulated seconds of every D13 busy pulse logged so far."""
    out = []
    for line in b.log.read_text().splitlines():
        w = line.split()
        if len(w) == 3 and w[0] == "6":
            out.append((int(w[1]) / F_CPU, int(w[2]) / F_CPU))
    return out


def tenths(q) -> list[int]:
    return [round(v * 10) for v in q]


def move(raw: Raw, q, ms: int) -> tuple[str, ...]:
    r = words(raw.cmd("M", *tenths(q), ms))
    assert r[0] == "OK", r
    return r


def held(b, after: float = 0.15) -> np.ndarray:
    t = b.sim_time()
    b.wait_sim(t + after)
    return settled(b.frames(), t + 0.02)


def test_long_moves_are_checked_within_the_bound_and_complete(board):
    from jerimun import Arm

    arm = Arm()
    b = board()
    raw = Raw(b.pty)
    try:
        raw.enable(timeout=20)
        at = [0.0] * 5
        for start, end in LONG_MOVES:
            assert arm.check_path(start, end), "a valid path, as the PC's validator says"
            assert arm.check_path(at, start)
            move(raw, start, 1500)
            raw.wait_event(b"DONE", timeout=30)
            r = move(raw, end, 1000)
            raw.wait_event(b"DONE", timeout=30)
            assert held(b) == pytest.approx(expected_us(end), abs=TOL_US), (end, r)
            at = end
        widths = busy_widths(b)
    finally:
        raw.close()
    assert len(widths) > 50, "the check steps between frames are on D13 too"
    longest = max(w for _, w in widths)
    assert longest <= BOUND_S, f"the arm was busy {longest * 1000:.1f} ms at once"
    # and the check did take its time, spread over the motion: many steps of ~4 ms
    steps = [w for _, w in widths if 0.002 < w < 0.006]
    assert len(steps) > 100, sorted(w for _, w in widths)[-20:]


def test_a_path_refused_halfway_stops_on_the_proven_stretch_and_says_halt(board):
    """A PC without the validator sends a path that is valid at both ends and far into it, but
    takes the gripper up to 8 mm into the bench's clearance from 43 %: the arm accepts it (its first
    poses are clear), stops before the refused stretch, and says ``@HALT <seq>``; its pulses
    never enter the refused stretch."""
    from jerimun import Arm

    arm = Arm()
    q0 = np.array([-32.2, 34.1, 20.8, -59.2, -59.9])
    q1 = np.array([59.6, -8.2, 33.6, 66.7, 56.8])
    assert arm.check(q0).ok and arm.check(q1).ok and arm.check_path([0] * 5, q0)
    refused = arm.check_path(q0, q1)
    assert not refused and "bench" in refused.reasons[0], refused.reasons
    u_refused = float(np.median((np.asarray(refused.pose) - q0) / (q1 - q0)))
    assert 0.42 < u_refused < 0.44, u_refused  # far into the path: not among the first poses
    b = board()
    raw = Raw(b.pty)
    try:
        raw.enable(timeout=20)
        move(raw, q0, 1500)
        raw.wait_event(b"DONE", timeout=30)
        t_move = b.sim_time()
        r = move(raw, q1, 1500)
        seq = raw.seq
        halt = raw.wait_event(b"HALT", timeout=30)
        assert halt.split(b"*")[0] == b"@HALT %d" % seq, halt
        ping = words(raw.cmd("PING"))
        assert ping[1] == "IDLE", ping
        got = held(b)
        frames = [w for t, w in b.frames() if t > t_move]
    finally:
        raw.close()
    q = np.array([int(v) / 10 for v in ping[3:8]])
    u = (q - q0) / (q1 - q0)
    assert np.ptp(u) < 0.01, "it stopped on the line"
    assert 0.0 < u.mean() < u_refused, (
        f"stopped at {u.mean():.3f} of the way, the refusal is at {u_refused:.3f}")
    assert arm.check(q).ok
    assert got == pytest.approx(expected_us(q), abs=TOL_US)
    # no frame went further along the line than the proven stretch (the wrist's widths)
    w0, w1 = expected_us(q0), expected_us(q1)
    frac = [(w[3] - w0[3]) / (w1[3] - w0[3]) for w in frames if not np.isnan(w[3])]
    assert max(frac) < u_refused, max(frac)
    assert r[1] == "1500"
