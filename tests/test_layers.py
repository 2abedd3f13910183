"""The library's five parts point one way, and no import closes a circle (issue 29).

Every ``import`` in ``jerimun/`` is read with :mod:`ast`, the lazy ones inside functions too (a
lazy import is still an arrow: ``errors -> i18n`` was one). The parts, lowest first:

- the ground: ``jerimun.errors``, ``jerimun.i18n`` (and the package's own ``__init__`` and
  ``_moved``): they import nothing of the kit above them;
- the arm (``jerimun.arm``): pure math;
- the link (``jerimun.link``): the wire, the driver, the simulated arm;
- the views (``jerimun.views``) and the course (``jerimun.course``), side by side: each may use
  the arm and the link, neither the other;
- the commands (``jerimun.cli``), on top.

A module may import its own part or a part below. The kit's code imports the new homes, never
an old path (those are kept for the labs and scripts outside: ``jerimun/_moved.py``).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from jerimun._moved import new_home

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "jerimun"

GROUND = ("jerimun", "jerimun.errors", "jerimun.i18n", "jerimun._moved")
RANK = {"ground": 0, "arm": 1, "link": 2, "views": 3, "course": 3, "cli": 4}
# what a part may never import from outside the kit
FOREIGN = {
    "ground": ("numpy", "serial", "ipywidgets", "matplotlib", "anywidget", "IPython"),
    "arm": ("serial", "ipywidgets", "matplotlib", "anywidget", "IPython"),
    "link": ("ipywidgets", "matplotlib", "anywidget"),
}


def modules(package: Path) -> dict[str, Path]:
    """Dotted name -> file, for every module under ``package`` (a folder named like its
    package)."""
    out = {}
    for path in sorted(package.rglob("*.py")):
        parts = list(path.relative_to(package.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def imports(name: str, path: Path, known: set[str]) -> list[tuple[int, str]]:
    """(line, dotted module) for every import in the module ``name``: absolute, relative and
    lazy; ``from p import m`` names the module ``p.m`` when ``m`` is one."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            subs = [f"{module}.{a.name}" for a in node.names
                    if f"{module}.{a.name}" in known or new_home(f"{module}.{a.name}")]
            found += [(node.lineno, s) for s in subs] or [(node.lineno, module)]
    return found


def part(module: str) -> str:
    if module in GROUND:
        return "ground"
    head = module.split(".")[1]
    return head if head in RANK else f"?{head}"


def unit(module: str) -> str:
    """What a circle is looked for between: a module of a part, or a sub-package (``grading``,
    ``course.i18n``, ``link.transports``) taken whole."""
    parts = module.split(".")
    return ".".join(parts[:3]) if len(parts) > 3 else module


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one node (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def violations(package: Path) -> list[str]:
    """Every arrow that points up a part or sideways between the views and the course, every
    old path used inside the kit, every foreign import a part must not make, every circle."""
    mods = modules(package)
    known = set(mods)
    said = []
    graph: dict[str, set[str]] = {}
    units: dict[str, set[str]] = {}
    for name, path in mods.items():
        here = part(name)
        if here.startswith("?"):
            said.append(f"{name}: in no part (jerimun.{here[1:]} is not one of {sorted(RANK)})")
            continue
        for line, target in imports(name, path, known):
            top = target.split(".")[0]
            where = f"{path.relative_to(package.parent)}:{line}"
            if top != "jerimun":
                if top in FOREIGN.get(here, ()):
                    said.append(f"{where}: the {here} imports {target}")
                continue
            if target not in known:
                said.append(f"{where}: imports {target}, which is no module of the kit "
                            "(an old path? the kit imports the new homes)")
                continue
            there = part(target)
            if there.startswith("?"):
                continue  # said above, as the module's own
            if target != name:
                graph.setdefault(name, set()).add(target)
                if unit(name) != unit(target):
                    units.setdefault(unit(name), set()).add(unit(target))
            if there == here or target == "jerimun":
                continue
            if RANK[there] > RANK[here]:
                said.append(f"{where}: the {here} imports {target} (the {there}, above it)")
            elif RANK[there] == RANK[here]:
                said.append(f"{where}: the {here} imports {target} (the {there}, beside it)")
    said += [f"a circle of modules: {' <-> '.join(c)}" for c in circles(graph)]
    said += [f"a circle of packages: {' <-> '.join(c)}" for c in circles(units)]
    return said


def test_no_arrow_runs_back_up_and_none_closes_a_circle():
    bad = violations(PACKAGE)
    assert not bad, "the library's layers (tests/test_layers.py's docstring):\n" + "\n".join(bad)


def test_every_module_is_in_a_part():
    mods = modules(PACKAGE)
    assert all(not part(m).startswith("?") for m in mods), sorted(
        m for m in mods if part(m).startswith("?"))
    # the five parts and the ground, each there
    assert {part(m) for m in mods} == set(RANK) | {"ground"}


@pytest.mark.parametrize(
    "files, expected",
    [
        ({"arm/__init__.py": "", "arm/k.py": "from jerimun.views import v\n",
          "views/__init__.py": "", "views/v.py": ""},
         "the arm imports jerimun.views.v (the views, above it)"),
        ({"views/__init__.py": "", "views/v.py": "def f():\n    from jerimun.course import c\n",
          "course/__init__.py": "", "course/c.py": ""},
         "the views imports jerimun.course.c (the course, beside it)"),
        ({"errors.py": "def f():\n    from .i18n import t\n", "i18n.py": "from .errors import E\n"},
         "a circle of modules: jerimun.errors <-> jerimun.i18n"),
        ({"course/__init__.py": "", "course/g/__init__.py": "", "course/g/b.py":
          "from jerimun.course.t import x\n", "course/t/__init__.py": "",
          "course/t/x.py": "from jerimun.course.g.c import y\n", "course/g/c.py": ""},
         "a circle of packages: jerimun.course.g <-> jerimun.course.t"),
        ({"arm/__init__.py": "", "arm/k.py": "import serial\n"}, "the arm imports serial"),
        ({"link/__init__.py": "", "link/d.py": "from jerimun import kinematics\n"},
         "imports jerimun.kinematics, which is no module of the kit"),
        ({"extra/__init__.py": ""}, "jerimun.extra: in no part"),
    ],
)
def test_the_layer_check_sees_each_kind_of_wrong_arrow(tmp_path, files, expected):
    """The check above, on small made-up packages: each wrong arrow is named."""
    package = tmp_path / "jerimun"
    for rel, text in {"__init__.py": "", **files}.items():
        (package / rel).parent.mkdir(parents=True, exist_ok=True)
        (package / rel).write_text(text)
    said = violations(package)
    assert any(expected in s for s in said), said
    right = tmp_path / "right" / "jerimun"  # and a package whose arrows all point down is clean
    for rel, text in {"__init__.py": "", "errors.py": "", "arm/__init__.py": "",
                      "arm/k.py": "from jerimun.errors import E\n", "link/__init__.py": "",
                      "link/d.py": "from jerimun.arm import k\n"}.items():
        (right / rel).parent.mkdir(parents=True, exist_ok=True)
        (right / rel).write_text(text)
    assert violations(right) == []
