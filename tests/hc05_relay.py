"""A Bluetooth-like link for tests: bytes between two ptys, delayed as an HC-05 delays them.

    relay = Relay(arm_pty, latency=0.1)   # the arm's pty (the firmware in simavr, `jerimun sim`)
    link = jerimun.connect(relay.path)    # the driver opens the relay's own pty
    relay.stall(1.0)                      # nothing gets through for 1 s, then all of it at once
    relay.drop_from_arm(b"$", 1)          # lose the next reply line from the arm
    relay.stall_after_arm(b" OK ", 0.3)   # a stall starting as the next such line leaves the arm
    relay.close()

Every byte is held ``latency`` seconds each way (an HC-05 adds about 100 ms in reports), and
released in bursts every ``burst`` seconds (a Bluetooth link moves bytes in packets, not one by
one). A stall holds both directions until it ends, then lets everything through together: what
an HC-05 does after a radio hiccup. The relay never reorders and never drops a byte unless told
to (``drop_from_arm`` loses whole lines, as a reply lost on the air would be).

``clock`` is the time the latency and the stalls are measured in: the wall clock for the
simulated arm, the simulated clock for the firmware in simavr (which runs slower than the wall
clock on a loaded machine: 100 ms of wall time would then be less than 100 ms for the AVR).
"""

from __future__ import annotations

import os
import select
import threading
import time
import tty
from collections import deque
from collections.abc import Callable


class Relay:
    def __init__(
        self,
        upstream: str,
        latency: float = 0.1,
        burst: float = 0.0,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        from jerimun.sim import open_pty

        self.clock = clock
        self.latency = latency
        self.burst = burst
        self.up = os.open(upstream, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
        tty.setraw(self.up)
        self.master, self.slave, self.path = open_pty()
        os.set_blocking(self.master, False)
        self._lock = threading.Lock()
        self._hold_until = 0.0
        self._to_arm: deque[tuple[float, bytes]] = deque()
        self._to_pc: deque[tuple[float, bytes]] = deque()
        self._from_arm_line = b""
        self._drops: list[list] = []  # [prefix, count]
        self._stall_after: list[tuple[bytes, float]] = []  # (prefix, seconds)
        self.log: list[tuple[float, str, bytes]] = []  # (time released, "pc>arm"/"arm>pc", bytes)
        self.dropped: list[bytes] = []
        self._stop = False
        self._thread = threading.Thread(target=self._run, name="hc05-relay", daemon=True)
        self._thread.start()

    # ---- what a test does -----------------------------------------------------------------------
    def stall(self, seconds: float) -> None:
        """Hold every byte, both ways, for ``seconds`` from now; then release them in a burst."""
        with self._lock:
            self._hold_until = max(self._hold_until, self.clock() + seconds)

    def release(self) -> None:
        """End a stall now: what it held goes through at once."""
        with self._lock:
            self._hold_until = 0.0

    def drop_from_arm(self, prefix: bytes, count: int = 1) -> None:
        """Lose the next ``count`` lines from the arm that start with ``prefix``."""
        with self._lock:
            self._drops.append([prefix, count])

    def stall_after_arm(self, prefix: bytes, seconds: float) -> None:
        """Stall both ways for ``seconds`` from the moment the next line from the arm that
        contains ``prefix`` comes in (that line is held too): a stall while a reply is in flight."""
        with self._lock:
            self._stall_after.append((prefix, seconds))

    def close(self) -> None:
        self._stop = True
        self._thread.join(2)
        for fd in (self.up, self.master, self.slave):
            try:
                os.close(fd)
            except OSError:
                pass

    # ---- the thread ---------------------------------------------------------------------------
    def _due(self, now: float) -> float:
        t = now + self.latency
        if self.burst > 0:
            t = (int(t / self.burst) + 1) * self.burst
        return t

    def _from_arm(self, data: bytes, now: float) -> None:
        self._from_arm_line += data
        while b"\n" in self._from_arm_line:
            line, _, self._from_arm_line = self._from_arm_line.partition(b"\n")
            line += b"\n"
            for k, (prefix, seconds) in enumerate(self._stall_after):
                if prefix in line:
                    self._hold_until = max(self._hold_until, now + seconds)
                    del self._stall_after[k]
                    break
            for d in self._drops:
                if d[1] > 0 and line.startswith(d[0]):
                    d[1] -= 1
                    self.dropped.append(line)
                    break
            else:
                self._to_pc.append((self._due(now), line))
        self._drops = [d for d in self._drops if d[1] > 0]

    def _release(self, q: deque, fd: int, tag: str, now: float) -> None:
        if now < self._hold_until:
            return
        while q and q[0][0] <= now:
            _, data = q.popleft()
            try:
                os.write(fd, data)
            except BlockingIOError:  # the reader is slow: try again next pass
                q.appendleft((now, data))
                return
            except OSError:
                return
            self.log.append((now, tag, data))

    def _run(self) -> None:
        while not self._stop:
            try:
                ready, _, _ = select.select([self.up, self.master], [], [], 0.002)
            except (OSError, ValueError):
                return
            now = self.clock()
            with self._lock:
                for fd in ready:
                    try:
                        data = os.read(fd, 4096)
                    except (BlockingIOError, InterruptedError):
                        continue
                    except OSError:
                        data = b""
                    if not data:
                        continue
                    if fd == self.master:
                        self._to_arm.append((self._due(now), data))
                    else:
                        self._from_arm(data, now)
                self._release(self._to_arm, self.up, "pc>arm", now)
                self._release(self._to_pc, self.master, "arm>pc", now)
