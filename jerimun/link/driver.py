"""Drive the arm from Python: ``jerimun.connect(target)`` and the :class:`Link` it returns.

The link speaks protocol 2 (``docs/protocol.md``; an arm with protocol 1 firmware, which has no
name, too) over any pyserial port: a device
(``/dev/rfcomm0``, ``COM5``, ``/dev/cu.HC-05``, a pty), any pyserial URL, or ``sim://`` for an
in-process simulated arm. Every motion is checked by the validator *before* anything is sent
(:class:`~jerimun.errors.Rejected`), acknowledged by the arm, retried with the same sequence
number when the acknowledgement is lost, and refused with the arm's reason when it cannot be done.

One background thread owns the port; every public method may be called from any thread
(a widget callback, say) and talks to that thread through a queue.

>>> import jerimun
>>> with jerimun.connect("sim://?baud=0&time_scale=20") as link:
...     _ = link.enable()
...     m = link.move([30, -15, 20, -5, 0], duration=1.0)
...     link.state().pose
(30.0, -15.0, 20.0, -5.0, 0.0)
>>> with jerimun.connect("sim://?baud=0") as link:
...     link.move([0, 80, 60, 0, 0])            # doctest: +ELLIPSIS
Traceback (most recent call last):
...
jerimun.errors.Rejected: refused the move to (0, 80, 60, 0, 0) deg: end pose: wrist 21.1 mm ...
"""

from __future__ import annotations

import math
import queue
import threading
import time
import warnings
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from jerimun.arm.kinematics import as_pose
from jerimun.errors import (
    ArmFault,
    ArmNotResponding,
    InvalidInput,
    LinkError,
    LinkLost,
    Rejected,
)
from jerimun.link import protocol as P
from jerimun.link.replies import ArmInfo, ArmState, EnablePreview, Motion

DEFAULT_BAUD = 9600  # the HC-05's factory setting
_S_FRAME = 34  # bytes of the widest stream frame
_LEAD_S = 0.004  # a frame may be written this long before the line is free (see Link._lead)
_KEEPALIVE = P.encode_command(0, "K")  # protocol 2: feeds the watchdog, never answered
_MOTION_VERBS = ("M", "HOME", "ENABLE")
# At most 20 S frames a second: what the arm can take in (its path check of a target takes up to
# 40 ms on the 328P), and a slider needs no more. A burst after an HC-05 stall then holds at
# most seven frames in the arm's 256-byte receive queue, and the arm skips to the newest.
_S_GAP_S = 0.05
CHECK_HINTS = (
    "is the arm powered and its firmware running? is the Bluetooth module paired "
    "(Linux: `rfcomm bind 0 <MAC> 1` gives /dev/rfcomm0; Windows: use the 'Outgoing' COM port; "
    "macOS: /dev/cu.<name>, not /dev/tty.<name>)? does the HC-05's data baud (AT+UART, factory "
    "9600) match the firmware's (default 9600)? Over Bluetooth the PC's baud setting never "
    "reaches the module: a mismatch is fixed with AT+UART or `make -C firmware BAUD=...`"
)


# ---- inside the link ---------------------------------------------------------------------------
@dataclass
class _Request:
    verb: str
    args: tuple[int | str, ...] = ()  # integers, or NAME's one name
    timeout: float = 0.5
    retries: int = 3
    internal: bool = False  # a keepalive PING: nobody waits for it
    event: threading.Event = field(default_factory=threading.Event)
    reply: P.Frame | None = None
    error: BaseException | None = None
    seq: int = -1
    frame: bytes = b""
    tries: int = 0
    sent_at: float = 0.0
    resend_soon: bool = False  # a damaged line came back: resend as soon as the line is free
    last_err: P.Frame | None = None  # the last "can't read that" error the arm sent for it
    stopped: tuple[str, str] | None = None  # a motion frame: (code, why) of a stop heard since

    def finish(self, reply: P.Frame | None = None, error: BaseException | None = None) -> None:
        self.reply, self.error = reply, error
        self.event.set()


