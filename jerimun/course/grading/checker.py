"""The trusted checker: the instructor's check cells run in a process of its own, and it judges.

One checker process per graded notebook, started by the grader's pytest plugin outside the
student's kernel (in a bubblewrap sandbox of its own when the kernels are sandboxed). It never
runs student code. It executes the instructor's cells — the given cells the checks need, then
each check cell when its turn comes — with every name the student's answers define bound to a
:class:`Proxy`: calling one sends the arguments to the kernel over a Unix socket
(:mod:`jerimun.course.grading.wire`: length-prefixed JSON, plain data only) where
:mod:`jerimun.course.grading.answer_server` calls the student's function and sends back the result,
or the exception's type and message cut short. The verdict (passed, or the message, and the
earned share of a check that declares ``partial=True``) is written to the plugin on this
process's standard output; nothing the kernel prints or sends decides it.

The plugin talks to it in JSON lines on stdin/stdout: ``init`` (the cells), then ``check`` per
check cell (the kernel then connects for that cell), ``abort`` when the kernel is gone.
``JERIMUN_CHECK_SEED`` seeds numpy's and ``random``'s generators before each check (per cell,
so a regrade with the same seed draws the same inputs).

>>> p = Proxy("f", None)
>>> p.__name__, getattr(p, "__wrapped__", None), getattr(p, "__code__", None)
('f', None, None)
"""

from __future__ import annotations

import ast
import builtins
import contextlib
import hashlib
import io
import json
import os
import random
import select
import socket
import sys
import time
from fractions import Fraction
from typing import Any

from jerimun.course.grading import wire

#: characters of a student exception's message the checker keeps
MESSAGE_CHARS = 120


class KernelGone(BaseException):
    """The kernel closed the channel (it died, or was interrupted at the cell timeout).

    A BaseException: a check's own ``except Exception`` cannot turn it into a pass.
    """


class KernelTimeout(BaseException):
    """The kernel did not answer before the check's time ran out."""


class NotPlainData(TypeError):
    """The student's function returned something that is not plain data."""


class BadReply(ValueError):
    """The kernel's reply could not be read as plain data (too big, too deep, a forged kind)."""


_REBUILT: dict[tuple[str, type], type] = {}
#: student exceptions are never rebuilt as these (an AssertionError of the answer's own would
#: read as the instructor's failed assertion)
_NEVER = (AssertionError, KeyboardInterrupt, SystemExit, GeneratorExit)


def _base_for(types_: list[str]) -> type[BaseException]:
    for qual in types_:
        module, _, name = str(qual).rpartition(".")
        cls: Any = None
        if module == "builtins":
            cls = getattr(builtins, name, None)
        elif module.split(".")[0] == "jerimun" and module in sys.modules:
            cls = getattr(sys.modules[module], name, None)  # never imported at the kernel's word
        if (isinstance(cls, type) and issubclass(cls, Exception)
                and not issubclass(cls, _NEVER)):
            return cls
    return Exception


def rebuild(reply: dict[str, Any]) -> BaseException:
    """The student's exception as the checker raises it: the nearest builtin or kit class in its
    MRO, under the student's class name, with the message cut short.

    >>> exc = rebuild({"types": ["__main__.Oops", "builtins.ValueError"], "msg": "bad x"})
    >>> isinstance(exc, ValueError), type(exc).__name__, str(exc)
    (True, 'Oops', 'bad x')
    >>> isinstance(rebuild({"types": ["builtins.AssertionError"], "msg": "seen: 1"}),
    ...            AssertionError)
    False
    """
    names = [str(t) for t in reply.get("types", [])][:12] or ["builtins.Exception"]
    base = _base_for(names)
    shown = names[0].rpartition(".")[2][:60] or "Exception"
    if not shown.isidentifier():
        shown = "Exception"
    key = (shown, base)
    if key not in _REBUILT:
        _REBUILT[key] = type(shown, (base,), {"__module__": "student", "jerimun_student": True})
    msg = str(reply.get("msg", ""))
    if len(msg) > MESSAGE_CHARS:
        msg = msg[: MESSAGE_CHARS - 1] + "…"
    try:
        return _REBUILT[key](msg)
    except Exception:  # a kit exception whose constructor wants more than a message
        plain = type(shown, (Exception,), {"__module__": "student"})
        return plain(msg)


