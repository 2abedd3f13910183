"""Forbid by allow-list: an answer may use of the kit only what its exercise allows.

The instructor's own answer cell says what its exercise allows: every kit function, class,
table or attribute it uses (``kin.trans``, ``arm.calibration.joint_min_deg``), plus what the
answer cell's metadata lists under ``allow`` (``["jerimun.kinematics.wrap180"]``). An answer
that reaches anything else of the kit — by any name or alias, by another module path to the
same object (``jerimun.fk`` for ``jerimun.kinematics.fk``), through ``getattr`` with a constant
name, through a private name, a data table or a helper function the lab's given cells define —
is flagged, and so is what a check's ``forbid=`` names (``np.linalg.inv`` for ``invert``),
whichever way it is written. What the scan cannot follow (``getattr`` with a computed name,
a kit module passed around as a value, ``from jerimun... import *``) is flagged too.

Names are compared by the objects they resolve to in this process (imported here, never in
the student's kernel), so ``from numpy.linalg import inv as I`` is ``np.linalg.inv``.
Harmless constructs are not flagged: ``getattr(math, "atan2")``, numpy and math themselves.

>>> ctx = Context(given=["import math\\nimport numpy as np\\n"
...                        "from jerimun import kinematics as kin"])
>>> rules = ctx.rules(solution="def f(q):\\n    return kin.trans(0, 0, 1) @ kin.rot_z(q)",
...                   forbid=["np.linalg.inv"])
>>> rules.findings("def f(q):\\n    return kin.link_matrices([q, 0, 0, 0, 0])[0]")
['line 2: f uses jerimun.kinematics.link_matrices, which this exercise does not allow (write it \
yourself)']
>>> rules.findings("import jerimun.kinematics as k\\ndef f(q):\\n    return getattr(k, 'fk')(q)")
['line 3: f uses jerimun.kinematics.fk, which this exercise does not allow (write it yourself)']
>>> rules.findings("from numpy.linalg import inv as I\\ndef f(m):\\n    return I(m)")
['line 3: f uses numpy.linalg.inv, which this exercise does not allow (write it yourself): its \
check forbids it']
>>> rules.findings("def f(q):\\n    a = getattr(math, 'atan2')\\n    return kin.rot_z(a(q, 1))")
[]
"""

from __future__ import annotations

import ast
import importlib
import sys
import types
from collections.abc import Iterable
from typing import Any

from jerimun._moved import public_name

#: modules an answer may import without the solution doing so (their functions compute no
#: exercise of the kit; a check's ``forbid`` still applies to them)
SAFE_MODULES = {"math", "cmath", "numpy", "itertools", "functools", "collections", "fractions",
                "decimal", "statistics", "operator", "copy", "random", "typing", "dataclasses",
                "enum", "string", "time", "re", "textwrap", "numbers", "bisect", "heapq"}
_KIT = "jerimun"
#: the kit's elementary building blocks, which compute no exercise on their own: allowed in
#: every answer unless a check forbids one for it (lab 1's ``rot_y`` may not be ``kin.rot_y``)
KIT_HELPERS = ("jerimun.arm.kinematics.rot_x", "jerimun.arm.kinematics.rot_y",
               "jerimun.arm.kinematics.rot_z", "jerimun.arm.kinematics.trans",
               "jerimun.arm.kinematics.wrap180", "jerimun.arm.kinematics.BRANCHES",
               "jerimun.arm.kinematics.PAPER_LENGTHS", "jerimun.arm.model.Arm")
_OK_DUNDERS = {"__init__", "__repr__", "__str__", "__name__", "__doc__"}


def _resolve(path: str) -> Any:
    """The object ``path`` names in this process, or None (an instance's attribute, unknown)."""
    parts = path.split(".")
    obj: Any = None
    for i in range(len(parts), 0, -1):
        name = ".".join(parts[:i])
        if name in sys.modules or parts[0] in (_KIT, *SAFE_MODULES):
            try:
                obj = importlib.import_module(name)
            except Exception:
                continue
            for attr in parts[i:]:
                try:
                    obj = getattr(obj, attr)
                except Exception:
                    return None
            return obj
    return obj