class Link:
    """A link to one arm. Made by :func:`connect`; use it as a context manager.

    ``arm`` is the :class:`~jerimun.Arm` whose validator checks every motion before it is sent.
    ``timeout`` is how long to wait for each acknowledgement, ``retries`` how many times to
    resend a frame (same bytes, same sequence number) before giving up, ``keepalive`` how often
    to keep the link alive while the arm may be moving (the arm's watchdog stops it after 500 ms
    of silence; 0: never). A PING when nothing awaits a reply, else a K frame (protocol 2: never
    answered, never remembered), so one lost reply or a latency spike never silences the link.
    """

    def __init__(
        self,
        port: Any,
        *,
        arm: Any = None,
        baud: int = DEFAULT_BAUD,
        timeout: float = 0.5,
        retries: int = 3,
        keepalive: float = 0.2,
        name: str = "",
    ) -> None:
        if arm is None:
            from jerimun.arm.model import Arm

            arm = Arm()
        self.arm = arm
        self.port = port
        self.name = name or str(getattr(port, "port", "") or port)
        self.baud = int(baud)
        self.timeout = float(timeout)
        self.retries = int(retries)
        self.keepalive = float(keepalive)
        self.info: ArmInfo | None = None
        self.stats = {
            "sent": 0,  # frames sent once
            "resent": 0,  # frames sent again (same bytes)
            "timeouts": 0,  # of those, after silence
            "bad_lines": 0,  # lines from the arm that failed their CRC or made no sense
            "stale_replies": 0,  # replies to frames already answered
            "stream": 0,  # S frames sent
            "keepalive": 0,  # K frames sent while a reply was awaited
        }
        self.events: deque[str] = deque(maxlen=50)  # the last events, as text ("DONE 4", "WDT")
        self._byte_time = 10.0 / self.baud if self.baud > 0 else 0.0
        self._q: queue.Queue[_Request | None] = queue.Queue()
        self._lock = threading.RLock()
        self._motion_lock = threading.RLock()  # one caller at a time plans and sends a motion
        self._closed = False
        self._lost: LinkLost | None = None
        self._seq = 0
        self._rx = bytearray()
        self._line_free = 0.0
        self._last_sent = 0.0
        self._last_stream = 0.0
        self._current: _Request | None = None
        self._motions: dict[int, Motion] = {}
        self._stream_want: tuple[int, ...] | None = None
        self._stream_sent: tuple[int, ...] | None = None
        self._stream_seqs: deque[int] = deque(maxlen=8)
        self._stream_active = False
        self._stream_error: ArmFault | Rejected | None = None
        self._estop = False
        self._state = "OFF"
        self._pose: tuple[float, ...] = (0.0,) * P.N_JOINTS
        self._pose_at = 0.0
        self._pose_known = False
        self._mseq: int | None = None
        self._planned: tuple[float, ...] | None = None  # target of the newest accepted motion
        self._wire_log: deque[tuple[float, bytes]] | None = None
        self._done: dict[int, Motion] = {}  # recently finished motions, by seq
        self._thread = threading.Thread(target=self._run, name=f"jerimun-link {self.name}")
        self._thread.daemon = True
        self._thread.start()

    # ---- context manager ----------------------------------------------------------------------
    def __enter__(self) -> Link:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        status = "closed" if self._closed else ("lost" if self._lost else self._state)
        return f"<jerimun.Link {self.name} {self.baud} baud, {status}>"

    def close(self) -> None:
        """Stop what the arm is doing (if it moves), stop the thread, close the port."""
        if self._closed:
            return
        if self._lost is None and (self._motions or self._stream_active):
            try:
                self._request("STOP", timeout=min(self.timeout, 0.3), retries=1)
            except LinkError:
                pass
        self._closed = True
        self._q.put(None)
        self._thread.join(timeout=2.0)
        try:
            self.port.close()
        except Exception:  # noqa: BLE001 - closing a port that already failed
            pass

    # ---- public commands ----------------------------------------------------------------------
    def hello(self, timeout: float | None = None, retries: int | None = None) -> ArmInfo:
        """Ask the arm who it is (protocol version, joints, limits, state)."""
        r = self._request("HELLO", timeout=timeout, retries=retries)
        w = r.words
        try:
            if w[1] != "JERIMUN":
                raise ValueError("not a Jeri-Mun")
            proto, n, state = int(w[2]), int(w[3]), w[4]
            lims = []
            for tok in w[5 : 5 + n]:
                lo, hi, v = tok.split(":")
                lims.append((int(lo) / 10, int(hi) / 10, float(v)))
            # protocol 2 ends with the arm's name; protocol 1 firmware has none
            rest = w[5 + n :]
            if len(rest) != (1 if proto >= 2 else 0) or (rest and P.name_error(rest[0])):
                raise ValueError("not a name")
            arm_name = rest[0] if rest else None
        except (IndexError, ValueError):
            raise LinkError(
                f"{self.name} answered HELLO with {' '.join(w)!r}, not a Jeri-Mun protocol reply"
            ) from None
        if not P.OLDEST_PROTOCOL <= proto <= P.PROTOCOL_VERSION:
            raise LinkError(
                f"the arm speaks protocol {proto}, this library protocols {P.OLDEST_PROTOCOL}.."
                f"{P.PROTOCOL_VERSION}: update the firmware or the jerimun package so they match"
            )
        if n != P.N_JOINTS or len(lims) != n:
            raise LinkError(f"the arm reports {n} joints; protocol 2 drives {P.N_JOINTS}")
        self.info = ArmInfo(proto, n, state, tuple(lims), arm_name)
        with self._lock:
            self._state = state
        self._compare_limits(lims)
        return self.info

    @property
    def arm_name(self) -> str | None:
        """The name the arm gave in its HELLO (None: protocol 1 firmware, which has none).

        >>> from jerimun import connect
        >>> with connect("sim://?baud=0&name=arm-3") as link:
        ...     link.arm_name
        'arm-3'
        """
        return self.info.name if self.info is not None else None

    def set_name(self, name: str) -> str:
        """Give the arm a new name (kept in its EEPROM; HELLO reports it from then on).

        Refused before anything is sent for a bad name (:class:`~jerimun.errors.InvalidInput`,
        saying what is allowed) or an arm with protocol 1 firmware (no NAME command); by the
        arm with ``BUSY`` while it moves. Returns the name the arm echoed.

        >>> from jerimun import connect
        >>> with connect("sim://?baud=0&name=arm-3") as link:
        ...     link.set_name("arm-5"), link.hello().name
        ('arm-5', 'arm-5')
        """
        P.check_name(name)
        if self.info is not None and self.info.protocol < 2:
            raise LinkError(
                f"the arm on {self.name} runs protocol {self.info.protocol} firmware, which has "
                "no name and no NAME command: flash the kit's firmware (make -C firmware) first"
            )
        r = self._request("NAME", (name,))
        echoed = r.words[1]
        if echoed != name:  # _absorb checks this; a belt to its braces
            raise LinkError(f"the arm echoed the name {echoed!r}, not {name!r}")
        with self._lock:
            if self.info is not None:
                self.info = ArmInfo(self.info.protocol, self.info.joints, self.info.state,
                                    self.info.limits, echoed)
        return echoed

    def ping(self) -> ArmState:
        """Ask the arm for its state and setpoint (one round trip)."""
        self._request("PING")
        return self.state(refresh=False)

    def state(self, refresh: bool = True) -> ArmState:
        """The arm's state and pose. ``refresh=False`` returns what the link last heard
        without asking (cheap enough for a widget callback)."""
        if refresh:
            self._request("PING")
        with self._lock:
            return ArmState(self._state, self._pose, time.monotonic() - self._pose_at, self._mseq)

    def enable_preview(self) -> EnablePreview:
        """What :meth:`enable` would do now (asks the arm: one PING), for a confirmation.

        From OFF the arm drives every joint to the pose kept in its EEPROM (its setpoint while
        OFF, which PING reports), or to home when that pose is outside the limits or refused by
        the validator (as the firmware and the simulated arm decide); after an emergency stop
        it resumes holding where it froze.

        >>> import jerimun
        >>> with jerimun.connect("sim://?baud=0") as link:
        ...     p = link.enable_preview()
        >>> p.state, p.target, p.duration, p.snaps
        ('OFF', (0.0, 0.0, 0.0, 0.0, 0.0), 1.0, True)
        """
        st = self.state()
        if st.state != "OFF":
            return EnablePreview(st.state, tuple(st.pose), 0.0, False)
        target = tuple(st.pose)
        lims = self.info.limits if self.info is not None else None
        inside = lims is None or all(
            lo <= v <= hi for v, (lo, hi, _) in zip(target, lims, strict=True)
        )
        if not inside or not self.arm.check(target).ok:
            target = (0.0,) * P.N_JOINTS
        return EnablePreview("OFF", target, 0.2 * P.N_JOINTS, True)

    def enable(self, wait: bool = True, *, confirm: Any = None) -> Motion:
        """Drive the servos: from OFF the soft start (one joint every 200 ms, to the pose kept
        in the arm's EEPROM, home on a new board); after an emergency stop, resume holding where
        the arm froze.

        Hobby servos cannot say where they are: a limp servo snaps to that pose at full speed
        as its pulses start. ``confirm`` shows that first motion before it runs:

        * a callable gets the :class:`EnablePreview` and returns True to go on (a prompt, a
          panel's button); anything else raises :class:`~jerimun.errors.NotConfirmed` and
          nothing is sent;
        * a pose (five angles, deg) must be the preview's target (within 0.05 deg): what the
          caller showed the user is what runs, else ``NotConfirmed`` names both;
        * True: confirmed by the caller already; None (the default): no check.

        >>> import jerimun
        >>> with jerimun.connect("sim://?baud=0&time_scale=20") as link:
        ...     m = link.enable(confirm=lambda p: p.snaps and p.target == (0, 0, 0, 0, 0))
        ...     m.target
        (0.0, 0.0, 0.0, 0.0, 0.0)
        """
        from jerimun.errors import NotConfirmed

        with self._motion_lock:
            self._wait_motions()
            if confirm is not None and confirm is not True:
                preview = self.enable_preview()
                if callable(confirm):
                    if confirm(preview) is not True:
                        raise NotConfirmed(
                            f"ENABLE not confirmed; nothing sent. {preview.describe()}"
                        )
                else:
                    want = as_pose(confirm, "confirm")
                    if any(abs(a - b) > 0.05 for a, b in zip(want, preview.target, strict=True)):
                        shown = ", ".join(f"{v:g}" for v in want)
                        raise NotConfirmed(
                            f"ENABLE was confirmed for ({shown}) deg, but {preview.describe()} "
                            "Nothing sent."
                        )
            m = self._motion_request("ENABLE", ())
        return m.wait() if wait else m

    def home(self, wait: bool = True) -> Motion:
        """Move to the home pose (all joints 0) at half the speed limit; checked first."""
        home = P.joints_from_wire(P.joints_to_wire((0,) * P.N_JOINTS))
        with self._motion_lock:
            self._check_move(home)
            if self._wait_motions():
                self._check_move(home)
            m = self._motion_request("HOME", ())
        return m.wait() if wait else m

    def move(self, q: Sequence[float], duration: float = 1.0, *, wait: bool = True) -> Motion:
        """Move to joint angles ``q`` (5 values, deg) in ``duration`` seconds (the arm may take
        longer to respect its speed limits; ``Motion.duration`` says how long).

        The straight joint-space path from where the arm is (or will be, after the motions
        already accepted) to ``q`` is checked by ``arm.check_path``; a refused path raises
        :class:`~jerimun.errors.Rejected` with ``.reasons`` and nothing is sent. The target is
        checked as it will be sent (rounded to 0.1 deg). ``wait=False`` returns once the arm
        accepted the motion; call ``.wait()`` on the returned :class:`Motion` later.
        """
        wire = P.joints_to_wire(as_pose(q))
        ms = _duration_ms(duration)
        target = P.joints_from_wire(wire)
        with self._motion_lock:
            self._check_move(target)
            if self._wait_motions():
                self._check_move(target)  # again, from where the arm really stopped
            m = self._motion_request("M", (*wire, ms))
        return m.wait() if wait else m

    def move_to(
        self,
        p: Sequence[float],
        duration: float = 1.0,
        *,
        gripper: float | None = None,
        wait: bool = True,
        **ik_options: Any,
    ) -> Motion:
        """Move the tool to the point ``p`` (x, y, z in mm): inverse kinematics picks the valid
        solution nearest the current pose (``arm.ik(p, valid_only=True, near=current)``), then
        :meth:`move` checks and sends it. ``gripper`` (deg) defaults to the current one."""
        start = self._planned_pose()
        theta5 = start[4] if gripper is None else gripper  # checked by arm.ik
        q = self.arm.ik(p, valid_only=True, near=list(start), theta5=theta5, **ik_options)
        return self.move([float(v) for v in q], duration, wait=wait)

    def stream(self, q: Sequence[float]) -> None:
        """Make ``q`` (deg) the arm's target, newest wins: returns at once (cheap enough for a
        slider callback). The link sends an ``S`` frame only when the target changed and only
        as fast as the line carries it, so a burst of slider events never builds a backlog.

        The pose is checked here (:class:`~jerimun.errors.Rejected` at once); the path from the
        previous target is checked by the link thread just before the frame leaves, for the
        targets actually sent. A target refused there, or by the arm, is not sent, and the
        error is raised by the next ``stream()`` call."""
        wire = P.joints_to_wire(as_pose(q))
        target = P.joints_from_wire(wire)
        self._raise_if_lost()
        with self._lock:
            err, self._stream_error = self._stream_error, None
            first = self._stream_want is None
        if err is not None:
            raise err
        refusal = self._refusal(None, target, "stream target")
        if refusal is not None:
            raise refusal
        if first:
            self._planned_pose()  # make sure the first path starts from the arm's real pose
        with self._lock:
            self._stream_want = wire
        self._wake()

    def stop(self) -> None:
        """End the motion or stream where the arm is now, and hold."""
        with self._lock:
            self._stream_want = self._stream_sent
        self._request("STOP")
        with self._lock:
            self._stream_active = False
            for m in list(self._motions.values()):
                m._finish(ArmFault(f"motion #{m.seq} stopped by STOP", "STOP", "stopped"))
            self._motions.clear()
            self._planned = None
            self._pose_known = False

    def relax(self) -> None:
        """Stop driving the servos: the arm goes limp (hold it!)."""
        self._request("RELAX")
        with self._lock:
            for m in list(self._motions.values()):
                m._finish(ArmFault(f"motion #{m.seq} ended by RELAX", "OFF", "relaxed"))
            self._motions.clear()
            self._planned = None

    def estop(self) -> None:
        """Emergency stop: sends the lone ``!`` byte at once (ahead of anything queued)."""
        self._raise_if_lost()
        with self._lock:
            self._estop = True
            self._stream_want = self._stream_sent
        self._wake()

    # ---- checks -------------------------------------------------------------------------------
    def _compare_limits(self, lims: list[tuple[float, float, float]]) -> None:
        try:
            cal = self.arm.calibration
            mine = list(zip(cal.joint_min_deg, cal.joint_max_deg, strict=False))
        except Exception:  # noqa: BLE001 - no calibration to compare with
            return
        for i, ((lo, hi, _), (mlo, mhi)) in enumerate(zip(lims, mine, strict=False), start=1):
            if abs(lo - mlo) > 0.05 or abs(hi - mhi) > 0.05:
                warnings.warn(
                    f"joint {i}: the arm's limits are {lo:g}..{hi:g} deg, this Arm's calibration "
                    f"says {mlo:g}..{mhi:g}; load the calibration the firmware was built with",
                    stacklevel=3,
                )

    def _refusal(
        self, q0: Sequence[float] | None, q1: Sequence[float], what: str
    ) -> Rejected | None:
        """Why the validator refuses the path q0 -> q1 (the pose q1 alone if q0 is None)."""
        res = self.arm.check(list(q1)) if q0 is None else self.arm.check_path(list(q0), list(q1))
        shown = "(" + ", ".join(f"{v:g}" for v in q1) + ")"
        if not res:
            reasons = tuple(getattr(res, "reasons", ()) or ("refused by the validator",))
            return Rejected(f"refused the {what} {shown} deg: {'; '.join(reasons)}", reasons)
        if self.info is not None:
            for i, (v, (lo, hi, _)) in enumerate(zip(q1, self.info.limits, strict=True), 1):
                if not lo <= v <= hi:
                    msg = f"joint {i} = {v:g} deg is outside the arm's limits {lo:g}..{hi:g} deg"
                    return Rejected(f"refused the {what} {shown}: {msg}", (msg,))
        return None

    def _validate(self, q0: Sequence[float], q1: Sequence[float], what: str) -> None:
        refusal = self._refusal(q0, q1, what)
        if refusal is not None:
            raise refusal

    def _check_move(self, target: tuple[float, ...]) -> None:
        self._raise_if_lost()
        self._validate(self._planned_pose(), target, "move to")

    def _planned_pose(self) -> tuple[float, ...]:
        """Where the arm will be when the next motion starts."""
        with self._lock:
            if self._planned is not None and self._motions:
                return self._planned
            known = self._pose_known and not self._stream_active
        if not known:
            self._request("PING")
        with self._lock:
            return self._pose

    def _wait_motions(self) -> bool:
        """Wait until the arm has finished what it was doing (it refuses a MOVE while moving);
        True if there was something to wait for."""
        waited = False
        while True:
            with self._lock:
                pending = list(self._motions.values())
            if not pending:
                return waited
            waited = True
            for m in pending:
                try:
                    m.wait()
                except ArmFault:
                    pass  # its own caller hears about it; the arm is no longer moving

    # ---- requests (caller side) ---------------------------------------------------------------
    def _wake(self) -> None:
        """Cut the link thread's wait for bytes short: there is something to send."""
        cancel = getattr(self.port, "cancel_read", None)
        if cancel is not None:
            try:
                cancel()
            except Exception:  # noqa: BLE001 - a port without it is served on its next poll
                pass

    def _raise_if_lost(self) -> None:
        if self._lost is not None:
            raise LinkLost(str(self._lost))
        if self._closed:
            raise LinkError(f"the link to {self.name} is closed")

    def _request(
        self,
        verb: str,
        args: tuple[int | str, ...] = (),
        *,
        timeout: float | None = None,
        retries: int | None = None,
    ) -> P.Frame:
        self._raise_if_lost()
        P.encode_command(0, verb, *args)  # refuse a bad frame here, in the caller's thread
        r = _Request(
            verb,
            args,
            timeout=self.timeout if timeout is None else timeout,
            retries=self.retries if retries is None else retries,
        )
        self._q.put(r)
        self._wake()
        budget = (r.retries + 1) * (r.timeout + 0.2) + 2.0
        if not r.event.wait(budget):
            raise ArmNotResponding(f"the link thread did not answer {verb} within {budget:.1f} s")
        if r.error is not None:
            raise r.error
        assert r.reply is not None
        if r.reply.err_code:
            hint = ""
            if r.reply.err_code == "DISABLED":
                hint = " (the arm starts disabled, a soft start: call link.enable() first)"
            raise ArmFault(
                f"the arm refused {verb} #{r.seq}: {r.reply.err_code} {r.reply.err_text}".rstrip()
                + hint,
                r.reply.err_code,
                r.reply.err_text,
            )
        return r.reply

    def _motion_request(self, verb: str, args: tuple[int, ...]) -> Motion:
        with self._lock:  # a motion replaces the stream: a target not yet sent is dropped
            self._stream_want = self._stream_sent = None
        reply = self._request(verb, args)
        with self._lock:
            m = self._motions.get(reply.seq) if reply.seq is not None else None
            if m is None and reply.seq is not None:  # done already (T = 0), or failed
                m = self._done.pop(reply.seq, None)
        if m is None:
            raise LinkError(f"the arm acknowledged {verb} but the link lost track of it")
        if m._error is not None and isinstance(m._error, ArmFault) and m._error.code == "ECHO":
            raise m._error
        return m  # a motion that failed already raises from .wait()

    # ---- the thread ---------------------------------------------------------------------------
    def _run(self) -> None:
        try:
            self.port.timeout = 0.005
        except Exception:  # noqa: BLE001 - a port without timeouts still works, more slowly
            pass
        try:
            while True:
                if self._closed and self._current is None:
                    break
                self._service()
        except (OSError, Exception) as exc:  # noqa: BLE001 - any port failure ends the link
            if self._closed:
                return
            self._fail_all(exc)

    def _fail_all(self, exc: BaseException) -> None:
        lost = LinkLost(
            f"lost the link to {self.name}: {exc}. Check the cable or that the arm is powered "
            "and within Bluetooth range, then connect again"
        )
        with self._lock:
            self._lost = lost
            if self._current is not None:
                self._current.finish(error=lost)
                self._current = None
            for m in self._motions.values():
                m._finish(lost)
            self._motions.clear()
        while True:
            try:
                r = self._q.get_nowait()
            except queue.Empty:
                break
            if r is not None:
                r.finish(error=lost)
        try:
            self.port.close()
        except Exception:  # noqa: BLE001
            pass

    def _write(self, data: bytes, now: float) -> None:
        self.port.write(data)
        self._line_free = max(now, self._line_free) + len(data) * self._byte_time
        self._last_sent = now
        if self._wire_log is not None:
            self._wire_log.append((now, data))

    def _lead(self, nbytes: int) -> float:
        """How far ahead of the line a frame may be written: half of its own time on the wire,
        at least 4 ms (so the thread's wake-up jitter does not leave the line idle at high
        baud rates). Whatever waits in the port's buffer is thus bounded: no backlog."""
        return max(0.5 * nbytes * self._byte_time, _LEAD_S)

    def _line_ready(self, now: float, nbytes: int) -> bool:
        """May ``nbytes`` be written now (the line will be free within :meth:`_lead`)?"""
        return now >= self._line_free - self._lead(nbytes)

    def _next_seq(self) -> int:
        self._seq = (self._seq + 1) % (P.MAX_SEQ + 1)
        return self._seq

    def _service(self) -> None:
        now = time.monotonic()
        # 1. emergency stop goes first, whatever is in flight
        if self._estop:
            self._estop = False
            self._write(b"\n!\n", now)
        # 2. the request in flight: resend on timeout, give up after the retries
        cur = self._current
        wire_time = (len(cur.frame) + 60) * self._byte_time if cur is not None else 0.0
        if cur is not None and now - cur.sent_at > cur.timeout + wire_time:
            self.stats["timeouts"] += 1
            self._resend_or_fail(cur, now)
        elif cur is not None and cur.resend_soon and self._line_ready(now, len(cur.frame)):
            self._resend_or_fail(cur, now)
        # 2b. a keepalive PING of ours still unanswered gives way to a caller's request (its
        #     reply, if it comes, is stale then; the arm remembers nothing that needs it)
        cur = self._current
        if cur is not None and cur.internal and not self._q.empty():
            self._current = None
        # 2c. while something waits for its reply (a lost one, a latency spike), the keepalive
        #     is K: never answered and never remembered, so it is safe to send at any time and
        #     a resend of the frame in flight is still recognised as a repeat
        #     (at half the interval: a 0.3 s stall on top of it still leaves the arm under 500 ms
        #     without a frame)
        if (self._current is not None and self._speaks_k()
                and self._keepalive_due(now, self.keepalive / 2) and self._line_ready(now, 8)):
            self._write(_KEEPALIVE, now)
            self.stats["keepalive"] += 1
        # 3. nothing in flight: the next request, else the newest stream target, else keepalive
        if self._current is None:
            self._start_next(now)
        # 4. read what has arrived (the port's read timeout paces this loop), but do not sleep
        #    past the moment the line is free for a waiting stream target
        n = self.port.in_waiting
        wait_for_line = self._stream_due(now)
        if n or wait_for_line is None:
            data = self.port.read(n if n else 1)
        else:
            data = b""
            time.sleep(wait_for_line)
        if data:
            self._rx += data
            while True:
                i = self._rx.find(b"\n")
                if i < 0:
                    break
                line = bytes(self._rx[: i + 1])
                del self._rx[: i + 1]
                self._on_line(line)
            if len(self._rx) > 4 * P.MAX_REPLY:  # a line with no end: noise
                self._rx.clear()
                self.stats["bad_lines"] += 1

    def _stream_due(self, now: float) -> float | None:
        """Seconds until the line is free for the pending stream target (None: no such wait)."""
        if self._current is not None or self._stream_want == self._stream_sent or self._motions:
            return None
        due = max(self._line_free - self._lead(_S_FRAME), self._last_stream + _S_GAP_S) - now
        return due if 0 < due < 0.005 else None

    def _start_next(self, now: float) -> None:
        try:
            r = self._q.get_nowait()
        except queue.Empty:
            r = None
        if r is None and self._closed:
            return
        if r is not None:
            r.seq = self._next_seq()
            r.frame = P.encode_command(r.seq, r.verb, *r.args)
            self._send_request(r, now)
            return
        with self._lock:
            want, sent, busy = self._stream_want, self._stream_sent, bool(self._motions)
            start = P.joints_from_wire(sent) if sent is not None else self._pose
        if want is not None and want != sent and not busy:
            if self._line_ready(now, _S_FRAME) and now - self._last_stream >= _S_GAP_S:
                refusal = self._refusal(start, P.joints_from_wire(want), "stream path to")
                if refusal is not None:
                    with self._lock:
                        self._stream_error = refusal
                        if self._stream_want == want:
                            self._stream_want = sent
                    return
                seq = self._next_seq()
                frame = P.encode_command(seq, "S", *want)
                self._write(frame, now)
                self._last_stream = now
                self.stats["stream"] += 1
                with self._lock:
                    self._stream_sent = want
                    self._stream_seqs.append(seq)
                    self._stream_active = True
                    self._pose_known = False
            return
        if self._keepalive_due(now) and self._line_ready(now, 11):
            # nothing in flight: PING, whose reply also tells a motion's end if @DONE was lost
            ping = _Request("PING", internal=True, timeout=self.timeout, retries=0)
            self._send_request(ping, now)

    def _speaks_k(self) -> bool:
        """K is protocol 2: an arm with protocol 1 firmware answers it ERR VERB K."""
        info = getattr(self, "info", None)
        return info is None or info.protocol >= 2

    def _motion_in_flight(self) -> bool:
        """A motion frame has been written and its reply is awaited: the arm may be running it
        already (its reply lost or slow), so the watchdog must be fed from the moment it left."""
        cur = self._current
        return cur is not None and cur.verb in _MOTION_VERBS and cur.tries > 0

    def _keepalive_due(self, now: float, interval: float | None = None) -> bool:
        """A motion may be running (from the moment its frame was written until its @DONE) or
        the stream is active, and nothing was sent for ``interval`` (``keepalive``) seconds."""
        interval = self.keepalive if interval is None else interval
        if self.keepalive <= 0 or now - self._last_sent < interval:
            return False
        if self._motion_in_flight():
            return True
        with self._lock:
            return bool(self._motions) or self._stream_active

    def _send_request(self, r: _Request, now: float) -> None:
        if not r.frame:
            r.seq = self._next_seq()
            r.frame = P.encode_command(r.seq, r.verb, *r.args)
        r.tries += 1
        r.sent_at = now
        self._current = r
        self._write(r.frame, now)
        self.stats["sent"] += 1

    def _resend_or_fail(self, r: _Request, now: float) -> None:
        if r.tries > r.retries:
            self._current = None
            if r.internal:
                return
            if r.last_err is not None:  # the arm kept refusing it: say what the arm said
                r.finish(reply=r.last_err)
                return
            r.finish(
                error=ArmNotResponding(
                    f"no reply from the arm on {self.name} to {r.frame.decode().strip()!r} after "
                    f"{r.tries} tries ({r.timeout:g} s each). The arm may or may not have acted on "
                    f"it; link.state() asks. Check: {CHECK_HINTS}"
                )
            )
            with self._lock:
                self._pose_known = False
            return
        self.stats["resent"] += 1
        r.tries += 1
        r.sent_at = now
        r.resend_soon = False
        self._write(r.frame, now)  # the same bytes: the arm answers a repeat without re-executing

    # ---- lines from the arm -------------------------------------------------------------------
    def _on_line(self, line: bytes) -> None:
        now = time.monotonic()
        if self._wire_log is not None:
            self._wire_log.append((now, b"<" + line))
        try:
            f = P.parse_line(line)
        except P.ParseError:
            self.stats["bad_lines"] += 1
            if self._current is not None:  # a damaged line may be our reply: ask again soon
                self._current.resend_soon = True
            return
        if f.kind == "@":
            self._on_event(f, now)
        elif f.kind == "$":
            self._on_reply(f, now)

    def _on_event(self, f: P.Frame, now: float) -> None:
        name = f.words[0]
        self.events.append(" ".join(f.words))
        with self._lock:
            if name == "DONE" and len(f.words) > 1 and f.words[1].isdigit():
                seq = int(f.words[1])
                m = self._motions.pop(seq, None)
                if m is not None:
                    self._pose, self._pose_at, self._pose_known = m.target, now, True
                    self._state = "IDLE" if not self._motions else self._state
                    m._finish()
                    self._done[seq] = m
                    self._trim_done()
            elif name == "HALT" and len(f.words) > 1 and f.words[1].isdigit():
                # the arm's own path check, run as the motion went, refused a stretch ahead:
                # it stopped on the stretch it had proven (only a PC that skipped the
                # validator can send such a path; docs/protocol.md, @HALT)
                seq = int(f.words[1])
                m = self._motions.pop(seq, None)
                why = "the arm's own path check refused the path ahead; it stopped short"
                cur = self._current
                if self._motion_in_flight() and cur is not None and cur.seq == seq:
                    cur.stopped = ("COLLISION", why)
                if m is not None:
                    m._finish(ArmFault(f"motion #{m.seq} ({m.verb}) failed: {why}",
                                       "COLLISION", why))
                    self._done[seq] = m
                    self._trim_done()
                self._planned = None
                self._pose_known = False
                self._state = "IDLE" if not self._motions else self._state
            elif name in ("WDT", "ESTOP", "BOOT") or (name == "RAIL" and f.words[1:2] == ("0",)):
                code = name
                why = {
                    "WDT": "the arm's watchdog stopped it (no frame for 500 ms)",
                    "ESTOP": "emergency stop",
                    "BOOT": "the arm restarted (power dip or reset?); it is OFF now",
                    "RAIL": "the servo supply was cut (the e-stop switch?): every servo is limp "
                            "and the arm is OFF; nothing moves until ENABLE",
                }[name]
                cur = self._current
                if self._motion_in_flight() and cur is not None and (
                        name != "WDT" or f.words[1:2] == (str(cur.seq),)):
                    # the motion frame awaiting its reply may have run already (its reply lost):
                    # this stopped it, so its reply, when it comes (a repeat), must not start
                    # a Motion that waits for a @DONE that will never come
                    cur.stopped = (code, why)
                for seq, m in self._motions.items():
                    m._finish(ArmFault(f"motion #{m.seq} ({m.verb}) failed: {why}", code, why))
                    self._done[seq] = m
                self._motions.clear()
                self._trim_done()
                self._planned = None
                self._pose_known = False
                self._stream_active = False
                self._state = {"WDT": "IDLE", "ESTOP": "ESTOP", "BOOT": "OFF", "RAIL": "OFF"}[name]
                if name != "WDT":
                    self._stream_want = self._stream_sent

    def _trim_done(self) -> None:
        while len(self._done) > 32:
            self._done.pop(next(iter(self._done)))

    def _on_reply(self, f: P.Frame, now: float) -> None:
        cur = self._current
        if f.seq is None:  # "$- ERR ...": the arm could not read a frame (ours, damaged)
            if cur is not None:
                cur.resend_soon = True
            return
        if cur is None or f.seq != cur.seq:
            with self._lock:
                if f.seq in self._stream_seqs and f.err_code:
                    self._stream_error = ArmFault(
                        f"the arm refused a stream target: {f.err_code} {f.err_text}",
                        f.err_code,
                        f.err_text,
                    )
                    self._stream_sent = None
                else:
                    self.stats["stale_replies"] += 1
            return
        if f.err_code in ("CRC", "LONG", "SYNTAX", "VERB"):
            # the arm could not read a frame we know is well formed: it was damaged on the
            # way (its CRC still matched). Not executed: send it again.
            self.stats["bad_lines"] += 1
            cur.resend_soon = True
            cur.last_err = f
            return
        if f.ok and not self._absorb(cur, f, now):
            # it passed its CRC but makes no sense (a damaged line that slipped through)
            self.stats["bad_lines"] += 1
            cur.resend_soon = True
            return
        self._current = None
        if not cur.internal:
            cur.finish(reply=f)

    def _absorb(self, r: _Request, f: P.Frame, now: float) -> bool:
        """Update what the link knows from an OK reply (in the thread, before anyone is told);
        False if the reply does not have the shape its command's reply has."""
        w = f.words
        with self._lock:
            if r.verb == "PING":
                if len(w) != 3 + P.N_JOINTS or w[1] not in P.STATES:
                    return False
                try:
                    pose = tuple(int(v) / 10 for v in w[3 : 3 + P.N_JOINTS])
                    mseq = None if w[2] == "-" else int(w[2])
                except ValueError:
                    return False
                self._state, self._pose, self._pose_at, self._mseq = w[1], pose, now, mseq
                self._pose_known = w[1] not in ("MOVING", "STREAM")
                if w[1] != "STREAM":
                    self._stream_active = False
                if w[1] != "MOVING":  # anything still pending is over; its @DONE was lost
                    for seq, m in list(self._motions.items()):
                        if seq == mseq:
                            m._finish()
                            self._done[seq] = m
                        else:
                            why = (f"the arm is {w[1]} and reports no finished motion: it was "
                                   "stopped short (watchdog, STOP, emergency stop, servo rail) "
                                   "or never started")
                            m._finish(ArmFault(f"motion #{seq} failed: {why}", w[1], why))
                        self._done[seq] = m
                    self._motions.clear()
                    self._trim_done()
            elif r.verb in ("M", "HOME", "ENABLE"):
                if len(w) != 2 + P.N_JOINTS:
                    return False
                try:
                    ms = int(w[1])
                    echo = tuple(int(v) for v in w[2 : 2 + P.N_JOINTS])
                except ValueError:
                    return False
                target = P.joints_from_wire(echo)
                m = Motion(r.seq, r.verb, target, ms / 1000)
                self._mseq = r.seq
                self._state = "MOVING"
                expected = r.args[: P.N_JOINTS] if r.verb == "M" else None
                if r.verb == "HOME":
                    expected = (0,) * P.N_JOINTS
                if expected is not None and echo != tuple(expected):
                    # the arm executes something else than we sent (a damaged frame that passed
                    # its CRC): stop it at once and report the move as failed
                    self._estop_stop()
                    m._finish(
                        ArmFault(
                            f"the arm echoed target {echo} for #{r.seq}, not {tuple(expected)}: "
                            "the frame was damaged on the way; stopped it",
                            "ECHO",
                            "echo mismatch",
                        )
                    )
                    self._done[r.seq] = m
                    self._pose_known = False
                    return True
                if r.stopped is not None:  # stopped while its reply was on the way
                    code, why = r.stopped
                    m._finish(ArmFault(f"motion #{r.seq} ({r.verb}) failed: {why}", code, why))
                    self._done[r.seq] = m
                    self._pose_known = False
                    self._planned = None
                    self._state = {"ESTOP": "ESTOP", "BOOT": "OFF", "RAIL": "OFF"}.get(code, "IDLE")
                    return True
                self._motions[r.seq] = m
                self._planned = target
            elif r.verb in ("STOP", "RELAX"):
                if len(w) != 1:
                    return False
                self._state = "IDLE" if r.verb == "STOP" else "OFF"
            elif r.verb == "HELLO":
                if len(w) < 5 or w[4] not in P.STATES:
                    return False
                self._state = w[4]
            elif r.verb == "NAME":  # the arm echoes the name it keeps
                if len(w) != 2 or w[1] != r.args[0]:
                    return False
        return True

    def _estop_stop(self) -> None:
        """Queue a STOP right behind the current exchange (from inside the thread)."""
        stop = _Request("STOP", internal=True, timeout=self.timeout, retries=self.retries)
        # put it in front: a fresh queue with STOP first
        items = []
        while True:
            try:
                items.append(self._q.get_nowait())
            except queue.Empty:
                break
        self._q.put(stop)
        for it in items:
            self._q.put(it)


