"""Record a session with the arm: every frame sent and received, with its time.

A :class:`Recorder` puts a :class:`Spy` between a :class:`~jerimun.link.Link` and its port (the
link never knows: it reads and writes the spy as it did the port), and writes what went by to a
recording file, JSON lines (``docs/protocol.md``, section 10): a header with the arm's name and
firmware (protocol) version from its HELLO and the calibration in force, then one line per frame,
``{"t": seconds, "dir": ">" or "<", "line": "..."}``, ``t`` on the monotonic clock from the start
of the recording, ``>`` sent to the arm, ``<`` received from it. Notes a program adds
(:meth:`Recorder.mark`, e.g. a measured arrival) are lines ``{"t": ..., "note": kind, ...}``.

>>> import jerimun, tempfile, os
>>> from jerimun.recording import Recorder, load
>>> path = os.path.join(tempfile.mkdtemp(), "session.jsonl")
>>> with jerimun.connect("sim://?baud=0&time_scale=20&name=arm-3") as link:
...     with Recorder(link, path) as rec:
...         _ = link.enable()
...         _ = link.move([30, -15, 20, -5, 0], duration=1.0)
>>> r = load(path)
>>> r.arm_name, r.protocol, r.simulated
('arm-3', 2, True)
>>> [(verb, target) for _, verb, target, _ in r.motions()]
[('ENABLE', None), ('M', (30.0, -15.0, 20.0, -5.0, 0.0))]
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

from jerimun.errors import InvalidInput
from jerimun.link import protocol as P

FORMAT = "jerimun-recording"
VERSION = 1
#: the file a student hands in beside the lab 7 notebook (docs/instructor.md)
HANDIN_NAME = "lab7-recording.jsonl"


class RecordingError(InvalidInput):
    """A recording file that cannot be read, or is not a Jeri-Mun recording."""


@dataclass(frozen=True)
class Entry:
    """One line of a recording after its header: a frame (``dir`` ``>`` sent, ``<`` received,
    ``line`` without its ``\\n``) or a note (``dir`` ``"note"``, ``line`` its kind, ``data``)."""

    t: float
    dir: str
    line: str
    data: dict[str, Any] = field(default_factory=dict)

    def frame(self) -> P.Frame | None:
        """The parsed frame (None for a note, the lone ``!`` or a line that does not parse)."""
        if self.dir == "note":
            return None
        try:
            return P.parse_line(self.line.encode("ascii"))
        except (P.ParseError, UnicodeEncodeError):
            return None


@dataclass
class Recording:
    """A recording: its ``header`` (a dict) and ``entries`` (:class:`Entry`, in time order)."""

    header: dict[str, Any]
    entries: list[Entry]

    @property
    def arm_name(self) -> str | None:
        return self.header.get("arm")

    @property
    def protocol(self) -> int | None:
        return self.header.get("protocol")

    @property
    def simulated(self) -> bool:
        return bool(self.header.get("simulated"))

    def calibration(self) -> Any:
        """The calibration in force when it was recorded (a :class:`~.calibration.Calibration`)."""
        from jerimun.arm import calibration

        cal = self.header.get("calibration")
        return calibration.load(None) if cal is None else calibration.from_dict(cal, "recording")

    def notes(self, kind: str | None = None) -> list[Entry]:
        """The notes (of one ``kind``), in time order."""
        return [e for e in self.entries if e.dir == "note" and (kind is None or e.line == kind)]

    def motions(self) -> list[tuple[float, str, tuple[float, ...] | None, float]]:
        """What the arm was told to do and accepted: ``(t, verb, target deg, duration s)``.

        ``M`` and ``HOME`` with an ``OK`` reply (the target and duration the arm echoed),
        ``ENABLE`` (target None), ``S`` stream targets the arm did not refuse, and ``STOP``.
        A command resent with the same sequence number before its reply came counts once.
        """
        out: list[tuple[float, str, tuple[float, ...] | None, float]] = []
        pending: dict[int, tuple[float, str]] = {}  # seq -> (time sent, verb), awaiting a reply
        seen_streams: dict[int, int] = {}  # seq -> index in out, until refused
        for e in self.entries:
            f = e.frame()
            if f is None:
                continue
            if e.dir == ">" and f.kind == "#":
                if f.verb in ("M", "HOME", "ENABLE", "STOP") and f.seq not in pending:
                    pending[f.seq] = (e.t, f.verb)  # type: ignore[index]
                elif f.verb == "S":  # never resent: each one counts (its seq comes round again)
                    seen_streams[f.seq] = len(out)  # type: ignore[index]
                    out.append((e.t, "S", P.joints_from_wire(f.args), 0.0))
            elif e.dir == "<" and f.kind == "$" and f.seq is not None:
                if f.seq in seen_streams and f.err_code:
                    i = seen_streams.pop(f.seq)
                    out[i] = (out[i][0], "S-refused", out[i][2], 0.0)
                if f.seq not in pending:
                    continue
                t, verb = pending.pop(f.seq)
                if not f.ok:
                    continue
                if verb == "STOP":
                    out.append((t, "STOP", None, 0.0))
                    continue
                try:
                    ms = int(f.words[1])
                    target = P.joints_from_wire([int(v) for v in f.words[2 : 2 + P.N_JOINTS]])
                except (IndexError, ValueError):
                    continue
                out.append((t, verb, None if verb == "ENABLE" else target, ms / 1000))
        out.sort(key=lambda m: m[0])
        return [m for m in out if m[1] != "S-refused"]

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write it as JSON lines (:func:`load` reads it back unchanged)."""
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(json.dumps(self.header, sort_keys=True) + "\n")
            for e in self.entries:
                if e.dir == "note":
                    fh.write(json.dumps({"t": round(e.t, 6), "note": e.line, **e.data}) + "\n")
                else:
                    fh.write(json.dumps({"t": round(e.t, 6), "dir": e.dir, "line": e.line}) + "\n")


