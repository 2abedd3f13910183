"""A simulated arm served over a byte stream, as a check needs one: the arm on one side, a link on
the other, and nothing but bytes between them.

:func:`served_arm` starts the ``sim://`` arm of a URL (:class:`~jerimun.link.sim.SimArm`, the
firmware's twin, with its hardware model) behind one end of a Unix socket pair, served by a thread
exactly as ``jerimun sim`` serves a pty: every byte goes through the firmware's parser, CRC, range
checks and validator. ``robot.link`` is a :class:`~jerimun.link.Link` on the other end
(``fd://N``), the same driver a student uses on the real arm. What the check reads comes from the
arm's own side: where it is (:meth:`ServedArm.pose`), the lines it received
(:attr:`ServedArm.received`), the moves it executed and the duration each frame asked for
(:meth:`ServedArm.moves`), what it refused (:attr:`ServedArm.refusals`).

In the grader the arm stays in the trusted checker and the link is made in the student's kernel:
the checker hands the kernel only its end of the socket pair (:class:`LinkHandle`, see
:mod:`jerimun.course.grading.checker`), so the answer can reach the arm with frames and nothing
else.

>>> with served_arm("sim://?baud=0&time_scale=40", enabled=True) as robot:
...     m = robot.link.move([30, -15, 20, -5, 0], duration=0.5)
...     robot.pose(), [(mv.target, mv.duration) for mv in robot.moves()]
((30.0, -15.0, 20.0, -5.0, 0.0), [((30.0, -15.0, 20.0, -5.0, 0.0), 0.5)])
"""

from __future__ import annotations

import itertools
import socket
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from jerimun.link import protocol as P

#: True in the grader's checker: ``robot.link`` is then a :class:`LinkHandle` for the kernel
HAND_TO_KERNEL = False
#: lines of the arm's record kept (a line flooded with newlines must not fill the checker)
MAX_LINES = 20_000
_IDS = itertools.count(1)


@dataclass(frozen=True)
class Move:
    """A move the arm executed: its sequence number, target (deg) and the duration its frame
    asked for (s; the arm may take longer when the servos cannot go that fast)."""

    seq: int
    target: tuple[float, ...]
    duration: float


class LinkHandle:
    """The kernel's end of a served arm's line, as the checker hands it to the student's code
    (the kernel makes a :class:`~jerimun.link.Link` of it). Nothing else of the arm goes with it."""

    def __init__(self, robot: ServedArm) -> None:
        self.id = next(_IDS)
        self._robot = robot

    def take(self) -> int:
        """The descriptor to hand over (once; the checker's copy is closed once it is sent)."""
        return self._robot._take_kernel_end()

    def __repr__(self) -> str:
        return "<a link to the simulated arm>"


class _Locked:
    """The endpoint the serving thread uses, one caller at a time."""

    def __init__(self, endpoint: Any, lock: threading.RLock) -> None:
        self._endpoint, self._lock = endpoint, lock

    def write(self, data: bytes, now: float) -> None:
        with self._lock:
            self._endpoint.write(data, now)

    def read(self, now: float) -> bytes:
        with self._lock:
            return self._endpoint.read(now)

    def next_time(self, now: float) -> float:
        with self._lock:
            return self._endpoint.next_time(now)