class Channel:
    """The checker's end of one check's connection to the kernel."""

    def __init__(self, sock: socket.socket, deadline: float, secrets: set[str] | None = None,
                 public: set[str] | None = None) -> None:
        self.sock = sock
        self.deadline = deadline
        self.handles: dict[int, Any] = {}
        self.streams: dict[int, Any] = {}  # the arms' lines handed to the kernel, by id
        self.unsent: list[Any] = []  # ... and those the next message names, not handed yet
        #: the text of every value sent while a hidden test ran: never shown back to the
        #: student inside a message of their own code's (``raise AssertionError(str(seen))``)
        self.secrets = secrets if secrets is not None else set()
        #: what visible tests sent (the student sees those anyway): never blanked out
        self.public = public if public is not None else set()
        self.hidden = False

    def _wait(self) -> None:
        left = self.deadline - time.monotonic()
        if left <= 0:
            raise KernelTimeout("the answer did not reply within the cell timeout")
        self.sock.settimeout(left)

    def send(self, message: dict[str, Any]) -> None:
        self._wait()
        try:
            wire.send(self.sock, wire.dumps(message))
        except (OSError, ConnectionError):
            raise KernelGone("the kernel stopped answering") from None

    def receive(self) -> dict[str, Any]:
        self._wait()
        try:
            body = wire.receive(self.sock)
        except TimeoutError:
            raise KernelTimeout("the answer did not reply within the cell timeout") from None
        except wire.BadMessage as exc:
            raise BadReply(f"your code's reply could not be read: {exc}") from None
        except (OSError, ConnectionError):
            raise KernelGone("the kernel stopped answering") from None
        try:
            message = wire.loads(body)
        except wire.BadMessage as exc:
            raise BadReply(f"your code's reply could not be read: {exc}") from None
        if not isinstance(message, dict):
            raise BadReply("your code's reply could not be read: not a message")
        return message

    def plain(self, value: Any) -> Any:
        """The checker's value as the kernel gets it: plain data; the checker's own functions
        as handles the kernel calls back; a served arm's link (:class:`~jerimun.arm_stream.
        LinkHandle`) as its end of the arm's byte stream, handed over before the message that
        names it; a dataclass (``ArmState``) as its fields. No other object crosses."""
        import dataclasses

        from jerimun.link.arm_stream import LinkHandle

        def handle(obj: Any) -> Any:
            arm = arm_data(obj)
            if arm is not None:  # an arm crosses as what it is made of: the kernel builds one
                return arm
            if type(obj) is LinkHandle:  # the line to the trusted arm: bytes only
                if obj.id not in self.streams:
                    self.streams[obj.id] = obj
                    self.unsent.append(obj)
                return {"t": "link", "h": obj.id}
            if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
                return {"t": "ns", "type": type(obj).__name__,
                        "v": [[f.name, wire.to_plain(getattr(obj, f.name), other=handle)]
                              for f in dataclasses.fields(obj)]}
            h = len(self.handles) + 1
            if callable(obj):
                self.handles[h] = obj
                return {"t": "fn", "h": h, "name": str(getattr(obj, "__name__", "function"))[:40]}
            raise wire.Unsendable(f"a {type(obj).__name__}")

        return wire.to_plain(value, other=handle)

    def hand_over(self) -> None:
        """Give the kernel the ends of the arms' lines that the next message names: one
        ``stream`` message each, then the descriptor itself (SCM_RIGHTS), then the kernel's
        ``streamed``. The checker's copy of the descriptor is closed at once."""
        while self.unsent:
            link = self.unsent.pop(0)
            self.send({"op": "stream", "h": link.id})
            fd = link.take()
            try:
                self._wait()
                socket.send_fds(self.sock, [b"S"], [fd])
            except (OSError, ConnectionError):
                raise KernelGone("the kernel stopped answering") from None
            finally:
                os.close(fd)
            if self.receive().get("op") != "streamed":
                raise BadReply("the kernel did not take the line to the arm")

    def substitute(self, name: str, value: Any) -> None:
        """Bind the notebook's global ``name`` in the kernel to ``value`` (another arm, say) until
        :meth:`restore`: the check's ``names=`` / ``substituted`` reach the student's functions."""
        data = self.plain(value)
        self.hand_over()
        self.send({"op": "bind", "name": name, "v": data})
        reply = self.receive()
        if reply.get("op") != "bound":
            raise BadReply(f"the kernel did not bind {name!r} for the check")

    def restore(self, name: str) -> None:
        """Put back the kernel's own ``name`` after :meth:`substitute`."""
        self.send({"op": "unbind", "name": name})
        reply = self.receive()
        if reply.get("op") != "bound":
            raise BadReply(f"the kernel did not put back {name!r} after the check")

    def value(self, data: Any) -> Any:
        try:
            return wire.from_plain(data)
        except wire.BadMessage as exc:
            raise BadReply(f"your code's reply could not be read: {exc}") from None

    def names(self, names: list[str]) -> dict[str, Any]:
        self.send({"op": "names", "names": names})
        reply = self.receive()
        found = reply.get("v") if reply.get("op") == "names" else None
        return found if isinstance(found, dict) else {}

    def remember(self, plain: Any, into: set[str]) -> None:
        """Note the leaves of data sent (numbers, strings of 3+ characters) in ``into``."""
        stack = [plain]
        while stack:
            item = stack.pop()
            if isinstance(item, list):
                stack.extend(item)
            elif isinstance(item, dict):
                stack.extend(item.values())
            elif isinstance(item, bool) or item is None:
                continue
            elif isinstance(item, (int, float, str)):
                for text in {repr(item), str(item), f"{item:g}" if isinstance(
                        item, float) else str(item)}:
                    if len(text) >= 3:
                        into.add(text)

    def call(self, name: str, args: tuple, kwargs: dict[str, Any],
             report: bool = False) -> dict[str, Any]:
        sent = [self.plain(a) for a in args]
        named = {str(k): self.plain(v) for k, v in kwargs.items()}
        self.remember([sent, named], self.secrets if self.hidden else self.public)
        self.hand_over()
        self.send({"op": "call", "name": name, "args": sent, "kwargs": named, "report": report})
        while True:
            reply = self.receive()
            op = reply.get("op")
            if op == "callback":
                self._callback(reply)
                continue
            if op == "result":
                return reply
            if op == "raise":
                raise rebuild(self.redacted(reply))
            if op == "unsendable":
                what = str(reply.get("type", "an object"))[:80]
                raise NotPlainData(f"{name} returned {what}, which is not plain data "
                                   "(numbers, arrays, strings, lists, tuples, dicts)")
            raise BadReply(f"your code's reply could not be read: an {str(op)[:20]!r} message")

    def redacted(self, reply: dict[str, Any]) -> dict[str, Any]:
        """A student exception's message with every hidden input it quotes blanked out."""
        msg = str(reply.get("msg", ""))
        for text in sorted(self.secrets - self.public, key=len, reverse=True):
            if text in msg:
                msg = msg.replace(text, "▒")
        return {**reply, "msg": msg}

    def _callback(self, reply: dict[str, Any]) -> None:
        func = self.handles.get(reply.get("h"))  # type: ignore[arg-type]
        try:
            args = [self.value(a) for a in reply.get("args", [])]
            kwargs = {str(k): self.value(v) for k, v in dict(reply.get("kwargs", {})).items()}
            if func is None:
                raise ValueError("no such function")
            out = {"op": "result", "v": self.plain(func(*args, **kwargs))}
        except (KernelGone, KernelTimeout):
            raise
        except Exception as exc:  # its class names too: the kernel raises the same kind
            out = {"op": "raise", "msg": f"{type(exc).__name__}: {str(exc)[:MESSAGE_CHARS]}",
                   "types": [f"{c.__module__}.{c.__qualname__}" for c in type(exc).__mro__][:12]}
        self.send(out)


