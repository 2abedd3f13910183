"""Run spliced notebooks with pytest + nbval, each in its own kernel, several at a time.

One ``pytest --nbval-lax --nbval-current-env`` run covers the batch; with ``jobs > 1``
pytest-xdist spreads whole notebooks over worker processes (``--dist loadfile``: a notebook's
cells never leave its worker, so they share one kernel). The kernels are started from this
environment's Python, never from the kernelspec a notebook names, with a private IPython
profile directory and the non-interactive matplotlib backend.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

PYTEST_INI = "[pytest]\n"


def pytest_command(notebooks: list[Path], *, jobs: int, timeout: float, results: Path,
                   workdir: Path, plugin: bool = True) -> list[str]:
    """The pytest command line that grades ``notebooks`` (``plugin=False``: plain nbval)."""
    ini = workdir / "pytest.ini"
    if not ini.exists():
        ini.write_text(PYTEST_INI, encoding="utf-8")
    # only the plugins grading needs (no autoload of every pytest plugin in the environment)
    cmd = [sys.executable, "-m", "pytest", "-p", "nbval.plugin", "-q", "--assert=plain",
           "--nbval-lax", "--nbval-current-env",
           f"--nbval-cell-timeout={timeout:g}", "-c", str(ini), "--rootdir", str(workdir),
           "-p", "no:cacheprovider", "-p", "no:randomly", "--color=no", "-o", "addopts=",
           "-W", "ignore::DeprecationWarning"]
    if plugin:
        cmd[3:3] = ["-p", "jerimun.grading.nbval_plugin"]  # first: it speeds up nbval's import
        cmd += ["--jerimun-results", str(results)]
    if jobs > 1:
        cmd += ["-p", "xdist.plugin", "-n", str(jobs), "--dist", "loadfile"]
    return cmd + [str(p) for p in notebooks]


def kernel_env(workdir: Path) -> dict[str, str]:
    """The environment for the grading run and its kernels."""
    env = dict(os.environ)
    for key in ("PYTEST_ADDOPTS", "PYTHONSTARTUP", "PYTHONPATH", "JUPYTER_PATH",
                "JUPYTER_CONFIG_DIR", "IPYTHONDIR"):
        env.pop(key, None)
    (workdir / "ipython").mkdir(exist_ok=True)
    (workdir / "runtime").mkdir(exist_ok=True)
    env.update(PYTEST_DISABLE_PLUGIN_AUTOLOAD="1", JERIMUN_GRADE_RUN="1",
               IPYTHONDIR=str(workdir / "ipython"),
               JUPYTER_RUNTIME_DIR=str(workdir / "runtime"),
               MPLBACKEND="agg", PYTHONHASHSEED="0", JUPYTER_PLATFORM_DIRS="1",
               PYDEVD_DISABLE_FILE_VALIDATION="1", PYTHONDONTWRITEBYTECODE="1")
    return env


def run_batch(notebooks: list[Path], *, jobs: int, timeout: float, workdir: Path,
              budget: float) -> tuple[dict[str, list[dict[str, Any]]], str]:
    """Grade ``notebooks``; per notebook path, the plugin's records (cell order), and a problem.

    ``budget`` (seconds) bounds the whole run: past it the run is killed, and notebooks without
    records are the caller's to report.
    """
    results = workdir / "results.jsonl"
    results.unlink(missing_ok=True)
    jobs = max(1, min(jobs, len(notebooks)))
    cmd = pytest_command(notebooks, jobs=jobs, timeout=timeout, results=results, workdir=workdir)
    log = workdir / "pytest.log"
    problem = ""
    with open(log, "wb") as fh:
        proc = subprocess.Popen(cmd, cwd=workdir, env=kernel_env(workdir), stdout=fh,
                                stderr=subprocess.STDOUT, start_new_session=True)
        try:
            code = proc.wait(timeout=budget)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            code = None
            problem = f"the grading run passed its {budget:.0f} s budget and was stopped"
    if code not in (0, 1, None):  # 1: some cells failed, the normal case
        tail = log.read_text(encoding="utf-8", errors="replace").strip().splitlines()[-3:]
        problem = f"pytest exited with code {code}: " + " / ".join(tail)
    records: dict[str, list[dict[str, Any]]] = {}
    if results.exists():
        for line in results.read_text(encoding="utf-8").splitlines():
            try:
                rec = json.loads(line)
            except ValueError:
                continue
            records.setdefault(str(Path(rec["file"]).resolve()), []).append(rec)
    return records, problem
