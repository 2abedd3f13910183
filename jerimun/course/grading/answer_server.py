"""Runs inside the student's kernel: answers the trusted checker's calls, with plain data only.

Where a spliced notebook had a check cell, the kernel runs ``serve(cell_id, socket_path)``
instead: it connects to the checker (which runs the instructor's check in its own process, see
:mod:`jerimun.course.grading.checker`) and does what it is asked until told to stop:

- ``names``: for each name the check reads, whether the notebook defines it, as a function
  (the checker then binds a proxy) or as plain data (sent);
- ``call``: call a student's function with the arguments sent and send the result back, or the
  exception it raised (its type names and its message cut short); with ``report`` also the
  arguments as they are after the call and whether the result is the very object the previous
  call returned (the ``call_report`` of a proxy);
- ``callback``: while a call runs, the student's function may call a function the checker passed
  (an IK to measure, say); the call goes back over the same channel;
- ``stream``: the checker hands over its end of a simulated arm's line (a Unix socket, passed as
  a descriptor): a check's link argument becomes a :class:`~jerimun.link.Link` on it, the
  driver a student uses on the real arm; the arm itself stays in the checker.

Nothing here is trusted: an answer can replace this module, and whatever it sends is only ever
taken as the answer's own return value, which the checker judges as plain data.
"""

from __future__ import annotations

import os
import socket
import sys
from typing import Any

from jerimun.course.grading import wire

#: characters of a student exception's message sent to the checker
MESSAGE_CHARS = 120


def _namespace() -> dict[str, Any]:
    ipython = sys.modules.get("IPython")
    shell = ipython.get_ipython() if ipython is not None else None
    return shell.user_ns if shell is not None else sys.modules["__main__"].__dict__


def _exception(exc: BaseException) -> dict[str, Any]:
    names = []
    for cls in type(exc).__mro__:
        names.append(f"{cls.__module__}.{cls.__qualname__}")
    try:
        text = str(exc)
    except Exception:  # a message that cannot be made
        text = ""
    text = " ".join(text.split())
    if len(text) > MESSAGE_CHARS:
        text = text[: MESSAGE_CHARS - 1] + "…"
    return {"op": "raise", "types": names[:12], "msg": text}


