"""Arm names (protocol 2, docs/protocol.md 3.1) on the simulated arm: connect to the arm you
mean, refuse another (nothing but HELLO sent to it), old firmware without a name, renaming,
`jerimun ports` listing several simulated arms on several ptys by name, `jerimun name`.

The firmware's side (HELLO, NAME, EEPROM, a reset) is tested in simavr: test_firmware_names.py.
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import pytest
import serial
from pty_kit import PtyArm
from serial.tools import list_ports_common

import jerimun
from jerimun import cli_link, ports
from jerimun import protocol as P
from jerimun.cli import main
from jerimun.errors import ArmFault, ArmNotFound, InvalidInput, LinkError, WrongArm
from jerimun.link import NoNameWarning
from jerimun.sim import SimArm

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="pseudo-terminals are POSIX")


@pytest.fixture
def pty_arms():
    made: list[PtyArm] = []

    def make(**kw) -> PtyArm:
        kw.setdefault("time_scale", 20)
        a = PtyArm(SimArm(validate=False, **kw))
        made.append(a)
        return a

    yield make
    for a in made:
        a.close()


def fake_port(device: str) -> list_ports_common.ListPortInfo:
    p = list_ports_common.ListPortInfo(device, skip_link_detection=True)
    p.description, p.hwid, p.vid = "Standard Serial over Bluetooth link", "BTHENUM\\{0000}", None
    return p


# ---- names on the wire ------------------------------------------------------------------------
@pytest.mark.parametrize(
    "bad", ["Arm-3", "arm 3", "-arm", "", "a" * 21, "arm_3", "arm*3", "ärm"]
)
def test_a_bad_name_is_refused_on_both_sides_saying_what_is_allowed(bad):
    with pytest.raises(InvalidInput, match="1 to 20 characters: a-z, 0-9 and '-'") as e:
        P.check_name(bad)
    assert repr(bad) in str(e.value)
    with pytest.raises(InvalidInput):
        P.encode_command(1, "NAME", bad)
    with pytest.raises(InvalidInput):
        SimArm(name=bad)
    with pytest.raises(InvalidInput, match="1 to 20"):
        jerimun.connect("sim://?baud=0", name=bad)
    # what a sender without these checks would put on the wire: the arm says SYNTAX bad name
    if bad and all(c in "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_"
                   for c in bad):
        sim = SimArm(validate=False, name="arm-1")
        reply = sim.receive(P.seal(f"#4 NAME {bad}"), now=0.0)
        assert P.parse_line(reply).err_text == "bad name" and P.parse_line(reply).seq == 4
        assert sim.name == "arm-1"


def test_good_names_and_the_widest_frames_fit():
    for good in ("arm-3", "a", "0", "bench-07", "z" * 20, "9-lives"):
        assert P.check_name(good) == good
    assert len(P.encode_command(99, "NAME", "z" * 20)) == 33
    # the widest HELLO reply: seq 99, MOVING, five widest limits, a 20-character name
    lims = " ".join(["-999:9999:999"] * 5)
    widest = P.encode_reply(99, True, "JERIMUN", 2, 5, "MOVING", lims, "z" * 20)
    assert len(widest) == P.MAX_REPLY
    assert P.parse_line(widest).words[-1] == "z" * 20


def test_the_sim_names_itself_like_a_new_board_and_renames_only_when_still():
    names = {SimArm(validate=False).name for _ in range(20)}
    assert all(n.startswith("jerimun-") and len(n) == 12 and not P.name_error(n) for n in names)
    assert len(names) > 1  # new boards tell themselves apart (20 equal: p = 65536**-19)
    sim = SimArm(validate=False, name="arm-3", time_scale=10)
    assert P.parse_line(sim.receive(P.encode_command(1, "HELLO"), now=0.0)).words[-1] == "arm-3"
    assert P.parse_line(sim.receive(P.encode_command(2, "NAME", "arm-5"), now=0.0)).words == (
        "OK", "arm-5")
    assert P.parse_line(sim.receive(P.encode_command(3, "HELLO"), now=0.0)).words[-1] == "arm-5"
    sim.receive(P.encode_command(4, "ENABLE"), now=0.0)
    sim.tick(now=1.0)
    sim.receive(P.encode_command(5, "M", 300, 0, 0, 0, 0, 5000), now=1.0)
    assert sim.state == "MOVING"
    busy = sim.receive(P.encode_command(6, "NAME", "arm-7"), now=1.1)
    assert P.parse_line(busy).words == ("ERR", "BUSY", "MOVING") and sim.name == "arm-5"


def test_an_old_firmware_sim_has_no_name_and_no_name_command():
    sim = SimArm(validate=False, protocol=1)
    w = P.parse_line(sim.receive(P.encode_command(1, "HELLO"), now=0.0)).words
    assert w[2] == "1" and len(w) == 5 + 5  # OK JERIMUN 1 5 OFF + five limits, no name
    w = P.parse_line(sim.receive(P.encode_command(2, "NAME", "arm-3"), now=0.0)).words
    assert w == ("ERR", "VERB", "NAME")
    with pytest.raises(InvalidInput, match="protocol must be 1"):
        SimArm(protocol=3)
    with pytest.raises(ArmNotFound, match="protocol is 1"):
        jerimun.connect("sim://?protocol=3")
    with pytest.raises(ArmNotFound, match="'Arm-3' has 'A'"):
        jerimun.connect("sim://?name=Arm-3")


# ---- connect(port, name=) ---------------------------------------------------------------------
def test_the_named_arm_connects_and_moves():
    with jerimun.connect("sim://?baud=0&time_scale=20&name=arm-3", name="arm-3") as link:
        assert link.arm_name == "arm-3" and link.info.name == "arm-3"
        link.enable()
        link.move([10, 0, 0, 0, 0], 0.2)
        assert link.state().pose[0] == 10.0


def test_the_wrong_arm_is_refused_with_nothing_but_hello_sent(pty_arms):
    neighbour = pty_arms(name="arm-5")
    with pytest.raises(WrongArm) as e:
        jerimun.connect(neighbour.path, name="arm-3", timeout=0.3)
    msg = str(e.value)
    assert "'arm-3'" in msg and "'arm-5' answered" in msg and neighbour.path in msg
    assert e.value.wanted == "arm-3" and e.value.answered == "arm-5"
    assert isinstance(e.value, LinkError) and isinstance(e.value, OSError)
    assert neighbour.verbs() == ["HELLO"]  # no PING, no STOP, no ENABLE
    assert neighbour.sim.state == "OFF" and neighbour.sim.executed == []
    # and the right name on the same arm connects
    with jerimun.connect(neighbour.path, name="arm-5", timeout=0.3) as link:
        assert link.arm_name == "arm-5"


def test_a_moving_neighbour_is_not_even_stopped(pty_arms, monkeypatch):
    # the neighbour's own laptop is not in this test (an HC-05 takes one connection at a time;
    # two readers on one pty would steal each other's replies), so its motion must outlast
    # the silence after its sender left: the simulated arm's watchdog waits 10 min here
    monkeypatch.setattr(P, "WATCHDOG_S", 600.0)
    neighbour = pty_arms(name="arm-5", time_scale=1)
    with serial.Serial(neighbour.path, timeout=5) as s:

        def ask(seq: int, verb: str, *args: int) -> tuple[str, ...]:
            s.write(P.encode_command(seq, verb, *args))
            while True:
                line = s.readline()
                assert line, f"no reply to {verb}"
                if line.startswith(b"$%d " % seq):
                    return P.parse_line(line).words

        assert ask(1, "ENABLE")[0] == "OK"
        time.sleep(1.2)  # the soft start: 200 ms a joint
        assert ask(2, "M", 200, 0, 0, 0, 0, 60000)[0] == "OK"  # a minute's move
    assert neighbour.sim.state == "MOVING"
    neighbour.received.clear()
    with pytest.raises(WrongArm, match="'arm-5' answered"):
        jerimun.connect(neighbour.path, name="arm-3", timeout=0.3)
    assert neighbour.verbs() == ["HELLO"]  # no PING, and above all no STOP
    assert neighbour.sim.state == "MOVING"  # still the neighbour's motion, not stopped
    # while connect() without a name (or with the right one) stops an earlier session's motion
    jerimun.connect(neighbour.path, name="arm-5", timeout=0.3).close()
    assert "STOP" in neighbour.verbs() and neighbour.sim.state == "IDLE"


def test_old_firmware_connects_with_a_warning_or_is_refused_when_a_name_is_asked(pty_arms):
    with pytest.warns(NoNameWarning, match="protocol 1 firmware and has no name"):
        link = jerimun.connect("sim://?baud=0&protocol=1")
    with link:
        assert link.info.protocol == 1 and link.arm_name is None
        with pytest.raises(LinkError, match="no NAME command"):
            link.set_name("arm-3")
    old = pty_arms(protocol=1)
    with pytest.raises(WrongArm, match="has no name") as e:
        jerimun.connect(old.path, name="arm-3", timeout=0.3)
    assert e.value.answered is None and old.verbs() == ["HELLO"]
    # a named arm gives no warning
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        jerimun.connect("sim://?baud=0&name=arm-3").close()


def test_renaming_is_kept_by_the_arm_and_reported_from_then_on(pty_arms):
    a = pty_arms(name="arm-1")
    with jerimun.connect(a.path, timeout=0.3) as link:
        assert link.set_name("arm-4") == "arm-4"
        assert link.arm_name == "arm-4"
        with pytest.raises(InvalidInput, match="'ARM-4'"):
            link.set_name("ARM-4")
    assert a.sim.name == "arm-4"
    with pytest.raises(WrongArm, match="'arm-4' answered"):
        jerimun.connect(a.path, name="arm-1", timeout=0.3)
    with jerimun.connect(a.path, name="arm-4", timeout=0.3) as link:
        assert link.hello().name == "arm-4"
    # a reset of the simulated board: a new SimArm with what its EEPROM kept
    assert SimArm(name=a.sim.name).name == "arm-4"


# ---- finding arms by name: ports, connect(name=) ----------------------------------------------
def test_ports_lists_several_arms_by_name_and_connect_finds_one(pty_arms, monkeypatch, capsys):
    arms = [pty_arms(name="arm-1"), pty_arms(name="arm-2"), pty_arms(protocol=1)]
    fake = [fake_port(a.path) for a in arms] + [fake_port("/dev/rfcomm9")]
    monkeypatch.setattr("serial.tools.list_ports.comports", lambda: fake)
    args = argparse.Namespace(baud=9600, timeout=0.5, all=False, no_probe=False)
    assert cli_link.run_ports(args) == 0
    out = capsys.readouterr().out.splitlines()

    def line(dev: str) -> list[str]:
        return next(ln for ln in out if dev in ln).split()

    assert line(arms[0].path)[:3] == ["ARM", "arm-1", arms[0].path]
    assert line(arms[1].path)[:3] == ["ARM", "arm-2", arms[1].path]
    assert line(arms[2].path)[:4] == ["ARM", "(no", "name)", arms[2].path]
    assert line("/dev/rfcomm9")[:3] == ["-", "-", "/dev/rfcomm9"]
    assert all(a.verbs() == ["HELLO"] for a in arms)  # looking is only HELLO
    # connect(name=) with no port greets them and takes the one of that name
    with jerimun.connect(name="arm-2", timeout=0.3, hello_timeout=0.5) as link:
        assert link.name == arms[1].path and link.arm_name == "arm-2"
    with pytest.raises(ArmNotFound, match="no arm named 'arm-7'") as e:
        jerimun.connect(name="arm-7", timeout=0.3, hello_timeout=0.5)
    assert f"arm-1 on {arms[0].path}" in str(e.value) and "(no name) on" in str(e.value)
    with pytest.raises(InvalidInput, match="needs a port"):
        jerimun.connect()


def test_two_arms_with_one_name_are_not_guessed_between(pty_arms, monkeypatch, capsys):
    arms = [pty_arms(name="arm-1"), pty_arms(name="arm-1")]
    monkeypatch.setattr("serial.tools.list_ports.comports",
                        lambda: [fake_port(a.path) for a in arms])
    with pytest.raises(ArmNotFound, match="2 arms are named 'arm-1'"):
        jerimun.connect(name="arm-1", timeout=0.3, hello_timeout=0.5)
    args = argparse.Namespace(baud=9600, timeout=0.5, all=False, no_probe=False)
    assert cli_link.run_ports(args) == 0
    warning = next(ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("warning"))
    assert "2 arms are named 'arm-1'" in warning and all(a.path in warning for a in arms)


# ---- the command line -------------------------------------------------------------------------
def test_send_with_name_moves_the_right_arm_and_refuses_the_wrong_one(pty_arms, capsys):
    a = pty_arms(name="arm-3")
    base = ["send", "--port", a.path, "--timeout", "0.3", "--enable", "--yes",
            "--angles", "5", "0", "0", "0", "0", "--duration", "0.2"]
    assert main([*base, "--name", "arm-5"]) == cli_link.EXIT_WRONG_ARM
    err = capsys.readouterr().err
    assert "'arm-3' answered" in err and "'arm-5'" in err
    assert a.verbs() == ["HELLO"] and a.sim.state == "OFF"
    assert main([*base, "--name", "arm-3"]) == cli_link.EXIT_OK
    assert a.sim.executed[-1].target[0] == 50  # tenths
    assert main([*base, "--name", "Arm 3"]) == cli_link.EXIT_BAD_INPUT
    assert "'Arm 3' has 'A', ' '" in capsys.readouterr().err
    assert main(["send", "--angles", "0", "0", "0", "0", "0"]) == cli_link.EXIT_BAD_INPUT


def test_send_with_only_a_name_finds_the_arm_among_the_ports(pty_arms, monkeypatch, capsys):
    arms = [pty_arms(name="arm-2"), pty_arms(name="arm-3")]
    monkeypatch.setattr("serial.tools.list_ports.comports",
                        lambda: [fake_port(a.path) for a in arms])
    argv = ["send", "--name", "arm-3", "--timeout", "0.3", "--enable", "--yes", "--home"]
    assert main(argv) == cli_link.EXIT_OK
    assert arms[1].sim.state == "IDLE" and [e.verb for e in arms[1].sim.executed][-1] == "HOME"
    assert arms[0].verbs() == ["HELLO"] and arms[0].sim.state == "OFF"  # only looked at
    assert main([*argv[:2], "arm-9", *argv[3:]]) == cli_link.EXIT_NO_ARM
    assert "no arm named 'arm-9'" in capsys.readouterr().err


def test_jerimun_name_sets_the_name_and_prints_the_hc05_commands(pty_arms, capsys):
    a = pty_arms()
    assert main(["name", "--port", a.path]) == 0
    assert capsys.readouterr().out.strip() == a.sim.name  # a new board's jerimun-xxxx
    assert main(["name", "--port", a.path, "arm-3", "--pin", "583920"]) == 0
    out = capsys.readouterr().out
    assert a.sim.name == "arm-3" and "is now 'arm-3'" in out
    for at in ("AT+NAME=arm-3", "AT+PSWD=583920", "AT+RESET"):
        assert f"    {at}\n" in out
    assert main(["name", "--port", a.path, "arm-4"]) == 0  # a random PIN of 6 digits
    pin = next(ln for ln in capsys.readouterr().out.splitlines() if "AT+PSWD=" in ln)
    assert pin.strip()[len("AT+PSWD="):].isdigit() and len(pin.strip()) == len("AT+PSWD=") + 6
    for bad in (["arm_4"], ["arm-4", "--pin", "1234"], ["arm-4", "--pin", "12a4"]):
        assert main(["name", "--port", a.path, *bad]) == cli_link.EXIT_BAD_INPUT
    assert a.sim.name == "arm-4"
    old = pty_arms(protocol=1)
    assert main(["name", "--port", old.path]) == 0
    assert "has no name" in capsys.readouterr().out
    assert main(["name", "--port", old.path, "arm-9"]) == cli_link.EXIT_REFUSED
    assert "no NAME command" in capsys.readouterr().err


def test_jerimun_name_refuses_while_the_arm_moves(pty_arms, capsys):
    a = pty_arms(name="arm-3")
    with jerimun.connect(a.path, timeout=0.3) as link:
        link.enable()
        link.move([20, 0, 0, 0, 0], 30.0, wait=False)
        with pytest.raises(ArmFault, match="BUSY"):
            link.set_name("arm-4")
        link.stop()
    assert a.sim.name == "arm-3"


def test_the_panel_and_lab_pass_the_name_on(pty_arms, monkeypatch, capsys):
    pytest.importorskip("ipywidgets")
    from jerimun import cli_lab
    from jerimun.widgets import ArmPanel

    a = pty_arms(name="arm-5")
    panel = ArmPanel(link=False, name="arm-3", view="inline")
    assert panel.connect(a.path) is False
    assert "&#x27;arm-5&#x27; answered" in panel.status.value or "arm-5" in panel.status.value
    assert a.verbs() == ["HELLO"] and a.sim.state == "OFF"
    monkeypatch.setenv("JERIMUN_ARM_NAME", "arm-5")
    panel = ArmPanel(link=False, view="inline")  # jerimun lab --name arm-5 sets this
    assert panel.arm_name == "arm-5"
    assert panel.connect(a.path) is True and panel.link.arm_name == "arm-5"
    panel.disconnect()
    monkeypatch.setenv("JERIMUN_ARM_NAME", "Arm 5")
    with pytest.raises(InvalidInput, match="'Arm 5'"):
        ArmPanel(link=False, view="inline")
    monkeypatch.delenv("JERIMUN_ARM_NAME")
    assert main(["lab", "--dry-run", "--name", "arm-3"]) == 0
    assert capsys.readouterr().out.startswith("JERIMUN_ARM_NAME=arm-3 ")
    args = argparse.Namespace(notebook=None, voila=False, port=None, no_browser=True,
                              dry_run=True, name="arm 3")
    with pytest.raises(InvalidInput, match="'arm 3'"):
        cli_lab.run(args)


def test_find_arm_refuses_a_bad_name_before_looking():
    with pytest.raises(InvalidInput):
        ports.find_arm("ARM", cands=[])


def test_jerimun_sim_serves_a_named_arm_on_a_pty(tmp_path):
    import os
    import subprocess

    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[1])}
    cmd = [sys.executable, "-m", "jerimun.cli", "sim", "--name", "arm-6"]
    bad = subprocess.run([*cmd[:-1], "Arm 6"], capture_output=True, text=True, env=env,
                         timeout=60)
    assert bad.returncode == cli_link.EXIT_BAD_INPUT and "'Arm 6' has 'A', ' '" in bad.stderr
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True, env=env)
    try:
        first = proc.stdout.readline()
        assert "protocol 2, named 'arm-6'" in first, first
        path = first.rsplit(" on ", 1)[1].strip()
        with jerimun.connect(path, name="arm-6", timeout=0.5) as link:
            assert link.arm_name == "arm-6"
        with pytest.raises(WrongArm, match="'arm-6' answered"):
            jerimun.connect(path, name="arm-3", timeout=0.5)
    finally:
        proc.terminate()
        proc.wait(10)
