"""`jerimun ports`: candidates from serial.tools.list_ports, probed with HELLO."""

from __future__ import annotations

import argparse
import sys
import threading

import pytest
from serial.tools import list_ports_common

from jerimun import cli_link, ports
from jerimun.sim import Endpoint, SimArm, open_pty, serve_pty

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="pseudo-terminals are POSIX")


def fake_port(device, description, hwid, vid=None):
    p = list_ports_common.ListPortInfo(device, skip_link_detection=True)
    p.description, p.hwid, p.vid = description, hwid, vid
    return p


@pytest.fixture
def pty_arm():
    master, slave, path = open_pty()
    stop = []
    th = threading.Thread(
        target=serve_pty,
        args=(Endpoint(SimArm(validate=False)), master),
        kwargs={"stop": lambda: bool(stop)},
        daemon=True,
    )
    th.start()
    yield path
    stop.append(1)
    th.join(2)


def test_candidates_keep_bluetooth_and_usb_serial_first_and_skip_the_rest(monkeypatch):
    fake = [
        fake_port("/dev/ttyS0", "ttyS0", "PNP0501"),
        fake_port("/dev/ttyACM0", "Arduino Uno", "USB VID:PID=2341:0043", vid=0x2341),
        fake_port("/dev/rfcomm0", "n/a", "n/a"),
        fake_port("/dev/ttyUSB0", "USB2.0-Serial", "USB VID:PID=1A86:7523", vid=0x1A86),
    ]
    monkeypatch.setattr("serial.tools.list_ports.comports", lambda: fake)
    got = ports.candidates()
    assert [c.device for c in got] == ["/dev/rfcomm0", "/dev/ttyACM0", "/dev/ttyUSB0"]
    assert [c.kind for c in got] == ["bluetooth", "usb-serial", "usb-serial"]
    assert "CH340" in got[2].description
    assert "/dev/ttyS0" in [c.device for c in ports.candidates(include_other=True)]


def test_ports_finds_the_arm_among_the_candidates(monkeypatch, capsys, pty_arm):
    fake = [fake_port("/dev/rfcomm7", "n/a", "n/a"), fake_port(pty_arm, "pty", "USB pty")]
    monkeypatch.setattr("serial.tools.list_ports.comports", lambda: fake)
    args = argparse.Namespace(baud=9600, timeout=0.5, all=False, no_probe=False)
    assert cli_link.run_ports(args) == 0
    out = capsys.readouterr().out
    assert "protocol 2, 5 joints, state OFF" in out
    arm_line = next(line for line in out.splitlines() if pty_arm in line)
    assert arm_line.startswith("ARM jerimun-") and "protocol 2, 5 joints, state OFF" in arm_line
    rf_line = next(line for line in out.splitlines() if "/dev/rfcomm7" in line)
    assert rf_line.split()[:3] == ["-", "-", "/dev/rfcomm7"] and "cannot open" in rf_line


def test_no_arm_says_what_to_check(monkeypatch, capsys):
    monkeypatch.setattr("serial.tools.list_ports.comports", lambda: [])
    args = argparse.Namespace(baud=38400, timeout=0.2, all=False, no_probe=False)
    assert cli_link.run_ports(args) == cli_link.EXIT_NO_ARM
    out = capsys.readouterr().out
    for hint in ("paired", "rfcomm bind", "Outgoing", "/dev/cu.HC-05", "baud", "jerimun sim"):
        assert hint in out
    # a baud mismatch over Bluetooth is fixed on the module or in the firmware, not on the PC
    assert "AT+UART" in out and "BAUD=" in out and "never reaches the HC-05" in out
    assert "try `jerimun ports --baud" not in out
