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


def _geometry(p: argparse.ArgumentParser) -> None:
    for name in ("a1", "a2", "a3", "a4"):
        p.add_argument(f"--{name}", type=_number, metavar="MM", help=f"link {name} in mm "
                       "(default: the paper's)")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")


def configure_fk(p: argparse.ArgumentParser) -> None:
    p.add_argument("q", nargs=5, type=_number, metavar="θ",
                   help="joint angles in degrees: base shoulder elbow wrist gripper")
    _geometry(p)


def configure_ik(p: argparse.ArgumentParser) -> None:
    p.add_argument("xyz", nargs=3, type=_number, metavar="MM", help="tool point x y z in mm")
    p.add_argument("--elbow", choices=("up", "down"), default="up",
                   help="elbow branch (default: up, the paper's)")
    p.add_argument("--reach", choices=("front", "back"), default="front",
                   help="front, or back over the base (default: front)")
    p.add_argument("--all", action="store_true", help="print every solution")
    _geometry(p)


def _arm(args: argparse.Namespace):
    from .arm import Arm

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
    arm = _arm(args)
    if args.all:
        from .kinematics import ik_branches

        solutions = ik_branches(args.xyz, arm.lengths)
    else:
        q = arm.ik(args.xyz, elbow=args.elbow, reach=args.reach)
        solutions = {f"{args.reach}/{args.elbow}": q}
    # IK is geometry only; say which solutions the validator would refuse (limits, bench, ...)
    verdicts = {name: arm.check(q) for name, q in solutions.items()}
    if args.json:
        print(json.dumps({"xyz_mm": args.xyz,
                          "solutions_deg": {k: q.tolist() for k, q in solutions.items()},
                          "refused": {k: list(v.reasons) for k, v in verdicts.items() if not v}}))
        return 0
    for name, q in solutions.items():
        reach, elbow = name.split("/")
        print(f"{reach}, elbow {elbow}: {_solution_text(q)}")
        if not verdicts[name]:
            print("    refused by the validator: " + "; ".join(verdicts[name].reasons))
    return 0
