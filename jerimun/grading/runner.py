"""Run spliced notebooks with pytest + nbval, each in its own kernel, several at a time.

The batch is dealt round-robin into ``jobs`` chunks, and each chunk is one
``pytest --nbval-lax --nbval-current-env`` process (its own process group, its own results
file); the chunks run at once. Within a chunk the notebooks run one after another, each in a
fresh kernel, the next one's kernel started while the current one runs. The kernels are started
from this environment's Python, never from the kernelspec a notebook names, with a private
IPython profile directory and the non-interactive matplotlib backend.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

PYTEST_INI = "[pytest]\n"


def pytest_command(notebooks: list[Path], *, timeout: float, results: Path,
                   workdir: Path) -> list[str]:
    """The pytest command line that grades ``notebooks`` (one chunk), recording to ``results``."""
    ini = workdir / "pytest.ini"
    if not ini.exists():
        ini.write_text(PYTEST_INI, encoding="utf-8")
    # only the plugins grading needs (no autoload of every pytest plugin in the environment);
    # ours first: it speeds up nbval's import
    return [sys.executable, "-m", "pytest", "-p", "jerimun.grading.nbval_plugin",
            "-p", "nbval.plugin", "-q", "--assert=plain", "--nbval-lax", "--nbval-current-env",
            f"--nbval-cell-timeout={timeout:g}", "-c", str(ini), "--rootdir", str(workdir),
            "-p", "no:cacheprovider", "--color=no", "-o", "addopts=",
            "-W", "ignore::DeprecationWarning", "--jerimun-results", str(results),
            *[str(p) for p in notebooks]]


def kernel_env(workdir: Path) -> dict[str, str]:
    """The environment for the grading run and its kernels."""
    env = dict(os.environ)
    for key in ("PYTEST_ADDOPTS", "PYTHONSTARTUP", "PYTHONPATH", "JUPYTER_PATH",
                "JUPYTER_CONFIG_DIR", "IPYTHONDIR"):
        env.pop(key, None)
    (workdir / "ipython").mkdir(exist_ok=True)
    (workdir / "runtime").mkdir(exist_ok=True)
    # the kernels import the grader's own jerimun (the guard must match the splicing), not
    # whichever copy the interpreter would find first (an editable install of another checkout)
    env["PYTHONPATH"] = str(Path(__file__).resolve().parents[2])
    env.update(PYTEST_DISABLE_PLUGIN_AUTOLOAD="1", JERIMUN_GRADE_RUN="1",
               IPYTHONDIR=str(workdir / "ipython"),
               JUPYTER_RUNTIME_DIR=str(workdir / "runtime"),
               MPLBACKEND="agg", PYTHONHASHSEED="0", JUPYTER_PLATFORM_DIRS="1",
               PYDEVD_DISABLE_FILE_VALIDATION="1", PYTHONDONTWRITEBYTECODE="1")
    return env


def run_batch(notebooks: list[Path], *, jobs: int, timeout: float, workdir: Path,
              budget: float) -> tuple[dict[str, list[dict[str, Any]]], str]:
    """Grade ``notebooks``; per notebook path, the plugin's records, and a problem (or "").

    ``budget`` (seconds) bounds the whole run: past it the runs are killed, and notebooks without
    records are the caller's to report.
    """
    jobs = max(1, min(jobs, len(notebooks)))
    env = kernel_env(workdir)
    runs = []
    for i in range(jobs):
        results = workdir / f"results-{i}.jsonl"
        results.unlink(missing_ok=True)
        cmd = pytest_command(notebooks[i::jobs], timeout=timeout, results=results,
                             workdir=workdir)
        log = open(workdir / f"pytest-{i}.log", "wb")  # noqa: SIM115 (closed below)
        proc = subprocess.Popen(cmd, cwd=workdir, env=env, stdout=log, stderr=subprocess.STDOUT,
                                start_new_session=True)
        runs.append((proc, log, results))
    deadline = time.monotonic() + budget
    problems = []
    for proc, log, _ in runs:
        try:
            code = proc.wait(timeout=max(1.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            code = None
            problems.append(f"the grading run passed its {budget:.0f} s budget and was stopped")
        log.close()
        if code not in (0, 1, None):  # 1: some cells failed, the normal case
            text = Path(log.name).read_text(encoding="utf-8", errors="replace")
            tail = text.strip().splitlines()[-3:]
            problems.append(f"pytest exited with code {code}: " + " / ".join(tail))
    with open(workdir / "pytest.log", "wb") as merged:
        for _, log, _ in runs:
            merged.write(Path(log.name).read_bytes())
    records: dict[str, list[dict[str, Any]]] = {}
    for _, _, results in runs:
        if not results.exists():
            continue
        for line in results.read_text(encoding="utf-8").splitlines():
            try:
                rec = json.loads(line)
            except ValueError:
                continue
            records.setdefault(str(Path(rec["file"]).resolve()), []).append(rec)
    return records, "; ".join(dict.fromkeys(problems))
