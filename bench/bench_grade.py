"""Grading speed: ``jerimun grade`` against a plain serial ``pytest --nbval-lax`` in the same run.

Builds a batch of submissions (default 40) of the fixture course in tests/fixtures/grading (or
``--course`` and a solution notebook of your own): solutions, blank labs, partly right and wrong
answers in turn. Then, ``--repeat`` times, in alternation:

- the grader: ``jerimun grade SUBMISSIONS --course ... --jobs N`` (all cores by default), which
  splices, runs nbval in parallel kernels and writes the CSVs, all inside the timed command;
- the same with ``--verdict kernel``: the previous grader, whose checks run in the student's
  kernel (the verdict outside the kernel costs at most 20 % more time: the goal);
- the same with ``--sandbox none`` (the sandbox's cost: at most 10 % is the goal);
- ``--scheduler local:N`` (with ``--sides ...,dask``: dask.distributed's cost on one machine);
- the baseline: one plain serial ``pytest --nbval-lax --nbval-current-env`` over the very same
  spliced notebooks (kept from the grader's first run), one kernel after another.

Prints wall seconds per notebook (medians over the repeats) and the ratios.

    .venv/bin/python bench/bench_grade.py            # 40 submissions, 2 repeats
    .venv/bin/python bench/bench_grade.py --n 20 --repeat 1 --sides sandbox,none,dask
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from jerimun.grading.runner import kernel_env  # noqa: E402
from jerimun.release import release_notebook  # noqa: E402

FIXTURE = ROOT / "tests" / "fixtures" / "grading" / "solutions" / "lab_a.ipynb"


def variants(solution: dict) -> list[dict]:
    """The solution, the blank lab, and the solution with one answer blanked (for each answer)."""
    blank = release_notebook(solution, name="lab.ipynb")
    out = [solution, blank]
    answer_ids = [c["metadata"]["jerimun"]["id"] for c in solution["cells"]
                  if c["metadata"]["jerimun"]["role"] == "answer"]
    blank_cells = {c["metadata"]["jerimun"]["id"]: c for c in blank["cells"]}
    for aid in answer_ids:
        nb = copy.deepcopy(solution)
        for cell in nb["cells"]:
            if cell["metadata"]["jerimun"]["id"] == aid:
                cell["source"] = blank_cells[aid]["source"]
        out.append(nb)
    return out


SIDES = {
    "sandbox": ("jerimun grade --jobs N (each kernel sandboxed)", []),
    "kernel": ("the same, --verdict kernel (the previous grader)", ["--verdict", "kernel"]),
    "none": ("jerimun grade --jobs N --sandbox none", ["--sandbox", "none"]),
    "dask": ("jerimun grade --scheduler local:N", None),
}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=40, help="submissions in the batch")
    parser.add_argument("--repeat", type=int, default=2, help="runs of each side")
    parser.add_argument("--jobs", type=int, default=None, help="grader jobs (default: all cores)")
    parser.add_argument("--course", type=Path, default=FIXTURE, help="one solution notebook")
    parser.add_argument("--sides", default="sandbox,kernel,none,plain",
                        help="what to time, in turn: sandbox, kernel, none, dask, plain "
                        "(comma-separated)")
    args = parser.parse_args()

    solution = json.loads(args.course.read_text(encoding="utf-8"))
    lab = args.course.stem
    pool = variants(solution)
    jobs = args.jobs or os.cpu_count() or 1
    sides = [s.strip() for s in args.sides.split(",") if s.strip()]
    times: dict[str, list[float]] = {side: [] for side in sides}
    cpu: dict[str, list[float]] = {side: [] for side in sides}
    with tempfile.TemporaryDirectory(prefix="bench-grade-") as tmp:
        tmp = Path(tmp)
        subs = tmp / "submissions"
        for i in range(args.n):
            folder = subs / f"student{i:03d}"
            folder.mkdir(parents=True)
            (folder / f"{lab}.ipynb").write_text(json.dumps(pool[i % len(pool)]),
                                                 encoding="utf-8")
        keep = tmp / "spliced"
        notebooks: list[Path] = []
        csvs: dict[str, bytes] = {}
        for rep in range(args.repeat):
            for side in sides:
                if side == "plain":
                    if not notebooks:
                        _grade(args, subs, tmp, jobs, [], keep)
                        notebooks = sorted(keep.glob("*/*.ipynb"))
                    times[side].append(_plain(notebooks, tmp / f"plain{rep}"))
                    continue
                extra = (["--scheduler", f"local:{jobs}"] if side == "dask"
                         else SIDES[side][1])
                first = rep == 0 and not notebooks
                before = _children_cpu()
                seconds, said = _grade(args, subs, tmp, jobs, extra, keep if first else None)
                cpu[side].append(_children_cpu() - before)
                if first:
                    notebooks = sorted(keep.glob("*/*.ipynb"))
                times[side].append(seconds)
                if rep == 0:
                    print(f"{side}: {said}")
                csvs[side] = (tmp / "out" / "grades.csv").read_bytes()
    if len({v for k, v in csvs.items() if k != "kernel"}) > 1:
        print("warning: the sides wrote different grades.csv bytes", file=sys.stderr)
    print(f"{args.n} submissions of {lab}, {os.cpu_count()} cores, --jobs {jobs}, "
          f"{args.repeat} runs each (medians)")
    med = {side: statistics.median(t) for side, t in times.items()}
    for side, m in med.items():
        name = SIDES[side][0] if side in SIDES else "plain serial pytest --nbval-lax"
        name = name.replace("N", str(jobs))
        used = f", CPU {statistics.median(cpu[side]) / args.n:.2f} s" if cpu.get(side) else ""
        print(f"  {name:<50} {m:7.1f} s  {m / args.n:.2f} s per notebook{used}  "
              f"(runs: {', '.join(f'{t:.1f}' for t in times[side])})")
    if "sandbox" in med and "kernel" in med:
        print(f"  verdict outside the kernel: {med['sandbox'] / med['kernel']:.3f}x the previous "
              "grader, --verdict kernel (goal: at most 1.20x); CPU "
              f"{statistics.median(cpu['sandbox']) / statistics.median(cpu['kernel']):.3f}x")
    if "sandbox" in med and "none" in med:
        print(f"  sandbox cost: {med['sandbox'] / med['none']:.3f}x the unsandboxed run "
              "(goal: at most 1.10x)")
    if "dask" in med and "sandbox" in med:
        print(f"  dask local:{jobs} / --jobs {jobs}: {med['dask'] / med['sandbox']:.3f}x")
    if "plain" in med and "sandbox" in med:
        print(f"  speed-up over plain serial nbval: {med['plain'] / med['sandbox']:.2f}x")
    return 0


def _grade(args: argparse.Namespace, subs: Path, tmp: Path, jobs: int, extra: list[str],
           keep: Path | None) -> tuple[float, str]:
    cmd = [sys.executable, "-m", "jerimun.cli", "grade", str(subs), "--course",
           str(args.course), "--out", str(tmp / "out" / "grades.csv"),
           "--jobs", str(jobs), "--timeout", "60", "--seed", "1", *extra]
    if keep is not None:
        cmd += ["--keep", str(keep)]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    seconds = time.perf_counter() - t0
    if proc.returncode not in (0, 1):
        print(proc.stdout, proc.stderr, file=sys.stderr)
        raise SystemExit(1)
    return seconds, proc.stdout.strip().splitlines()[0]


def _children_cpu() -> float:
    """CPU seconds (user + system) of the finished child processes so far: a shared machine's
    other load changes wall time, much less this."""
    import resource

    used = resource.getrusage(resource.RUSAGE_CHILDREN)
    return used.ru_utime + used.ru_stime


def _plain(notebooks: list[Path], work: Path) -> float:
    work.mkdir()
    (work / "pytest.ini").write_text("[pytest]\n", encoding="utf-8")
    plain = [sys.executable, "-m", "pytest", "-q", "--nbval-lax", "--nbval-current-env",
             "--nbval-cell-timeout=60", "-c", str(work / "pytest.ini"), "--rootdir",
             str(work), "-p", "no:cacheprovider", *map(str, notebooks)]
    env = kernel_env(work)  # the same kernels' environment, pytest as it comes
    env.pop("PYTEST_DISABLE_PLUGIN_AUTOLOAD")
    t0 = time.perf_counter()
    subprocess.run(plain, cwd=work, env=env, capture_output=True, text=True)
    return time.perf_counter() - t0


if __name__ == "__main__":
    sys.exit(main())
