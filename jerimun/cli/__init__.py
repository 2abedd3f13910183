"""The ``jerimun`` command.

Each sub-command lives in its own module with two functions,
``configure(parser)`` (add its arguments) and ``run(args) -> int`` (its exit code);
only the module of the command being run is imported, so the CLI starts fast.

Exit codes: 0 success, 1 a refused or failed request (invalid pose, arm error),
2 bad input (argparse's own convention).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from importlib import import_module

from jerimun.errors import JerimunError

# name -> (module, one-line help). Add a command by adding one line here.
COMMANDS: dict[str, tuple[str, str]] = {
    "fk": ("jerimun.cli.kinematics", "forward kinematics: tool pose for five joint angles (deg)"),
    "ik": ("jerimun.cli.kinematics", "inverse kinematics: joint angles (deg) for a point (mm)"),
    "send": ("jerimun.cli.link", "move the arm to joint angles or a point (checked first)"),
    "sim": ("jerimun.cli.link", "run a simulated arm on a pseudo-terminal (prints its path)"),
    "ports": ("jerimun.cli.link", "list serial/Bluetooth ports and probe each for the arm (HELLO)"),
    "name": ("jerimun.cli.link", "show or set an arm's name (and the HC-05 AT commands to match)"),
    "record": ("jerimun.cli.record", "drive the arm from the prompt, record every frame"),
    "replay": ("jerimun.cli.record", "play a recording on the simulated or real arm"),
    "check": ("jerimun.cli.safety", "is a pose valid? OK, or the reasons it is refused (exit 1)"),
    "release": ("jerimun.cli.release", "write the student labs from the solution notebooks"),
    "lab": ("jerimun.cli.lab", "open JupyterLab on the start-here notebook (the arm panel demo)"),
    "grade": ("jerimun.cli.grade", "autograde submissions against the solution notebooks (nbval)"),
    "gradebook": ("jerimun.cli.gradebook", "a graded class as Canvas's or Moodle's grade import"),
}


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one clear line (and exit 2), not usage plus error."""

    def error(self, message: str):  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser; only ``command``'s module is imported to add its arguments."""
    parser = _Parser(
        prog="jerimun",
        description="Jeri-Mun Lab Kit: the arm's kinematics, safety check and link from the shell. "
        "Angles in degrees, lengths in millimetres.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        if name == command:
            mod = import_module(module)
            configure = getattr(mod, "configure_" + name.replace("-", "_"), None) or mod.configure
            configure(p)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    command = next((a for a in argv if not a.startswith("-")), None)
    args = build_parser(command if command in COMMANDS else None).parse_args(argv)
    module = import_module(COMMANDS[args.command][0])
    run = getattr(module, "run_" + args.command.replace("-", "_"), None) or module.run
    try:
        return int(run(args) or 0)
    except JerimunError as exc:
        # a bad request is the user's input: exit 2 like argparse; a link failure is 1
        print(f"jerimun {args.command}: error: {exc}", file=sys.stderr)
        return 2 if isinstance(exc, ValueError) else 1
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # `jerimun ... | head`: the reader left, nothing is wrong
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - stop the flush at exit from failing
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
