"""One nbval run over many notebooks, its results read back by the course's stable cell ids.

nbval's junit names a cell by its position among code cells ("Cell N"), so the results are
mapped through each notebook's own ``metadata.jerimun.id`` (the start-here notebook, which
has none, by its cell ids).
"""

from __future__ import annotations

import json
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

#: {(folder, notebook name): {cell id: (outcome, message)}}
Results = dict[tuple[str, str], dict[str, tuple[str, str]]]


def code_ids(nb: dict) -> list[str]:
    return [c["metadata"].get("jerimun", {}).get("id", c.get("id"))
            for c in nb["cells"] if c["cell_type"] == "code"]  # fmt: skip


def run_nbval(cwd: Path, notebooks: list[str], report: Path, *, cell_timeout: int,
              timeout: int, extra: tuple[str, ...] = ()) -> Results:
    """Run ``notebooks`` (``folder/name`` under ``cwd``) in ONE pytest process, each in its own
    kernel: far cheaper than a process per notebook on a busy two-core machine."""
    cmd = [
        sys.executable, "-m", "pytest", "--nbval-lax", "--nbval-current-env",
        f"--nbval-cell-timeout={cell_timeout}", "-p", "no:cacheprovider", "-p", "no:xdist",
        "-o", "addopts=", "-q", f"--junitxml={report}", *extra, *notebooks,
    ]  # fmt: skip
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    assert report.exists(), f"nbval did not run:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    ids = {}
    for nbpath in notebooks:
        kind, _, name = nbpath.partition("/")
        ids[kind, name] = code_ids(json.loads((cwd / nbpath).read_text(encoding="utf-8")))
    results: Results = {key: {} for key in ids}
    for case in ET.parse(report).iter("testcase"):
        kind, _, name = case.get("classname", "").partition(".")
        index = int(case.get("name", "").removeprefix("Cell "))
        outcome, message = "passed", ""
        for child in case:
            if child.tag in ("failure", "error", "skipped"):
                outcome = child.tag
                message = (child.get("message") or "") + (child.text or "")
        results[kind, name][ids[kind, name][index]] = (outcome, message)
    for key, cells in results.items():
        assert set(cells) == set(ids[key]), f"nbval did not report every cell of {key}"
    return results
