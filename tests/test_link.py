"""The driver against the in-process simulated arm (sim://)."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

import jerimun
from jerimun import ArmFault, ArmNotFound, ArmNotResponding, LinkLost, Rejected
from jerimun import protocol as P

FAST = "sim://?baud=0&time_scale=50"


@pytest.fixture
def link():
    with jerimun.connect(FAST, timeout=0.1, keepalive=0.05) as lk:
        lk.enable()
        yield lk


def arm_moves(lk):
    return [e for e in lk.port.sim.executed if e.verb == "M"]


def test_connect_greets_the_arm_and_reads_its_limits():
    with jerimun.connect(FAST) as lk:
        assert lk.info.protocol == 2 and lk.info.joints == 5 and lk.info.state == "OFF"
        assert lk.info.limits[2] == (-90.0, 60.0, 120.0)
        st = lk.state()
        assert (st.state, st.pose, st.enabled) == ("OFF", (0.0,) * 5, False)
        with pytest.raises(ArmFault) as exc:
            lk.move([10, 0, 0, 0, 0], 0.2)
        assert exc.value.code == "DISABLED" and "OFF" in str(exc.value)


def test_move_waits_until_done_and_reports_the_pose(link):
    m = link.move([30, -15, 20, -5, 10], duration=1.0)
    assert m.done and m.target == (30, -15, 20, -5, 10) and m.duration == 1.0
    assert link.state().pose == (30, -15, 20, -5, 10)
    assert link.port.sim.setpoint == (300, -150, 200, -50, 100)
    # rounded to the wire's tenths, and the validated pose is the rounded one
    m = link.move([30.04, -15, 20, -5, 10.06], duration=0)
    assert m.target == (30.0, -15, 20, -5, 10.1) and m.duration > 0  # speed-limited


def test_an_invalid_move_is_rejected_and_nothing_is_sent(link):
    sent = link.port.endpoint.to_arm.sent
    with pytest.raises(Rejected) as exc:
        link.move([0, 90, 60, 0, 0])
    assert any("bench" in r for r in exc.value.reasons)
    assert isinstance(exc.value, ValueError)
    with pytest.raises(Rejected, match="elbow"):
        link.move([0, 0, 61, 0, 0])  # the elbow stops at +60
    assert link.port.endpoint.to_arm.sent == sent
    assert arm_moves(link) == []


def test_the_path_is_checked_not_only_the_target(link):
    a, b = [20, 28, -6, -88, 0], [20, 28, -6, 88, 0]  # the wrist sweeps the gripper down
    arm = link.arm
    assert arm.check(a) and arm.check(b) and not arm.check_path(a, b)  # the premise
    link.move(a, 0.5)
    with pytest.raises(Rejected, match="of the way"):
        link.move(b, 0.5)
    assert [e.target for e in arm_moves(link)] == [(200, 280, -60, -880, 0)]


def test_move_to_goes_through_ik_and_lands_on_the_point(link):
    m = link.move_to([200, 50, 150], duration=0.5)
    tool = link.arm.fk(list(m.target))[:3, 3]
    assert np.allclose(tool, [200, 50, 150], atol=0.6)  # 0.1 deg steps on the wire
    with pytest.raises(jerimun.Unreachable):
        link.move_to([900, 0, 100])


def test_bad_input_is_refused_in_words(link):
    with pytest.raises(jerimun.InvalidInput, match="duration"):
        link.move([0, 0, 0, 0, 0], duration=-1)
    with pytest.raises(jerimun.InvalidInput, match="5 joint"):
        link.move([0, 0, 0])
    with pytest.raises(jerimun.InvalidInput, match="finite"):
        link.stream([0, float("inf"), 0, 0, 0])


def test_a_lost_ack_is_retried_with_the_same_bytes_and_executed_once(link):
    ep = link.port.endpoint
    real_send = ep.to_pc.send
    swallowed = []

    def lose_first_move_reply(data, now):
        if data.startswith(b"$") and b" OK " in data and not swallowed and len(data) > 20:
            swallowed.append(data)
            return
        real_send(data, now)

    sent_frames = []
    real_write = ep.to_arm.send

    def record(data, now):
        sent_frames.append(data)
        real_write(data, now)

    ep.to_pc.send, ep.to_arm.send = lose_first_move_reply, record
    m = link.move([20, 0, 0, 0, 0], 0.2)
    assert swallowed and m.done
    moves = [f for f in sent_frames if b" M " in f]
    assert len(moves) == 2 and moves[0] == moves[1]  # resent, same seq, same bytes
    assert len(arm_moves(link)) == 1  # and executed once


def test_the_arm_not_answering_is_arm_not_responding():
    with jerimun.connect(FAST, timeout=0.05, retries=2) as lk:
        lk.port.endpoint.to_arm.drop = 1.0
        t0 = time.monotonic()
        with pytest.raises(ArmNotResponding, match="3 tries"):
            lk.ping()
        assert time.monotonic() - t0 < 1.0
        lk.port.endpoint.to_arm.drop = 0.0
        assert lk.ping().state == "OFF"  # the link still works afterwards


def test_a_port_that_cannot_be_opened_is_arm_not_found():
    with pytest.raises(ArmNotFound, match="jerimun ports"):
        jerimun.connect("/dev/ttyNOSUCH0")
    with pytest.raises(ArmNotFound) as info:
        jerimun.connect("sim://?bogus=1")
    assert "bogus" in str(info.value) and "paired" not in str(info.value)


def test_nothing_answers_hello_is_arm_not_responding_with_advice():
    with pytest.raises(ArmNotResponding, match="paired"):
        jerimun.connect("loop://", hello_timeout=0.3, timeout=0.1)  # our own echo is no reply


def test_keepalive_lets_a_long_motion_finish_despite_the_watchdog():
    with jerimun.connect("sim://?baud=0&time_scale=1", keepalive=0.1) as lk:
        lk.enable()  # 1 s soft start: longer than the watchdog
        m = lk.move([10, 0, 0, 0, 0], duration=0.8)
        assert m.done and b"WDT" not in b" ".join(e.encode() for e in lk.events)


def test_watchdog_and_estop_become_arm_faults(link):
    m = link.move([40, 0, 0, 0, 0], duration=2.0, wait=False)  # 40 ms at time_scale 50
    link.estop()
    with pytest.raises(ArmFault) as exc:
        m.wait(timeout=2)
    assert exc.value.code == "ESTOP"
    with pytest.raises(ArmFault, match="DISABLED ESTOP"):
        link.move([0, 0, 0, 0, 0], 0.2)
    link.enable()
    frozen = link.state().pose
    assert 0 < frozen[0] < 40
    assert link.move([0, 0, 0, 0, 0], 0.2).done


def test_stop_ends_a_motion_where_it_is(link):
    m = link.move([60, 0, 0, 0, 0], duration=10.0, wait=False)  # 0.2 s at time_scale 50
    time.sleep(0.05)
    link.stop()
    with pytest.raises(ArmFault, match="STOP"):
        m.wait(timeout=1)
    st = link.state()
    assert st.state == "IDLE" and 0 < st.pose[0] < 60


def test_moves_from_other_threads_are_serialized(link):
    errors = []

    def worker(k):
        try:
            for i in range(4):
                link.move([k * 10 + i, 0, 0, 0, 0], 0.05)
        except Exception as e:  # noqa: BLE001
            errors.append(e)

    threads = [threading.Thread(target=worker, args=(k,)) for k in (1, 2, 3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(10)
    assert not errors
    assert len(arm_moves(link)) == 12
    assert sorted(e.target[0] for e in arm_moves(link)) == sorted(
        (k * 10 + i) * 10 for k in (1, 2, 3) for i in range(4)
    )


def test_stream_sends_only_the_newest_target_and_only_when_it_changed():
    with jerimun.connect("sim://?baud=9600&time_scale=5", baud=9600) as lk:
        lk.enable()
        sent0 = lk.stats["stream"]
        t0 = time.monotonic()
        for i in range(300):  # a burst of slider events, far faster than 9600 baud carries
            lk.stream([i / 10, 0, 0, 0, 0])
        burst = time.monotonic() - t0
        time.sleep(0.15)
        n = lk.stats["stream"] - sent0
        capacity = (burst + 0.15) * 960 / 27 + 2
        assert 1 <= n <= capacity
        last = [e for e in lk.port.sim.executed if e.verb == "S"][-1]
        assert last.target == (299, 0, 0, 0, 0)  # the newest always gets through
        for _ in range(5):
            lk.stream([29.9, 0, 0, 0, 0])  # unchanged: nothing more is sent
        time.sleep(0.1)
        assert lk.stats["stream"] - sent0 == n


def test_stream_is_checked_before_sending(link):
    with pytest.raises(Rejected):
        link.stream([0, 90, 60, 0, 0])
    assert [e for e in link.port.sim.executed if e.verb == "S"] == []


def test_link_lost_mid_stream():
    lk = jerimun.connect("sim://?baud=115200&time_scale=5", baud=115200)
    lk.enable()
    m = lk.move([10, 0, 0, 0, 0], 10.0, wait=False)
    lk.port.unplug()
    with pytest.raises(LinkLost, match="lost the link"):
        m.wait(timeout=2)
    with pytest.raises(LinkLost):
        for i in range(100):
            lk.stream([i / 10, 0, 0, 0, 0])
            time.sleep(0.01)
    lk.close()


def test_an_echo_that_differs_from_what_was_sent_stops_the_arm(link):
    """A damaged frame whose CRC still matches (1 in 256 of the multi-byte errors): the arm's
    echo gives it away, the link stops the arm and reports the move as failed."""
    ep = link.port.endpoint
    real = ep.to_arm.send

    def forge(data, now):
        if b" M " in data:  # rewrite the base angle and seal it again
            body = data[: data.rindex(b"*")].split(b" ")
            body[2] = b"123"
            data = P.seal(b" ".join(body))
        real(data, now)

    ep.to_arm.send = forge
    with pytest.raises(ArmFault) as exc:
        link.move([20, 0, 0, 0, 0], 4.0)  # slow: a loaded machine still stops it midway
    assert exc.value.code == "ECHO"
    ep.to_arm.send = real
    time.sleep(0.05)
    assert link.port.sim.state == "IDLE"
    assert link.state().pose[0] < 12.3  # stopped before it got there


def test_a_stream_path_the_validator_refuses_is_not_sent_and_raised_next_time(link):
    a, b = [20, 28, -6, -88, 0], [20, 28, -6, 88, 0]  # both valid; the sweep between is not
    link.stream(a)
    time.sleep(0.1)
    link.stream(b)  # the pose is fine, so this returns; the link thread checks the path
    time.sleep(0.1)
    sent = [e.target for e in link.port.sim.executed if e.verb == "S"]
    assert sent == [(200, 280, -60, -880, 0)]
    with pytest.raises(Rejected, match="stream path"):
        link.stream(a)
    link.stream(a)  # raised once; the stream goes on


def test_sim_url_simulates_the_arm_given_to_connect():
    short = jerimun.Arm(a4=90)
    with jerimun.connect(FAST, arm=short) as lk:
        assert lk.port.sim.arm is short


def test_a_move_drops_a_stream_target_not_yet_sent():
    with jerimun.connect("sim://?baud=1200&time_scale=20", baud=1200) as lk:
        lk.enable()
        lk.stream([5, 0, 0, 0, 0])
        lk.stream([6, 0, 0, 0, 0])  # still waiting for the slow line when the move comes
        lk.move([-10, 0, 0, 0, 0], 0.1)
        time.sleep(0.4)
        assert lk.port.sim.setpoint == (-100, 0, 0, 0, 0)  # the stale 6 deg never followed


def test_an_arm_that_keeps_calling_a_good_frame_malformed_is_reported_in_its_words():
    with jerimun.connect(FAST, timeout=0.05, retries=2) as lk:
        sim = lk.port.sim
        real = sim._line

        def picky(line, now):  # a firmware bug: every PING is a syntax error
            if b"PING" in line:
                return P.encode_reply(P.parse_line(line).seq, False, "SYNTAX", "bad spacing")
            return real(line, now)

        sim._line = picky
        with pytest.raises(ArmFault, match="SYNTAX bad spacing") as exc:
            lk.ping()
        assert exc.value.code == "SYNTAX"
        sim._line = real


def test_latency_injection_delays_each_way():
    with jerimun.connect("sim://?baud=0&delay_ms=40", timeout=0.3) as lk:
        t0 = time.perf_counter()
        lk.ping()
        assert 0.08 <= time.perf_counter() - t0 < 0.5


def test_garbage_from_the_arm_never_breaks_the_link():
    from hypothesis import given, settings
    from hypothesis import strategies as st

    with jerimun.connect(FAST, timeout=0.2) as lk:
        ep = lk.port.endpoint

        @settings(max_examples=60, deadline=None)
        @given(st.binary(max_size=150))
        def inject(junk):
            ep.to_pc.send(junk + b"\n", time.monotonic())

        inject()
        time.sleep(0.05)
        assert lk.ping().state == "OFF"  # still talking, nothing raised in the thread
        assert lk._lost is None and lk.stats["bad_lines"] > 30
