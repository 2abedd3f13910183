"""The link: everything between the Python side and an arm, real or simulated.

- :mod:`~jerimun.link.protocol`: the wire (frames, CRC, replies), as the firmware reads it.
- :mod:`~jerimun.link.opening`, :mod:`~jerimun.link.connecting`: open a port, greet the arm,
  connect to the one you mean; :mod:`~jerimun.link.ports` finds arms on the machine's ports.
- :mod:`~jerimun.link.driver`: :class:`Link`, the driver (checks every motion first, retries,
  streams, keeps the watchdog fed); :mod:`~jerimun.link.replies`: what it hands back.
- :mod:`~jerimun.link.sim`, :mod:`~jerimun.link.sim_hardware`: the simulated arm and its
  hardware (rail, button, servos, EEPROM); :mod:`~jerimun.link.transports` puts it behind the
  ``sim://`` URL, as pyserial puts a loopback behind ``loop://``.
- :mod:`~jerimun.link.recording`, :mod:`~jerimun.link.replay`: a session's frames, kept and
  played again.

It imports the arm (:mod:`jerimun.arm`) and nothing above it: never a widget or a plot.
pyserial is imported only when a port is opened.

>>> from jerimun.link import connect
>>> with connect("sim://?baud=0&name=arm-3") as link:
...     link.arm_name
'arm-3'
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

# name -> module that defines it, imported on first use (PEP 562): importing the wire's
# protocol alone does not load the driver
_NAMES = {
    "connect": "connecting", "NoNameWarning": "connecting",
    "open_port": "opening", "hello": "opening",
    "Link": "driver", "DEFAULT_BAUD": "driver", "CHECK_HINTS": "driver",
    "ArmInfo": "replies", "ArmState": "replies", "EnablePreview": "replies", "Motion": "replies",
}
__all__ = sorted(_NAMES)


def __getattr__(name: str) -> Any:
    where = _NAMES.get(name)
    if where is None:
        raise AttributeError(f"module 'jerimun.link' has no attribute {name!r}")
    value = getattr(import_module(f"jerimun.link.{where}"), name)
    globals()[name] = value
    return value
