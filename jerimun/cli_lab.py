"""``jerimun lab``: open JupyterLab on the start-here notebook (the classroom demo).

    jerimun lab                      # JupyterLab on notebooks/00-start-here.ipynb
    jerimun lab --voila              # the same notebook as a Voila app (no code shown)
    jerimun lab --dry-run            # print the command instead of running it

Run as root (a container, a lab PC's admin account), it adds ``--allow-root``, without
which ``jupyter lab`` refuses to start.  Ctrl-C stops the server.
"""

from __future__ import annotations

import argparse
import os
import shlex
import subprocess
import sys
from pathlib import Path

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
    parser.add_argument("--port", type=int, default=None, help="the server's port (default: 8888)")
    parser.add_argument("--no-browser", action="store_true", help="do not open a browser")
    parser.add_argument("--dry-run", action="store_true", help="print the command; run nothing")
    parser.add_argument("--name", metavar="ARM", help="the arm on your bench (e.g. arm-3): the "
                        "panel refuses any other arm (sets JERIMUN_ARM_NAME for the notebooks)")


def find_start_here(cwd: Path | None = None) -> Path:
    """The start-here notebook: beside the installed package (an editable install from the
    repository), else under the current folder.  Raises InvalidInput when neither has it."""
    from .errors import InvalidInput

    here = Path(__file__).resolve().parent.parent / START_HERE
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
    from .errors import InvalidInput

    if args.notebook is None:
        nb = find_start_here()
    else:
        nb = Path(args.notebook).resolve()
        if not nb.is_file():
            raise InvalidInput(f"no notebook at {args.notebook!r}")
    root = nb.parent.parent if nb.parent.name == "notebooks" else nb.parent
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


def run(args: argparse.Namespace) -> int:
    cmd = command(args)
    env = None
    shown = shlex.join(cmd)
    name = getattr(args, "name", None)
    if name is not None:  # the panel in the notebooks reads it (ArmPanel(name=None))
        from .protocol import check_name

        env = {**os.environ, "JERIMUN_ARM_NAME": check_name(name)}
        shown = f"JERIMUN_ARM_NAME={name} {shown}"
    if args.dry_run:
        print(shown)
        return 0
    print("jerimun lab:", shown, file=sys.stderr)
    return subprocess.call(cmd, env=env)
