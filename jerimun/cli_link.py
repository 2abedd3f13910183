"""``jerimun send``, ``jerimun sim`` and ``jerimun ports``: the link from the shell.

Cheap to import: pyserial and the link are imported inside the ``run_*`` functions.

Exit codes of ``send``: 0 the arm moved (and finished, unless ``--no-wait``); 1 refused (by the
validator before sending, or by the arm, which says why); 2 bad input; 3 no arm (the port cannot
be opened or nothing answers); 4 the link was lost or the arm stopped mid-way.
"""

from __future__ import annotations

import argparse
import sys

EXIT_OK, EXIT_REFUSED, EXIT_BAD_INPUT, EXIT_NO_ARM, EXIT_LOST = 0, 1, 2, 3, 4

_SEND_EPILOG = (
    "exit codes: 0 moved; 1 refused (validator or arm, reasons printed); 2 bad input; "
    "3 no arm on that port (cannot open / no answer); 4 link lost or motion stopped mid-way. "
    "example: jerimun send --port /dev/rfcomm0 --angles 30 -15 20 -5 0 --duration 1.5"
)


def configure_send(p: argparse.ArgumentParser) -> None:
    p.epilog = _SEND_EPILOG
    p.add_argument("--port", required=True, help="serial port or URL: /dev/rfcomm0, COM5, sim://")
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


def run_send(args: argparse.Namespace) -> int:
    from .errors import (
        ArmFault,
        ArmNotFound,
        ArmNotResponding,
        InvalidInput,
        LinkLost,
        NotConfirmed,
        Rejected,
    )
    from .link import connect

    def err(msg: str) -> None:
        print(f"jerimun send: {msg}", file=sys.stderr)

    try:
        link = connect(args.port, baud=args.baud, timeout=args.timeout, retries=args.retries)
    except (ArmNotFound, ArmNotResponding) as e:
        err(str(e))
        return EXIT_NO_ARM
    except InvalidInput as e:
        err(str(e))
        return EXIT_BAD_INPUT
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


def run_sim(args: argparse.Namespace) -> int:
    import os
    import signal

    from .sim import Endpoint, SimArm, open_pty, serve_pty

    for name in ("drop", "corrupt"):
        if not 0 <= getattr(args, name) <= 1:
            print(f"jerimun sim: --{name} is a probability 0..1", file=sys.stderr)
            return EXIT_BAD_INPUT
    sim = SimArm(time_scale=args.time_scale, validate=not args.no_validate)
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
    print(f"simulated Jeri-Mun arm (protocol 1, {baud}) on {path}", flush=True)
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
    from .ports import advice, candidates, probe_all

    cands = candidates(include_other=args.all)
    if args.no_probe:
        for c in cands:
            print(f"{c.device:28s} {c.kind:11s} {c.description}")
        if not cands:
            print(advice(cands, args.baud))
        return EXIT_OK if cands else EXIT_NO_ARM
    results = probe_all(cands, baud=args.baud, timeout=args.timeout)
    for r in results:
        mark = "ARM" if r.ok else "-  "
        print(f"{mark} {r.candidate.device:28s} {r.candidate.kind:11s} {r.detail}")
    if any(r.ok for r in results):
        return EXIT_OK
    print(advice(cands, args.baud))
    return EXIT_NO_ARM