class Proxy:
    """A student's function as the check sees it: each call goes to the kernel, plain data back.

    ``call_report(*args, **kw)`` returns ``(result, args_after_call, same_object)``: the
    arguments as the student's function left them (an answer that changes its input in place
    shows here) and whether the result is the very object the previous call returned.
    """

    def __init__(self, name: str, checker: Checker | None) -> None:
        self.__name__ = self.__qualname__ = name
        self._checker = checker

    def __repr__(self) -> str:
        return f"<your function {self.__name__}>"

    def _channel(self) -> Channel:
        channel = self._checker.channel if self._checker is not None else None
        if channel is None:
            raise KernelGone("no kernel to call")
        return channel

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        channel = self._channel()
        reply = channel.call(self.__name__, args, kwargs)
        return channel.value(reply.get("v"))

    def call_report(self, *args: Any, **kwargs: Any) -> tuple[Any, tuple, bool]:
        channel = self._channel()
        reply = channel.call(self.__name__, args, kwargs, report=True)
        after = reply.get("after")
        # a handle the check passed (the kit's ik) comes back as itself: the kernel cannot
        # change the checker's function; a "kept" the kernel says of a data argument is refused
        after = tuple(args[i] if i < len(args) and _is_kept(a) and not _plain_kind(args[i])
                      else channel.value(a)
                      for i, a in enumerate(after)) if isinstance(after, list) else ()
        return channel.value(reply.get("v")), after, reply.get("same") is True


