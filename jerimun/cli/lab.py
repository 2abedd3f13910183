"""``jerimun lab``: open JupyterLab on the start-here notebook (the classroom demo).

    jerimun lab                      # JupyterLab on notebooks/00-start-here.ipynb
    jerimun lab --voila              # the same notebook as a Voila app (no code shown)
    jerimun lab --dry-run            # print the command instead of running it
    jerimun lab --lang pt-BR         # notebooks/pt-BR/00-start-here.ipynb, the kit in Portuguese

Run as root (a container, a lab PC's admin account), it adds ``--allow-root``, without
which ``jupyter lab`` refuses to start.  Ctrl-C stops the server, and so does a SIGTERM or a
SIGHUP to ``jerimun lab`` (a closed terminal, ``kill``, a process manager): the signal is passed
on to the server and ``jerimun lab`` waits for it, so no server is left running on its own.
"""

from __future__ import annotations

import argparse
import os
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

START_HERE = Path("notebooks") / "00-start-here.ipynb"


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "notebook",
        nargs="?",
        default=None,
        help=f"the notebook to open (default: the kit's {START_HERE.as_posix()})",
    )
    parser.add_argument(
        "--voila", action="store_true", help="serve it with Voila (an app, no code)"
    )
    parser.add_argument(
        "--port", type=int, default=None,
        help="the server's port (default: 8888 for JupyterLab, 8866 for Voila; "
        "JupyterLab takes the next free one if it is busy)",
    )
    parser.add_argument("--no-browser", action="store_true", help="do not open a browser")
    parser.add_argument("--dry-run", action="store_true", help="print the command; run nothing")
    parser.add_argument("--name", metavar="ARM", help="the arm on your bench (e.g. arm-3): the "
                        "panel refuses any other arm (sets JERIMUN_ARM_NAME for the notebooks)")
    parser.add_argument(
        "--lang",
        default=None,
        help="the kit's language (pt-BR): its start-here notebook, JERIMUN_LANG for the kernels",
    )


def find_start_here(cwd: Path | None = None) -> Path:
    """The start-here notebook: beside the installed package (an editable install from the
    repository), else under the current folder.  Raises InvalidInput when neither has it."""
    from jerimun.errors import InvalidInput

    here = Path(__file__).resolve().parents[2] / START_HERE
    cwd_nb = (cwd or Path.cwd()) / START_HERE
    for path in (here, cwd_nb):
        if path.is_file():
            return path
    raise InvalidInput(
        f"cannot find {START_HERE.as_posix()} (looked in {here.parent.parent} and "
        f"{cwd_nb.parent.parent}); run from the kit's folder or name the notebook: jerimun lab PATH"
    )


def command(args: argparse.Namespace) -> list[str]:
    """The command line that ``jerimun lab`` runs."""
    from jerimun.errors import InvalidInput

    lang = _lang(args)
    if args.notebook is None:
        nb = find_start_here()
        if lang != "en":
            nb = nb.parent / lang / nb.name
            if not nb.is_file():
                raise InvalidInput(f"no start-here notebook in {lang} at {nb}")
    else:
        nb = Path(args.notebook).resolve()
        if not nb.is_file():
            raise InvalidInput(f"no notebook at {args.notebook!r}")
    folder = nb.parent.parent if nb.parent.name == getattr(args, "lang", None) else nb.parent
    root = folder.parent if folder.name == "notebooks" else nb.parent
    if args.voila:
        cmd = [sys.executable, "-m", "voila", str(nb), f"--Voila.root_dir={root}"]
        if args.no_browser:
            cmd.append("--no-browser")
        if args.port is not None:
            cmd.append(f"--port={args.port}")
    else:
        cmd = [sys.executable, "-m", "jupyter", "lab", str(nb), f"--ServerApp.root_dir={root}"]
        if args.no_browser:
            cmd.append("--no-browser")
        if args.port is not None:
            cmd.append(f"--ServerApp.port={args.port}")
        if hasattr(os, "geteuid") and os.geteuid() == 0:
            cmd.append("--allow-root")
    return cmd


def _lang(args: argparse.Namespace) -> str:
    from jerimun.i18n import normalize

    lang = getattr(args, "lang", None)
    return "en" if lang is None else normalize(lang)


def run(args: argparse.Namespace) -> int:
    cmd = command(args)
    env = None
    shown = shlex.join(cmd)
    name = getattr(args, "name", None)
    if name is not None:  # the panel in the notebooks reads it (ArmPanel(name=None))
        from jerimun.link.protocol import check_name

        env = {**os.environ, "JERIMUN_ARM_NAME": check_name(name)}
        shown = f"JERIMUN_ARM_NAME={name} {shown}"
    lang = _lang(args)
    if lang != "en":  # the kit's messages in the kernels (jerimun.i18n)
        env = {**(env or os.environ), "JERIMUN_LANG": lang}
        shown = f"JERIMUN_LANG={lang} {shown}"
    if args.dry_run:
        print(shown)
        return 0
    print("jerimun lab:", shown, file=sys.stderr)
    return serve(cmd, env)


#: how long the server may take to stop after the signal is passed on, before it is killed
STOP_GRACE_S = 10.0


def serve(cmd: list[str], env: dict[str, str] | None = None) -> int:
    """Run the server and wait for it; a SIGTERM or SIGHUP to this process is passed on to it,
    and Ctrl-C reaches it through the terminal (or is passed on when sent to this process
    alone).  The server is never left running when this returns."""
    proc = subprocess.Popen(cmd, env=env)
    caught: list[int] = []

    def pass_on(signum: int, _frame: Any) -> None:
        caught.append(signum)
        if proc.poll() is None:
            proc.send_signal(signum)

    names = ("SIGTERM", "SIGHUP")
    old = {s: signal.signal(s, pass_on) for n in names if (s := getattr(signal, n, None))}
    deadline: float | None = None
    try:
        while True:
            try:
                code = proc.wait(timeout=0.25)  # short waits: a signal's grace starts at once
                break
            except KeyboardInterrupt:  # Jupyter stops at a second Ctrl-C: send it one more
                caught.append(signal.SIGINT)
                if proc.poll() is None:
                    proc.send_signal(signal.SIGINT)
            except subprocess.TimeoutExpired:
                if caught and deadline is None:
                    deadline = time.monotonic() + STOP_GRACE_S
                if deadline is not None and time.monotonic() > deadline:  # it did not stop
                    proc.kill()
                    code = proc.wait()
                    break
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    if caught and caught[-1] != signal.SIGINT:
        return 128 + caught[-1]
    return 130 if caught else code
