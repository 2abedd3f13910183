"""The simulated arm: protocol 2 behaviour frame by frame, on an explicit clock."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from jerimun import protocol as P
from jerimun.sim import Endpoint, JointLimit, SimArm, Wire, limits_from_calibration


def cmd(seq, verb, *args):
    return P.encode_command(seq, verb, *args)


def lines(out: bytes) -> list[P.Frame]:
    return [P.parse_line(x) for x in out.splitlines(keepends=True)]


# The servos' whole travel (±90°, the elbow -90..60°): the kit's default calibration stays 10°
# inside it until an arm is calibrated; the tests below drive the simulated arm out there.
WIDE = tuple(
    JointLimit(-900, 600 if i == 2 else 900, lim.vmax)
    for i, lim in enumerate(limits_from_calibration())
)


def enabled(**kw) -> SimArm:
    sim = SimArm(**kw)
    sim.receive(cmd(1, "HELLO") + cmd(2, "ENABLE"), now=0.0)
    for i, t in enumerate((0.3, 0.6, 0.9)):
        sim.receive(cmd(3 + i, "PING"), now=t)
    assert sim.tick(now=1.0) == P.encode_event("DONE", 2)
    assert sim.state == "IDLE"
    return sim


@pytest.fixture(scope="module")
def validator():
    return SimArm().validator  # the library's, built once


def test_hello_reports_version_joints_state_and_the_calibration_limits():
    sim = SimArm(validate=False, name="arm-3")
    (f,) = lines(sim.receive(cmd(1, "HELLO"), now=0.0))
    assert f.words[:5] == ("OK", "JERIMUN", "2", "5", "OFF")
    want = [f"{lim.lo}:{lim.hi}:{int(lim.vmax)}" for lim in limits_from_calibration()]
    assert list(f.words[5:]) == [*want, "arm-3"]  # protocol 2: the name comes last
    assert want[2] == "-800:600:120"  # elbow: servo 10..150 deg = joint -80..+60 (uncalibrated)


def test_soft_start_takes_200_ms_a_joint_and_ends_at_home():
    sim = SimArm(validate=False)
    (r,) = lines(sim.receive(cmd(2, "ENABLE"), now=0.0))
    assert r.words == ("OK", "1000", "0", "0", "0", "0", "0")
    assert sim.state == "MOVING"
    sim.receive(cmd(3, "PING"), now=0.4)
    sim.receive(cmd(4, "PING"), now=0.8)
    assert sim.tick(now=0.99) == b""
    assert sim.tick(now=1.0) == P.encode_event("DONE", 2)


def test_motion_is_speed_limited_eased_and_synchronized():
    sim = enabled(validate=False)
    # base 60 deg at vmax 180 deg/s: eased peak 1.5x average -> at least 0.5 s; asked 0.2 s
    (r,) = lines(sim.receive(cmd(9, "M", 600, 300, 0, 0, 0, 200), now=1.0))
    assert r.words == ("OK", "500", "600", "300", "0", "0", "0")
    # the shoulder (30 deg at 120 deg/s needs 0.375 s) moves in step with the base
    q = sim.pose(now=1.125)  # u = 0.25: smoothstep 3u^2 - 2u^3 = 0.15625
    assert q[0] == pytest.approx(600 * 0.15625) and q[1] == pytest.approx(300 * 0.15625)
    q = sim.pose(now=1.25)  # halfway in time is halfway in angle
    assert q[:2] == pytest.approx((300, 150))
    sim.receive(cmd(10, "PING"), now=1.4)
    assert sim.tick(now=1.4999) == b""
    assert sim.tick(now=1.5) == P.encode_event("DONE", 9)
    assert sim.setpoint == (600, 300, 0, 0, 0)
    # a longer duration than needed is kept
    (r,) = lines(sim.receive(cmd(11, "M", 0, 0, 0, 0, 0, 3000), now=1.5))
    assert r.words[1] == "3000"


def test_out_of_range_targets_and_durations_are_refused_with_the_limit():
    sim = enabled(validate=False, limits=WIDE)
    (r,) = lines(sim.receive(cmd(7, "M", 0, 0, 601, 0, 0, 500), now=1.0))
    assert (r.seq, r.err_code, r.err_text) == (7, "RANGE", "j3 601>600")
    (r,) = lines(sim.receive(cmd(8, "S", -901, 0, 0, 0, 0), now=1.0))
    assert (r.err_code, r.err_text) == ("RANGE", "j1 -901<-900")
    (r,) = lines(sim.receive(cmd(9, "M", 0, 0, 0, 0, 0, 60001), now=1.0))
    assert (r.err_code, r.err_text) == ("RANGE", "ms 60001>60000")
    assert [e.verb for e in sim.executed] == ["ENABLE"]


def test_the_arm_refuses_a_colliding_pose_itself(validator):
    sim = enabled(validator=validator, limits=WIDE)
    (r,) = lines(sim.receive(cmd(7, "M", 0, 900, 600, 0, 0, 1000), now=1.0))
    assert r.err_code == "COLLISION" and len(r.err_text) <= 24
    assert "bench" in " ".join(sim.refused_reasons[-1])
    (r,) = lines(sim.receive(cmd(8, "S", 0, 900, 600, 0, 0), now=1.0))
    assert r.err_code == "COLLISION"
    assert sim.state == "IDLE" and sim.setpoint == (0, 0, 0, 0, 0)


def test_busy_and_disabled():
    sim = SimArm(validate=False)
    (r,) = lines(sim.receive(cmd(1, "M", 0, 0, 0, 0, 0, 100), now=0.0))
    assert (r.err_code, r.err_text) == ("DISABLED", "OFF")
    sim = enabled(validate=False)
    sim.receive(cmd(7, "M", 300, 0, 0, 0, 0, 1000), now=1.0)
    (r,) = lines(sim.receive(cmd(8, "M", 0, 0, 0, 0, 0, 1000), now=1.1))
    assert (r.err_code, r.err_text) == ("BUSY", "MOVING")
    (r,) = lines(sim.receive(cmd(9, "ENABLE"), now=1.1))
    assert r.err_code == "BUSY"


def test_a_repeated_frame_is_acknowledged_again_and_not_executed_twice():
    sim = enabled(validate=False)
    frame = cmd(7, "M", 300, 0, 0, 0, 0, 1000)
    first = sim.receive(frame, now=1.0)
    again = sim.receive(frame, now=1.1)
    assert again == first and lines(first)[0].ok
    assert [e.seq for e in sim.executed if e.verb == "M"] == [7]
    # the same number with other bytes is a new frame (here: refused, busy)
    (r,) = lines(sim.receive(cmd(7, "M", 200, 0, 0, 0, 0, 1000), now=1.2))
    assert r.err_code == "BUSY"
    # HELLO makes the arm forget: a new session's #7 is executed
    sim.receive(cmd(8, "STOP"), now=1.3)
    sim.receive(cmd(1, "HELLO"), now=1.3)
    (r,) = lines(sim.receive(frame, now=1.3))
    assert r.ok
    assert [e.seq for e in sim.executed if e.verb == "M"] == [7, 7]


def test_an_error_is_not_remembered_so_a_damaged_copy_cannot_unlock_a_second_run():
    sim = enabled(validate=False)
    frame = cmd(7, "M", 300, 0, 0, 0, 0, 100)
    assert lines(sim.receive(frame, now=1.0))[0].ok  # executed; say its OK is lost on the way
    damaged = P.seal(b"#7 M 300 0 0 0 0 1x0")  # a resend, damaged, whose CRC still matches
    (r,) = lines(sim.receive(damaged, now=1.05))
    assert (r.seq, r.err_code) == (7, "SYNTAX")
    assert lines(sim.receive(frame, now=1.1))[0].ok  # the next resend: the remembered reply
    assert [e.seq for e in sim.executed if e.verb == "M"] == [7]  # and still only one run
    # a refused frame sent again is checked again (here: no longer busy, so it runs)
    sim.receive(cmd(8, "PING"), now=1.3)  # #7 ended at 1.25
    assert lines(sim.receive(cmd(10, "M", 100, 0, 0, 0, 0, 300), now=1.3))[0].ok  # until 1.6
    busy = cmd(9, "M", 0, 0, 0, 0, 0, 100)
    assert lines(sim.receive(busy, now=1.4))[0].err_code == "BUSY"
    sim.receive(cmd(11, "PING"), now=1.5)
    assert lines(sim.receive(busy, now=1.7))[-1].ok  # after the @DONE of #10


def test_emergency_stop_is_handled_as_the_byte_arrives_even_mid_frame():
    sim = enabled(validate=False)
    sim.receive(cmd(7, "M", 600, 0, 0, 0, 0, 1000), now=1.0)
    sim.receive(cmd(20, "PING"), now=1.3)  # keeps the watchdog quiet
    half = cmd(8, "PING")[:5]
    out = sim.receive(half + b"!", now=1.5)
    assert out == P.encode_event("ESTOP")
    frozen = sim.setpoint
    assert sim.state == "ESTOP" and frozen[0] == pytest.approx(300)  # halfway, held
    assert sim.pose(now=3.0) == frozen  # no @DONE, no drift
    rest, r = lines(sim.receive(b"NG*94\n" + cmd(9, "M", 0, 0, 0, 0, 0, 500), now=3.0))
    # the rest of the broken frame is an error, the motion is refused until ENABLE
    assert rest.seq is None and rest.err_code == "CRC"
    assert (r.err_code, r.err_text) == ("DISABLED", "ESTOP")
    out = lines(sim.receive(cmd(10, "ENABLE"), now=3.1))
    assert out[0].words[:2] == ("OK", "0") and out[1].words == ("DONE", "10")
    assert sim.state == "IDLE" and sim.setpoint == frozen


def test_watchdog_slows_a_motion_to_a_hold_after_500_ms_without_a_valid_frame():
    sim = enabled(validate=False)
    sim.receive(cmd(7, "M", 600, 0, 0, 0, 0, 2000), now=1.0)
    sim.receive(b"#8 PING*00\n", now=1.3)  # a damaged frame does not count
    assert sim.tick(now=1.4999) == b""
    assert sim.tick(now=1.6) == P.encode_event("WDT", 7)  # the move it stopped
    assert sim.state == "IDLE"
    # not frozen where it was at 1.5 s (u = 1/4, s = 0.15625, ds/dt = 6u(1-u)/T = 0.5625/s):
    # it slows at the acceleration limit, full speed (3/s: 60 deg at 180 deg/s) per 0.25 s,
    # so it comes to rest 0.5625^2 / (2 * 12) further on
    assert sim.setpoint[0] == pytest.approx(600 * (0.15625 + 0.5625**2 / 24))
    assert sim.tick(now=5.0) == b""  # no @DONE: the stopped motion never arrives
    assert sim.setpoint[0] == pytest.approx(600 * (0.15625 + 0.5625**2 / 24))
    # with a PING every 200 ms the same motion completes
    sim = enabled(validate=False)
    sim.receive(cmd(7, "M", 600, 0, 0, 0, 0, 2000), now=1.0)
    out = b""
    for k in range(1, 11):
        out += sim.receive(cmd(10 + k, "PING"), now=1.0 + 0.2 * k)
    assert P.encode_event("DONE", 7) in out and b"WDT" not in out


def _samples(sim, t0, t1, dt=0.001, ping_every=None):
    """The setpoint every ``dt`` from ``t0`` to ``t1``, time running (ticks), with a PING
    every ``ping_every`` seconds if given."""
    import numpy as np

    ts = np.arange(t0, t1 + dt / 2, dt)
    out, next_ping, seq = [], t0, 50
    for t in ts:
        if ping_every is not None and t >= next_ping:
            sim.receive(cmd(seq, "PING"), now=t)
            next_ping, seq = next_ping + ping_every, seq + 1
        sim.tick(now=t)
        out.append(sim.pose(now=t))
    return ts, np.array(out)


def test_watchdog_decelerates_along_the_checked_line_never_jumps():
    import numpy as np

    sim = enabled(validate=False)
    target = np.array([600.0, -300.0, 200.0, 100.0, 0.0])
    sim.receive(cmd(7, "M", *target.astype(int).tolist(), 1200), now=1.0)
    ts, q = _samples(sim, 1.40, 1.90)  # the watchdog fires at 1.5
    sim.tick(now=1.90)
    assert sim.state == "IDLE"
    s = q[:, 0] / target[0]
    assert np.allclose(q, np.outer(s, target), atol=1e-6), "left the straight line"
    v = np.diff(s) / 0.001
    at = np.searchsorted(ts, 1.5)
    u = 0.5 / 1.2
    assert v[at] == pytest.approx(6 * u * (1 - u) / 1.2, rel=0.02)  # still in flight at 1.5
    brake = v[at + 1 :]
    assert np.all(np.diff(brake) <= 1e-9), "the speed only falls"
    full = 1 / (600 / 1800)  # base: 60 deg at 180 deg/s
    moving = brake[brake > 1e-9]
    # it slows at the acceleration limit (full speed in 0.25 s): several ms, not one step
    assert np.diff(moving).min() == pytest.approx(-full / 0.25 * 0.001, rel=0.05)
    assert 0.05 < len(moving) * 0.001 <= 0.25
    assert 0 < s[-1] < 1 and np.all(np.diff(s) >= 0)  # held short of the target


def test_stream_follows_the_checked_straight_line_with_speed_and_acceleration_limits():
    """Every joint together along the line from the setpoint where the S was checked to its
    target (the firmware's rule), not each joint on its own at full speed."""
    import numpy as np

    sim = enabled(validate=False, limits=WIDE)
    vmax = np.array([lim.vmax * 10 for lim in sim.limits])  # tenths per second
    assert sim.receive(cmd(7, "S", 900, 300, -200, 0, 0), now=1.0) == b""
    sim.receive(cmd(8, "PING"), now=1.2)
    start = np.array(sim.pose(now=1.3))
    q1 = np.array([-300.0, 600.0, 100.0, -100.0, 50.0])
    assert sim.receive(cmd(9, "S", *q1.astype(int).tolist()), now=1.3) == b""  # a new target
    ts, q = _samples(sim, 1.3, 2.3, ping_every=0.2)
    sim.tick(now=2.3)
    assert sim.state == "IDLE" and sim.setpoint == tuple(q1)
    d = q1 - start
    s = (q - start) @ d / (d @ d)
    assert np.allclose(q, start + np.outer(s, d), atol=1e-6), "left the checked line"
    assert np.all((s >= -1e-12) & (s <= 1 + 1e-12)) and np.all(np.diff(s) >= -1e-12)
    v = np.diff(q, axis=0) / 0.001
    assert np.all(np.abs(v) <= vmax * 1.001), "a joint beyond its speed limit"
    assert (np.abs(v) / vmax).max() > 0.99, "the slowest joint sets the pace at full speed"
    # the acceleration limit: no joint goes from rest to its full speed in less than 0.25 s
    j = int(np.argmax(np.abs(d) / vmax))  # the joint that sets the pace
    acc = np.diff(v[:, j]) / 0.001
    assert np.abs(acc).max() <= vmax[j] / 0.25 * 1.01
    # from rest, the first S starts slowly: a quarter second to full speed
    sim = enabled(validate=False, limits=WIDE)
    sim.receive(cmd(7, "S", 900, 0, 0, 0, 0), now=1.0)
    f = 1800 / 900  # full speed along this line, 1/s
    assert sim.pose(now=1.1)[0] == pytest.approx(900 * (f / 0.25) * 0.1**2 / 2)


def test_stream_newest_target_wins_at_the_speed_limit_without_replies():
    sim = enabled(validate=False, limits=WIDE)
    assert sim.receive(cmd(7, "S", 900, 0, 0, 0, 0), now=1.0) == b""
    assert sim.state == "STREAM"
    # full speed 180 deg/s = 2 lines a second, reached in 0.25 s: s = 8 * 0.25^2 / 2
    assert sim.pose(now=1.25)[0] == pytest.approx(225)
    assert sim.receive(cmd(8, "S", 0, 0, 0, 0, 0), now=1.25) == b""  # turn back
    # a new line (225 -> 0, full speed 8/s) entered at full speed, braking at 32/s^2 all the way
    assert sim.pose(now=1.35)[0] == pytest.approx(225 * (1 - (8 * 0.1 - 32 * 0.1**2 / 2)))
    sim.receive(cmd(9, "PING"), now=1.5)
    sim.tick(now=1.6)
    assert sim.state == "IDLE" and sim.setpoint == (0, 0, 0, 0, 0)


def test_too_long_lines_get_exactly_err_long_without_a_text():
    sim = SimArm(validate=False, limits=WIDE)
    line41 = P.seal(b"#99 M -900 -900 -900 -900 -900 -60000")  # 41 bytes with its '\n'
    assert len(line41) == 41
    assert sim.receive(line41, now=0.0) == b"$- ERR LONG*A2\n"
    assert sim.receive(b"#1 " + b"9" * 60 + b"\n", now=0.0) == b"$- ERR LONG*A2\n"
    assert sim.receive(line41[:-1] + b"\r\n", now=0.0) == b"$- ERR LONG*A2\n"
    line40 = P.seal(b"#99 M -900 -900 -900 -900 -900 60000")  # the widest frame is fine
    assert sim.receive(line40, now=0.0).startswith(b"$99 ERR DISABLED OFF*")


@pytest.mark.parametrize(
    "body",
    ["$1 OK", "$7 OK 0 300 0 0 0 0", "$5 FOO", "$x OK", "$- ERR LONG", "$7  OK", "@DONE 7",
     "@WDT", "@ BAD", "$1 OK ;", "@DONE;7"],
)
def test_dollar_and_at_lines_are_always_syntax_not_a_command_and_never_a_repeat(body):
    sim = enabled(validate=False)
    frame = cmd(7, "M", 300, 0, 0, 0, 0, 0)
    first = sim.receive(frame, now=1.0)
    want = b"$- ERR SYNTAX not a command*%02X\n" % P.crc8(b"$- ERR SYNTAX not a command")
    for _ in range(2):  # the same answer again: never taken for a repeat
        assert sim.receive(P.seal(body), now=1.01) == want
    assert sim.receive(frame, now=1.02) == first  # and #7 is still the frame remembered
    assert [e.seq for e in sim.executed if e.verb == "M"] == [7]
    # a damaged one is a CRC error first (the order of section 6)
    assert lines(sim.receive(body.encode() + b"*00\n", now=1.03))[0].err_code in ("CRC", "SYNTAX")


def test_soft_start_is_not_stopped_by_the_watchdog_and_stays_moving_after_stop():
    sim = SimArm(validate=False)
    sim.receive(cmd(1, "HELLO") + cmd(2, "ENABLE"), now=0.0)
    assert sim.tick(now=0.7) == b""  # 700 ms of silence: no @WDT during a soft start
    (r,) = lines(sim.receive(cmd(3, "M", 100, 0, 0, 0, 0, 0), now=0.7))
    assert (r.err_code, r.err_text) == ("BUSY", "MOVING")
    (r,) = lines(sim.receive(cmd(4, "HOME"), now=0.7))
    assert (r.err_code, r.err_text) == ("BUSY", "MOVING")
    (r,) = lines(sim.receive(cmd(5, "S", 100, 0, 0, 0, 0), now=0.7))
    assert (r.err_code, r.err_text) == ("BUSY", "MOVING")
    assert lines(sim.receive(cmd(6, "STOP"), now=0.8))[0].ok
    assert lines(sim.receive(cmd(7, "PING"), now=0.8))[0].words[1] == "MOVING"
    assert sim.tick(now=1.0) == b""  # every joint attached: IDLE, but no @DONE (stopped)
    # (its <mseq> is "-": a motion stopped short is never reported as one that finished)
    assert lines(sim.receive(cmd(8, "PING"), now=1.0))[0].words[1:3] == ("IDLE", "-")
    # '!' during a soft start pauses it; ENABLE attaches the joints still limp
    sim = SimArm(validate=False)
    sim.receive(cmd(2, "ENABLE"), now=0.0)
    sim.receive(b"!", now=0.45)  # base, shoulder, elbow attached
    (r,) = lines(sim.receive(cmd(3, "ENABLE"), now=0.6))
    assert r.words[:2] == ("OK", "400") and sim.state == "MOVING"
    assert sim.tick(now=1.0) == P.encode_event("DONE", 3)


def test_soft_start_begins_at_the_pose_kept_in_eeprom_or_home_on_a_new_board():
    sim = SimArm(validate=False, stored_pose=(200, -100, 300, -200, 150))
    (r,) = lines(sim.receive(cmd(2, "ENABLE"), now=0.0))
    assert r.words == ("OK", "1000", "200", "-100", "300", "-200", "150")
    assert sim.pose(now=0.5) == (200, -100, 300, -200, 150)  # nothing moves meanwhile
    assert SimArm(validate=False, stored_pose=(200, 0, 700, 0, 0)).receive(
        cmd(2, "ENABLE"), now=0.0
    ).startswith(b"$2 OK 1000 0 0 0 0 0*")  # outside the limits: home
    # RELAX keeps the pose, as the firmware's EEPROM does; the next ENABLE starts there
    sim = enabled(validate=False)
    sim.receive(cmd(7, "M", 300, -150, 0, 0, 0, 0), now=1.0)
    sim.receive(cmd(8, "PING"), now=1.3)
    sim.receive(cmd(9, "RELAX"), now=1.4)
    assert sim.stored_pose == (300, -150, 0, 0, 0)
    (r,) = lines(sim.receive(cmd(10, "ENABLE"), now=2.0))
    assert r.words == ("OK", "1000", "300", "-150", "0", "0", "0")


def test_too_long_bad_crc_and_wrong_head_get_seqless_errors():
    sim = SimArm(validate=False)
    (r,) = lines(sim.receive(b"#1 " + b"9" * 60 + b"\n", now=0.0))
    assert (r.seq, r.err_code) == (None, "LONG")
    (r,) = lines(sim.receive(b"#1 PING*00\n", now=0.0))
    assert (r.seq, r.err_code, r.err_text) == (None, "CRC", f"want {P.crc8(b'#1 PING'):02X}")
    (r,) = lines(sim.receive(P.encode_reply(1, True), now=0.0))
    assert (r.seq, r.err_code, r.err_text) == (None, "SYNTAX", "not a command")
    assert sim.receive(b"\r\n\n", now=0.0) == b""  # empty lines are ignored
    (r,) = lines(sim.receive(cmd(2, "PING")[:-1] + b"\r\n", now=0.0))  # CR LF is fine
    assert r.ok


def test_wire_paces_bytes_at_the_baud_rate_and_injects_faults():
    w = Wire(baud=9600)
    w.send(b"x" * 40, now=0.0)
    got = w.recv(now=10.0)
    assert got[-1][0] == pytest.approx(40 / 960)
    assert got[0][0] == pytest.approx(1 / 960)
    import random

    w = Wire(drop=0.01, corrupt=0.01, rng=random.Random(5))
    data = bytes(range(256)) * 400
    w.send(data, now=0.0)
    got = bytes(b for _, b in w.recv(now=1.0))
    assert 0.008 < w.dropped / len(data) < 0.012 and 0.008 < w.corrupted / len(data) < 0.012
    assert len(got) == len(data) - w.dropped


def test_endpoint_round_trip_at_9600_baud_takes_the_bytes_time():
    ep = Endpoint(SimArm(validate=False), baud=9600)
    ep.write(cmd(1, "PING"), now=0.0)
    reply = P.encode_reply(1, True, "OFF", "-", 0, 0, 0, 0, 0)
    t_expected = (len(cmd(1, "PING")) + len(reply)) * 10 / 9600
    assert ep.read(now=t_expected - 1e-4) == reply[:-1]
    assert ep.read(now=t_expected + 1e-9) == reply[-1:]


_junk = st.binary(max_size=70).map(lambda b: b.replace(b"\n", b"").replace(b"!", b""))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(_junk, min_size=1, max_size=5))
def test_garbage_lines_never_crash_the_sim_and_each_gets_one_err(lines_):
    sim = SimArm(validate=False)
    for junk in lines_:
        out = sim.receive(junk + b"\n", now=0.0)
        if not junk.rstrip(b"\r"):
            assert out == b""
            continue
        (r,) = lines(out)
        assert r.kind == "$" and r.err_code in P.ERR_CODES


