"""What pyserial's ``SerialBase`` asks of a port that has no modem wires (``sim://``, ``fd://``):
no break, RTS or DTR to set, and the lines a modem would drive read as a quiet, ready line.

>>> from serial.serialutil import SerialBase
>>> class Port(NoModemLines, SerialBase):
...     pass
>>> Port().cts, Port().ri
(True, False)
"""

from __future__ import annotations


class NoModemLines:
    """A mixin for a ``SerialBase`` subclass with nothing behind its control lines."""

    def _update_break_state(self) -> None:
        pass

    def _update_rts_state(self) -> None:
        pass

    def _update_dtr_state(self) -> None:
        pass

    @property
    def cts(self) -> bool:
        return True

    @property
    def dsr(self) -> bool:
        return True

    @property
    def ri(self) -> bool:
        return False

    @property
    def cd(self) -> bool:
        return True
