"""Validator speed, measured against the kit's own FK in the same run.

    .venv/bin/python bench/bench_safety.py

Goals (issue 3): checking 1e5 poses takes at most 3x the batch ``arm.fk`` of the same poses;
one check takes at most 20 µs.  Every figure is the median of several repeats, so a busy
machine slows both sides of a ratio alike.
"""

from __future__ import annotations

import os
import platform
import statistics
import sys
import timeit

import numpy as np

from jerimun import Arm
from jerimun.safety import path_samples

REPEATS = 9


def median_seconds(fn, number: int) -> float:
    """Median over REPEATS runs of the time of one call."""
    return statistics.median(timeit.repeat(fn, number=number, repeat=REPEATS)) / number


def best_seconds(fn, number: int) -> float:
    """The fastest of REPEATS runs: what one call costs when no other job takes the core."""
    return min(timeit.repeat(fn, number=number, repeat=REPEATS)) / number


def main() -> int:
    arm = Arm()
    rng = np.random.default_rng(0)
    poses = rng.uniform(-100, 100, size=(100_000, 5))
    arm.check(poses[:10])  # build the model, warm the caches

    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, {platform.processor() or '?'}")
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, load {os.getloadavg()[0]:.2f}")
    print()

    t_fk = median_seconds(lambda: arm.fk(poses), 1)
    t_check = median_seconds(lambda: arm.check(poses), 1)
    valid = int(arm.check(poses).ok.sum())
    ratio = t_check / t_fk
    print(
        f"1e5 poses ({valid} valid): arm.check {t_check * 1e3:.1f} ms, arm.fk {t_fk * 1e3:.1f} ms"
    )
    print(f"  ratio check / fk = {ratio:.2f}   (goal <= 3)   {'ok' if ratio <= 3 else 'MISSED'}")

    good = [10.0, 20.0, 30.0, -40.0, 0.0]
    bad = [0.0, 60.0, 30.0, 0.0, 0.0]
    n = 20_000
    t_one = median_seconds(lambda: arm.check(good), n)
    t_bad = median_seconds(lambda: arm.check(bad), n // 4)
    t_fk1 = median_seconds(lambda: arm.fk(good), n)
    print(
        f"one valid pose: arm.check {t_one * 1e6:.1f} µs   (goal <= 20 µs)   "
        f"{'ok' if t_one <= 20e-6 else 'MISSED'}; one arm.fk {t_fk1 * 1e6:.1f} µs "
        f"(ratio {t_one / t_fk1:.2f})"
    )
    print(f"one refused pose, with its reasons: {t_bad * 1e6:.1f} µs")
    b_one, b_fk1 = best_seconds(lambda: arm.check(good), n), best_seconds(lambda: arm.fk(good), n)
    print(
        f"  fastest of {REPEATS} runs: arm.check {b_one * 1e6:.1f} µs, arm.fk {b_fk1 * 1e6:.1f} µs"
    )

    q0, q1 = [0.0, 0.0, 0.0, 0.0, 0.0], [40.0, 45.0, -20.0, -25.0, 0.0]
    steps = path_samples(arm, q0, q1)
    t_path = median_seconds(lambda: arm.check_path(q0, q1), 50)
    print(f"check_path rest -> {q1}: {steps} steps, {t_path * 1e3:.2f} ms")
    t_ik = median_seconds(lambda: arm.ik([200, 0, 150], valid_only=True), 2000)
    t_ik0 = median_seconds(lambda: arm.ik([200, 0, 150]), 2000)
    print(f"ik(valid_only=True) {t_ik * 1e6:.0f} µs (plain ik {t_ik0 * 1e6:.0f} µs)")
    return 0 if ratio <= 3 and t_one <= 20e-6 else 1


if __name__ == "__main__":
    sys.exit(main())
