"""What the arm says back, as the caller of a :class:`~jerimun.link.driver.Link` sees it: who
answered HELLO (:class:`ArmInfo`), its state and pose (:class:`ArmState`), what ENABLE will do
(:class:`EnablePreview`), and each accepted motion (:class:`Motion`, to ``wait()`` on).

>>> ArmState("IDLE", (0.0, 0.0, 0.0, 0.0, 0.0), age=0.1).enabled
True
>>> m = Motion(7, "M", (30.0, -15.0, 20.0, -5.0, 0.0), 1.5)
>>> m
Motion(#7 M -> (30, -15, 20, -5, 0) deg, 1.500 s, running)
>>> m._finish(); m.done
True
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass

from jerimun.errors import ArmNotResponding


@dataclass(frozen=True)
class ArmInfo:
    """What the arm said in its HELLO reply."""

    protocol: int
    joints: int
    state: str
    limits: tuple[tuple[float, float, float], ...]  # (lo deg, hi deg, vmax deg/s) per joint
    name: str | None = None  # the arm's name (protocol 2); None: protocol 1 firmware, no name


@dataclass(frozen=True)
class ArmState:
    """The arm's state (``OFF``, ``IDLE``, ``MOVING``, ``STREAM``, ``ESTOP``) and pose (deg).

    ``pose`` is the setpoint the arm last reported (PING) or acknowledged (a finished motion);
    ``age`` is how many seconds ago that was. ``motion`` is the sequence number of the last
    motion the arm accepted (None if none).
    """

    state: str
    pose: tuple[float, ...]
    age: float
    motion: int | None = None

    @property
    def enabled(self) -> bool:
        return self.state in ("IDLE", "MOVING", "STREAM")


@dataclass(frozen=True)
class EnablePreview:
    """What ENABLE will do, shown before it runs (:meth:`Link.enable_preview`).

    ``target`` (deg) is the pose the servos are driven to; ``duration`` (s) how long it takes;
    ``snaps`` is true when servos that are limp now will be driven to it. Hobby servos have no
    position feedback: a limp servo jumps from wherever it hangs to ``target`` at its full speed
    as its pulses start (the soft start only attaches one joint every 200 ms, base first, so
    the current does not peak), so the arm must rest near ``target`` and hands must be clear.
    """

    state: str
    target: tuple[float, ...]
    duration: float
    snaps: bool

    def describe(self) -> str:
        """One paragraph for a prompt or a panel."""
        q = ", ".join(f"{v:g}" for v in self.target)
        if not self.snaps:
            return f"ENABLE resumes holding at ({q}) deg: no servo moves."
        return (
            f"ENABLE will drive the limp servos to ({q}) deg, one joint every 200 ms, base "
            "first. A servo cannot say where it is: each one snaps to that pose at full speed "
            "as its pulses start. Rest the arm near that pose and keep hands clear."
        )


class Motion:
    """An accepted motion (M, HOME, ENABLE): ``seq``, ``target`` (deg), ``duration`` (s, as the
    arm will take it). ``wait()`` blocks until the arm reports it done, or raises why not."""

    def __init__(self, seq: int, verb: str, target: tuple[float, ...], duration: float) -> None:
        self.seq, self.verb, self.target, self.duration = seq, verb, target, duration
        self.accepted_at = time.monotonic()
        self._event = threading.Event()
        self._error: BaseException | None = None

    @property
    def done(self) -> bool:
        return self._event.is_set() and self._error is None

    def _finish(self, error: BaseException | None = None) -> None:
        if not self._event.is_set():
            self._error = error
            self._event.set()

    def wait(self, timeout: float | None = None) -> Motion:
        """Wait for the arm's ``@DONE``; raises ArmFault (watchdog, e-stop), LinkLost or
        ArmNotResponding (``timeout`` seconds; default: the duration plus 3 s)."""
        limit = self.duration + 3.0 if timeout is None else timeout
        if not self._event.wait(max(0.0, self.accepted_at + limit - time.monotonic())):
            raise ArmNotResponding(
                f"motion #{self.seq} ({self.verb}) did not report done within {limit:.1f} s"
            )
        if self._error is not None:
            raise self._error
        return self

    def __repr__(self) -> str:
        status = "done" if self.done else ("failed" if self._event.is_set() else "running")
        tgt = ", ".join(f"{v:g}" for v in self.target)
        return f"Motion(#{self.seq} {self.verb} -> ({tgt}) deg, {self.duration:.3f} s, {status})"