def _is_kept(value: Any) -> bool:
    return type(value) is dict and value == {"t": "kept"}


def _plain_kind(value: Any) -> bool:
    """Is ``value`` data that crosses as itself (not a handle the kernel calls back)?"""
    try:
        wire.to_plain(value)
    except wire.Unsendable:
        return False
    return True


class Opaque:
    """A name the student bound to something that is not plain data (the check sees only that)."""

    def __init__(self, name: str, what: str) -> None:
        self.name, self.what = name, what

    def __repr__(self) -> str:
        return f"<{self.name}: {self.what}, not plain data>"


class _Shell:
    """``get_ipython()`` for instructor cells that use magics (``%matplotlib inline``)."""

    def run_line_magic(self, *args: Any, **kwargs: Any) -> None:
        return None

    def run_cell_magic(self, *args: Any, **kwargs: Any) -> None:
        return None

    def system(self, *args: Any, **kwargs: Any) -> None:
        return None


def declares_partial(source: str) -> bool:
    """Does a check cell call ``check(..., partial=True)`` itself (written, not computed)?

    >>> declares_partial("with check('a', partial=True):\\n    pass")
    True
    >>> declares_partial("with check('a'):\\n    print('partial=True')")
    False
    """
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return False
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and any(
                k.arg == "partial" and isinstance(k.value, ast.Constant) and k.value.value is True
                for k in node.keywords):
            return True
    return False


def arm_data(obj: Any) -> dict[str, Any] | None:
    """A kit :class:`~jerimun.arm.Arm` as plain data (its lengths and calibration), else None.

    >>> from jerimun import Arm
    >>> arm_data(Arm(70, 150, 160, 95))["lengths"], arm_data("an arm")
    ([70.0, 150.0, 160.0, 95.0], None)
    """
    import dataclasses

    from jerimun.arm.model import Arm

    if type(obj) is not Arm:
        return None
    cal = None
    if obj.calibration_source is not None:
        c = obj.calibration
        cal = {"name": str(c.name), "joints": [
            [[f.name, getattr(j, f.name)] for f in dataclasses.fields(j)] for j in c.joints]}
    return {"t": "arm", "lengths": [float(v) for v in obj.lengths], "cal": cal}


class _Namespace(dict):
    """The check cells' globals. A check that binds a notebook global for a while (``names=`` of
    :func:`~jerimun.checking.expect_cases`, :func:`~jerimun.checking.substituted`) tells it
    here, and the kernel's global is bound too, so the student's functions see it."""

    def __init__(self, checker: Checker) -> None:
        super().__init__()
        self.checker = checker

    def substitute(self, name: str, value: Any) -> None:
        channel = self.checker.channel
        if channel is not None:
            channel.substitute(name, value)

    def restore(self, name: str) -> None:
        channel = self.checker.channel
        if channel is not None:
            channel.restore(name)