def check_settings(
    *, baud: Any, timeout: Any, retries: Any, keepalive: Any, hello_timeout: Any
) -> None:
    """Refuse link settings that cannot work, by name, before any port is opened."""
    def whole(value: Any) -> bool:
        return isinstance(value, (int, np.integer)) and not isinstance(value, bool)

    def seconds(value: Any) -> bool:
        return (isinstance(value, (int, float, np.integer, np.floating))
                and not isinstance(value, bool) and math.isfinite(value))

    if not whole(baud) or baud <= 0:
        raise InvalidInput(f"baud must be a positive whole number (9600, 115200 ...), got {baud!r}")
    if not seconds(timeout) or timeout <= 0:
        raise InvalidInput(f"timeout must be a number of seconds above 0, got {timeout!r}")
    if not whole(retries) or retries < 0:
        raise InvalidInput(f"retries must be a whole number, 0 or more, got {retries!r}")
    if not seconds(keepalive) or keepalive < 0:
        raise InvalidInput(f"keepalive must be a number of seconds, 0 or more, got {keepalive!r}")
    if not seconds(hello_timeout) or hello_timeout <= 0:
        raise InvalidInput(
            f"hello_timeout must be a number of seconds above 0, got {hello_timeout!r}"
        )


def _duration_ms(duration: float) -> int:
    if isinstance(duration, (str, bytes, bool)):
        raise InvalidInput(f"duration must be a number of seconds, got {duration!r}")
    try:
        d = float(duration)
    except (TypeError, ValueError):
        raise InvalidInput(f"duration must be a number of seconds, got {duration!r}") from None
    if not math.isfinite(d) or not 0 <= d <= P.MAX_DURATION_MS / 1000:
        raise InvalidInput(
            f"duration must be 0..{P.MAX_DURATION_MS / 1000:g} s (0 = as fast as allowed), "
            f"got {duration!r}"
        )
    return int(round(d * 1000))