class Key:
    """What a chain of names stands for: a module, an object, or (an instance's data) a path."""

    def __init__(self, path: str) -> None:
        self.path = path
        base, _, rest = path.partition("()")
        obj = None
        if not rest:
            obj = _resolve(path)
        elif rest.startswith("."):  # an instance's attribute: its class's, when it has one
            cls = _resolve(base)
            attr = rest[1:].split(".")
            if isinstance(cls, type) and len(attr) == 1 and attr[0] in dir(cls):
                obj = getattr(cls, attr[0], None)
        self.obj = obj
        if isinstance(obj, types.ModuleType):
            self.token: tuple[str, Any] = ("module", obj.__name__)
            self.shown = public_name(obj.__name__)
        elif obj is not None and not isinstance(obj, (int, float, str, bool, tuple)):
            self.token = ("object", id(obj))
            module = getattr(obj, "__module__", None)
            qual = getattr(obj, "__qualname__", None)
            self.shown = f"{public_name(module)}.{qual}" if isinstance(module, str) and isinstance(
                qual, str) and not module.startswith("numpy") else path.replace("()", "")
        else:
            self.token = ("path", path)
            self.shown = path.replace("()", "")

    @property
    def kit(self) -> bool:
        return self.path.split(".")[0] == _KIT

    @property
    def is_class(self) -> bool:
        return isinstance(self.obj, type)


def _import_env(source: str) -> dict[str, str]:
    env: dict[str, str] = {}
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return env
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                env[a.asname or a.name.split(".")[0]] = a.name if a.asname else a.name.split(
                    ".")[0]
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            for a in node.names:
                if a.name != "*":
                    env[a.asname or a.name] = f"{node.module}.{a.name}"
    return env


class _Walker:
    """Every chain of names an answer uses, resolved against the lab's and its own bindings."""

    def __init__(self, env: dict[str, str]) -> None:
        self.env = dict(env)
        self.uses: list[tuple[int, Key, bool]] = []  # (line, key, used as a bare value)
        self.problems: list[tuple[int, str]] = []

    def chain(self, node: ast.AST) -> str | None:
        if isinstance(node, ast.Name):
            return self.env.get(node.id)
        if isinstance(node, ast.Attribute):
            base = self.chain(node.value)
            return None if base is None else f"{base}.{node.attr}"
        if isinstance(node, ast.Call):
            base = self.chain(node.func)
            if base is not None and "()" not in base and Key(base).is_class:
                return base + "()"
            if (isinstance(node.func, ast.Name) and node.func.id == "getattr"
                    and len(node.args) >= 2):
                target = self.chain(node.args[0])
                name = node.args[1]
                if target is not None and isinstance(name, ast.Constant) and isinstance(
                        name.value, str):
                    return f"{target}.{name.value}"
        return None

    def walk(self, tree: ast.AST) -> None:
        parents: dict[int, ast.AST] = {}
        for node in ast.walk(tree):
            for child in ast.iter_child_nodes(node):
                parents[id(child)] = node
        for node in ast.walk(tree):  # aliases first: ``k = kin`` makes k.fk kin.fk
            if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(
                    node.targets[0], ast.Name):
                path = self.chain(node.value)
                if path is not None:
                    self.env[node.targets[0].id] = path
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and any(a.name == "*" for a in node.names):
                self.problems.append((node.lineno, f"imports * from {node.module}"))
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and (
                    node.func.id == "getattr"):
                name = node.args[1] if len(node.args) >= 2 else None
                if not (isinstance(name, ast.Constant) and isinstance(name.value, str)):
                    self.problems.append((node.lineno, "uses getattr with a computed name"))
                elif name.value.startswith("_") and name.value not in _OK_DUNDERS:
                    self.problems.append((node.lineno, f"uses the private name {name.value}"))
            if not isinstance(node, (ast.Name, ast.Attribute, ast.Call)):
                continue
            if isinstance(node, (ast.Name, ast.Attribute)) and not isinstance(
                    getattr(node, "ctx", None), ast.Load):
                continue
            parent = parents.get(id(node))
            if isinstance(parent, ast.Attribute) and parent.value is node:
                continue  # not the whole chain
            if (isinstance(parent, ast.Call) and isinstance(parent.func, ast.Name)
                    and parent.func.id == "getattr" and parent.args and parent.args[0] is node):
                continue  # getattr(k, "fk"): the chain k.fk, seen at the call
            if isinstance(node, ast.Call) and not (isinstance(node.func, ast.Name)
                                                   and node.func.id == "getattr"):
                continue  # a call's function is its own chain
            path = self.chain(node)
            if path is None:
                continue
            if any(p.startswith("_") and p not in _OK_DUNDERS
                   for p in path.replace("()", "").split(".")[1:]):
                shown = path.replace("()", "")
                self.problems.append((node.lineno, f"uses the private name {shown}"))
                continue
            self.uses.append((node.lineno, Key(path), isinstance(node, ast.Name)))