class _Session:
    def __init__(self, sock: socket.socket, cell_id: str = "") -> None:
        self.sock = sock
        self.cell_id = cell_id
        self.ns = _namespace()
        self.previous: dict[str, Any] = {}
        self.saved: dict[str, list[Any]] = {}  # globals the check bound for a while: the own
        self.lines: dict[str, int] = {}  # arms' lines handed over, not yet made links
        self.links: dict[str, Any] = {}  # ... and the links made on them

    def send(self, message: dict[str, Any]) -> None:
        wire.send(self.sock, wire.dumps(message))

    def receive(self) -> dict[str, Any]:
        message = wire.loads(wire.receive(self.sock))
        if not isinstance(message, dict):
            raise wire.BadMessage("a control message that is not a dict")
        return message

    def plain(self, value: Any) -> Any:
        return wire.to_plain(value)

    def decode(self, data: Any) -> Any:
        return wire.from_plain(data, tags={"fn": self.callback, "link": self.link,
                                           "ns": self.fields, "arm": arm_from_data})

    def bind(self, name: str, data: Any) -> None:
        """The check binds the notebook's global ``name`` for a while (another arm)."""
        value = self.decode(data)
        self.saved.setdefault(name, []).append(self.ns.get(name, _MISSING))
        self.ns[name] = value

    def unbind(self, name: str) -> None:
        stack = self.saved.get(name)
        if not stack:
            return
        old = stack.pop()
        if old is _MISSING:
            self.ns.pop(name, None)
        else:
            self.ns[name] = old

    def fields(self, tag: dict[str, Any]) -> Any:
        import types

        return types.SimpleNamespace(**{str(k): self.decode(v) for k, v in tag.get("v", [])})

    def take_stream(self, request: dict[str, Any]) -> None:
        """The checker hands over its end of a simulated arm's line: one byte, the descriptor."""
        _, fds, _, _ = socket.recv_fds(self.sock, 1, 1)
        for extra in fds[1:]:
            os.close(extra)
        if not fds:
            raise wire.BadMessage("no descriptor came with the arm's line")
        self.lines[str(request.get("h"))] = fds[0]
        self.send({"op": "streamed"})

    def link(self, tag: dict[str, Any]) -> Any:
        """A :class:`~jerimun.link.Link` on an arm's line the checker handed over (made once per
        line: every call of the check gets the same link), exactly as on a serial port."""
        key = str(tag.get("h"))
        if key not in self.links:
            fd = self.lines.pop(key, None)
            if fd is None:
                raise wire.BadMessage("a link to an arm whose line was not handed over")
            from jerimun.link.connecting import connect

            self.links[key] = connect(f"fd://{fd}")
        return self.links[key]

    def close(self) -> None:
        for link in self.links.values():
            try:
                link.close()
            except Exception:  # noqa: BLE001 - the arm's side may be gone already
                pass
        for fd in self.lines.values():
            os.close(fd)

    def callback(self, tag: dict[str, Any]) -> Any:
        handle = tag.get("h")
        session = self

        def call_checker(*args: Any, **kwargs: Any) -> Any:
            session.send({"op": "callback", "h": handle,
                          "args": [session.plain(a) for a in args],
                          "kwargs": {k: session.plain(v) for k, v in kwargs.items()}})
            reply = session.receive()
            if reply.get("op") == "raise":
                raise _rebuilt(reply)
            return session.decode(reply.get("v"))

        call_checker.__name__ = str(tag.get("name", "function"))
        return call_checker

    def names(self, names: list[str]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for name in names:
            if name not in self.ns:
                out[name] = {"k": "missing"}
                continue
            value = self.ns[name]
            if callable(value):
                out[name] = {"k": "call"}
                continue
            try:
                out[name] = {"k": "value", "v": self.plain(value)}
            except wire.Unsendable as exc:
                out[name] = {"k": "unsendable", "type": str(exc)}
        return out

    def call(self, request: dict[str, Any]) -> dict[str, Any]:
        name = str(request.get("name"))
        func = self.ns.get(name)
        if func is None or not callable(func):
            return {"op": "raise", "types": ["builtins.NameError"],
                    "msg": f"name {name!r} is not defined"}
        args = [self.decode(a) for a in request.get("args", [])]
        kwargs = {str(k): self.decode(v) for k, v in dict(request.get("kwargs", {})).items()}
        try:
            result = func(*args, **kwargs)
        except KeyboardInterrupt as exc:  # the cell timeout: say which function was running
            (_PLAIN or _Plain(1_000_000)).note_running(self.cell_id, exc)
            raise
        except BaseException as exc:  # SystemExit too: it is the answer's doing
            return _exception(exc)
        previous = self.previous.get(name)
        self.previous[name] = result
        try:
            reply: dict[str, Any] = {"op": "result", "v": self.plain(result)}
            if request.get("report"):  # a checker's handle (a function, an arm's line) as sent
                raw = list(request.get("args", []))
                reply["after"] = [{"t": "kept"} if _handle(r) else self.plain(a)
                                  for r, a in zip(raw, args, strict=True)]
                reply["same"] = bool(previous is result and isinstance(
                    result, (list, dict, set, bytearray, __import__("numpy").ndarray)))
        except wire.Unsendable as exc:
            return {"op": "unsendable", "type": str(exc)}
        return reply


_MISSING = object()


def arm_from_data(tag: dict[str, Any]) -> Any:
    """The :class:`~jerimun.arm.Arm` a check sent as data (its lengths, its calibration)."""
    import dataclasses

    from jerimun.arm.calibration import Calibration, JointCalibration
    from jerimun.arm.model import Arm

    lengths = [float(v) for v in tag.get("lengths", [])][:4]
    cal = tag.get("cal")
    if not isinstance(cal, dict):
        return Arm(*lengths)
    known = {f.name for f in dataclasses.fields(JointCalibration)}
    joints = []
    for pairs in cal.get("joints", []):
        fields = {str(k): v for k, v in pairs if str(k) in known}
        joints.append(JointCalibration(**fields))
    return Arm(*lengths, calibration=Calibration(tuple(joints), name=str(cal.get("name", "b"))))


def _handle(raw: Any) -> bool:
    """Was this argument one of the checker's handles (not data the answer could change)?"""
    return isinstance(raw, dict) and raw.get("t") in ("fn", "link", "ns", "arm")


def _rebuilt(reply: dict[str, Any]) -> Exception:
    """The exception a checker's function raised, as the student's code gets it: of the nearest
    builtin or kit class in its MRO (an IK's ``Unreachable`` stays a kit ``Unreachable``, so the
    answer raises, or catches, what it would in Jupyter); a RuntimeError when none is known.

    >>> exc = _rebuilt({"types": ["jerimun.errors.Unreachable", "builtins.ValueError"],
    ...                 "msg": "Unreachable: 12 mm too far"})
    >>> type(exc).__name__, isinstance(exc, ValueError), str(exc)
    ('Unreachable', True, '12 mm too far')
    >>> _rebuilt({"types": ["student.Odd"], "msg": "Odd: no"})
    RuntimeError("the checker's function raised Odd: no")
    """
    msg = str(reply.get("msg", ""))
    types_ = reply.get("types") if isinstance(reply.get("types"), list) else []
    first = str(types_[0]).rpartition(".")[2] if types_ else ""
    text = msg.partition(": ")[2] if first and msg.startswith(f"{first}: ") else msg
    for qual in types_:
        module, _, name = str(qual).rpartition(".")
        cls: Any = None
        if module == "builtins":
            cls = getattr(__import__("builtins"), name, None)
        elif module.split(".")[0] == "jerimun" and module in sys.modules:
            cls = getattr(sys.modules[module], name, None)
        if isinstance(cls, type) and issubclass(cls, Exception) and cls is not Exception:
            try:
                return cls(text)
            except Exception:  # a class whose constructor wants more than a message
                continue
    return RuntimeError(f"the checker's function raised {msg}")


def serve(cell_id: str, path: str) -> None:
    """Answer the checker for check cell ``cell_id`` until it says ``end``."""
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    session: _Session | None = None
    try:
        sock.connect(path)
        session = _Session(sock, cell_id)
        session.send({"op": "hello", "cell": cell_id})
        while True:
            request = session.receive()
            op = request.get("op")
            if op == "end":
                return
            if op == "stream":
                session.take_stream(request)
                continue
            if op in ("bind", "unbind"):
                try:
                    if op == "bind":
                        session.bind(str(request.get("name")), request.get("v"))
                    else:
                        session.unbind(str(request.get("name")))
                    session.send({"op": "bound"})
                except (TypeError, ValueError, KeyError, wire.BadMessage) as exc:
                    session.send({"op": "raise", "types": ["builtins.ValueError"],
                                  "msg": str(exc)[:MESSAGE_CHARS]})
            elif op == "names":
                session.send({"op": "names", "v": session.names(list(request.get("names", [])))})
            elif op == "call":
                reply = session.call(request)
                try:
                    session.send(reply)
                except wire.Unsendable as exc:
                    session.send({"op": "unsendable", "type": str(exc)})
            else:
                session.send({"op": "raise", "types": ["builtins.ValueError"],
                              "msg": f"unknown request {op!r}"})
    except (ConnectionError, OSError, wire.BadMessage):
        return  # the checker is gone (its time ran out): nothing to answer
    finally:
        if session is not None:
            session.close()
        sock.close()


# ---------------------------------------------------------------------------------------------
# the notebook's other cells, run as in Jupyter: output captured and capped, nothing restored

class _Plain:
    """What :func:`jerimun.course.grading.kernel_guard._execute` needs of a guard, and no snapshot:
    the student's names are never restored or changed (the verdict is not given here)."""

    def __init__(self, limit: int) -> None:
        ipython = sys.modules.get("IPython")
        self.shell = ipython.get_ipython() if ipython is not None else None
        self.ns = _namespace()
        self.limit = limit
        self.display_pub = getattr(self.shell, "display_pub", None)

    def note_running(self, cell_id: str, exc: BaseException) -> None:
        from jerimun.course.grading.kernel_guard import NOTES, running_function

        running = running_function(exc)
        if running:
            try:
                with open(NOTES, "a", encoding="utf-8") as fh:
                    import json

                    fh.write(json.dumps({"cell": cell_id, "when": "timeout",
                                         "running": running}) + "\n")
            except OSError:
                pass


_PLAIN: _Plain | None = None


def install(limit: int) -> None:
    """The first cell: how much a cell may print."""
    global _PLAIN
    _PLAIN = _Plain(int(limit))


def run_given(cell_id: str, source: str) -> None:
    """An instructor cell, run for the student's state (plots, the names answers use)."""
    from jerimun.course.grading.kernel_guard import CheckFailed, _describe, _execute

    exc = _execute(_PLAIN or _Plain(1_000_000), cell_id, source)
    if exc is not None:
        raise CheckFailed(f"instructor cell {cell_id} failed: {_describe(exc)}") from None


def run_answer(cell_id: str, source: str) -> None:
    """A student's answer cell; what it raised is reported."""
    from jerimun.course.grading.kernel_guard import AnswerFailed, _describe, _execute

    exc = _execute(_PLAIN or _Plain(1_000_000), cell_id, source)
    if exc is not None:
        raise AnswerFailed(_describe(exc)) from None
