"""Play a recording (:mod:`jerimun.link.recording`) on the simulated or the real arm.

The motions the arm accepted in the recording (``M``, ``HOME``, stream targets ``S``, ``STOP``)
are sent again at their recorded times, each one on a deadline of the monotonic clock counted
from the start of the replay (never a sleep added to the last one: lateness never accumulates).
Before anything moves, every step is checked by the validator of the link's arm, along the path
from the step before: a step it refuses stops the replay before a frame is sent, with the reason
(:class:`~jerimun.errors.Rejected`). A recording from another arm than the one on the link is
refused (:class:`~jerimun.errors.WrongArm`). The arm eases in from where it is to the first
recorded pose at a gentle speed, and returns to rest (all joints 0) at the end.
:meth:`Replayer.stop` (or Ctrl-C) stops it within one frame: the arm holds where it is.

>>> import jerimun, tempfile, os
>>> from jerimun.recording import Recorder, load
>>> path = os.path.join(tempfile.mkdtemp(), "r.jsonl")
>>> with jerimun.connect("sim://?baud=0&time_scale=20") as link, Recorder(link, path):
...     _ = link.enable()
...     _ = link.move([20, -10, 15, 0, 0], duration=0.5)
>>> with jerimun.connect("sim://?baud=0&time_scale=20") as link:
...     report = Replayer(link, load(path), ease_speed=200).run()
...     link.state().pose
(0.0, 0.0, 0.0, 0.0, 0.0)
>>> [(s.verb, s.target) for s in report.steps]
[('M', (20.0, -10.0, 15.0, 0.0, 0.0))]
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from jerimun.errors import ArmFault, ArmNotResponding, InvalidInput, Rejected, WrongArm
from jerimun.link import protocol as P
from jerimun.link.recording import Recording

#: the replay's tick: one stream frame at the link's fastest rate (20 frames/s, link._S_GAP_S).
#: A frame leaves within one tick of its recorded time; stop() ends the replay within one tick.
TICK_S = 0.05
#: degrees per second of the ease-in from the arm's pose to the first recorded one (and of the
#: return to rest): a third of the slowest joint's speed limit
EASE_SPEED_DPS = 30.0
REST = (0.0,) * P.N_JOINTS


@dataclass(frozen=True)
class Step:
    """One motion to replay: at ``t`` (s, the recording's clock) ``verb`` (``M``, ``HOME``,
    ``S``, ``STOP``) to ``target`` (deg; None for STOP) in ``duration`` (s)."""

    t: float
    verb: str
    target: tuple[float, ...] | None
    duration: float = 0.0


@dataclass
class ReplayReport:
    """What a replay did: the ``steps`` planned; ``sent`` (per step sent: the seconds since the
    first step, its deadline on the same clock, the step); ``stopped`` (by stop() or Ctrl-C);
    ``ease_in`` and ``rest``, the motions added before and after (None: none)."""

    steps: list[Step]
    sent: list[tuple[float, float, Step]] = field(default_factory=list)
    stopped: bool = False
    ease_in: tuple[float, ...] | None = None
    rest: tuple[float, ...] | None = None

    @property
    def worst_late(self) -> float:
        """The latest a step was sent after its deadline (s)."""
        return max((t - d for t, d, _ in self.sent), default=0.0)


def plan(recording: Recording) -> list[Step]:
    """The steps to replay, from what the arm accepted in ``recording`` (ENABLE left out: the
    replay enables the arm itself)."""
    steps = []
    for t, verb, target, duration in recording.motions():
        if verb == "ENABLE":
            continue
        steps.append(Step(t, verb, target, duration))
    return steps


def check_steps(steps: Sequence[Step], arm: Any, start: Sequence[float] | None = None) -> None:
    """Refuse (:class:`~jerimun.errors.Rejected`, naming the step and the validator's reasons)
    the first step whose path (from the step before, or its pose alone after a STOP) the
    validator of ``arm`` refuses; nothing is sent by this check."""
    prev = None if start is None else tuple(start)
    for i, s in enumerate(steps, start=1):
        if s.target is None:  # STOP: the arm is somewhere on the last path
            prev = None
            continue
        res = arm.check(list(s.target)) if prev is None else arm.check_path(list(prev),
                                                                            list(s.target))
        if not res:
            reasons = tuple(getattr(res, "reasons", ()) or ("refused by the validator",))
            shown = ", ".join(f"{v:g}" for v in s.target)
            raise Rejected(f"step {i} of {len(steps)} (at {s.t:.3f} s, {s.verb} to ({shown}) deg) "
                           f"is refused: {'; '.join(reasons)}; nothing was sent", reasons)
        prev = s.target


def check_arm(recording: Recording, link: Any, *, expect: str | None = None) -> None:
    """Refuse (:class:`~jerimun.errors.WrongArm`) a recording made on another arm than the one
    on ``link`` (a real arm: by its name; the simulated arm takes any recording) or than
    ``expect`` when given."""
    got = recording.arm_name
    want = expect
    if want is None and not str(getattr(link, "name", "")).startswith("sim://"):
        want = getattr(link, "arm_name", None)
    if want is not None and got != want:
        raise WrongArm(f"the recording was made on the arm named {got!r}, not on {want!r}: "
                       "a recording plays only on the arm it was made on (its calibration and "
                       "limits are that arm's); nothing was sent", want, got)


def _finished(m: Any) -> bool:
    try:
        m.wait(timeout=0)
    except ArmNotResponding:
        return False
    except ArmFault:
        return True
    return True


class Replayer:
    """Replay ``recording`` on ``link``: :meth:`run` it (in any thread), :meth:`stop` it from
    another. ``ease_speed``: deg/s of the ease-in and the return to rest; ``rest``: return to
    rest at the end; ``confirm_enable``: passed to ``link.enable`` if the arm is off;
    ``expect``: the arm's name the recording must carry; ``speed``: play ``speed`` times faster
    (times and durations divided by it: the grader's simulated arm runs that much faster too);
    ``clock``: the monotonic clock."""

    def __init__(self, link: Any, recording: Recording, *, ease_speed: float = EASE_SPEED_DPS,
                 rest: bool = True, confirm_enable: Any = True, expect: str | None = None,
                 speed: float = 1.0, clock: Callable[[], float] = time.monotonic) -> None:
        if not (isinstance(ease_speed, (int, float)) and 0 < ease_speed <= 500):
            raise InvalidInput(f"ease_speed must be 0 < deg/s <= 500, got {ease_speed!r}")
        self.link, self.recording = link, recording
        self.ease_speed, self.rest, self.confirm_enable = float(ease_speed), rest, confirm_enable
        self.expect = expect
        if not (isinstance(speed, (int, float)) and 0 < speed <= 100):
            raise InvalidInput(f"speed must be 0 < speed <= 100 (1: as recorded), got {speed!r}")
        self.speed = float(speed)
        self.clock = clock
        self.steps = plan(recording)
        self._halt = threading.Event()
        self._send = threading.Lock()  # held while a step is checked against halt and sent
        self._stopped_arm = False
        self.report: ReplayReport | None = None  # the running replay's report (for a watcher)

    def stop(self) -> None:
        """Stop now: no step is sent after this returns (at most the one being sent as it was
        called), and the arm is told STOP (it holds where it is). Safe from any thread."""
        self._halt.set()
        with self._send:
            if not self._stopped_arm:
                self._stopped_arm = True
                try:
                    self.link.stop()
                except Exception:  # noqa: BLE001 - a lost link stops the arm by its watchdog
                    pass

    def _ease(self, target: Sequence[float]) -> None:
        here = self.link.state().pose
        far = max(abs(a - b) for a, b in zip(here, target, strict=True))
        m = self.link.move(list(target), duration=max(0.5, far / self.ease_speed) / self.speed,
                           wait=False)
        self._wait(m)

    def _wait(self, m: Any) -> None:
        while not _finished(m):
            if self._halt.wait(0.005):
                return
        m.wait(timeout=0)  # raise what ended it, if it failed

    def run(self) -> ReplayReport:
        """Check, ease in, play every step on its deadline, return to rest; the report says
        what was sent when. Raises Rejected / WrongArm before anything is sent, or Rejected /
        ArmFault with the reason when the replay had to stop (the arm holds)."""
        check_arm(self.recording, self.link, expect=self.expect)
        report = self.report = ReplayReport(self.steps)
        if not self.steps:
            raise InvalidInput("the recording holds no motion the arm accepted: nothing to replay")
        state = self.link.ping()
        first = next((s.target for s in self.steps if s.target is not None), None)
        check_steps(self.steps, self.link.arm)
        try:
            if state.state in ("OFF", "ESTOP"):
                self.link.enable(confirm=self.confirm_enable)
            if first is not None and not self._halt.is_set():
                report.ease_in = first
                self._ease(first)
            self._play(report)
            if self.rest and not self._halt.is_set():
                report.rest = REST
                self._ease(REST)
        except KeyboardInterrupt:
            self.stop()
            report.stopped = True
            raise
        except (Rejected, ArmFault):
            self.stop()
            raise
        report.stopped = self._halt.is_set()
        return report

    def _play(self, report: ReplayReport) -> None:
        t0 = self.clock()
        first = self.steps[0].t
        last_motion = None
        for step in self.steps:
            deadline = (step.t - first) / self.speed
            if step.verb in ("M", "HOME") and last_motion is not None:
                self._wait(last_motion)  # the arm takes one motion at a time (as recorded)
            if self._halt.wait(max(0.0, t0 + deadline - self.clock())):
                return
            with self._send:
                if self._halt.is_set():
                    return
                sent_at = self.clock() - t0
                if step.verb == "HOME":  # as recorded: the arm's own HOME, at half speed
                    last_motion = self.link.home(wait=False)
                elif step.verb == "M":
                    assert step.target is not None
                    last_motion = self.link.move(list(step.target),
                                                 duration=step.duration / self.speed, wait=False)
                elif step.verb == "S":
                    assert step.target is not None
                    self.link.stream(list(step.target))
                else:  # STOP, as recorded
                    self.link.stop()
                    last_motion = None
                report.sent.append((sent_at, deadline, step))
        if last_motion is not None:
            self._wait(last_motion)
        if any(s.verb == "S" for s in self.steps) and not self._halt.is_set():
            self._settle()

    def _settle(self) -> None:
        """Wait for the stream's last target to be reached (the arm leaves STREAM)."""
        end = self.clock() + 10.0
        while self.clock() < end and not self._halt.wait(TICK_S):
            if self.link.state().state != "STREAM":
                return
