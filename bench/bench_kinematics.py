"""Kinematics speed against roboticstoolbox-python (C++ ETS) and ikpy, measured in the same run.

Set-up (peers are installed only for this benchmark, never for the kit):

    python3 -m venv .venv-bench
    .venv-bench/bin/pip install -r environment.txt -r bench/requirements.txt
    .venv-bench/bin/python bench/bench_kinematics.py

Every figure is the median of several repeats; each goal is a ratio against a baseline
timed in this same process, so a busy machine slows both sides alike.
"""

from __future__ import annotations

import math
import platform
import statistics
import subprocess
import sys
import timeit

import numpy as np

from jerimun import Arm
from jerimun.kinematics import PAPER_LENGTHS

REPEATS = 7


def median_seconds(fn, number: int) -> float:
    """Median over REPEATS runs of the time of one call."""
    return statistics.median(timeit.repeat(fn, number=number, repeat=REPEATS)) / number


def rtb_chain():
    from roboticstoolbox import ET

    a1, a2, a3, a4 = PAPER_LENGTHS
    # the paper's chain: T(a1) Rz(θ1) Ry(θ2) · T(a2) Ry(90°) Ry(θ3) · T(a3) Ry(θ4) · T(a4) Rz(θ5)
    return (
        ET.tz(a1) * ET.Rz() * ET.Ry()
        * ET.tz(a2) * ET.Ry(math.pi / 2) * ET.Ry()
        * ET.tz(a3) * ET.Ry()
        * ET.tz(a4) * ET.Rz()
    )  # fmt: skip


def ikpy_chain():
    from ikpy.chain import Chain
    from ikpy.link import OriginLink, URDFLink

    a1, a2, a3, a4 = PAPER_LENGTHS
    links = [OriginLink()]
    spec = [("base", (0, 0, a1), (0, 0, 0), (0, 0, 1)),
            ("shoulder", (0, 0, 0), (0, 0, 0), (0, 1, 0)),
            ("elbow", (0, 0, a2), (0, math.pi / 2, 0), (0, 1, 0)),
            ("wrist", (0, 0, a3), (0, 0, 0), (0, 1, 0)),
            ("gripper", (0, 0, a4), (0, 0, 0), (0, 0, 1))]
    for name, xyz, rpy, axis in spec:
        links.append(URDFLink(name=name, origin_translation=xyz, origin_orientation=rpy,
                              rotation=axis))
    return Chain(links, active_links_mask=[False] + [True] * 5)


def row(label: str, ours: float, base: float, base_name: str, goal: str, ok: bool) -> str:
    return (f"{label:<28} {ours * 1e6:>11.2f} µs {base * 1e6:>11.2f} µs  {base_name:<22} "
            f"{base / ours:>6.2f}x  goal {goal:<8} {'met' if ok else 'MISSED'}")


def import_time(statement: str) -> float:
    code = f"import time; t = time.perf_counter(); {statement}; print(time.perf_counter() - t)"
    runs = [float(subprocess.check_output([sys.executable, "-c", code], text=True))
            for _ in range(REPEATS)]
    return statistics.median(runs)


def main() -> int:
    try:
        ets = rtb_chain()
    except ImportError:
        print("roboticstoolbox-python is not installed: pip install -r bench/requirements.txt")
        return 1
    arm = Arm()
    rng = np.random.default_rng(0)
    deg = rng.uniform(-90, 90, (100_000, 5))
    rad = np.radians(deg)
    one_deg, one_rad = deg[0].tolist(), rad[0].copy()

    # the baselines compute the same arm
    assert np.allclose(ets.eval(one_rad), arm.fk(one_deg), atol=1e-9)
    assert np.allclose(ets.eval(rad[:100]), arm.fk(deg[:100]), atol=1e-9)

    print(f"machine: {platform.machine()}, {platform.processor() or 'cpu'}, "
          f"Python {platform.python_version()}, numpy {np.__version__}, "
          f"{__import__('os').cpu_count()} cores; medians of {REPEATS} repeats")
    print(f"{'':<28} {'jerimun':>14} {'baseline':>14}  {'(name)':<22} {'ratio':>7}")

    fk1 = median_seconds(lambda: arm.fk(one_deg), 20_000)
    rtb1 = median_seconds(lambda: ets.eval(one_rad), 20_000)
    print(row("one FK", fk1, rtb1, "RTB ETS.eval (C++)", ">= 2x", rtb1 / fk1 >= 2))

    fkn = median_seconds(lambda: arm.fk(deg), 3)
    rtbn = median_seconds(lambda: ets.eval(rad), 3)
    print(row("1e5 FKs (batch)", fkn, rtbn, "RTB ETS.eval batch", ">= 2x", rtbn / fkn >= 2))

    point = arm.fk(one_deg)[:3, 3]
    target = ets.eval(one_rad)
    q0 = np.zeros(5)
    ik1 = median_seconds(lambda: arm.ik(point.tolist()), 20_000)
    lm = median_seconds(lambda: ets.ik_LM(target, q0=q0, mask=[1, 1, 1, 0, 0, 0]), 2_000)
    print(row("one IK", ik1, lm, "RTB ik_LM (C++)", ">= 5x", lm / ik1 >= 5))
    sol = ets.ik_LM(target, q0=q0, mask=[1, 1, 1, 0, 0, 0])[0]
    horizontal = abs(ets.eval(sol)[2, 2]) < 1e-6  # a4 parallel to the bench: tool z-axis level
    print(f"{'':<28} (RTB's ik_LM answer keeps a4 parallel to the bench: {horizontal})")

    points = arm.fk(deg)[:, :3, 3]
    ikn = median_seconds(lambda: arm.ik(points), 3)
    print(row("1e5 IKs (batch)", ikn, fkn, "jerimun batch FK", "<= 3x", ikn <= 3 * fkn)
          .replace(f"{fkn / ikn:>6.2f}x", f"{ikn / fkn:>5.2f}x "))

    try:
        chain = ikpy_chain()
        full = [0.0, *one_rad]
        assert np.allclose(chain.forward_kinematics(full), arm.fk(one_deg), atol=1e-6)
        ikpy_fk = median_seconds(lambda: chain.forward_kinematics(full), 2_000)
        print(row("one FK", fk1, ikpy_fk, "ikpy forward_kinematics", "(info)", True))
        ikpy_ik = median_seconds(lambda: chain.inverse_kinematics(point), 20)
        print(row("one IK", ik1, ikpy_ik, "ikpy inverse_kinematics", "(info)", True))
    except ImportError:
        print("ikpy not installed: its rows are left out")

    t_numpy = import_time("import numpy")
    t_kit = import_time("import jerimun; jerimun.Arm")
    print(f"{'import jerimun':<28} {t_kit * 1e3:>11.1f} ms {t_numpy * 1e3:>11.1f} ms  "
          f"{'import numpy alone':<22} {t_kit / t_numpy:>6.2f}x  goal <= 150 ms "
          f"{'met' if t_kit <= 0.15 else 'MISSED'}")
    heavy = subprocess.check_output(
        [sys.executable, "-c", "import sys, jerimun; jerimun.Arm; print(sorted(m for m in "
         "('matplotlib', 'serial', 'ipywidgets') if m in sys.modules))"], text=True).strip()
    print(f"{'':<28} heavy modules imported by `import jerimun`: {heavy}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