def load(path: str | os.PathLike[str]) -> Recording:
    """Read a recording file; :class:`RecordingError` says what is wrong with it and where."""
    try:
        text = open(path, encoding="utf-8").read()  # noqa: SIM115 - read at once
    except (OSError, UnicodeDecodeError) as exc:
        raise RecordingError(f"cannot read the recording {os.fspath(path)!r}: {exc}") from None
    lines = [ln for ln in text.splitlines() if ln.strip()]
    if not lines:
        raise RecordingError(f"{os.fspath(path)}: empty, not a Jeri-Mun recording")
    try:
        rows = [json.loads(ln) for ln in lines]
    except json.JSONDecodeError as exc:
        raise RecordingError(f"{os.fspath(path)}: line {exc.doc and lines.index(exc.doc) + 1}: "
                             f"not JSON ({exc.msg})") from None
    header = rows[0]
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise RecordingError(f"{os.fspath(path)}: its first line is not a {FORMAT} header")
    if header.get("version") != VERSION:
        raise RecordingError(f"{os.fspath(path)}: recording version {header.get('version')!r}, "
                             f"this library reads version {VERSION}")
    entries = []
    last = 0.0
    for n, row in enumerate(rows[1:], start=2):
        t = row.get("t") if isinstance(row, dict) else None
        if not isinstance(t, (int, float)) or isinstance(t, bool) or t < last:
            raise RecordingError(f"{os.fspath(path)}: line {n}: 't' must be a number of seconds, "
                                 f"not before the line above; got {t!r}")
        last = float(t)
        if "note" in row:
            data = {k: v for k, v in row.items() if k not in ("t", "note")}
            entries.append(Entry(float(t), "note", str(row["note"]), data))
        elif row.get("dir") in (">", "<") and isinstance(row.get("line"), str):
            entries.append(Entry(float(t), row["dir"], row["line"]))
        else:
            raise RecordingError(f"{os.fspath(path)}: line {n}: a frame needs 'dir' ('>' or '<') "
                                 f"and 'line', a note 'note'; got {row!r}")
    return Recording(header, entries)


