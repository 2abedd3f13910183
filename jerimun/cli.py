"""The ``jerimun`` command.

Each sub-command lives in its own module with two functions,
``configure(parser)`` (add its arguments) and ``run(args) -> int`` (its exit code);
only the module of the command being run is imported, so the CLI starts fast.

Exit codes: 0 success, 1 a refused or failed request (invalid pose, arm error),
2 bad input (argparse's own convention).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from importlib import import_module

from .errors import JerimunError

# name -> (module, one-line help). Add a command by adding one line here.
COMMANDS: dict[str, tuple[str, str]] = {
    "fk": ("jerimun.cli_kinematics", "forward kinematics: tool pose for five joint angles (deg)"),
    "ik": ("jerimun.cli_kinematics", "inverse kinematics: joint angles (deg) for a point (mm)"),
    "check": ("jerimun.cli_safety", "is a pose valid? OK, or the reasons it is refused (exit 1)"),
    "release": ("jerimun.cli_release", "write the student labs from the solution notebooks"),
    "lab": ("jerimun.cli_lab", "open JupyterLab on the start-here notebook (the arm panel demo)"),
    "grade": ("jerimun.cli_grade", "autograde submissions against the solution notebooks (nbval)"),
}


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one clear line (and exit 2), not usage plus error."""

    def error(self, message: str):  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="jerimun",
        description="Jeri-Mun Lab Kit: the arm's kinematics, safety check and link from the shell. "
        "Angles in degrees, lengths in millimetres.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.set_defaults(_module=module)
        configure = getattr(import_module(module), "configure_" + name.replace("-", "_"), None)
        if configure is None:
            configure = import_module(module).configure
        configure(p)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    args = parser.parse_args(argv)
    module = import_module(args._module)
    run = getattr(module, "run_" + args.command.replace("-", "_"), None) or module.run
    try:
        return int(run(args) or 0)
    except JerimunError as exc:
        # a bad request is the user's input: exit 2 like argparse; a link failure is 1
        print(f"jerimun {args.command}: error: {exc}", file=sys.stderr)
        return 2 if isinstance(exc, ValueError) else 1
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
