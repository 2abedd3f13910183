"""Finding the arm: list the serial ports that may lead to it and greet each with HELLO.

Candidates come from ``serial.tools.list_ports``: USB serial adapters (an Uno's own USB port,
CH340, FTDI, CP210x) and Bluetooth serial ports (Linux ``/dev/rfcomm*``, Windows COM ports whose
hardware id is ``BTHENUM``, macOS ``/dev/cu.*`` other than the built-in ones).

>>> classify("/dev/rfcomm0", "n/a", "n/a")
'bluetooth'
>>> classify("COM7", "Standard Serial over Bluetooth link (COM7)", "BTHENUM\\\\{0000...}")
'bluetooth'
>>> classify("/dev/ttyUSB0", "USB2.0-Serial", "USB VID:PID=1A86:7523 LOCATION=1-1")
'usb-serial'
>>> classify("/dev/cu.Bluetooth-Incoming-Port", "n/a", "n/a")
'skip'
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

from .errors import LinkError

_MAC_BUILTIN = ("Bluetooth-Incoming-Port", "debug-console", "wlan-debug")
KNOWN_USB = {
    "2341": "Arduino",
    "2a03": "Arduino",
    "1a86": "CH340",
    "0403": "FTDI",
    "10c4": "CP210x",
}


@dataclass(frozen=True)
class Candidate:
    """A serial port that may lead to the arm."""

    device: str
    description: str
    kind: str  # "usb-serial", "bluetooth" or "other"


def classify(device: str, description: str, hwid: str) -> str:
    """``'usb-serial'``, ``'bluetooth'``, ``'other'`` or ``'skip'`` (never the arm)."""
    name = device.rsplit("/", 1)[-1]
    if any(b in name for b in _MAC_BUILTIN):
        return "skip"
    if device.startswith("/dev/tty.") and sys.platform == "darwin":
        return "skip"  # macOS: tty.* waits for carrier; cu.* is the one to open
    text = f"{description} {hwid}".lower()
    if name.startswith("rfcomm") or "bthenum" in text or "bluetooth" in text:
        return "bluetooth"
    if "usb" in text or name.startswith(("ttyUSB", "ttyACM", "cu.usb", "cu.wchusb")):
        return "usb-serial"
    if name.startswith("cu.") and sys.platform == "darwin":
        return "bluetooth"  # a paired module shows as /dev/cu.<its name>, e.g. cu.HC-05
    return "other"


def candidates(include_other: bool = False) -> list[Candidate]:
    """Serial ports that may lead to the arm, Bluetooth and USB serial first."""
    from serial.tools import list_ports

    out = []
    for p in list_ports.comports():
        kind = classify(p.device, p.description or "", p.hwid or "")
        if kind == "skip" or (kind == "other" and not include_other):
            continue
        desc = p.description or ""
        vid = f"{p.vid:04x}" if getattr(p, "vid", None) is not None else ""
        if vid in KNOWN_USB and KNOWN_USB[vid] not in desc:
            desc = f"{desc} ({KNOWN_USB[vid]})".strip()
        out.append(Candidate(p.device, desc, kind))
    order = {"bluetooth": 0, "usb-serial": 1, "other": 2}
    return sorted(out, key=lambda c: (order[c.kind], c.device))


@dataclass(frozen=True)
class ProbeResult:
    candidate: Candidate
    ok: bool
    detail: str  # "protocol 1, 5 joints, OFF" or why not


def probe(device: str, *, baud: int = 9600, timeout: float = 2.5) -> str:
    """Greet ``device`` with HELLO; returns a one-line summary or raises LinkError saying why.
    ``timeout`` covers an Uno that resets when its USB port opens (about 2 s)."""
    from .link import connect

    link = connect(device, baud=baud, timeout=0.25, retries=1, hello_timeout=timeout)
    try:
        info = link.info
        assert info is not None
        return f"Jeri-Mun, protocol {info.protocol}, {info.joints} joints, state {info.state}"
    finally:
        link.close()


def probe_all(
    cands: list[Candidate], *, baud: int = 9600, timeout: float = 2.5
) -> list[ProbeResult]:
    out = []
    for c in cands:
        try:
            out.append(ProbeResult(c, True, probe(c.device, baud=baud, timeout=timeout)))
        except LinkError as e:
            first = str(e).split(". ")[0]
            out.append(ProbeResult(c, False, first))
    return out


def advice(cands: list[Candidate], baud: int) -> str:
    """What to check when no port answered."""
    lines = []
    if not cands:
        lines.append("No USB serial or Bluetooth serial port found.")
    else:
        lines.append(f"None of these ports answered HELLO at {baud} baud.")
    lines += [
        "Check:",
        "  - is the arm powered (servo supply and Arduino) and running the kit's firmware?",
        "  - Bluetooth: is the HC-05 paired? Linux: `bluetoothctl` (pair, trust), then "
        "`sudo rfcomm bind 0 <MAC> 1` makes /dev/rfcomm0; Windows: use the 'Outgoing' COM port "
        "of the pairing; macOS: /dev/cu.HC-05 (not /dev/tty.HC-05).",
        "  - USB: is the cable a data cable? Linux: are you in the 'dialout' group?",
        "  - which baud? Over Bluetooth the PC's baud never reaches the HC-05 (the radio "
        "link has none): what must match is the module's data baud (AT+UART, factory 9600, "
        "some clones 38400) and the firmware's (make -C firmware BAUD=..., default 9600). Fix "
        "a mismatch there (docs/hardware.md, 'Setting the HC-05's baud'); --baud matters only "
        f"on a USB cable (you gave {baud}).",
        "  - no hardware? `jerimun sim` runs a simulated arm on a pseudo-terminal, and "
        "connect('sim://') one inside Python.",
    ]
    return "\n".join(lines)