#: the MIME type of the copy of a recording a notebook keeps in its outputs (:func:`kept`)
MIME = "application/vnd.jerimun.recording+jsonl"
#: a recording larger than this is not copied into the notebook: hand the file in
KEEP_BYTES = 2_000_000


class Kept:
    """A recording file as a cell's output: the notebook keeps a copy of it in its outputs, so
    a student who hands in only the notebook still hands in the recording (the grader reads it
    from there when no file is beside the notebook). See :func:`kept`."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = os.fspath(path)
        with open(self.path, encoding="utf-8") as fh:
            self.text = fh.read(KEEP_BYTES + 1)

    def _repr_mimebundle_(self, include: Any = None, exclude: Any = None) -> dict[str, str]:
        name = os.path.basename(self.path)
        if len(self.text) > KEEP_BYTES:
            return {"text/plain": f"{name} is over {KEEP_BYTES // 1_000_000} MB: not kept in "
                                  "this notebook, hand the file in beside it"}
        lines = self.text.count("\n")
        return {MIME: self.text,
                "text/plain": f"{name} ({lines} lines) kept in this notebook too, for the grader"}

    def __repr__(self) -> str:
        return self._repr_mimebundle_()["text/plain"]


def kept(path: str | os.PathLike[str]) -> Kept:
    """The recording file at ``path`` as a cell's output that keeps a copy of it in the notebook.

    >>> import tempfile
    >>> folder = tempfile.mkdtemp()
    >>> with open(f"{folder}/r.jsonl", "w") as fh:
    ...     _ = fh.write('{"format": "jerimun-recording"}' + chr(10))
    >>> sorted(kept(f"{folder}/r.jsonl")._repr_mimebundle_())
    ['application/vnd.jerimun.recording+jsonl', 'text/plain']
    """
    return Kept(path)


class Spy:
    """A port that passes everything on to ``port`` and tells ``on_line(direction, line)``
    of every whole line (``">"``: written, ``"<"``: read) as it goes by.

    >>> import serial
    >>> seen = []
    >>> spy = Spy(serial.serial_for_url("loop://", timeout=0.1), lambda d, ln: seen.append((d, ln)))
    >>> spy.write(b"#1 PING*30\\n")
    11
    >>> spy.read(11)
    b'#1 PING*30\\n'
    >>> seen
    [('>', '#1 PING*30'), ('<', '#1 PING*30')]
    """

    _OWN = ("port", "on_line", "_rx", "_tx")

    def __init__(self, port: Any, on_line: Callable[[str, str], None]) -> None:
        object.__setattr__(self, "port", port)
        object.__setattr__(self, "on_line", on_line)
        object.__setattr__(self, "_rx", bytearray())
        object.__setattr__(self, "_tx", bytearray())

    def __getattr__(self, name: str) -> Any:  # everything else is the port's
        return getattr(self.port, name)

    def __setattr__(self, name: str, value: Any) -> None:
        if name in self._OWN:
            object.__setattr__(self, name, value)
        else:
            setattr(self.port, name, value)

    def _split(self, buf: bytearray, data: bytes, direction: str) -> None:
        buf += data
        while True:
            i = buf.find(b"\n")
            if i < 0:
                break
            line = bytes(buf[:i]).rstrip(b"\r")
            del buf[: i + 1]
            if line:
                self.on_line(direction, line.decode("latin-1"))
        if direction == ">" and buf == b"!":  # the emergency stop is a lone byte
            buf.clear()
            self.on_line(direction, "!")
        if len(buf) > 4 * P.MAX_REPLY:  # a line with no end: noise, as the link treats it
            self.on_line(direction, bytes(buf).decode("latin-1"))
            buf.clear()

    def write(self, data: bytes) -> Any:
        n = self.port.write(data)
        self._split(self._tx, bytes(data), ">")
        return n

    def read(self, size: int = 1) -> bytes:
        data = self.port.read(size)
        if data:
            self._split(self._rx, data, "<")
        return data


class Recorder:
    """Record what ``link`` sends and receives from :meth:`start` to :meth:`stop` (a context
    manager does both); ``path``: where :meth:`stop` writes the recording (None: nowhere,
    :attr:`recording` still holds it). Needs the link's HELLO (every link :func:`~jerimun.connect`
    makes has it): the recording names the arm it came from.
    """

    def __init__(self, link: Any, path: str | os.PathLike[str] | None = None, *,
                 clock: Callable[[], float] = time.monotonic) -> None:
        if getattr(link, "info", None) is None:
            raise InvalidInput("record a link that has greeted its arm (jerimun.connect(...)): "
                               "the recording names the arm and its firmware from its HELLO")
        self.link = link
        self.path = path
        self.clock = clock
        self._lock = threading.Lock()
        self._t0: float | None = None
        self._spy: Spy | None = None
        self.recording: Recording | None = None

    @property
    def recording_now(self) -> bool:
        return self._spy is not None

    def _header(self) -> dict[str, Any]:
        info = self.link.info
        try:
            cal = self.link.arm.calibration.to_dict()
        except AttributeError:
            cal = None
        try:
            pose = list(self.link.state(refresh=False).pose)
        except Exception:  # noqa: BLE001 - a link that cannot say: no pose in the header
            pose = None
        port = str(self.link.name)
        return {
            "format": FORMAT, "version": VERSION,
            "arm": info.name, "protocol": info.protocol, "firmware": f"protocol {info.protocol}",
            "limits": [list(lim) for lim in info.limits], "calibration": cal,
            "port": port, "simulated": port.startswith("sim://"), "pose": pose,
            "baud": getattr(self.link, "baud", None),
            "started_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
            "clock": "monotonic seconds since the start of the recording",
        }

    def start(self) -> Recorder:
        """Start recording (the link's next byte is recorded)."""
        if self._spy is not None:
            return self
        header = self._header()
        with self._lock:
            self.recording = Recording(header, [])
            self._t0 = self.clock()
        self._spy = Spy(self.link.port, self._on_line)
        self.link.port = self._spy  # the link thread reads self.port afresh on every pass
        return self

    def _now(self) -> float:
        assert self._t0 is not None
        return self.clock() - self._t0

    def _on_line(self, direction: str, line: str) -> None:
        with self._lock:
            if self.recording is not None and self._spy is not None:
                self.recording.entries.append(Entry(self._now(), direction, line))

    def mark(self, kind: str, **data: Any) -> None:
        """Add a note (``kind``, JSON-able ``data``) at this moment, e.g.
        ``rec.mark("arrival", xyz=[200.1, 0.2, 150.0])``."""
        if not isinstance(kind, str) or not kind:
            raise InvalidInput(f"a note's kind is a non-empty str, got {kind!r}")
        json.dumps(data)  # refuse what cannot be written, here
        with self._lock:
            if self.recording is None or self._spy is None:
                raise InvalidInput("mark() while recording: call start() first")
            self.recording.entries.append(Entry(self._now(), "note", kind, dict(data)))

    def stop(self) -> Recording:
        """Stop recording, put the port back, write the file (if a path was given)."""
        spy, self._spy = self._spy, None
        if spy is not None and self.link.port is spy:
            self.link.port = spy.port
        assert self.recording is not None, "stop() before start()"
        if self.path is not None:
            self.recording.save(self.path)
        return self.recording

    def __enter__(self) -> Recorder:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()


def frames(recording: Recording, direction: str = ">") -> Iterator[tuple[float, P.Frame]]:
    """The parsed frames of one direction, with their times."""
    for e in recording.entries:
        if e.dir == direction:
            f = e.frame()
            if f is not None:
                yield e.t, f