_words = st.lists(
    st.one_of(
        st.sampled_from(sorted(P.VERBS) + ["MOVE", "m", "", "-", "--1", "007", "99999", "-0"]),
        st.integers(-120000, 120000).map(str),
        st.text("0123456789-ABCSMx:,", max_size=7),
    ),
    max_size=9,
)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seq=st.integers(0, 120), words=_words, state=st.sampled_from(["OFF", "IDLE", "ESTOP"]))
def test_fuzzed_frames_with_a_right_crc_never_crash_and_are_answered(seq, words, state):
    sim = SimArm(validate=False)
    if state != "OFF":
        sim = enabled(validate=False)
    if state == "ESTOP":
        sim.receive(b"!", now=1.0)
    body = " ".join([f"#{seq}", *words]).encode()
    out = sim.receive(body + b"*%02X\n" % P.crc8(body), now=1.0)
    replies = [f for f in lines(out) if f.kind == "$"]
    if len(body) + 4 > P.MAX_FRAME:
        assert replies[0].err_code == "LONG"
        return
    try:
        f = P.parse_line(body + b"*%02X" % P.crc8(body))
    except P.ParseError as e:
        assert len(replies) == 1 and replies[0].err_code == e.code
        return
    if f.verb == "S" and not replies:
        assert sim.executed[-1].target == f.args  # taken silently, and valid by range
        return
    if f.verb == "K":  # the keepalive (protocol 2): never answered, nothing executed
        assert out == b"" and not [e for e in sim.executed if e.seq == f.seq and e.verb == "K"]
        return
    assert len(replies) == 1 and replies[0].seq == f.seq
    for e in sim.executed:
        assert all(lim.lo <= v <= lim.hi for v, lim in zip(e.target, sim.limits, strict=True))
