"""The driver against the simulated arm over a REAL pseudo-terminal (as with `jerimun sim`)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest
from pty_kit import PtyArm

import jerimun
from jerimun import LinkLost

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="pseudo-terminals are POSIX")


@pytest.fixture
def pty_arm():
    arm = PtyArm()
    yield arm
    arm.close()


def test_the_driver_moves_the_arm_over_a_pty(pty_arm):
    assert pty_arm.path.startswith("/dev/")
    with jerimun.connect(pty_arm.path, timeout=0.2) as link:
        assert link.info.protocol == 2
        link.enable()
        m = link.move([30, -15, 20, -5, 0], 0.5)
        assert m.done and link.state().pose == (30, -15, 20, -5, 0)
        m = link.move_to([220, -40, 180], 0.3)
        assert m.done
        with pytest.raises(jerimun.Rejected):
            link.move([0, 90, 60, 0, 0])
        for i in range(20):
            link.stream([i, 0, 0, 0, 0])
            time.sleep(0.005)
        time.sleep(0.2)
    moves = [e.target for e in pty_arm.sim.executed if e.verb == "M"]
    assert moves[0] == (300, -150, 200, -50, 0) and len(moves) == 2
    assert [e.target for e in pty_arm.sim.executed if e.verb == "S"][-1] == (190, 0, 0, 0, 0)


def test_two_sessions_on_the_same_arm_send_the_same_bytes_and_both_execute(pty_arm):
    """Each session numbers its frames from 1 again (HELLO makes the arm forget the previous
    session; test_sim checks that rule frame by frame)."""
    for _ in (1, 2):
        with jerimun.connect(pty_arm.path, timeout=0.2) as link:
            link.enable()
            link.move([10, 0, 0, 0, 0], 0.2)
    moves = [e for e in pty_arm.sim.executed if e.verb == "M"]
    assert len(moves) == 2
    assert moves[0].seq == moves[1].seq and moves[0].target == moves[1].target


def test_stale_bytes_in_the_pty_are_flushed_and_never_replayed(pty_arm):
    fd = os.open(pty_arm.path, os.O_RDWR | os.O_NOCTTY)
    os.write(fd, b"#5 ENABLE*")  # half a frame from an earlier program, never finished
    time.sleep(0.1)
    os.close(fd)
    with jerimun.connect(pty_arm.path, timeout=0.2) as link:
        assert link.state().state == "OFF"  # the stale ENABLE did not happen
    assert [e.verb for e in pty_arm.sim.executed] == []


def test_an_arm_still_moving_for_an_earlier_program_is_stopped_on_connect(pty_arm):
    from jerimun.protocol import encode_command

    fd = os.open(pty_arm.path, os.O_RDWR | os.O_NOCTTY)
    os.write(fd, encode_command(1, "ENABLE"))
    time.sleep(1.0 / 20 + 0.1)  # the soft start, at time scale 20
    os.write(fd, encode_command(2, "M", 600, 0, 0, 0, 0, 60000))  # a minute long, even at x20
    time.sleep(0.05)
    os.close(fd)  # that program is gone
    with jerimun.connect(pty_arm.path, timeout=0.2) as link:
        st = link.state()
        assert st.state == "IDLE" and 0 < st.pose[0] < 60
    assert [e.verb for e in pty_arm.sim.executed] == ["ENABLE", "M"]  # and nothing replayed


def test_link_lost_when_the_pty_goes_away_mid_stream():
    arm = PtyArm()
    link = jerimun.connect(arm.path, timeout=0.2)
    link.enable()
    with pytest.raises(LinkLost, match="lost the link"):
        for i in range(400):
            link.stream([i / 10, 0, 0, 0, 0])
            time.sleep(0.005)
            if i == 20:
                arm.close()  # the other end disappears (an unplugged adapter)
    link.close()


def test_jerimun_sim_command_prints_its_pty_and_serves_until_interrupted():
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    # A test run started from a non-interactive shell (`cmd &`, CI) inherits SIGINT ignored, and
    # Python keeps it ignored: give the command the default, as a terminal's Ctrl-C would find it.
    proc = subprocess.Popen(
        [sys.executable, "-m", "jerimun.cli", "sim", "--time-scale", "20"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),  # noqa: PLW1509
    )
    stopped = False
    try:
        first = proc.stdout.readline()
        path = first.rsplit(" on ", 1)[-1].strip()
        assert path.startswith("/dev/"), first
        send = [sys.executable, "-m", "jerimun.cli", "send", "--port", path, "--enable",
                "--angles", "30", "-15", "20", "-5", "0", "--duration", "0.5"]  # fmt: skip
        # --enable shows the first motion and asks; with no terminal to ask on, it refuses
        asked = subprocess.run(send, capture_output=True, text=True, timeout=60,
                               stdin=subprocess.DEVNULL)  # fmt: skip
        assert asked.returncode == 1, asked.stderr
        assert "snaps to that pose" in asked.stdout and "(0, 0, 0, 0, 0)" in asked.stdout
        assert "--yes" in asked.stderr and "not confirmed" in asked.stderr
        done = subprocess.run([*send, "--yes"], capture_output=True, text=True, timeout=60)
        assert done.returncode == 0, done.stderr
        assert "moved to (30, -15, 20, -5, 0)" in done.stdout
        refused = subprocess.run(
            [sys.executable, "-m", "jerimun.cli", "send", "--port", path,
             "--angles", "0", "90", "60", "0", "0"],
            capture_output=True, text=True, timeout=60,
        )  # fmt: skip
        assert refused.returncode == 1 and "bench" in refused.stderr
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
        stopped = True
    finally:
        if not stopped:  # a failed assertion above, or no stop on SIGINT: never leave it running
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, err
    assert "stopped" in out