class Checker:
    """One notebook's checks: the namespace, the given cells run so far, the verdicts."""

    def __init__(self, spec: dict[str, Any], seed: int) -> None:
        self.cells: list[dict[str, Any]] = list(spec.get("cells", []))
        self.answer_names: list[str] = list(spec.get("answer_names", []))
        self.seed = seed
        self.ns: dict[str, Any] = _Namespace(self)
        self.ns.update({"__name__": "__main__", "__builtins__": builtins,
                        "get_ipython": _Shell, "display": lambda *a, **k: None})
        self.done: set[str] = set()
        self.channel: Channel | None = None
        self.secrets: set[str] = set()  # what hidden tests sent, over every check
        self.public: set[str] = set()  # what visible tests sent

    def _seed(self, cell_id: str) -> None:
        digest = hashlib.sha256(f"{self.seed}:{cell_id}".encode()).digest()
        value = int.from_bytes(digest[:4], "big")
        random.seed(value)
        import numpy as np

        np.random.seed(value)

    def bind(self, names: list[str]) -> None:
        """Bind the student's names the next cell reads: proxies, plain data, or nothing."""
        wanted = [n for n in names if n in self.answer_names]
        if not wanted or self.channel is None:
            return
        for name, desc in self.channel.names(wanted).items():
            if name not in wanted or not isinstance(desc, dict):
                continue
            kind = desc.get("k")
            if kind == "call":
                self.ns[name] = Proxy(name, self)
            elif kind == "value":
                try:
                    self.ns[name] = self.channel.value(desc.get("v"))
                except BadReply as exc:
                    self.ns[name] = Opaque(name, str(exc)[:80])
            elif kind == "unsendable":
                self.ns[name] = Opaque(name, str(desc.get("type", "an object"))[:80])
            else:
                self.ns.pop(name, None)

    def _exec(self, cell: dict[str, Any], source: str) -> BaseException | None:
        code = compile(source, f"<check {cell['id']}>", "exec")
        sink = _Discard()
        try:
            with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
                exec(code, self.ns)
        except (KernelGone, KernelTimeout):
            raise
        except Exception as exc:
            return exc
        return None

    def run_given(self, upto: str) -> list[str]:
        """Run the given cells before check ``upto`` not run yet; what failed."""
        problems = []
        for cell in self.cells:
            if cell["id"] == upto:
                break
            if cell["kind"] != "given" or cell["id"] in self.done:
                continue
            self.done.add(cell["id"])
            self.bind(cell.get("reads", []))
            exc = self._exec(cell, cell["source"])
            if exc is not None:
                problems.append(f"instructor cell {cell['id']}: {type(exc).__name__}: {exc}")
        return problems

    def run_check(self, cell_id: str) -> dict[str, Any]:
        """The verdict of check cell ``cell_id`` (the channel to the kernel is open)."""
        cell = next(c for c in self.cells if c["id"] == cell_id)
        problems = self.run_given(cell_id)
        full, visible = cell["source"], cell.get("visible")
        parts = [(visible, ""), (full, "[hidden test] ")] if visible else [(full, "")]
        partial = declares_partial(full)
        for part, label in parts:
            self._seed(cell_id)
            if self.channel is not None:
                self.channel.hidden = bool(label)
            self.bind(cell.get("reads", []))
            exc = self._exec(cell, part)
            if exc is None:
                continue
            earned = getattr(exc, "earned", None)
            share = None
            if (partial and type(exc).__name__ == "CheckFailed" and not getattr(
                    exc, "jerimun_student", False) and isinstance(earned, Fraction)
                    and 0 <= earned < 1):
                share = f"{earned.numerator}/{earned.denominator}"
            title = getattr(exc, "title", None) if label else None
            if isinstance(title, str) and title.strip():
                label += f"[property: {' '.join(title.split())[:80].replace(']', ')')}] "
            message = _describe(exc)
            if problems and isinstance(exc, NameError):
                message += " (" + "; ".join(problems)[:300] + ")"
            return {"passed": False, "message": label + message, "earned": share}
        return {"passed": True, "message": "", "earned": None}


class _Discard(io.TextIOBase):
    """Where the instructor cells' prints go (nothing is kept, nothing is read)."""

    def write(self, text: str) -> int:
        return len(text)


def _describe(exc: BaseException) -> str:
    text = str(exc).strip()
    name = type(exc).__name__
    if getattr(exc, "jerimun_student", False) or isinstance(exc, (NotPlainData, BadReply)):
        return f"your code raised {name}: {text}" if text else f"your code raised {name}"
    return f"{name}: {text}" if text else name


