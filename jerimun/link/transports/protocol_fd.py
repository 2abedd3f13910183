"""``fd://N``: a pyserial port over stream socket ``N`` already open in this process.

The byte pipe to an arm that lives in another process: the grader's trusted checker serves its
simulated arm on one end of a Unix socket pair and hands the other end to the student's kernel
(:mod:`jerimun.arm_stream`), where ``jerimun.connect("fd://N")`` drives it with the same link
code as a Bluetooth port. Only bytes cross: what the arm does with them is its own business.
Closing the port closes the descriptor.

>>> import socket, serial
>>> from jerimun.transports import register
>>> register()
>>> mine, theirs = socket.socketpair()
>>> port = serial.serial_for_url(f"fd://{theirs.detach()}", timeout=0.5)
>>> _ = mine.sendall(b"$1 OK*00\\n")
>>> port.readline(), port.write(b"#1 PING*30\\n"), mine.recv(64)
(b'$1 OK*00\\n', 11, b'#1 PING*30\\n')
>>> port.close(); mine.close()
"""

from __future__ import annotations

import select
import socket
import threading
import time
import urllib.parse

from serial.serialutil import PortNotOpenError, SerialBase, SerialException

from jerimun.link.transports.no_modem import NoModemLines


class Serial(NoModemLines, SerialBase):
    """A serial port whose line is a connected stream socket (``fd://<descriptor>``)."""

    BAUDRATES = (1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600)

    def __init__(self, *args, **kwargs):  # noqa: ANN002, ANN003 - pyserial's signature
        self._sock: socket.socket | None = None
        self._rx = bytearray()
        self._lock = threading.RLock()
        self._cancel = threading.Event()
        super().__init__(*args, **kwargs)

    def open(self) -> None:
        if self.is_open:
            raise SerialException("Port is already open.")
        if self._port is None:
            raise SerialException("Port must be configured before it can be used.")
        parts = urllib.parse.urlsplit(self.port)
        if parts.scheme != "fd" or not parts.netloc.isdigit():
            raise SerialException(f"expected a URL fd://<descriptor>, got {self.port!r}")
        try:
            sock = socket.socket(fileno=int(parts.netloc))
        except OSError as exc:
            raise SerialException(f"fd://{parts.netloc} is not an open socket: {exc}") from None
        if sock.type != socket.SOCK_STREAM:
            sock.detach()
            raise SerialException(f"fd://{parts.netloc} is not a stream socket")
        sock.setblocking(False)
        self._sock = sock
        self.is_open = True

    def close(self) -> None:
        self.is_open = False
        if self._sock is not None:
            self._sock.close()
            self._sock = None
        super().close()

    def _reconfigure_port(self) -> None:
        pass

    def _check(self) -> socket.socket:
        if not self.is_open or self._sock is None:
            raise PortNotOpenError()
        return self._sock

    def _pull(self, wait: float) -> None:
        """Take in what the socket holds, waiting up to ``wait`` s for the first byte."""
        sock = self._check()
        ready, _, _ = select.select([sock], [], [], max(0.0, wait))
        if not ready:
            return
        try:
            data = sock.recv(65536)
        except BlockingIOError:
            return
        if not data:
            raise SerialException("the other end of fd:// closed the line")
        self._rx += data

    @property
    def in_waiting(self) -> int:
        with self._lock:
            self._pull(0.0)
            return len(self._rx)

    def read(self, size: int = 1) -> bytes:
        deadline = None if self._timeout is None else time.monotonic() + self._timeout
        self._cancel.clear()
        while True:
            with self._lock:
                if len(self._rx) < size:
                    left = 0.0 if deadline is None else deadline - time.monotonic()
                    self._pull(min(max(left, 0.0), 0.05) if deadline is not None else 0.05)
                if (len(self._rx) >= size or (deadline is not None and time.monotonic() >= deadline)
                        or self._cancel.is_set()):
                    data = bytes(self._rx[:size])
                    del self._rx[:size]
                    return data

    def write(self, data: bytes) -> int:
        data = bytes(data)
        with self._lock:
            sock = self._check()
            view = memoryview(data)
            while view:
                select.select([], [sock], [], 1.0)
                try:
                    sent = sock.send(view)
                except BlockingIOError:
                    continue
                except OSError as exc:
                    raise SerialException(f"fd:// line failed: {exc}") from None
                view = view[sent:]
        return len(data)

    def reset_input_buffer(self) -> None:
        with self._lock:
            self._pull(0.0)
            self._rx.clear()

    def reset_output_buffer(self) -> None:
        self._check()

    def cancel_read(self) -> None:
        self._cancel.set()
