"""Open a port to an arm and greet it: the first steps of every link, and all that port discovery
sends (HELLO, nothing else).

:func:`open_port` opens a serial port, any pyserial URL or ``sim://``; :func:`hello` opens one
and sends HELLO, returning the :class:`~jerimun.link.driver.Link` whose ``info`` says who
answered. :func:`jerimun.connect` (in :mod:`jerimun.link.connecting`) and
:func:`jerimun.link.ports.greet` both start here.

>>> link = hello("sim://?baud=0&name=arm-3")
>>> link.info.name, link.info.joints
('arm-3', 5)
>>> link.close()
>>> open_port("/dev/no-such-port")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
jerimun.errors.ArmNotFound: cannot open '/dev/no-such-port': no such port ...
"""

from __future__ import annotations

import errno
import math
from typing import Any

from jerimun.errors import ArmNotFound, ArmNotResponding, InvalidInput
from jerimun.link.driver import CHECK_HINTS, DEFAULT_BAUD, Link, check_settings

OPEN_HINTS = (
    "is the name right and the port free (no serial monitor holding it)? for Bluetooth: is the "
    "module paired (Linux: `rfcomm bind 0 <MAC> 1` gives /dev/rfcomm0; Windows: use the "
    "'Outgoing' COM port; macOS: /dev/cu.<name>, not /dev/tty.<name>)?"
)

def open_port(target: str, baud: int = DEFAULT_BAUD) -> Any:
    """Open ``target`` with pyserial's ``serial_for_url`` (``sim://`` included); no DTR/RTS
    games, so a plain pty works. Raises :class:`~jerimun.errors.ArmNotFound` with a hint."""
    import serial

    from jerimun.link.transports import register

    register()
    try:
        port = serial.serial_for_url(target, baudrate=baud, timeout=0.005, do_not_open=True)
        port.open()
    except (serial.SerialException, OSError, ValueError) as exc:
        if target.startswith("sim://"):  # the simulator's own options: no Bluetooth advice
            raise ArmNotFound(f"cannot open {target!r}: {exc}") from None
        if getattr(exc, "errno", None) == errno.ENOENT:  # no such device: say it in one line
            raise ArmNotFound(
                f"cannot open {target!r}: no such port (`jerimun ports` lists the ports here; "
                "a Bluetooth arm must be paired first, see docs/hardware.md)"
            ) from None
        # the port itself is missing or busy: its name and the pairing, not power or baud
        raise ArmNotFound(
            f"cannot open {target!r}: {exc}. `jerimun ports` lists the serial ports here; "
            f"{OPEN_HINTS}"
        ) from None
    return port


def hello(
    target: str,
    *,
    arm: Any = None,
    baud: int = DEFAULT_BAUD,
    timeout: float = 0.5,
    retries: int = 3,
    keepalive: float = 0.2,
    hello_timeout: float = 3.0,
) -> Link:
    """Open ``target`` and send HELLO, nothing else (the link's ``info`` says who answered):
    what :func:`~jerimun.link.connecting.connect` does first, and all that
    :mod:`jerimun.link.ports` sends when it looks."""
    if not isinstance(target, str) or not target:
        raise InvalidInput(f"target must be a port name or URL (a non-empty str), got {target!r}")
    check_settings(baud=baud, timeout=timeout, retries=retries, keepalive=keepalive,
                    hello_timeout=hello_timeout)
    port = open_port(target, baud)
    endpoint = getattr(port, "endpoint", None)
    if arm is not None and endpoint is not None:  # sim://: the simulated arm is this arm
        from jerimun.link.sim import SimArm

        old = endpoint.sim
        endpoint.sim = SimArm(arm=arm, time_scale=old.time_scale, validate=old.validate,
                              name=old.name, protocol=old.protocol)
    try:
        port.reset_input_buffer()
        port.write(b"\n")  # end any half line the arm holds from before
    except Exception as exc:  # noqa: BLE001
        port.close()
        raise ArmNotFound(f"cannot use {target!r}: {exc}") from None
    link = Link(
        port, arm=arm, baud=baud, timeout=timeout, retries=retries, keepalive=keepalive, name=target
    )
    try:
        tries = max(1, int(math.ceil(hello_timeout / max(timeout, 0.05))))
        try:
            link.hello(timeout=min(timeout, hello_timeout), retries=tries - 1)
        except ArmNotResponding:
            raise ArmNotResponding(
                f"{target} opened, but nothing answered HELLO within {hello_timeout:g} s at "
                f"{baud} baud. Check: {CHECK_HINTS}"
            ) from None
    except BaseException:
        link.close()
        raise
    return link