class ServedArm:
    """A ``sim://`` arm served on a socket pair (see the module docstring)."""

    def __init__(self, url: str = "sim://?baud=0", *, enabled: bool = False) -> None:
        from jerimun.link.opening import open_port
        from jerimun.link.sim import serve_pty

        if not url.startswith("sim://"):
            raise ValueError(f"served_arm serves a simulated arm: a sim:// URL, got {url!r}")
        self._port = open_port(url)
        self.endpoint = self._port.endpoint
        self.sim = self.endpoint.sim
        self.hardware = self._port.hardware
        self.url = url
        self.received: list[bytes] = []  # every line that reached the arm, as it came
        self._partial = bytearray()
        self._lock = threading.RLock()
        self._stop = False
        self._link: Any = None
        self._handle: LinkHandle | None = None
        self._mine, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_STREAM)
        self._theirs: socket.socket | None = theirs
        if enabled:
            self.enable()
        self._thread = threading.Thread(
            target=serve_pty, args=(_Locked(self.endpoint, self._lock), self._mine.fileno()),
            kwargs={"stop": lambda: self._stop, "on_traffic": self._traffic},
            name="jerimun served arm", daemon=True)
        self._thread.start()

    # ---- the arm's own record ----------------------------------------------------------------
    def _traffic(self, way: str, data: bytes) -> None:
        if way != "in":
            return
        with self._lock:
            self._partial += data
            while b"\n" in self._partial:
                line, _, rest = bytes(self._partial).partition(b"\n")
                if len(self.received) < MAX_LINES:
                    self.received.append(line[: 2 * P.MAX_FRAME] + b"\n")
                self._partial = bytearray(rest)
            del self._partial[2 * P.MAX_FRAME:]  # an endless line: the arm drops it too (LONG)

    def enable(self) -> None:
        """Enable the arm on its own side, as a bench switched on before the student's code
        connects: its soft start, begun a moment ago on the arm's clock, is over now."""
        with self._lock:
            now = time.monotonic()
            begun = now - (P.N_JOINTS * 0.2 / self.sim.time_scale + 0.01)
            self.sim.receive(P.encode_command(0, "ENABLE"), begun)
            self.sim.tick(now)
            self.sim.receive(P.encode_command(0, "HELLO"), now)  # the next session starts afresh
            if self.sim.state != "IDLE":
                raise RuntimeError(f"the simulated arm did not enable: {self.sim.state} "
                                   f"{self.sim.errors[-1:]}")

    def pose(self) -> tuple[float, ...]:
        """Where the arm is now (deg), to the tenth its PING reports."""
        with self._lock:
            return tuple(P.to_tenths(v / 10) / 10 for v in self.sim.pose(time.monotonic()))

    @property
    def refusals(self) -> list[tuple[str, str]]:
        """Every error the arm replied (``("CRC", ...)``, ``("COLLISION", reason)``, ...)."""
        with self._lock:
            return list(self.sim.errors)

    def moves(self) -> list[Move]:
        """The M frames the arm executed, in order, with the duration each one asked for."""
        with self._lock:
            executed = [e for e in self.sim.executed if e.verb == "M"]
            lines = list(self.received)
        asked: dict[tuple[int, tuple[int, ...]], int] = {}
        for line in lines:
            try:
                f = P.parse_line(line, max_len=P.MAX_FRAME)
            except P.ParseError:
                continue
            if f.kind == "#" and f.verb == "M" and f.seq is not None:
                asked[(f.seq, tuple(f.args[:-1]))] = f.args[-1]
        return [Move(e.seq, tuple(v / 10 for v in e.target),
                     asked.get((e.seq, tuple(e.target)), e.duration_ms) / 1000)
                for e in executed]

    # ---- the other end -----------------------------------------------------------------------
    @property
    def link(self) -> Any:
        """A :class:`~jerimun.link.Link` to this arm over the socket (in the grader's checker, the
        :class:`LinkHandle` the student's kernel makes its link from)."""
        if HAND_TO_KERNEL:
            if self._handle is None:
                self._handle = LinkHandle(self)
            return self._handle
        if self._link is None:
            from jerimun.link.connecting import connect

            self._link = connect(f"fd://{self._take_kernel_end()}")
        return self._link

    def _take_kernel_end(self) -> int:
        if self._theirs is None:
            raise RuntimeError("this arm's line was handed over already")
        theirs, self._theirs = self._theirs, None
        return theirs.detach()

    def close(self) -> None:
        """Close the link (if made here), stop serving, close the line."""
        if self._link is not None:
            self._link.close()
        self._stop = True
        try:  # wakes the serving thread at once: its line reads as closed
            self._mine.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass
        self._thread.join(timeout=1.0)
        self._mine.close()
        if self._theirs is not None:
            self._theirs.close()
        self._port.close()

    def __enter__(self) -> ServedArm:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@contextmanager
def served_arm(url: str = "sim://?baud=0", *, enabled: bool = False) -> Iterator[ServedArm]:
    """``with served_arm("sim://?baud=0&time_scale=20", enabled=True) as robot:`` a simulated
    arm behind a byte stream, its link ``robot.link`` (see the module docstring)."""
    robot = ServedArm(url, enabled=enabled)
    try:
        yield robot
    finally:
        robot.close()