class Rules:
    """What one answer cell may use."""

    def __init__(self, ctx: Context, allowed: set[tuple[str, Any]], allowed_paths: set[str],
                 forbidden: set[tuple[str, Any]], modules: set[str]) -> None:
        self.ctx, self.allowed, self.allowed_paths = ctx, allowed, allowed_paths
        self.forbidden, self.modules = forbidden, modules

    def findings(self, source: str) -> list[str]:
        """``"line N: what"`` for each use the exercise does not allow."""
        try:
            tree = ast.parse(source)
        except SyntaxError:
            return []
        out: list[tuple[int, str]] = []
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                names = [a.name for a in node.names] if isinstance(node, ast.Import) else [
                    node.module or ""]
                for name in names:
                    top = name.split(".")[0]
                    if node.__class__ is ast.ImportFrom and node.level:
                        continue  # the old scan names relative imports
                    if top != _KIT and top not in SAFE_MODULES and top not in self.modules:
                        out.append((node.lineno, f"imports {name}, which this exercise does "
                                                 "not allow"))
        walker = _Walker({**self.ctx.env, **_import_env(source)})
        walker.walk(tree)
        out += walker.problems
        for line, key, bare in walker.uses:
            if key.token in self.forbidden:
                out.append((line, f"uses {key.shown}, which this exercise does not allow "
                                  "(write it yourself): its check forbids it"))
            elif key.kit and key.token not in self.allowed and not (
                    key.token[0] == "path" and key.path in self.allowed_paths) and not (
                    bare and key.token[0] == "path"):
                what = "the module" if key.token[0] == "module" else ""
                out.append((line, f"uses {what + ' ' if what else ''}{key.shown}, which this "
                                  "exercise does not allow (write it yourself)"))
        for line, name in self._helpers(tree):
            out.append((line, f"uses the lab's own helper {name}, which this exercise does "
                              "not allow (write it yourself)"))
        owners = []  # (first line, last line, the name a top-level statement defines)
        for stmt in getattr(tree, "body", []):
            name = None
            if isinstance(stmt, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                name = stmt.name
            elif isinstance(stmt, ast.Assign) and isinstance(stmt.targets[0], ast.Name):
                name = stmt.targets[0].id
            if name is not None:
                owners.append((stmt.lineno, getattr(stmt, "end_lineno", stmt.lineno), name))

        def who(line: int) -> str:
            return next((f"{name} " for a, b, name in owners if a <= line <= b), "")

        return [f"line {n}: {who(n)}{w}" for n, w in sorted(set(out))]

    def _helpers(self, tree: ast.AST) -> list[tuple[int, str]]:
        own = {n.name for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef,
                                                                   ast.AsyncFunctionDef))}
        return [(n.lineno, n.id) for n in ast.walk(tree)
                if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)
                and n.id in self.ctx.helpers and n.id not in own
                and ("helper", n.id) not in self.allowed]


