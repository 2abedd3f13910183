"""Finding the arm: list the serial ports that may lead to it, greet each with HELLO, and
tell the arms apart by the names they give (protocol 2; protocol 1 firmware has none).

Greeting sends HELLO and nothing else: looking for your arm never moves, stops or enables
anyone else's. :func:`find_arm` is what ``jerimun.connect(name="arm-3")`` uses without a port.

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
from typing import Any

from jerimun.errors import ArmNotFound, LinkError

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
    detail: str  # "Jeri-Mun, protocol 2, 5 joints, state OFF" or why not
    name: str | None = None  # the arm's name; None: no arm, or protocol 1 firmware (no name)

    @property
    def shown_name(self) -> str:
        """The name as ``jerimun ports`` prints it (``(no name)`` for protocol 1 firmware)."""
        if not self.ok:
            return "-"
        return self.name if self.name is not None else "(no name)"


def greet(device: str, *, baud: int = 9600, timeout: float = 2.5) -> Any:
    """Greet ``device`` with HELLO (and nothing else); returns the arm's
    :class:`~jerimun.link.ArmInfo` or raises LinkError saying why. ``timeout`` covers an Uno
    that resets when its USB port opens (about 2 s).

    >>> greet("sim://?baud=0&name=arm-3").name
    'arm-3'
    """
    from jerimun.link.opening import hello

    link = hello(device, baud=baud, timeout=0.25, retries=1, hello_timeout=timeout)
    try:
        assert link.info is not None
        return link.info
    finally:
        link.close()


def summary(info: Any) -> str:
    """One line about an arm, from its HELLO."""
    return f"Jeri-Mun, protocol {info.protocol}, {info.joints} joints, state {info.state}"


def probe(device: str, *, baud: int = 9600, timeout: float = 2.5) -> str:
    """Greet ``device`` with HELLO; returns a one-line summary or raises LinkError saying why."""
    return summary(greet(device, baud=baud, timeout=timeout))


def probe_all(
    cands: list[Candidate], *, baud: int = 9600, timeout: float = 2.5
) -> list[ProbeResult]:
    """Greet every candidate; the arms among them, with their names."""
    out = []
    for c in cands:
        try:
            info = greet(c.device, baud=baud, timeout=timeout)
        except LinkError as e:
            first = str(e).split(". ")[0]
            out.append(ProbeResult(c, False, first))
        else:
            out.append(ProbeResult(c, True, summary(info), info.name))
    return out


def find_arm(
    name: str,
    *,
    baud: int = 9600,
    timeout: float = 2.5,
    cands: list[Candidate] | None = None,
    include_other: bool = False,
) -> str:
    """The port of the arm named ``name``, found by greeting each candidate port with HELLO
    (:func:`candidates`, unless ``cands`` is given). Raises ArmNotFound listing the arms that
    did answer (by name and port) when none has that name, or when two have it."""
    from jerimun.link.protocol import check_name

    check_name(name)
    if cands is None:
        cands = candidates(include_other=include_other)
    results = probe_all(cands, baud=baud, timeout=timeout)
    hits = [r for r in results if r.ok and r.name == name]
    if len(hits) == 1:
        return hits[0].candidate.device
    arms = [f"{r.shown_name} on {r.candidate.device}" for r in results if r.ok]
    found = "; ".join(arms) if arms else "no arm at all"
    if len(hits) > 1:
        raise ArmNotFound(
            f"{len(hits)} arms are named {name!r} ({found}): rename all but one "
            "(jerimun name --port PORT NEW-NAME) before connecting by name"
        )
    raise ArmNotFound(
        f"no arm named {name!r} answered on the {len(cands)} port(s) looked at; found: {found}. "
        "Is your arm powered and its Bluetooth module paired with this computer? "
        "`jerimun ports` lists the ports and arms"
    )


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
