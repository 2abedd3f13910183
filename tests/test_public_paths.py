"""The public paths keep working after the library moved into its five parts (issue 29).

Last term's labs, the instructors' scripts and the docs import ``jerimun.kinematics``,
``jerimun.checking``, ``jerimun.grading.batch``...: each old path is the module at its new home
(the same object, so a patch or the grading kernel's guard sees one module), and every import
written in a lab, a notebook, a solution or a doc still finds what it names.
"""

from __future__ import annotations

import ast
import importlib
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from jerimun._moved import MOVED, new_home

ROOT = Path(__file__).resolve().parent.parent

# the list of the paths users import, and where each lives now
DOCUMENTED = {
    "jerimun.kinematics": "jerimun.arm.kinematics",
    "jerimun.protocol": "jerimun.link.protocol",
    "jerimun.statics": "jerimun.arm.statics",
    "jerimun.calibration": "jerimun.arm.calibration",
    "jerimun.workspace": "jerimun.views.workspace_map",
    "jerimun.checking": "jerimun.course.grading.checks",
    "jerimun.hints": "jerimun.course.hints",
    "jerimun.interactive": "jerimun.views.interactive",
    "jerimun.widgets": "jerimun.views.widgets",
    "jerimun.plot": "jerimun.views.plot",
    "jerimun.collision": "jerimun.arm.collision",
    "jerimun.sim_hardware": "jerimun.link.sim_hardware",
    "jerimun.transports": "jerimun.link.transports",
    "jerimun.grade": "jerimun.course.grading",
}


@pytest.mark.parametrize("old", sorted(MOVED))
def test_an_old_path_is_its_new_home(old):
    module = importlib.import_module(old)
    assert module is importlib.import_module(MOVED[old])
    assert sys.modules[old] is module


@pytest.mark.parametrize("old, new", sorted(DOCUMENTED.items()))
def test_the_documented_paths_live_where_the_docs_say(old, new):
    assert new_home(old) == new
    assert importlib.import_module(old) is importlib.import_module(new)


def test_a_module_inside_a_moved_package_is_one_module_under_both_names():
    import jerimun.course.grading.checks as home
    import jerimun.grading.checks as old

    assert old is home
    import jerimun.link.transports.protocol_sim as sim
    from jerimun.transports.protocol_sim import Serial

    assert Serial is sim.Serial


def test_the_package_names_its_old_modules_as_attributes():
    import jerimun

    assert jerimun.kinematics is importlib.import_module("jerimun.arm.kinematics")
    from jerimun import Arm, connect, kinematics, protocol, statics, workspace

    assert Arm().fk([0, 0, 0, 0, 0])[:3, 3].round(6).tolist() == [280.0, 0.0, 208.0]
    assert kinematics.fk is importlib.import_module("jerimun.arm.kinematics").fk
    assert protocol.crc8 is importlib.import_module("jerimun.link.protocol").crc8
    assert callable(connect) and callable(statics.gravity_torque) and callable(workspace.plot)
    with pytest.raises(AttributeError, match="no attribute 'nothing_here'"):
        jerimun.nothing_here  # noqa: B018


def test_python_m_still_runs_an_old_command_path(tmp_path):
    out = subprocess.run([sys.executable, "-m", "jerimun.cli", "fk", "0", "0", "0", "0", "0"],
                         capture_output=True, text=True, cwd=tmp_path, timeout=60)
    assert out.returncode == 0 and "280" in out.stdout, out.stderr
    # last term's guide: `python -m jerimun.i18n_extract LANG` (its module reads the package
    # beside its own file: it runs with the new home's __file__)
    for path in ("jerimun.i18n_extract", "jerimun.course.i18n.extract"):
        out = subprocess.run([sys.executable, "-m", path], capture_output=True, text=True,
                             cwd="/", timeout=120)  # no language: its usage line, exit 2
        assert out.returncode == 2 and out.stderr.startswith("usage: python -m"), (
            path, out.stderr[-1500:])


def _kit_imports(source: str) -> list[tuple[str, list[str]]]:
    """(module, names) of every ``from jerimun... import`` / ``import jerimun...`` in code."""
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return []
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("jerimun"):
            found.append((node.module, [a.name for a in node.names]))
        elif isinstance(node, ast.Import):
            found += [(a.name, []) for a in node.names if a.name.startswith("jerimun")]
    return found


def _sources() -> list[tuple[str, str]]:
    """(where, code) of every code cell of the labs, solutions and notebooks, and every Python
    block of the docs and READMEs."""
    out = []
    for folder in ("labs", "solutions", "notebooks"):
        for path in sorted((ROOT / folder).rglob("*.ipynb")):
            nb = json.loads(path.read_text(encoding="utf-8"))
            for n, cell in enumerate(nb["cells"]):
                if cell["cell_type"] == "code":
                    text = "".join(cell["source"])
                    text = "\n".join(line for line in text.split("\n")
                                     if not line.lstrip().startswith(("%", "!")))
                    out.append((f"{path.relative_to(ROOT)} cell {n}", text))
    for path in sorted([*ROOT.glob("*.md"), *(ROOT / "docs").rglob("*.md")]):
        text = path.read_text(encoding="utf-8")
        for n, block in enumerate(re.findall(r"```(?:python|py)\n(.*?)```", text, re.S)):
            lines = [line[4:] if line.startswith((">>> ", "... ")) else line
                     for line in block.split("\n")]
            out.append((f"{path.relative_to(ROOT)} block {n}", "\n".join(lines)))
    return out


def test_every_import_in_the_labs_notebooks_and_docs_finds_what_it_names():
    missing = []
    seen = set()
    sources = _sources()
    assert len(sources) > 200  # the labs in two languages, the solutions, the docs
    for where, code in sources:
        for module, names in _kit_imports(code):
            for name in names or [None]:
                key = (module, name)
                if key in seen:
                    continue
                seen.add(key)
                try:
                    mod = importlib.import_module(module)
                except ImportError as exc:
                    missing.append(f"{where}: import {module}: {exc}")
                    continue
                if name is not None and name != "*" and not hasattr(mod, name):
                    try:
                        importlib.import_module(f"{module}.{name}")
                    except ImportError:
                        missing.append(f"{where}: from {module} import {name}")
    assert len(seen) > 40
    assert not missing, "\n".join(missing)
