"""Replaying a recording (jerimun.replay, `jerimun replay`): paced by the recorded times, eased in,
back to rest, every step through the validator, stopped within one frame."""

from __future__ import annotations

import threading
import time

import pytest

import jerimun
from jerimun import calibration
from jerimun import protocol as P
from jerimun.errors import Rejected, WrongArm
from jerimun.recording import FORMAT, VERSION, Entry, Recorder, Recording, load
from jerimun.replay import TICK_S, Replayer

FAST = "sim://?baud=0&time_scale=20"


def synthetic(moves, arm="arm-3", gap=0.2):
    """A recording of M frames ``gap`` s apart, each acknowledged by the arm."""
    entries = []
    for i, q in enumerate(moves, start=1):
        wire = P.joints_to_wire(q)
        t = 0.1 + i * gap
        entries.append(Entry(t, ">", P.encode_command(i, "M", *wire, 100).decode().strip()))
        entries.append(Entry(t + 0.002, "<", P.encode_reply(i, True, 100, *wire).decode().strip()))
    head = {"format": FORMAT, "version": VERSION, "arm": arm, "protocol": 2, "port": "sim://",
            "simulated": True, "calibration": calibration.load(None).to_dict()}
    return Recording(head, entries)


def sent_motions(r):
    return [(t, v, q) for t, v, q, _ in r.motions() if v in ("M", "S", "HOME")]


def test_record_then_replay_gives_the_same_poses_within_half_a_degree_and_one_tick(tmp_path):
    path = tmp_path / "orig.jsonl"
    with jerimun.connect(FAST + "&name=arm-3") as link, Recorder(link, path):
        link.enable()
        link.move([20, -10, 15, 0, 0], duration=0.4)
        time.sleep(0.15)
        for k in range(6):  # a slider dragged: the stream
            link.stream([20 + 3 * k, -10, 15, 2 * k, 0])
            time.sleep(0.07)
        time.sleep(0.2)
        link.move([-15, 10, -5, 10, 20], duration=0.3)
        time.sleep(0.1)
        link.home()
    original = load(path)
    again = tmp_path / "again.jsonl"
    with jerimun.connect(FAST) as link:
        with Recorder(link, again):
            report = Replayer(link, original, ease_speed=300).run()
        assert link.state().pose == (0.0,) * 5  # back at rest
    want = sent_motions(original)
    got = sent_motions(load(again))
    assert got[0][2] == want[0][2]  # the ease-in to the first pose, then the recorded steps
    assert got[-1][2] == (0.0,) * 5  # and the return to rest
    got = got[1:-1]
    assert [v for _, v, _ in got] == [v for _, v, _ in want]
    for (tg, _, qg), (tw, _, qw) in zip(got, want, strict=True):
        assert max(abs(a - b) for a, b in zip(qg, qw, strict=True)) <= 0.5
        assert abs((tg - got[0][0]) - (tw - want[0][0])) <= TICK_S, (tg, tw)
    assert report.worst_late <= TICK_S and not report.stopped


def test_stop_ends_the_replay_within_one_frame_and_the_arm_holds():
    moves = [[(-1) ** i * 20, 10, -10 + i, 0, 0] for i in range(30)]
    with jerimun.connect("sim://?baud=0") as link:
        rp = Replayer(link, synthetic(moves, gap=0.1), ease_speed=400)
        rec = Recorder(link).start()
        th = threading.Thread(target=rp.run)
        th.start()
        deadline = time.monotonic() + 10
        while (rp.report is None or len(rp.report.sent) < 3) and time.monotonic() < deadline:
            time.sleep(0.005)
        asked = rec._now()
        rp.stop()
        returned = rec._now()
        th.join(timeout=2 * TICK_S + 0.5)
        assert not th.is_alive()
        state = link.state()
        r = rec.stop()
    assert returned - asked <= TICK_S + 0.2  # stop() itself is quick (a STOP round trip)
    after = [e for e in r.entries if e.dir == ">" and e.t > returned and e.frame() is not None
             and e.frame().verb in ("M", "S", "HOME")]
    assert after == []  # nothing moved the arm after stop() returned
    stops = [e for e in r.entries if e.dir == ">" and e.frame() and e.frame().verb == "STOP"]
    assert stops and asked <= stops[0].t <= returned
    assert len(rp.report.sent) < len(moves) and state.state == "IDLE"


def test_a_recording_from_another_arm_is_refused_and_nothing_is_sent():
    with jerimun.connect(FAST + "&name=arm-5") as link:
        rec = Recorder(link).start()
        with pytest.raises(WrongArm, match="made on the arm named 'arm-3', not on 'arm-5'"):
            Replayer(link, synthetic([[10, 0, 0, 0, 0]]), expect="arm-5").run()
        r = rec.stop()
    assert not [e for e in r.entries if e.dir == ">"]


def test_on_a_real_port_the_arms_own_name_decides():
    from types import SimpleNamespace

    from jerimun.replay import check_arm

    real = SimpleNamespace(name="/dev/rfcomm0", arm_name="arm-5")
    with pytest.raises(WrongArm, match="'arm-3', not on 'arm-5'"):
        check_arm(synthetic([[10, 0, 0, 0, 0]]), real)
    check_arm(synthetic([[10, 0, 0, 0, 0]], arm="arm-5"), real)  # its own: fine


def test_a_step_the_validator_refuses_stops_the_replay_before_anything_moves():
    with jerimun.connect(FAST) as link:
        rec = Recorder(link).start()
        with pytest.raises(Rejected, match=r"step 2 of 3 .* below the bench.*nothing was sent"):
            Replayer(link, synthetic([[10, 0, 0, 0, 0], [0, 80, 60, 0, 0], [0, 0, 0, 0, 0]])).run()
        r = rec.stop()
    verbs = {e.frame().verb for e in r.entries if e.dir == ">" and e.frame()}
    assert verbs <= {"PING", "K"}


def test_jerimun_replay_plays_a_file_and_refuses_a_refused_one(tmp_path, capsys):
    from jerimun.cli import main

    good, bad = tmp_path / "good.jsonl", tmp_path / "bad.jsonl"
    synthetic([[10, 0, 0, 0, 0], [-10, 5, 0, 0, 0]]).save(good)
    synthetic([[10, 0, 0, 0, 0], [0, 80, 60, 0, 0]]).save(bad)
    assert main(["replay", str(good), "--port", FAST, "--ease-speed", "300"]) == 0
    assert "replayed 2 steps" in capsys.readouterr().out
    assert main(["replay", str(bad), "--port", FAST]) == 1
    assert "step 2 of 2" in capsys.readouterr().err
