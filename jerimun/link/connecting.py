"""``jerimun.connect``: open a link to the arm you mean, by port, URL or name.

It greets the arm (:func:`jerimun.link.opening.hello`), refuses one with another name before
anything but HELLO reaches it, and holds an arm still moving for an earlier session. Without a
port it asks :func:`jerimun.link.ports.find_arm` to look for the arm by name.
"""

from __future__ import annotations

import warnings
from typing import Any

from jerimun.errors import InvalidInput, WrongArm
from jerimun.link import protocol as P
from jerimun.link.driver import DEFAULT_BAUD, Link
from jerimun.link.opening import hello


class NoNameWarning(UserWarning):
    """The arm answered without a name (protocol 1 firmware): nothing tells which arm it is."""


def connect(
    target: str | None = None,
    *,
    name: str | None = None,
    arm: Any = None,
    baud: int = DEFAULT_BAUD,
    timeout: float = 0.5,
    retries: int = 3,
    keepalive: float = 0.2,
    hello_timeout: float = 3.0,
) -> Link:
    """Open a link to the arm at ``target`` and greet it.

    ``target``: a serial port (``/dev/rfcomm0``, ``COM5``, ``/dev/cu.HC-05``, ``/dev/pts/3``),
    any pyserial URL (``socket://host:port``, ``rfc2217://...``) or ``sim://`` (an in-process
    simulated arm; see :mod:`jerimun.link.transports.protocol_sim` for its options).
    ``name``: the arm you mean (``"arm-3"``, the name on your bench's label). An arm that
    answers HELLO with another name, or with none (protocol 1 firmware), is refused with
    :class:`~jerimun.errors.WrongArm` saying which arm answered, before anything but HELLO is
    sent to it (not even the STOP below). Without ``target``, the serial ports that may lead to
    an arm (:func:`jerimun.link.ports.find_arm`) are greeted one by one for the arm of that name.
    Without ``name`` any arm is taken; one with no name is taken with a :class:`NoNameWarning`.
    ``arm``: the :class:`~jerimun.Arm` (geometry and calibration) whose validator checks every
    motion; default ``Arm()``. ``baud``: the serial speed, also used to pace the stream.
    ``timeout``/``retries``: per acknowledgement. ``hello_timeout``: how long to keep greeting
    an arm that is still booting (an Uno resets when its USB port opens).

    On connecting the link flushes what the port held, sends HELLO (so the arm forgets the
    previous session's sequence numbers) and then PING; it never resends an old command, and
    an arm still moving for an earlier session is stopped where it is (STOP: it holds).
    Raises ArmNotFound (cannot open, or no arm of that name found), ArmNotResponding (no HELLO
    reply), WrongArm or LinkError.

    >>> with connect("sim://?baud=0&name=arm-3", name="arm-3") as link:
    ...     link.arm_name
    'arm-3'
    >>> connect("sim://?baud=0&name=arm-5", name="arm-3")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    jerimun.errors.WrongArm: asked for the arm named 'arm-3', but 'arm-5' answered on sim://...
    """
    if name is not None:
        P.check_name(name)
    if target is None:
        if name is None:
            raise InvalidInput(
                "connect() needs a port or URL (connect('/dev/rfcomm0'), connect('sim://')), "
                "or the arm's name to look for (connect(name='arm-3')), or both"
            )
        from jerimun.link.ports import find_arm

        target = find_arm(name, baud=baud, timeout=hello_timeout)
    link = hello(target, arm=arm, baud=baud, timeout=timeout, retries=retries,
                  keepalive=keepalive, hello_timeout=hello_timeout)
    try:
        _check_arm_name(link, target, name)
        if link.ping().state in ("MOVING", "STREAM"):
            # still running an earlier session's motion: hold it here rather than let it go on
            link._request("STOP")
            link.ping()
    except BaseException:
        link.close()
        raise
    return link


def _check_arm_name(link: Link, target: str, name: str | None) -> None:
    """Refuse (WrongArm) an arm that is not the one named; warn about an arm with no name."""
    got = link.arm_name
    if name is None:
        if got is None:
            warnings.warn(
                f"the arm on {target} runs protocol 1 firmware and has no name: nothing tells "
                "it from the other arms in the room. Flash the kit's firmware (make -C firmware) "
                f"and name it: jerimun name --port {target} arm-N",
                NoNameWarning,
                stacklevel=3,
            )
        return
    if got == name:
        return
    if got is None:
        raise WrongArm(
            f"asked for the arm named {name!r}, but the arm on {target} has no name (protocol 1 "
            "firmware), so it cannot be told from the others; nothing but HELLO was sent to it. "
            f"Flash the kit's firmware and name it: jerimun name --port {target} {name}",
            name,
            None,
        )
    raise WrongArm(
        f"asked for the arm named {name!r}, but {got!r} answered on {target}: not your arm, "
        "nothing but HELLO was sent to it. Is this port (or Bluetooth pairing) the one of the "
        "arm on your bench? `jerimun ports` lists the arms by name and port",
        name,
        got,
    )
