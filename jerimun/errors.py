"""The kit's one exception family.

Every error the kit raises is a :class:`JerimunError`.  Bad requests (a wrong
shape, a NaN, an unreachable point, a pose the validator refuses, a malformed
calibration file or frame) are also :class:`ValueError`; trouble on the link to
the arm is also :class:`OSError`, as with pyserial's ``SerialException``.

>>> issubclass(Unreachable, ValueError) and issubclass(LinkLost, OSError)
True
"""

from __future__ import annotations

from collections.abc import Callable

# The errors import nothing of the kit: the translation of their messages is handed in by
# jerimun.i18n when it is imported (jerimun/__init__.py imports it first), not imported here.
_translate: Callable[[str], str] | None = None


def use_translation(translate: Callable[[str], str] | None) -> None:
    """Say every error's message through ``translate`` (None: as written, in English).

    >>> use_translation(str.upper); str(InvalidInput("bad pose")); use_translation(None)
    'BAD POSE'
    >>> str(InvalidInput("bad pose"))
    'bad pose'
    >>> import jerimun.i18n  # and back to the student's language, as the kit runs
    >>> use_translation(jerimun.i18n.translate)
    """
    global _translate
    _translate = translate


class JerimunError(Exception):
    """Base of every error the kit raises."""

    def __str__(self) -> str:  # in the student's language (jerimun.i18n); English by default
        text = super().__str__()
        return _translate(text) if _translate is not None else text


# ---- bad requests (ValueError) -------------------------------------------------------------
class InvalidInput(JerimunError, ValueError):
    """An argument has the wrong type, shape or a non-finite value."""


class Unreachable(InvalidInput):
    """The point lies outside the arm's reach; the message says by how many mm."""


class Rejected(JerimunError, ValueError):
    """The validator refused a pose or a motion; ``.reasons`` says why."""

    def __init__(self, message: str, reasons: tuple[str, ...] = ()) -> None:
        super().__init__(message)
        self.reasons = tuple(reasons)


class NoSafeSolution(Rejected):
    """The point is reachable, but only by poses the validator refuses."""


class NotConfirmed(JerimunError, ValueError):
    """ENABLE's first motion was not confirmed (declined, or confirmed for another pose)."""


class CalibrationError(JerimunError, ValueError):
    """A calibration or geometry file is malformed: names the file, the key and what is allowed."""


class FrameError(JerimunError, ValueError):
    """A protocol frame is malformed: names the field that is wrong."""


# ---- the link (OSError) --------------------------------------------------------------------
class LinkError(JerimunError, OSError):
    """Trouble on the link to the arm."""


class ArmNotFound(LinkError):
    """No port answered, or the named port cannot be opened."""


class ArmNotResponding(LinkError):
    """The arm did not acknowledge in time, even after retries."""


class LinkLost(LinkError):
    """The port went away (cable pulled, Bluetooth out of range, arm powered off)."""


class WrongArm(LinkError):
    """Another arm answered than the one asked for by name (or one without a name, old
    firmware); nothing but HELLO was sent to it. ``.wanted`` and ``.answered`` (None: no name)."""

    def __init__(self, message: str, wanted: str = "", answered: str | None = None) -> None:
        super().__init__(message)
        self.wanted = wanted
        self.answered = answered


class ArmFault(LinkError):
    """The arm answered with an error; ``.code`` and ``.reason`` carry its words."""

    def __init__(self, message: str, code: str = "", reason: str = "") -> None:
        super().__init__(message)
        self.code = code
        self.reason = reason
