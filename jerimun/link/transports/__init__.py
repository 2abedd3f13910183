"""pyserial URL handlers of the kit: ``sim://`` (an in-process simulated arm) and ``fd://N``
(a line that is an open stream socket, :mod:`jerimun.link.transports.protocol_fd`).

pyserial finds a handler for ``<scheme>://`` by importing ``<package>.protocol_<scheme>`` for
each package in ``serial.protocol_handler_packages``; :func:`register` adds this one.

>>> import serial
>>> register()
>>> "jerimun.link.transports" in serial.protocol_handler_packages
True
"""

from __future__ import annotations


def register() -> None:
    """Make ``serial.serial_for_url("sim://...")`` and ``"fd://N"`` work (idempotent)."""
    import serial

    if "jerimun.link.transports" not in serial.protocol_handler_packages:
        serial.protocol_handler_packages.append("jerimun.link.transports")
