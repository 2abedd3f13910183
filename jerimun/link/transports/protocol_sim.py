"""``sim://``: a pyserial port with the simulated arm (:class:`jerimun.link.sim.SimArm`) behind it.

    sim://[?baud=N][&drop=P][&corrupt=P][&delay_ms=MS][&seed=S][&time_scale=K][&validate=0]
          [&name=arm-3][&protocol=1][&miscal=SEED][&pot_noise=N]

``baud``: bytes are paced at N baud, 8N1, both ways (default: the port's ``baudrate``; 0 = no
pacing). ``drop``/``corrupt``: the probability that a byte is lost or altered, each way.
``delay_ms``: latency each way (an HC-05 adds about 50). ``seed``: makes faults repeatable.
``time_scale``: motions run K times faster than real time (tests). ``validate=0``: the arm checks
joint limits only. ``name``: the arm's name (default: a new board's, ``jerimun-`` and 4 random
hex digits). ``protocol=1``: an arm with the old firmware (no name, no NAME). ``miscal=SEED``:
the servos are miscalibrated (repeatably, from SEED) and ``pot_noise=N``: the master bench's pots
read N counts of noise; ``port.hardware`` (:class:`jerimun.link.sim_hardware.Hardware`) reads the
joints' real angles. The simulated arm is ``port.sim``; ``port.unplug()`` makes the port fail as
a pulled cable does.

>>> import serial
>>> from jerimun.transports import register
>>> register()
>>> port = serial.serial_for_url("sim://?baud=0&validate=0", timeout=0.5)
>>> _ = port.write(b"#1 PING*30\\n")
>>> port.readline()
b'$1 OK OFF - 0 0 0 0 0*9D\\n'
>>> port.close()
"""

from __future__ import annotations

import threading
import time
import urllib.parse

from serial.serialutil import PortNotOpenError, SerialBase, SerialException

from jerimun.link.protocol import PROTOCOL_VERSION, name_error
from jerimun.link.sim import Endpoint, SimArm
from jerimun.link.sim_hardware import from_url_options
from jerimun.link.transports.no_modem import NoModemLines

_OPTIONS = (
    "baud", "drop", "corrupt", "delay_ms", "seed", "time_scale", "validate", "name", "protocol",
    "miscal", "pot_noise",
)


