"""A simulated arm served on a pseudo-terminal by a thread, as `jerimun sim` serves it."""

from __future__ import annotations

import os
import threading
from typing import Any

from jerimun import protocol as P
from jerimun.sim import Endpoint, SimArm, open_pty, serve_pty


class PtyArm:
    """``sim`` (default: a new SimArm at ``time_scale``) behind an Endpoint made with ``endpoint``
    (baud, drop, ...); ``path`` is the pty to connect to, ``received`` every byte the arm got."""

    def __init__(self, sim: SimArm | None = None, *, time_scale: float = 20.0,
                 **endpoint: Any) -> None:
        self.sim = sim if sim is not None else SimArm(time_scale=time_scale)
        self.ep = Endpoint(self.sim, **endpoint)
        self.master, self.slave, self.path = open_pty()
        self.received = bytearray()
        self._stop = False
        self.thread = threading.Thread(
            target=serve_pty, args=(self.ep, self.master),
            kwargs={"stop": lambda: self._stop, "on_traffic": self._traffic}, daemon=True,
        )
        self.thread.start()

    def _traffic(self, direction: str, data: bytes) -> None:
        if direction == "in":
            self.received += data

    def verbs(self) -> list[str]:
        """The verbs of the command frames the arm received."""
        lines = bytes(self.received).split(b"\n")
        return [P.parse_line(line).verb for line in lines if line.startswith(b"#")]

    def close(self) -> None:
        self._stop = True
        self.thread.join(2)
        for fd in (self.master, self.slave):
            try:
                os.close(fd)
            except OSError:
                pass
