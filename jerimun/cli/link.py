"""``jerimun send``, ``sim``, ``ports`` and ``name``: the link from the shell.

Cheap to import: pyserial and the link are imported inside the ``run_*`` functions.

Exit codes of ``send``: 0 the arm moved (and finished, unless ``--no-wait``); 1 refused (by the
validator before sending, or by the arm, which says why); 2 bad input; 3 no arm (the port cannot
be opened or nothing answers); 4 the link was lost or the arm stopped mid-way; 5 another arm
answered than the one named with ``--name`` (nothing was sent to it but HELLO).
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

EXIT_OK, EXIT_REFUSED, EXIT_BAD_INPUT, EXIT_NO_ARM, EXIT_LOST = 0, 1, 2, 3, 4
EXIT_WRONG_ARM = 5  # --name: another arm (or one with no name) answered

_SEND_EPILOG = (
    "exit codes: 0 moved; 1 refused (validator or arm, reasons printed); 2 bad input; "
    "3 no arm on that port (cannot open / no answer); 4 link lost or motion stopped mid-way; "
    "5 not the arm named by --name (nothing sent to it). "
    "example: jerimun send --port /dev/rfcomm0 --name arm-3 --angles 30 -15 20 -5 0 --duration 1.5"
)


def configure_send(p: argparse.ArgumentParser) -> None:
    p.epilog = _SEND_EPILOG
    p.add_argument("--port", help="serial port or URL: /dev/rfcomm0, COM5, sim:// (without it, "
                   "--name looks for the arm among the ports)")
    _add_name_option(p)
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("--angles", nargs=5, type=float, metavar="DEG", help="q1..q5 in degrees")
    what.add_argument("--xyz", nargs=3, type=float, metavar="MM", help="tool point x y z in mm")
    what.add_argument("--home", action="store_true", help="move to the home pose (all 0)")
    p.add_argument("--duration", type=float, default=1.0, help="seconds (default 1.0)")
    p.add_argument("--baud", type=int, default=9600, help="baud rate (default 9600, the HC-05's)")
    p.add_argument("--timeout", type=float, default=0.5, help="seconds per acknowledgement")
    p.add_argument("--retries", type=int, default=3, help="resends before giving up")
    p.add_argument("--enable", action="store_true",
                   help="ENABLE the servos first if they are off: shows the pose every limp "
                   "servo will snap to and asks before it runs")
    p.add_argument("--yes", action="store_true",
                   help="with --enable: do not ask (scripts; you have checked the pose)")
    p.add_argument("--no-wait", action="store_true", help="return once the arm accepted the move")


def _ask(preview) -> bool:
    """The prompt of `jerimun send --enable`: the first motion, then y/N on a terminal."""
    print(preview.describe(), flush=True)
    if not preview.snaps:
        return True
    if not sys.stdin.isatty():
        print("jerimun send: not a terminal, so nobody can confirm: add --yes once the arm "
              "rests near that pose", file=sys.stderr)
        return False
    try:
        answer = input("Hands clear, arm near that pose? ENABLE now [y/N] ")
    except EOFError:
        return False
    return answer.strip().lower() in ("y", "yes")


def _connect(command: str, port: str | None, **options: Any) -> Any:
    """``connect(port, **options)``, or the exit code that says why not (the reason printed on
    stderr, after ``jerimun <command>:``)."""
    from jerimun.errors import ArmNotFound, ArmNotResponding, InvalidInput, WrongArm
    from jerimun.link.connecting import connect

    try:
        return connect(port, **options)
    except WrongArm as e:
        code, said = EXIT_WRONG_ARM, str(e)
    except (ArmNotFound, ArmNotResponding) as e:
        code, said = EXIT_NO_ARM, str(e)
    except InvalidInput as e:
        code, said = EXIT_BAD_INPUT, str(e)
    print(f"jerimun {command}: {said}", file=sys.stderr)
    return code


def run_send(args: argparse.Namespace) -> int:
    from jerimun.errors import (
        ArmFault,
        ArmNotResponding,
        InvalidInput,
        LinkLost,
        NotConfirmed,
        Rejected,
    )

    def err(msg: str) -> None:
        print(f"jerimun send: {msg}", file=sys.stderr)

    arm_name = getattr(args, "name", None)
    if args.port is None and arm_name is None:
        err("give the arm's port (--port /dev/rfcomm0), its name (--name arm-3), or both")
        return EXIT_BAD_INPUT
    link = _connect("send", args.port, name=arm_name, baud=args.baud, timeout=args.timeout,
                    retries=args.retries)
    if isinstance(link, int):
        return link
    try:
        with link:
            if args.enable and not link.state().enabled:
                link.enable(confirm=True if args.yes else _ask)
            wait = not args.no_wait
            if args.home:
                m = link.home(wait=wait)
            elif args.angles is not None:
                m = link.move(args.angles, args.duration, wait=wait)
            else:
                m = link.move_to(args.xyz, args.duration, wait=wait)
            q = ", ".join(f"{v:g}" for v in m.target)
            verb = "moved to" if wait else "moving to"
            print(f"{verb} ({q}) deg in {m.duration:.3f} s (#{m.seq})")
            return EXIT_OK
    except NotConfirmed as e:
        err(str(e))
        return EXIT_REFUSED
    except Rejected as e:
        err(f"refused, nothing sent: {e}")
        return EXIT_REFUSED
    except InvalidInput as e:  # includes Unreachable
        err(str(e))
        return EXIT_BAD_INPUT
    except ArmFault as e:
        err(str(e))
        if e.code in ("WDT", "ESTOP", "BOOT", "STOP", "IDLE", "OFF"):
            return EXIT_LOST
        if e.code == "DISABLED":
            err("the servos are off: add --enable (the arm soft-starts to its home pose)")
        return EXIT_REFUSED
    except LinkLost as e:
        err(str(e))
        return EXIT_LOST
    except ArmNotResponding as e:
        err(str(e))
        return EXIT_NO_ARM


def configure_sim(p: argparse.ArgumentParser) -> None:
    p.epilog = (
        "prints the pseudo-terminal's path; connect to it with jerimun.connect(path), "
        "`jerimun send --port PATH ...` or any serial monitor (lines end in \\n). Ctrl-C stops."
    )
    p.add_argument("--baud", type=int, default=0, help="emulate this baud rate (default: instant)")
    p.add_argument("--drop", type=float, default=0.0, help="probability a byte is lost, each way")
    p.add_argument("--corrupt", type=float, default=0.0, help="probability a byte is altered")
    p.add_argument("--delay-ms", type=float, default=0.0, help="latency each way (ms)")
    p.add_argument("--seed", type=int, default=None, help="seed for the faults")
    p.add_argument("--time-scale", type=float, default=1.0, help="run motions K times faster")
    p.add_argument("--no-validate", action="store_true", help="check joint limits only")
    p.add_argument("--link", metavar="PATH", help="also make a symlink PATH to the pty")
    p.add_argument("-v", "--verbose", action="store_true", help="print the traffic")
    _add_sim_name_options(p)


def run_sim(args: argparse.Namespace) -> int:
    import os
    import signal

    from jerimun.link.sim import Endpoint, SimArm, open_pty, serve_pty

    for name in ("drop", "corrupt"):
        if not 0 <= getattr(args, name) <= 1:
            print(f"jerimun sim: --{name} is a probability 0..1", file=sys.stderr)
            return EXIT_BAD_INPUT
    try:
        sim = SimArm(time_scale=args.time_scale, validate=not args.no_validate,
                     name=getattr(args, "name", None), protocol=getattr(args, "protocol", 2))
    except ValueError as e:  # a bad --name or --protocol, said plainly
        print(f"jerimun sim: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    ep = Endpoint(
        sim,
        baud=args.baud,
        drop=args.drop,
        corrupt=args.corrupt,
        delay=args.delay_ms / 1000,
        seed=args.seed,
    )
    master, slave, path = open_pty()
    if args.link:
        try:
            if os.path.islink(args.link):
                os.unlink(args.link)
            os.symlink(path, args.link)
        except OSError as e:
            print(f"jerimun sim: cannot make the symlink {args.link}: {e}", file=sys.stderr)
            return EXIT_REFUSED
    baud = f"{args.baud} baud emulated" if args.baud else "no baud pacing"
    named = f"named {sim.name!r}" if sim.protocol >= 2 else "no name"
    print(f"simulated Jeri-Mun arm (protocol {sim.protocol}, {named}, {baud}) on {path}",
          flush=True)
    print(f"try: jerimun send --port {path} --enable --angles 30 -15 20 -5 0", flush=True)
    stopping = []
    signal.signal(signal.SIGTERM, lambda *_: stopping.append(1))

    def show(direction: str, data: bytes) -> None:
        arrow = "->" if direction == "in" else "<-"
        print(f"{arrow} {data!r}", flush=True)

    try:
        traffic = show if args.verbose else None
        serve_pty(ep, master, stop=lambda: bool(stopping), on_traffic=traffic)
    except KeyboardInterrupt:
        pass
    finally:
        os.close(master)
        os.close(slave)
        if args.link and os.path.islink(args.link):
            os.unlink(args.link)
    print("simulated arm stopped", flush=True)
    return EXIT_OK


def configure_ports(p: argparse.ArgumentParser) -> None:
    p.add_argument("--baud", type=int, default=9600, help="baud rate to probe at (default 9600)")
    p.add_argument("--timeout", type=float, default=2.5, help="seconds to wait for HELLO a port")
    p.add_argument("--all", action="store_true", help="also list and probe ports of unknown kind")
    p.add_argument("--no-probe", action="store_true", help="list only, do not send HELLO")


def run_ports(args: argparse.Namespace) -> int:
    from jerimun.link.ports import advice, candidates, probe_all

    cands = candidates(include_other=args.all)
    if args.no_probe:
        for c in cands:
            print(f"{c.device:28s} {c.kind:11s} {c.description}")
        if not cands:
            print(advice(cands, args.baud))
        return EXIT_OK if cands else EXIT_NO_ARM
    results = probe_all(cands, baud=args.baud, timeout=args.timeout)
    for r in results:  # the arms by name and port (a name is at most 20 characters)
        mark = "ARM" if r.ok else "-  "
        print(f"{mark} {r.shown_name:20s} {r.candidate.device:28s} {r.candidate.kind:11s} "
              f"{r.detail}")
    _warn_same_names(results)
    if any(r.ok for r in results):
        return EXIT_OK
    print(advice(cands, args.baud))
    return EXIT_NO_ARM


# ---- arm names: `send --name`, `sim --name`, `jerimun name` (docs/protocol.md section 3.1) ------
def _add_name_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--name", metavar="ARM",
                   help="the arm you mean (the name on your bench's label, e.g. arm-3): another "
                        "arm, or one with no name, is refused before anything moves")


def hc05_commands(name: str, pin: str) -> list[str]:
    """The AT commands that give an HC-05 the arm's name and its own PIN (AT mode: hold the
    module's KEY/EN pin high while powering it, 38400 baud, lines end in CR LF).

    >>> hc05_commands("arm-3", "583920")
    ['AT', 'AT+NAME=arm-3', 'AT+PSWD=583920', 'AT+NAME?', 'AT+PSWD?', 'AT+RESET']
    """
    return ["AT", f"AT+NAME={name}", f"AT+PSWD={pin}", "AT+NAME?", "AT+PSWD?", "AT+RESET"]


def check_pin(pin: str) -> str:
    """A Bluetooth PIN for an HC-05: 4 to 8 digits, not the factory 1234 or 0000."""
    from jerimun.errors import InvalidInput

    if not (pin.isdigit() and pin.isascii() and 4 <= len(pin) <= 8):
        raise InvalidInput(f"--pin {pin!r}: a PIN is 4 to 8 digits (0-9)")
    if pin in ("1234", "0000"):
        raise InvalidInput(f"--pin {pin}: that is the factory PIN every HC-05 ships with; "
                           "give each arm its own (leave --pin out for a random one)")
    return pin


def configure_name(p: argparse.ArgumentParser) -> None:
    p.epilog = (
        "without NEW_NAME prints the arm's name. With it, the arm keeps the new name in its "
        "EEPROM (it survives a reset) and the AT commands are printed that give its HC-05 the "
        "same Bluetooth name and a PIN of its own. example: jerimun name --port /dev/ttyACM0 arm-3"
    )
    p.add_argument("new_name", nargs="?", metavar="NEW_NAME",
                   help="1 to 20 of a-z, 0-9 and '-', starting with a letter or digit")
    p.add_argument("--port", required=True, help="serial port or URL of the arm (USB is easiest)")
    p.add_argument("--pin", help="the HC-05 PIN to print (4 to 8 digits; default: a random 6)")
    p.add_argument("--baud", type=int, default=9600, help="baud rate (default 9600, the HC-05's)")
    p.add_argument("--timeout", type=float, default=0.5, help="seconds per acknowledgement")


def run_name(args: argparse.Namespace) -> int:
    import secrets
    import warnings

    from jerimun.errors import ArmFault, InvalidInput, LinkError
    from jerimun.link.connecting import NoNameWarning
    from jerimun.link.protocol import check_name

    def err(msg: str) -> None:
        print(f"jerimun name: {msg}", file=sys.stderr)

    try:
        if args.new_name is not None:
            check_name(args.new_name)
        pin = check_pin(args.pin) if args.pin is not None else f"{secrets.randbelow(10**6):06d}"
    except InvalidInput as e:
        err(str(e))
        return EXIT_BAD_INPUT
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NoNameWarning)  # said below, plainly
        link = _connect("name", args.port, baud=args.baud, timeout=args.timeout)
    if isinstance(link, int):
        return link
    with link:
        old = link.arm_name
        if args.new_name is None:
            if old is None:
                print(f"the arm on {args.port} has no name: it runs protocol 1 firmware "
                      "(flash the kit's firmware: make -C firmware)")
            else:
                print(old)
            return EXIT_OK
        try:
            new = link.set_name(args.new_name)
        except ArmFault as e:
            err(f"{e}" + (" (stop it first: the name is written while it stands still)"
                          if e.code == "BUSY" else ""))
            return EXIT_REFUSED
        except LinkError as e:
            err(str(e))
            return EXIT_REFUSED
    print(f"the arm on {args.port} was {old!r}, is now {new!r} (kept in its EEPROM)")
    print()
    print("Give its HC-05 the same Bluetooth name and a PIN of its own (docs/hardware.md, "
          "'A classroom'): power the module with KEY/EN held high (AT mode, 38400 baud, CR LF) "
          "and send:")
    for line in hc05_commands(new, pin):
        print(f"    {line}")
    print(f"Label the bench {new!r}; the PIN {pin} goes to that bench's students only.")
    print("(Some modules, firmware 3.0, want the PIN in quotes: AT+PSWD=\"" + pin + "\".)")
    return EXIT_OK


def _add_sim_name_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--name", metavar="ARM", help="the simulated arm's name (default: a new "
                   "board's, jerimun- and 4 random hex digits)")
    p.add_argument("--protocol", type=int, choices=(1, 2), default=2,
                   help="1: behave as an arm with the old firmware (no name)")


def _warn_same_names(results: list) -> None:
    """Two arms with one name cannot be told apart: say so under the list."""
    by_name: dict[str, list[str]] = {}
    for r in results:
        if r.ok and r.name is not None:
            by_name.setdefault(r.name, []).append(r.candidate.device)
    for name, devices in by_name.items():
        if len(devices) > 1:
            print(f"warning: {len(devices)} arms are named {name!r} ({', '.join(devices)}): "
                  "rename all but one (jerimun name --port PORT NEW-NAME)")