class Serial(NoModemLines, SerialBase):
    """A serial port to a simulated arm (see the module docstring for the URL)."""

    BAUDRATES = (1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600)

    def __init__(self, *args, **kwargs):  # noqa: ANN002, ANN003 - pyserial's signature
        self.endpoint: Endpoint | None = None
        self.hardware = None  # jerimun.sim_hardware.Hardware, once open
        self._lock = threading.RLock()
        self._wake = threading.Event()
        self._rx = bytearray()
        self._unplugged = False
        self._opts: dict[str, str] = {}
        super().__init__(*args, **kwargs)

    # ---- pyserial plumbing ------------------------------------------------------------------
    def open(self) -> None:
        if self.is_open:
            raise SerialException("Port is already open.")
        if self._port is None:
            raise SerialException("Port must be configured before it can be used.")
        self.from_url(self.port)
        o = self._opts
        baud = int(o["baud"]) if "baud" in o else int(self._baudrate)
        sim = SimArm(
            time_scale=float(o.get("time_scale", 1.0)),
            validate=o.get("validate", "1") != "0",
            name=o.get("name"),
            protocol=int(o.get("protocol", PROTOCOL_VERSION)),
        )
        self.endpoint = Endpoint(
            sim,
            baud=baud,
            drop=float(o.get("drop", 0.0)),
            corrupt=float(o.get("corrupt", 0.0)),
            delay=float(o.get("delay_ms", 0.0)) / 1000,
            seed=int(o["seed"]) if "seed" in o else None,
        )
        self.hardware = from_url_options(o)  # the servos' and pots' physical side (lab 7)
        self.is_open = True

    def from_url(self, url: str) -> None:
        parts = urllib.parse.urlsplit(url)
        if parts.scheme != "sim":
            raise SerialException(f"expected a URL sim://?..., got {url!r}")
        opts = {k: v[-1] for k, v in urllib.parse.parse_qs(parts.query, True).items()}
        unknown = sorted(set(opts) - set(_OPTIONS))
        if unknown:
            raise SerialException(
                f"unknown sim:// option(s) {', '.join(unknown)}; allowed: {', '.join(_OPTIONS)}"
            )
        try:
            for k in ("drop", "corrupt"):
                if k in opts and not 0.0 <= float(opts[k]) <= 1.0:
                    raise ValueError(f"{k} is a probability 0..1, got {opts[k]}")
            for k in ("baud", "seed"):
                if k in opts:
                    int(opts[k])
            for k in ("delay_ms", "time_scale"):
                if k in opts and not float(opts[k]) >= 0:
                    raise ValueError(f"{k} must be >= 0, got {opts[k]}")
            if "name" in opts and name_error(opts["name"]):
                raise ValueError(name_error(opts["name"]))
            if opts.get("protocol", "2") not in ("1", "2"):
                raise ValueError(f"protocol is 1 (the old firmware) or 2, got {opts['protocol']}")
            from_url_options(opts)  # miscal, pot_noise
        except ValueError as e:
            raise SerialException(f"bad sim:// URL {url!r}: {e}") from None
        self._opts = opts

    def close(self) -> None:
        self.is_open = False
        super().close()

    def _reconfigure_port(self) -> None:
        pass

    def _check(self) -> Endpoint:
        if not self.is_open or self.endpoint is None:
            raise PortNotOpenError()
        if self._unplugged:
            raise SerialException("device disconnected (the simulated cable was unplugged)")
        return self.endpoint

    @property
    def sim(self) -> SimArm:
        """The simulated arm behind this port."""
        if self.endpoint is None:
            raise PortNotOpenError()
        return self.endpoint.sim

    def unplug(self) -> None:
        """Make every later read or write fail, as when a cable is pulled."""
        self._unplugged = True

    # ---- data -------------------------------------------------------------------------------
    def _pull(self) -> None:
        ep = self._check()
        self._rx += ep.read(time.monotonic())

    @property
    def in_waiting(self) -> int:
        with self._lock:
            self._pull()
            return len(self._rx)

    @property
    def out_waiting(self) -> int:
        with self._lock:
            ep = self._check()
            return max(0, round((ep.to_arm.busy_until() - time.monotonic()) * ep.to_arm.baud / 10))

    def read(self, size: int = 1) -> bytes:
        deadline = None if self._timeout is None else time.monotonic() + self._timeout
        while True:
            with self._lock:
                self._pull()
                if len(self._rx) >= size or (self._rx and self._timeout == 0):
                    n = min(size, len(self._rx))
                    data = bytes(self._rx[:n])
                    del self._rx[:n]
                    return data
                ep = self._check()
                now = time.monotonic()
                wake = ep.next_time(now)
            if deadline is not None and now >= deadline:
                data = bytes(self._rx)
                self._rx.clear()
                return data
            until = wake if deadline is None else min(wake, deadline)
            if self._wake.wait(min(max(until - now, 0.0), 0.002) or 0.0002):
                self._wake.clear()
                with self._lock:
                    self._pull()
                    data = bytes(self._rx[:size])
                    del self._rx[:size]
                return data

    def write(self, data: bytes) -> int:
        with self._lock:
            ep = self._check()
            data = bytes(data)
            ep.write(data, time.monotonic())
            return len(data)

    def reset_input_buffer(self) -> None:
        with self._lock:
            ep = self._check()
            self._rx.clear()
            ep.read(time.monotonic())  # what has arrived so far is discarded

    def reset_output_buffer(self) -> None:
        with self._lock:
            self._check()

    def cancel_read(self) -> None:
        """Make a blocked :meth:`read` return now (what it has so far), as pyserial's do."""
        self._wake.set()
