"""The six labs: every solution passes nbval; every released lab runs and every check fails on it.

All twelve notebooks (six solutions, six released labs) run once, in one
`pytest --nbval-lax --nbval-current-env` subprocess, each in its own kernel; the per-cell results
come back through nbval's JUnit report ("Cell N" = the N-th code cell) and are mapped to the
cells' stable ids. labs/ itself is never collected by the suite: the blank labs fail by design.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SOLUTIONS = sorted((ROOT / "solutions").glob("lab*.ipynb"))
NAMES = [p.name for p in SOLUTIONS]
MACHINE_PATHS = re.compile(r"(/work/|/home/|/root/|/tmp/|/Users/|[A-Z]:\\\\)")


def load(path: Path) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))


def code_ids(nb: dict) -> list[str]:
    return [c["metadata"]["jerimun"]["id"] for c in nb["cells"] if c["cell_type"] == "code"]


def roles(nb: dict) -> dict[str, str]:
    return {c["metadata"]["jerimun"]["id"]: c["metadata"]["jerimun"]["role"] for c in nb["cells"]}


@pytest.fixture(scope="module")
def nbval(tmp_path_factory) -> dict[tuple[str, str], dict[str, tuple[str, str]]]:
    """{(solutions|labs, name): {cell id: (outcome, message)}} from ONE nbval run of all twelve.

    One pytest process for every notebook (each still gets its own kernel) costs far less than
    a process per notebook; run serially, it is also the fastest on a busy two-core machine.
    """
    report = tmp_path_factory.mktemp("nbval") / "nbval.xml"
    cmd = [
        sys.executable, "-m", "pytest", "--nbval-lax", "--nbval-current-env",
        "--nbval-cell-timeout=30", "-p", "no:cacheprovider", "-p", "no:xdist", "-o", "addopts=",
        "-q", f"--junitxml={report}",
        *(f"{kind}/{name}" for kind in ("solutions", "labs") for name in NAMES),
    ]  # fmt: skip
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert report.exists(), f"nbval did not run:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    ids = {(k, n): code_ids(load(ROOT / k / n)) for k in ("solutions", "labs") for n in NAMES}
    results: dict[tuple[str, str], dict[str, tuple[str, str]]] = {key: {} for key in ids}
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


def test_there_are_six_labs_with_released_versions():
    assert len(SOLUTIONS) == 6, NAMES
    assert sorted(p.name for p in (ROOT / "labs").glob("*.ipynb")) == NAMES


@pytest.mark.parametrize("name", NAMES)
def test_solution_passes_nbval(name, nbval):
    results = nbval["solutions", name]
    bad = {cid: msg[-600:] for cid, (outcome, msg) in results.items() if outcome != "passed"}
    assert not bad, f"solutions/{name}: cells that did not pass under nbval: {bad}"


@pytest.mark.parametrize("name", NAMES)
def test_blank_lab_runs_to_the_end_and_every_check_fails(name, nbval):
    results = nbval["labs", name]
    role = roles(load(ROOT / "labs" / name))
    for cid, (outcome, message) in results.items():
        if role[cid] == "check":
            assert outcome == "failure", f"labs/{name}: check {cid} passes on the blank lab"
            assert "not answered yet" in message, (
                f"labs/{name}: check {cid} fails for another reason than the blank answer:\n"
                + message[-800:]
            )
        else:
            assert outcome == "passed", f"labs/{name}: {role[cid]} {cid} fails:\n{message[-800:]}"


@pytest.mark.parametrize("name", NAMES)
def test_solution_structure(name):
    """Goals, the paper section, >= 3 graded checks plus hidden ones, a figure, run in order."""
    nb = load(ROOT / "solutions" / name)
    cells = nb["cells"]
    meta = [c["metadata"]["jerimun"] for c in cells]
    checks = [m for m in meta if m["role"] == "check"]
    assert len(checks) >= 3 and all(m["points"] > 0 for m in checks)
    assert any(m["role"] == "answer" for m in meta)
    sources = ["".join(c["source"]) for c in cells]
    assert any("### BEGIN HIDDEN TESTS" in s for s in sources), "no hidden checks"
    intro = sources[0]
    assert "**Follows:**" in intro and "**You will learn to**" in intro
    code = [c for c in cells if c["cell_type"] == "code"]
    counts = [c["execution_count"] for c in code]
    assert counts == list(range(1, len(code) + 1)), "not executed top to bottom in one run"
    outputs = [o for c in code for o in c["outputs"]]
    assert any("image/png" in o.get("data", {}) for o in outputs), "no figure"
    for c, m in zip(cells, meta, strict=True):
        if m["role"] == "check":
            text = "".join("".join(o.get("text", "")) for o in c["outputs"])
            assert "✓" in text and not any(o["output_type"] == "error" for o in c["outputs"])


@pytest.mark.parametrize("name", NAMES)
def test_no_machine_paths_no_stderr_no_addresses(name):
    nb = load(ROOT / "solutions" / name)
    for c in nb["cells"]:
        cid = c["metadata"]["jerimun"]["id"]
        assert not MACHINE_PATHS.search("".join(c["source"])), f"{cid}: a machine path"
        for o in c.get("outputs", []):
            assert not (o["output_type"] == "stream" and o["name"] == "stderr"), f"{cid}: stderr"
            text = "".join(o.get("text", "")) + "".join(o.get("data", {}).get("text/plain", ""))
            assert not MACHINE_PATHS.search(text), f"{cid}: a machine path in the output"
            assert " at 0x" not in text, f"{cid}: an object address in the output"


@pytest.mark.parametrize("name", NAMES)
def test_student_cells_are_short(name):
    """Cells of about ten lines: a long cell is hard to read and to debug for a student."""
    nb = load(ROOT / "labs" / name)
    for c in nb["cells"]:
        if c["cell_type"] == "code":
            lines = [ln for ln in "".join(c["source"]).splitlines() if ln.strip()]
            assert len(lines) <= 14, f"{c['metadata']['jerimun']['id']}: {len(lines)} lines"
