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


def paired(fn, base, number: int) -> tuple[float, float, float]:
    """Time ``fn`` and ``base`` back to back, REPEATS times: their medians and the median of
    the per-repeat ratios fn/base (a burst of load from another job hits both sides of a pair)."""
    a, b = [], []
    for _ in range(REPEATS):
        a.append(timeit.timeit(fn, number=number) / number)
        b.append(timeit.timeit(base, number=number) / number)
    ratios = [x / y for x, y in zip(a, b, strict=True)]
    return statistics.median(a), statistics.median(b), statistics.median(ratios)


def median_and_best(fn, number: int) -> tuple[float, float]:
    """Median and fastest of the same REPEATS runs (the fastest: what one call costs when no
    other job takes the core)."""
    runs = timeit.repeat(fn, number=number, repeat=REPEATS)
    return statistics.median(runs) / number, min(runs) / number


def main() -> int:
    arm = Arm()
    rng = np.random.default_rng(0)
    poses = rng.uniform(-100, 100, size=(100_000, 5))
    arm.check(poses[:10])  # build the model, warm the caches

    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, {platform.processor() or '?'}")
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, load {os.getloadavg()[0]:.2f}")
    print()

    t_check, t_fk, ratio = paired(lambda: arm.check(poses), lambda: arm.fk(poses), 1)
    valid = int(arm.check(poses).ok.sum())
    print(
        f"1e5 poses ({valid} valid): arm.check {t_check * 1e3:.1f} ms, arm.fk {t_fk * 1e3:.1f} ms"
    )
    print(
        f"  ratio check / fk = {ratio:.2f} (median of {REPEATS} back-to-back pairs)   "
        f"(goal <= 3)   {'ok' if ratio <= 3 else 'MISSED'}"
    )

    good = [10.0, 20.0, 30.0, -40.0, 0.0]
    bad = [0.0, 60.0, 30.0, 0.0, 0.0]
    n = 20_000
    t_one, t_fk1, ratio1 = paired(lambda: arm.check(good), lambda: arm.fk(good), n)
    _, b_one = median_and_best(lambda: arm.check(good), n)
    _, b_fk1 = median_and_best(lambda: arm.fk(good), n)
    t_bad = median_seconds(lambda: arm.check(bad), n // 4)
    print(
        f"one valid pose: arm.check {t_one * 1e6:.1f} µs   (goal <= 20 µs)   "
        f"{'ok' if t_one <= 20e-6 else 'MISSED'}; one arm.fk {t_fk1 * 1e6:.1f} µs "
        f"(ratio {ratio1:.2f})"
    )
    print(
        f"  fastest of {REPEATS} runs: arm.check {b_one * 1e6:.1f} µs, arm.fk {b_fk1 * 1e6:.1f} µs"
    )
    print(f"one refused pose, with its reasons: {t_bad * 1e6:.1f} µs")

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
