"""``jerimun fk`` and ``jerimun ik``: the paper's kinematics from the shell (degrees, mm)."""

from __future__ import annotations

import argparse
import json
import math

JOINTS = ("base", "shoulder", "elbow", "wrist", "gripper")


def _number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


class _Numbers(argparse.Action):
    """A fixed count of named numbers (five joint angles, a point's x y z), checked together so
    that a short list and a bad number are each one sentence saying what is needed."""

    names: tuple[str, ...] = ()
    what = ""

    def __call__(self, parser, namespace, values, option_string=None):  # type: ignore[override]
        values = list(values or [])
        need = f"{len(self.names)} {self.what} ({' '.join(self.names)})"
        if len(values) != len(self.names):
            got = f": {' '.join(values)}" if values else ""
            parser.error(f"{need} are needed; got {len(values)}{got}")
        out = []
        for name, text in zip(self.names, values, strict=True):
            try:
                out.append(_number(text))
            except argparse.ArgumentTypeError as exc:
                parser.error(f"{name} {exc}; {need} must be finite numbers")
        setattr(namespace, self.dest, out)


class _Angles(_Numbers):
    names = JOINTS
    what = "joint angles in degrees"


class _Point(_Numbers):
    names = ("x", "y", "z")
    what = "coordinates in mm"


def add_angles(p: argparse.ArgumentParser) -> None:
    """The five joint angles as positionals (``jerimun fk``, ``jerimun check``)."""
    p.add_argument("q", nargs="*", action=_Angles, metavar="θ",
                   help="the five joint angles in degrees: base shoulder elbow wrist gripper")


def _geometry(p: argparse.ArgumentParser) -> None:
    for name in ("a1", "a2", "a3", "a4"):
        p.add_argument(f"--{name}", type=_number, metavar="MM", help=f"link {name} in mm "
                       "(default: the paper's)")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")


def configure_fk(p: argparse.ArgumentParser) -> None:
    add_angles(p)
    _geometry(p)


def configure_ik(p: argparse.ArgumentParser) -> None:
    p.add_argument("xyz", nargs="*", action=_Point, metavar="MM", help="tool point x y z in mm")
    p.add_argument("--elbow", choices=("up", "down"),
                   help="elbow branch (default: up, the paper's)")
    p.add_argument("--reach", choices=("front", "back"),
                   help="front, or back with the base half a turn round (default: front)")
    p.add_argument("--tool", choices=("forward", "backward"),
                   help="a4 level, pointing forward (the paper's, default) or back along the "
                   "arm's plane")
    p.add_argument("--pitch", type=_number, default=0.0, metavar="DEG",
                   help="a4's angle below the bench in degrees (default 0: level, the paper's; "
                   "90: the tool pointing straight down)")
    p.add_argument("--all", action="store_true",
                   help="print every solution (up to eight: reach x elbow x tool)")
    p.add_argument("--valid", action="store_true",
                   help="the validator's choice: the valid solution nearest the rest pose "
                   "among the branches given (all eight unless --elbow/--reach/--tool)")
    _geometry(p)


def _arm(args: argparse.Namespace):
    from jerimun.arm.model import Arm

    return Arm(a1=args.a1, a2=args.a2, a3=args.a3, a4=args.a4)


def _fmt(values) -> str:
    return "  ".join(f"{v + 0.0:9.3f}" for v in values)  # + 0.0: no "-0.000"


def run_fk(args: argparse.Namespace) -> int:
    arm = _arm(args)
    m = arm.fk(args.q)
    if args.json:
        print(json.dumps({"q_deg": args.q, "position_mm": m[:3, 3].tolist(),
                          "matrix": m.tolist()}))
        return 0
    x, y, z = m[:3, 3]
    print(f"tool at x = {x:.3f} mm, y = {y:.3f} mm, z = {z:.3f} mm")
    print("tool frame M4_0:")
    for row in m:
        print("  " + _fmt(row))
    return 0


def _solution_text(q) -> str:
    return ", ".join(f"{name} {v + 0.0:.3f}°" for name, v in zip(JOINTS, q, strict=True))


def run_ik(args: argparse.Namespace) -> int:
    from jerimun.arm.kinematics import branch_name, branch_words, wrap180

    arm = _arm(args)
    if args.all:
        solutions = dict(arm.ik_branches(args.xyz, pitch=args.pitch))
    elif args.valid:
        q = arm.ik(args.xyz, args.elbow, args.reach, tool=args.tool, valid_only=True,
                   pitch=args.pitch)
        name = next(k for k, s in arm.ik_branches(args.xyz, pitch=args.pitch).items()
                    if all(abs(wrap180(a - b)) < 1e-9 for a, b in zip(s, q, strict=True)))
        solutions = {name: q}
    else:
        elbow, reach, tool = args.elbow or "up", args.reach or "front", args.tool or "forward"
        q = arm.ik(args.xyz, elbow=elbow, reach=reach, tool=tool, pitch=args.pitch)
        solutions = {branch_name(reach, elbow, tool): q}
    # IK is geometry only; say which solutions the validator would refuse (limits, bench, ...)
    verdicts = {name: arm.check(q) for name, q in solutions.items()}
    if args.json:
        print(json.dumps({"xyz_mm": args.xyz, "pitch_deg": args.pitch,
                          "solutions_deg": {k: q.tolist() for k, q in solutions.items()},
                          "refused": {k: list(v.reasons) for k, v in verdicts.items() if not v}}))
        return 0
    for name, q in solutions.items():
        print(f"{branch_words(name)}: {_solution_text(q)}")
        if not verdicts[name]:
            print("    refused by the validator: " + "; ".join(verdicts[name].reasons))
            if not args.all:
                print("    (--valid: the validator's choice among every branch; --all: each one)")
    return 0