class Context:
    """A lab's given cells: the names they bind to the kit, and the helpers they define."""

    def __init__(self, given: list[str]) -> None:
        self.env: dict[str, str] = {}
        self.helpers: set[str] = set()
        self.modules: set[str] = set()
        for source in given:
            env = _import_env(source)
            self.modules |= {p.split(".")[0] for p in env.values()}
            self.env.update(env)
            try:
                tree = ast.parse(source)
            except SyntaxError:
                continue
            walker = _Walker(self.env)
            for node in tree.body:
                if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(
                        node.targets[0], ast.Name):
                    path = walker.chain(node.value)
                    if path is not None:
                        self.env[node.targets[0].id] = path
                elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    self.helpers.add(node.name)
                    self.env.pop(node.name, None)

    def keys(self, source: str) -> tuple[set[tuple[str, Any]], set[str], set[str]]:
        """The objects, data paths and helpers ``source`` uses (what a solution allows)."""
        try:
            tree = ast.parse(source)
        except SyntaxError:
            return set(), set(), set()
        walker = _Walker({**self.env, **_import_env(source)})
        walker.walk(tree)
        tokens = {key.token for _, key, _ in walker.uses}
        paths = set()
        for _, key, _ in walker.uses:
            parts = key.path.split(".")
            paths |= {".".join(parts[:i]) for i in range(1, len(parts) + 1)}
        helpers = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)
                   and n.id in self.helpers}
        return tokens, paths, helpers

    def rules(self, solution: str, forbid: Iterable[str] = (), allow: Iterable[str] = (),
              lab_solutions: Iterable[str] = ()) -> Rules:
        """The rules of one answer cell: what ``solution`` (its instructor's answer) and the
        lab's other answers (``lab_solutions``) use of the kit, :data:`KIT_HELPERS` and
        ``allow`` are allowed; what ``forbid`` names (source text, as in a check's
        ``forbid=``) never is."""
        tokens, paths, helpers = self.keys(solution)
        for other in lab_solutions:
            more, more_paths, _ = self.keys(other)
            tokens |= more
            paths |= more_paths
        tokens |= {Key(p).token for p in KIT_HELPERS}
        for path in allow:
            key = Key(path)
            tokens.add(key.token)
            paths.add(path)
            helpers.add(path)
        tokens |= {("helper", h) for h in helpers}
        forbidden = set()
        for expr in forbid:
            try:
                node = ast.parse(expr, mode="eval").body
            except SyntaxError:
                continue
            path = _Walker(self.env).chain(node)
            if path is not None:
                forbidden.add(Key(path).token)
        modules = self.modules | {p.split(".")[0] for p in _import_env(solution).values()}
        return Rules(self, tokens, paths, forbidden, modules)


def forbid_of(check_source: str) -> dict[str, list[str]]:
    """What a check cell's ``forbid={...}`` names, per answer name, as source text.

    >>> forbid_of("with check('x', forbid={'f': (np.linalg.inv, kin.fk), 'g': arm.check}):\\n"
    ...           "    pass")
    {'f': ['np.linalg.inv', 'kin.fk'], 'g': ['arm.check']}
    """
    found: dict[str, list[str]] = {}
    try:
        tree = ast.parse(check_source)
    except SyntaxError:
        return found
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        for kw in node.keywords:
            if kw.arg != "forbid" or not isinstance(kw.value, ast.Dict):
                continue
            for k, v in zip(kw.value.keys, kw.value.values, strict=True):
                if not isinstance(k, ast.Constant) or not isinstance(k.value, str):
                    continue
                items = v.elts if isinstance(v, (ast.Tuple, ast.List)) else [v]
                found.setdefault(k.value, []).extend(ast.unparse(i) for i in items)
    return found