class _Lines:
    """The plugin's control lines, read from a file descriptor with a buffer of our own (so a
    ``select`` on the descriptor never misses a line already read ahead)."""

    def __init__(self, fd: int) -> None:
        self.fd, self.buffer = fd, b""

    def fileno(self) -> int:
        return self.fd

    def ready(self) -> bool:
        return b"\n" in self.buffer

    def readline(self) -> str:
        while b"\n" not in self.buffer:
            chunk = os.read(self.fd, 65536)
            if not chunk:
                rest, self.buffer = self.buffer, b""
                return rest.decode()
            self.buffer += chunk
        line, _, self.buffer = self.buffer.partition(b"\n")
        return line.decode() + "\n"


def _accept(listener: socket.socket, control: Any, deadline: float,
            cell_id: str) -> socket.socket | None:
    """The kernel's connection for check ``cell_id``, or None (aborted, or no kernel in time);
    an abort of an earlier check, come too late, is dropped."""
    while True:
        left = deadline - time.monotonic()
        if left <= 0:
            return None
        ready, _, _ = select.select([listener, control], [], [], 0 if control.ready() else left)
        if control.ready() and control not in ready:
            ready.append(control)
        if listener in ready:
            sock, _ = listener.accept()
            return sock
        if control in ready:
            line = control.readline()
            if not line:
                return None
            said = json.loads(line)
            if said.get("op") == "abort" and said.get("id") == cell_id:
                return None


def main(argv: list[str] | None = None) -> int:
    """``python -m jerimun.grading.checker --fd N``: serve the plugin on stdin/stdout."""
    argv = sys.argv[1:] if argv is None else argv
    fd = int(argv[argv.index("--fd") + 1])
    listener = socket.socket(fileno=fd)
    out = os.fdopen(os.dup(1), "w", encoding="utf-8", buffering=1)
    sys.stdout = sys.stderr = _Discard()  # instructor cells' prints never reach the plugin
    os.dup2(os.open(os.devnull, os.O_WRONLY), 1)
    control = _Lines(0)
    seed = int(os.environ.get("JERIMUN_CHECK_SEED", "0") or 0)
    checker: Checker | None = None
    import numpy  # noqa: F401  (imported before the first check: its time is the kernel's start)

    import jerimun.course.grading.checks  # noqa: F401
    import jerimun.link.arm_stream

    # a served arm stays here; the kernel gets its line
    jerimun.link.arm_stream.HAND_TO_KERNEL = True

    while True:
        line = control.readline()
        if not line:
            break
        request = json.loads(line)
        op = request.get("op")
        if op == "init":
            checker = Checker(request["spec"], seed)
            continue
        if op != "check" or checker is None:
            continue
        cell_id = str(request["id"])
        deadline = time.monotonic() + float(request.get("timeout", 30))
        sock = _accept(listener, control, deadline, cell_id)
        if sock is not None:  # the plugin then waits for the verdict, however long it takes
            out.write(json.dumps({"op": "connected", "id": cell_id}) + "\n")
        if sock is None:
            verdict = {"passed": False, "message": "the kernel was not there to answer",
                       "earned": None, "reason": "kernel-gone"}
        else:
            checker.channel = Channel(sock, deadline, checker.secrets, checker.public)
            try:
                hello = checker.channel.receive()
                if hello.get("op") != "hello":
                    raise BadReply("your code's reply could not be read: no hello")
                verdict = checker.run_check(cell_id)
            except KernelTimeout as exc:
                verdict = {"passed": False, "message": str(exc), "earned": None,
                           "reason": "timed out"}
            except KernelGone as exc:
                verdict = {"passed": False, "message": str(exc), "earned": None,
                           "reason": "kernel-gone"}
            except BadReply as exc:
                verdict = {"passed": False, "message": str(exc), "earned": None}
            finally:
                with contextlib.suppress(BaseException):
                    checker.channel.send({"op": "end"})
                checker.channel = None
                sock.close()
        verdict["id"] = cell_id
        out.write(json.dumps(verdict) + "\n")
    return 0


if __name__ == "__main__":
    # run as ``-m``, this file is ``__main__``: serve from the importable module instead, so a
    # Proxy's class is ``jerimun.grading.checker.Proxy`` (the checks' ``call_report`` uses a
    # proxy's own, which sees inputs changed in place and shared results, only for a kit class)
    from jerimun.course.grading import checker as _module

    sys.exit(_module.main())
