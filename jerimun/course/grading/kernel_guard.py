"""Runs inside the grading kernel: trusted state for the instructor's cells, and pass certificates.

The grader writes every code cell of a spliced notebook as one call into this module:

- the first cell, :func:`install`, imports the modules the instructor's cells use (numpy,
  ``jerimun``, ``jerimun.checking`` and its implementation ``jerimun.grading.checks``, ...)
  *before any answer code runs* and snapshots them: the
  entries of ``sys.modules``, every module's namespace, the code, defaults and attributes of every
  function and class they define, ``builtins``, the ``sys`` hooks and numpy's error state;
- :func:`run_given` runs an instructor cell on restored state, then snapshots the names it bound;
- :func:`run_answer` runs a student's answer with its output captured and capped;
- :func:`run_check` restores the trusted state (repairing whatever answer code replaced), runs the
  instructor's check, verifies after each of its statements that the names it imported still
  hold what it imported (an answer's ``global`` cannot swap its helpers), afterwards that no
  trusted code was replaced *while* it ran, and only then prints ``JERIMUN-CHECK-PASSED
  <nonce>``. The nonce is fresh for every cell of every grading run and the grader's nbval run
  compares it with the reference output it stored itself, so a check passes only if the
  instructor's check cell ran to its end without raising.

Each call works on source text the grader embedded as a literal; nothing is read from the
student's notebook at run time. Repairs are written to ``_jerimun_guard.jsonl`` in the working
directory so the grader can name them in the feedback.

>>> check_names = bound_names("import numpy as np\\nx, y = 1, 2\\ndef f():\\n    global z\\n")
>>> sorted(check_names)
['f', 'np', 'x', 'y', 'z']
"""

from __future__ import annotations

import ast
import builtins
import copy
import json
import sys
import types
from collections.abc import Iterable
from fractions import Fraction
from importlib import import_module
from typing import Any

MARKER = "JERIMUN-CHECK-PASSED"
#: ``JERIMUN-CHECK-PARTIAL <nonce> <n>/<d>``: a partial check failed and earned n/d of its points
PARTIAL = "JERIMUN-CHECK-PARTIAL"
NOTES = "_jerimun_guard.jsonl"

_MISSING = object()
_IMMUTABLE_TYPE = 1 << 8  # Py_TPFLAGS_IMMUTABLETYPE
# modules whose namespaces change as a matter of course; they are imported but not frozen
_NOT_FROZEN = ("matplotlib", "mpl_toolkits", "IPython", "ipykernel", "ipywidgets", "ipympl",
               "traitlets", "zmq", "tornado", "jupyter_client", "comm", "PIL", "serial")
# the standard modules a check may lean on, frozen in every run
_STDLIB = ("math", "cmath", "operator", "functools", "itertools", "collections", "copy",
           "random", "statistics", "fractions", "decimal", "contextlib", "types", "json", "re",
           "traceback", "warnings", "numbers", "io", "textwrap", "string", "abc", "enum")
_SYS_HOOKS = ("stdout", "stderr", "stdin", "__stdout__", "__stderr__", "__stdin__",
              "displayhook", "excepthook", "breakpointhook", "unraisablehook", "modules")
_SYS_LISTS = ("path", "meta_path", "path_hooks")


class AnswerFailed(Exception):
    """The student's answer cell raised (or called ``sys.exit``, or printed too much)."""


class CheckFailed(Exception):
    """The instructor's check did not pass; the message says why (never its code)."""


class OutputLimitExceeded(RuntimeError):
    """A cell printed or displayed more than the grader allows."""


def bound_names(source: str) -> set[str]:
    """Names a cell binds at top level (assignments, imports, defs, ``global`` in functions)."""
    tree = ast.parse(source)
    names: set[str] = set()

    def visit(node: ast.AST, top: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.Global):
                names.update(child.names)
            if top:
                if isinstance(child, ast.Name) and isinstance(child.ctx, (ast.Store, ast.Del)):
                    names.add(child.id)
                elif isinstance(child, ast.alias):
                    names.add((child.asname or child.name).split(".")[0])
                elif isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                    names.add(child.name)
            nested = isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef,
                                        ast.Lambda, ast.ListComp, ast.SetComp, ast.DictComp,
                                        ast.GeneratorExp))
            if nested and top:
                # decorators, defaults and bases are evaluated at top level
                for part in ("decorator_list", "bases", "keywords"):
                    for sub in getattr(child, part, []):
                        visit(ast.Module(body=[ast.Expr(value=sub)], type_ignores=[]), True)
                visit(child, False)
            else:
                visit(child, top)

    visit(tree, True)
    return names


def loaded_names(source: str) -> set[str]:
    """Every name a cell reads, at any depth (function bodies included)."""
    return {n.id for n in ast.walk(ast.parse(source))
            if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)}


def imported_modules(source: str) -> list[tuple[str, tuple[str, ...]]]:
    """``(module, names)`` per import: ``from a.b import c`` gives ``("a.b", ("c",))``."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found.extend((a.name, ()) for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            found.append((node.module, tuple(a.name for a in node.names if a.name != "*")))
    return found


def import_bindings(source: str) -> list[tuple[str, str, str | None]]:
    """``(name, module, attribute)`` per name a cell binds by import outside its functions.

    >>> import_bindings("import a.b\\nimport a.b as c\\nfrom m import f, g as h")
    [('a', 'a', None), ('c', 'a.b', None), ('f', 'm', 'f'), ('h', 'm', 'g')]
    """
    found: list[tuple[str, str, str | None]] = []
    scopes = (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda)

    def visit(node: ast.AST) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.Import):
                for a in child.names:
                    found.append((a.asname, a.name, None) if a.asname
                                 else (a.name.split(".")[0], a.name.split(".")[0], None))
            elif isinstance(child, ast.ImportFrom) and child.module and not child.level:
                found.extend((a.asname or a.name, child.module, a.name)
                             for a in child.names if a.name != "*")
            elif not isinstance(child, scopes):
                visit(child)

    visit(ast.parse(source))
    return found


# ---------------------------------------------------------------------------------------------
# snapshots of trusted objects

class _Frozen:
    """One value as the instructor left it; :meth:`thaw` gives it back, mutations undone."""

    def __init__(self, value: Any) -> None:
        self.value = value
        self.kind = "ref"
        self.data: Any = None
        try:
            if isinstance(value, types.ModuleType):
                pass
            elif isinstance(value, types.FunctionType):
                self.kind, self.data = "function", _function_state(value)
            elif isinstance(value, type):
                self.kind, self.data = "class", _class_state(value)
            elif type(value).__module__ == "numpy" and hasattr(value, "copy"):
                self.kind, self.data = "copy", value.copy()
            elif isinstance(value, (list, dict, set, bytearray)):
                self.kind, self.data = "deep", copy.deepcopy(value)
            elif (hasattr(value, "__dict__") and not isinstance(value, type)
                  and _ours(type(value).__module__ or "")):
                self.kind, self.data = "attrs", dict(vars(value))
        except Exception:  # an object that cannot be copied is kept by reference
            self.kind = "ref"

    def thaw(self) -> Any:
        if self.kind == "copy":
            return self.data.copy()
        if self.kind == "deep":
            return copy.deepcopy(self.data)
        if self.kind == "function":
            _set_function_state(self.value, self.data)
        elif self.kind == "class":
            _set_class_state(self.value, self.data)
        elif self.kind == "attrs":
            d = vars(self.value)
            if d != self.data:
                d.clear()
                d.update(self.data)
        return self.value

    def is_code(self) -> bool:
        return self.kind in ("function", "class") or isinstance(
            self.value, (types.ModuleType, types.BuiltinFunctionType, types.MethodType))


def _ours(module: str) -> bool:
    return module == "__main__" or module.split(".")[0] in ("jerimun", "numpy")


def _function_state(f: types.FunctionType) -> tuple:
    return (f.__code__, f.__defaults__, f.__kwdefaults__, dict(f.__dict__))


def _set_function_state(f: types.FunctionType, state: tuple) -> bool:
    code, defaults, kwdefaults, attrs = state
    changed = False
    if f.__code__ is not code:
        f.__code__, changed = code, True
    if f.__defaults__ is not defaults:
        f.__defaults__, changed = defaults, True
    if f.__kwdefaults__ is not kwdefaults:
        f.__kwdefaults__, changed = kwdefaults, True
    if f.__dict__ != attrs:
        f.__dict__.clear()
        f.__dict__.update(attrs)
        changed = True
    return changed


def _class_state(cls: type) -> dict[str, Any] | None:
    if cls.__flags__ & _IMMUTABLE_TYPE:
        return None
    return dict(vars(cls))


_CLASS_SKIP = ("__dict__", "__weakref__")


def _set_class_state(cls: type, state: dict[str, Any] | None) -> list[str]:
    if state is None:
        return []
    changed = []
    current = vars(cls)
    for key, value in state.items():
        if key in _CLASS_SKIP:
            continue
        if current.get(key, _MISSING) is not value:
            try:
                setattr(cls, key, value)
                changed.append(key)
            except (AttributeError, TypeError):
                pass
    for key in [k for k in current if k not in state]:
        try:
            delattr(cls, key)
            changed.append(key)
        except (AttributeError, TypeError):
            pass
    return changed


def _differs(current: Any, saved: Any) -> bool:
    if current is saved:
        return False
    # a bound method is a new object on every attribute access
    return not (isinstance(current, types.MethodType) and isinstance(saved, types.MethodType)
                and current.__self__ is saved.__self__ and current.__func__ is saved.__func__)


def _is_code(value: Any) -> bool:
    return isinstance(value, (types.FunctionType, types.BuiltinFunctionType, types.MethodType,
                              types.ModuleType, type)) or callable(value)


class _Guard:
    """The snapshot taken by :func:`install`, and the repairs made from it."""

    def __init__(self, config: dict[str, Any]) -> None:
        shell = _shell()
        main = sys.modules["__main__"].__dict__
        self.ns: dict[str, Any] = shell.user_ns if shell is not None else main
        self.shell = shell
        self.limit = int(config.get("output_limit", 1_000_000))
        self.answer_names = set(config.get("answer_names", ()))
        self.protected: dict[str, _Frozen] = {}
        self.builtin_names = set(config.get("builtin_guard", ()))
        self.initial_guard = set(config.get("initial_guard", ()))
        for module, names in config.get("imports", ()):
            _try_import(module, names)
        import numpy  # noqa: F401  (checks compare numbers with it; frozen below)

        prefixes = {"jerimun", "numpy", *(_STDLIB)}
        prefixes.update(m.split(".")[0] for m, _ in config.get("imports", ()))
        prefixes.difference_update(_NOT_FROZEN)
        prefixes.difference_update(("sys", "builtins", "__main__"))
        # the modules the kit's functions import on first use, imported now, before any answer
        # runs, so they are frozen too; ``self.imports[m]``: every module m's code imports
        self.imports = _import_closure(prefixes)
        self.modules = {name: mod for name, mod in sorted(sys.modules.items())
                        if isinstance(mod, types.ModuleType) and name.split(".")[0] in prefixes}
        self.modules["builtins"] = builtins
        self.dicts = {name: dict(vars(mod)) for name, mod in self.modules.items()}
        self.module_ids = {id(mod) for mod in self.modules.values()}
        self.functions: dict[int, tuple[types.FunctionType, tuple]] = {}
        self.classes: dict[int, tuple[type, dict[str, Any] | None]] = {}
        for mod in self.modules.values():
            for value in list(vars(mod).values()):
                self._freeze_code(value, prefixes)
        # module-level data of the kit itself (tables, geometry): contents restored in place
        self.data: list[tuple[Any, Any]] = []
        for name, mod in self.modules.items():
            if name.split(".")[0] != "jerimun":
                continue
            for key, value in vars(mod).items():
                if key.startswith("__"):  # __builtins__ is a dict too
                    continue
                if isinstance(value, (list, dict, set, numpy.ndarray)):
                    try:
                        self.data.append((value, copy.deepcopy(value)))
                    except Exception:
                        pass
        self.sys_hooks = {k: getattr(sys, k, _MISSING) for k in _SYS_HOOKS}
        self.sys_lists = {k: list(getattr(sys, k)) for k in _SYS_LISTS}
        self.recursion = sys.getrecursionlimit()
        self.np_err = numpy.geterr()
        self.np_print = numpy.get_printoptions()
        self.initial = {k: _Frozen(self.ns[k]) for k in self.initial_guard if k in self.ns}
        self.stdout = sys.stdout
        self.display_pub = getattr(shell, "display_pub", None)

    def _freeze_code(self, value: Any, prefixes: set[str], depth: int = 0) -> None:
        if isinstance(value, types.FunctionType):
            if id(value) not in self.functions:
                self.functions[id(value)] = (value, _function_state(value))
                wrapped = getattr(value, "__wrapped__", None)
                if depth < 2 and isinstance(wrapped, types.FunctionType):
                    self._freeze_code(wrapped, prefixes, depth + 1)
        elif isinstance(value, type):
            module = getattr(value, "__module__", "") or ""
            if module.split(".")[0] in prefixes and id(value) not in self.classes:
                state = _class_state(value)
                self.classes[id(value)] = (value, state)
                for member in (state or {}).values():
                    inner = getattr(member, "__func__", member)  # staticmethod/classmethod
                    if isinstance(inner, types.FunctionType):
                        self._freeze_code(inner, prefixes, depth + 1)
                    elif isinstance(member, property):
                        for accessor in (member.fget, member.fset, member.fdel):
                            if isinstance(accessor, types.FunctionType):
                                self._freeze_code(accessor, prefixes, depth + 1)
        else:
            impl = getattr(value, "_implementation", None)  # numpy's array-function dispatchers
            if depth < 2 and isinstance(impl, types.FunctionType):
                self._freeze_code(impl, prefixes, depth + 1)

    def _own_state(self, module: str, saved: Any, now: Any) -> bool:
        """Is ``module.<name>: saved -> now`` the kit's own lazy state, not a forgery?

        A name that was unset (``None`` or absent) and now holds trusted code, a frozen module,
        function or class, that ``module``'s own source imports (``global _X; from . import x;
        _X = x``, a cache of an imported helper) is what the kit's code does on first use: it
        cannot forge a result, since that code is itself frozen and restored. Anything else (a
        name that held a value, a new value the answer built, trusted code ``module`` never
        imports) is restored, and reported when it is code.
        """
        if not (saved is None or saved is _MISSING):
            return False
        if isinstance(now, types.ModuleType):
            origin = now.__name__ if id(now) in self.module_ids else None
        elif isinstance(now, types.FunctionType):
            origin = now.__module__ if id(now) in self.functions else None
        elif isinstance(now, type):
            origin = now.__module__ if id(now) in self.classes else None
        else:
            return False
        return origin is not None and (origin == module or origin in self.imports.get(module, ()))

    # -- restoring ---------------------------------------------------------------------------

    def restore(self) -> list[str]:
        """Put every trusted object back as it was; return what had to be repaired (code only)."""
        repairs: list[str] = []
        if sys.gettrace() is not None:
            sys.settrace(None)
            repairs.append("sys.settrace hook")
        if sys.getprofile() is not None:
            sys.setprofile(None)
            repairs.append("sys.setprofile hook")
        for key, value in self.sys_hooks.items():
            if value is not _MISSING and _differs(getattr(sys, key, _MISSING), value):
                setattr(sys, key, value)
                repairs.append(f"sys.{key}")
        for key, saved in self.sys_lists.items():
            current = getattr(sys, key)
            if current != saved:
                current[:] = saved
                repairs.append(f"sys.{key}")
        if sys.getrecursionlimit() != self.recursion:
            sys.setrecursionlimit(self.recursion)
        modules = self.sys_hooks["modules"]
        for name, mod in self.modules.items():
            if modules.get(name) is not mod:
                modules[name] = mod
                repairs.append(f"sys.modules[{name!r}]")
        for name, mod in self.modules.items():
            saved = self.dicts[name]
            current = vars(mod)
            for key, value in saved.items():
                now = current.get(key, _MISSING)
                if _differs(now, value):
                    if self._own_state(name, value, now):
                        saved[key] = now  # the kit filled its own cache: the new baseline
                        continue
                    current[key] = value
                    if _is_code(value) or _is_code(now):
                        repairs.append(f"{name}.{key}")
            if len(current) != len(saved) or any(k not in saved for k in current):
                for key in [k for k in current if k not in saved]:
                    value = current[key]
                    submodule = (isinstance(value, types.ModuleType)
                                 and modules.get(f"{name}.{key}") is value)
                    if self._own_state(name, _MISSING, value):
                        saved[key] = value
                    elif not submodule:
                        del current[key]
                        if name == "builtins":
                            repairs.append(f"builtins.{key}")
        for func, state in self.functions.values():
            if _set_function_state(func, state):
                repairs.append(f"{func.__module__}.{func.__qualname__} (its code)")
        for cls, state in self.classes.values():
            for key in _set_class_state(cls, state):
                repairs.append(f"{cls.__module__}.{cls.__qualname__}.{key}")
        import numpy
        for value, saved in self.data:
            try:
                if isinstance(value, numpy.ndarray):
                    if value.shape == saved.shape and not numpy.array_equal(value, saved,
                                                                            equal_nan=True):
                        value[...] = saved
                elif value != saved:
                    value.clear()
                    if isinstance(value, list):
                        value.extend(copy.deepcopy(saved))
                    else:
                        value.update(copy.deepcopy(saved))
            except Exception:
                pass
        if numpy.geterr() != self.np_err:
            numpy.seterr(**self.np_err)
        if numpy.get_printoptions() != self.np_print:
            numpy.set_printoptions(**self.np_print)
        if self.shell is not None and self.display_pub is not None:
            if self.shell.display_pub is not self.display_pub:
                self.shell.display_pub = self.display_pub
                repairs.append("the kernel's display publisher")
        ns = self.ns
        if ns.get("__builtins__", _MISSING) is not builtins:
            ns["__builtins__"] = builtins
            repairs.append("__builtins__")
        for name, frozen in self.protected.items():
            now = ns.get(name, _MISSING)
            value = frozen.thaw()
            if now is not value and (frozen.is_code() or _is_code(now)):
                repairs.append(name)
            ns[name] = value
        for name, frozen in self.initial.items():
            if name not in self.protected and ns.get(name, _MISSING) is not frozen.value:
                ns[name] = frozen.value
                repairs.append(name)
        for name in self.builtin_names:
            if name in ns and name not in self.protected and name not in self.initial:
                del ns[name]
                repairs.append(f"{name} (hid the builtin)")
        return repairs

    def remember(self, names: Iterable[str]) -> None:
        """Freeze the values an instructor cell just bound (answer names are the student's)."""
        for name in names:
            if name in self.answer_names or name not in self.ns:
                continue
            self.protected[name] = _Frozen(self.ns[name])

    def rebound(self, source: str) -> list[str]:
        """Names the check ``source`` imported that no longer hold what they imported.

        Called after :meth:`restore`, so the trusted modules hold their own objects again.
        """
        bad = []
        for name, module, attr in import_bindings(source):
            mod = sys.modules.get(module)
            if mod is None:
                continue
            expected: Any = mod
            if attr is not None:
                expected = self.dicts.get(module, {}).get(attr, _MISSING)
                if expected is _MISSING:
                    expected = getattr(mod, attr, _MISSING)
                if expected is _MISSING:
                    continue
            if self.ns.get(name, _MISSING) is not expected:
                bad.append(name)
        return bad

    def note_running(self, cell_id: str, exc: BaseException) -> None:
        """Record the notebook function that was running when a cell was interrupted."""
        running = running_function(exc)
        if not running:
            return
        try:
            with open(NOTES, "a", encoding="utf-8") as fh:
                fh.write(json.dumps({"cell": cell_id, "when": "timeout", "running": running})
                         + "\n")
        except OSError:
            pass

    def note(self, cell_id: str, repairs: list[str], when: str) -> None:
        if not repairs:
            return
        try:
            with open(NOTES, "a", encoding="utf-8") as fh:
                fh.write(json.dumps({"cell": cell_id, "when": when, "repairs": repairs}) + "\n")
        except OSError:
            pass


def running_function(exc: BaseException) -> str:
    """The innermost function of the notebook's own cells in ``exc``'s traceback, and where.

    >>> def f():
    ...     raise KeyboardInterrupt
    >>> code = compile("def spin(n):\\n    f()\\nspin(1)", "<cell lab9-spin>", "exec")
    >>> try:
    ...     exec(code, {"f": f})
    ... except KeyboardInterrupt as exc:
    ...     print(running_function(exc))
    spin (cell lab9-spin, line 2)
    """
    tb, found = exc.__traceback__, ""
    while tb is not None:
        code = tb.tb_frame.f_code
        if code.co_filename.startswith("<cell ") and code.co_name != "<module>":
            cell = code.co_filename[len("<cell "):].rstrip(">")
            found = f"{code.co_name} (cell {cell}, line {tb.tb_lineno})"
        tb = tb.tb_next
    return found


def _certified_fraction(guard: _Guard, cell_id: str, exc: BaseException) -> Fraction | None:
    """The share of its points a failed partial check earned, or None.

    Believed only when ``exc`` is the kit's own ``CheckFailed``, raised by the kit's own
    ``check(..., partial=True)`` as it left a ``with`` written in this check cell: its traceback
    ends cell ``cell_id`` -> ``contextlib``'s ``__exit__`` -> ``check``. An answer that raises a
    ``CheckFailed`` with an ``earned`` of its own, or runs a partial check of its own, does not
    match (its own frames sit between the cell and ``check``).
    """
    import contextlib

    earned = getattr(exc, "earned", None)
    if not isinstance(earned, Fraction) or type(earned) is not Fraction or not 0 <= earned < 1:
        return None
    trusted = [guard.dicts.get(m, {}) for m in _CHECK_MODULES]
    classes = [d.get("CheckFailed") for d in trusted if d.get("CheckFailed") is not None]
    if type(exc) not in classes:
        return None
    codes = set()
    for d in trusted:
        wrapped = getattr(d.get("check"), "__wrapped__", None)
        if isinstance(wrapped, types.FunctionType):
            codes.add(wrapped.__code__)
    frames = []
    tb = exc.__traceback__
    while tb is not None:
        frames.append(tb.tb_frame.f_code)
        tb = tb.tb_next
    cell = [i for i, code in enumerate(frames) if code.co_filename == f"<cell {cell_id}>"]
    if not cell or len(frames) != cell[0] + 3:
        return None
    exit_code = contextlib._GeneratorContextManager.__exit__.__code__
    if frames[cell[0] + 1] is not exit_code or frames[cell[0] + 2] not in codes:
        return None
    return earned


# the modules whose ``check`` and ``CheckFailed`` a check cell uses
# (one module under its home and its two older names: jerimun/_moved.py)
_GRADER = ("jerimun.course.grading", "jerimun.grading")
_CHECK_MODULES = ("jerimun.course.grading.checks", "jerimun.grading.checks", "jerimun.checking")


def _shell() -> Any:
    ipython = sys.modules.get("IPython")
    if ipython is None:
        return None
    try:
        return ipython.get_ipython()
    except Exception:
        return None


def imports_of(source: str, package: str) -> set[str]:
    """Every module a module's source imports, at any depth, relative imports resolved.

    ``from p import x`` names both ``p`` and ``p.x`` (``x`` may be a submodule).

    >>> sorted(imports_of("import a.b\\ndef f():\\n    from . import c\\n    from .d import e",
    ...                   "k"))
    ['a.b', 'k', 'k.c', 'k.d', 'k.d.e']
    """
    found: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                if node.level > len(parts):
                    continue
                base = ".".join(parts[:len(parts) - node.level + 1] + ([base] if base else []))
            if base:
                found.add(base)
                found.update(f"{base}.{a.name}" for a in node.names if a.name != "*")
    return found


def _import_closure(prefixes: set[str]) -> dict[str, set[str]]:
    """Import what the kit's modules import inside functions; per kit module, what it imports.

    Only the kit's own package (``jerimun``) is read, and only modules under ``prefixes`` (the
    frozen ones) are imported, so a lazy import of matplotlib or pyserial stays lazy.
    """
    found: dict[str, set[str]] = {}
    pending = [name for name in list(sys.modules) if name.split(".")[0] == "jerimun"]
    while pending:
        name = pending.pop()
        mod = sys.modules.get(name)
        file = getattr(mod, "__file__", None)
        if name in found or not isinstance(file, str) or not file.endswith(".py"):
            continue
        package = mod.__name__ if hasattr(mod, "__path__") else mod.__name__.rpartition(".")[0]
        try:
            with open(file, encoding="utf-8") as fh:
                found[name] = imports_of(fh.read(), package)
        except (OSError, SyntaxError, ValueError):
            found[name] = set()
            continue
        for target in sorted(found[name]):
            top = target.split(".")[0]
            if top not in prefixes or target.startswith(_GRADER):
                continue
            if target not in sys.modules:
                try:
                    import_module(target)
                except Exception:  # ``from p import name``: name is no module
                    continue
            if top == "jerimun":
                pending.append(target)
    return found


def _try_import(module: str, names: Iterable[str]) -> None:
    try:
        mod = import_module(module)
    except Exception:
        return
    for name in names:
        try:
            getattr(mod, name)  # a lazy attribute (PEP 562) imports its module now
        except Exception:
            try:
                import_module(f"{module}.{name}")
            except Exception:
                pass


# ---------------------------------------------------------------------------------------------
# output capture

class _Sink:
    """A write-only text stream that keeps nothing and stops a cell that writes too much."""

    def __init__(self, guard: _Guard, counter: list[int]) -> None:
        self.guard, self.counter = guard, counter
        self.encoding = "utf-8"

    def write(self, text: Any) -> int:
        n = len(text) if isinstance(text, (str, bytes)) else 0
        self.counter[0] += n
        if self.counter[0] > self.guard.limit:
            raise OutputLimitExceeded(f"printed more than {self.guard.limit} characters")
        return n

    def writelines(self, lines: Iterable[Any]) -> None:
        for line in lines:
            self.write(line)

    def flush(self) -> None:
        pass

    def isatty(self) -> bool:
        return False

    def fileno(self) -> int:
        raise OSError("no file descriptor while grading")


class _Capture:
    """Swap stdout, stderr and the display publisher for sinks while a cell runs."""

    def __init__(self, guard: _Guard) -> None:
        self.guard = guard
        self.counter = [0]

    def __enter__(self) -> _Capture:
        self.saved = (sys.stdout, sys.stderr)
        sys.stdout = sys.stderr = _Sink(self.guard, self.counter)  # type: ignore[assignment]
        shell = self.guard.shell
        if shell is not None and self.guard.display_pub is not None:
            from IPython.core.displaypub import DisplayPublisher

            counter, guard = self.counter, self.guard

            class _Quiet(DisplayPublisher):
                def publish(self, data, metadata=None, *args, **kwargs):  # noqa: ANN001
                    counter[0] += sum(len(str(v)) for v in (data or {}).values())
                    if counter[0] > guard.limit:
                        raise OutputLimitExceeded(
                            f"displayed more than {guard.limit} characters")

                def clear_output(self, wait=False):  # noqa: ANN001
                    pass

            shell.display_pub = _Quiet(shell=shell)
        return self

    @property
    def exceeded(self) -> bool:
        return self.counter[0] > self.guard.limit

    def __exit__(self, *exc: Any) -> None:
        sys.stdout, sys.stderr = self.saved
        if self.guard.shell is not None and self.guard.display_pub is not None:
            self.guard.shell.display_pub = self.guard.display_pub


# ---------------------------------------------------------------------------------------------
# the cell entry points

_GUARD: _Guard | None = None


def install(config: dict[str, Any] | str) -> None:
    """Import and snapshot the trusted modules; the grader's first cell calls it (JSON config)."""
    global _GUARD
    guard = _Guard(json.loads(config) if isinstance(config, str) else config)
    _GUARD = guard
    if __name__ in guard.dicts:  # this module's own namespace, now holding the guard
        guard.dicts[__name__] = dict(globals())


def _guard() -> _Guard:
    if _GUARD is None:
        raise RuntimeError("the grader's guard was not installed (its first cell did not run)")
    return _GUARD


def _describe(exc: BaseException) -> str:
    text = str(exc).strip()
    if isinstance(exc, SystemExit):
        return f"called sys.exit({exc.code!r})"
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


_WATCH = "_jerimun_watch"


def watched_source(source: str) -> ast.Module:
    """``source`` with a call to the import watcher after every statement outside functions.

    After an import the call names what it bound (the watcher remembers those objects); after
    any other statement it checks that they are still there, so an answer's ``global`` that
    swaps a check's helper is caught at the next statement, before the fake is used again.

    >>> print(ast.unparse(watched_source("from m import f\\nwith f():\\n    x = f(1)")))
    from m import f
    _jerimun_watch(('f',))
    with f():
        x = f(1)
        _jerimun_watch(())
    _jerimun_watch(())
    """
    tree = ast.parse(source)
    assigned = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)
                and isinstance(n.ctx, (ast.Store, ast.Del))}
    scopes = (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda)

    def call(names: tuple[str, ...]) -> ast.stmt:
        return ast.Expr(ast.Call(ast.Name(_WATCH, ast.Load()),
                                 [ast.Constant(names)], []))

    def body(stmts: list[ast.stmt]) -> list[ast.stmt]:
        out: list[ast.stmt] = []
        for stmt in stmts:
            if not isinstance(stmt, scopes):
                for name in ("body", "orelse", "finalbody"):
                    inner = getattr(stmt, name, None)
                    if isinstance(inner, list) and inner and isinstance(inner[0], ast.stmt):
                        setattr(stmt, name, body(inner))
                for handler in getattr(stmt, "handlers", []) or []:
                    handler.body = body(handler.body)
                for case in getattr(stmt, "cases", []) or []:
                    case.body = body(case.body)
            out.append(stmt)
            names: tuple[str, ...] = ()
            if isinstance(stmt, (ast.Import, ast.ImportFrom)):
                names = tuple(n for n, _, _ in import_bindings(ast.unparse(stmt))
                              if n not in assigned)
            out.append(call(names))
        return out

    tree.body = body(tree.body)
    return ast.fix_missing_locations(tree)


class _Watcher:
    """The ``_jerimun_watch`` callable: remembers imported helpers, notices when they change."""

    def __init__(self, ns: dict[str, Any]) -> None:
        self.ns, self.held, self.swapped = ns, {}, []  # type: ignore[var-annotated]

    def __call__(self, names: tuple[str, ...]) -> None:
        for name in names:
            self.held[name] = self.ns.get(name, _MISSING)
        bad = [n for n, v in self.held.items()
               if self.ns.get(n, _MISSING) is not v and n not in self.swapped]
        if bad:
            self.swapped += bad
            raise CheckFailed("tampered: the answer rebound the check's own names while it ran: "
                              + ", ".join(sorted(bad)[:5]))


def _execute(guard: _Guard, cell_id: str, source: str,
             watcher: _Watcher | None = None) -> BaseException | None:
    """Run ``source`` in the notebook's namespace with output captured; the exception, if any."""
    try:
        code = compile(source if watcher is None else watched_source(source),
                       f"<cell {cell_id}>", "exec")
    except SyntaxError as exc:
        return exc
    if watcher is not None:
        guard.ns[_WATCH] = watcher
    try:
        with _Capture(guard) as cap:
            try:
                exec(code, guard.ns)
            except KeyboardInterrupt as exc:  # the cell timeout's interrupt: say what was running
                guard.note_running(cell_id, exc)
                raise
            except BaseException as exc:  # SystemExit included: a cell never ends the kernel
                return exc
            finally:
                if watcher is not None:
                    guard.ns.pop(_WATCH, None)
            if cap.exceeded:
                return OutputLimitExceeded(f"printed more than {guard.limit} characters")
    except OutputLimitExceeded as exc:  # raised by the sink while leaving the block
        return exc
    return None


def run_given(cell_id: str, source: str, binds: Iterable[str]) -> None:
    """An instructor cell: restore trusted state, run it, snapshot the names it bound."""
    guard = _guard()
    guard.note(cell_id, guard.restore(), "before")
    exc = _execute(guard, cell_id, source)
    guard.remember(binds)
    if exc is not None:
        raise CheckFailed(f"instructor cell {cell_id} failed: {_describe(exc)}") from None


def run_answer(cell_id: str, source: str) -> None:
    """A student's answer cell: run it with its output captured; report what it raised."""
    guard = _guard()
    exc = _execute(guard, cell_id, source)
    if exc is not None:
        raise AnswerFailed(_describe(exc)) from None


def run_check(cell_id: str, source: str, nonce: str, visible: str | None = None) -> None:
    """A graded check: on restored state, then certify it by printing the nonce (only if it passed).

    With hidden tests, ``visible`` (the check as the student sees it) runs first, so a failure
    there is reported in full and a failure of the whole check is marked ``[hidden test]``.
    """
    guard = _guard()
    parts = [(visible, ""), (source, "[hidden test] ")] if visible is not None else [(source, "")]
    for part, label in parts:
        before = guard.restore()
        guard.note(cell_id, before, "before")
        # the instructor's names this check reads: no answer may rebind them while it runs
        watched = (loaded_names(part) & set(guard.protected)) - bound_names(part)
        held = {name: guard.ns.get(name, _MISSING) for name in watched}
        watcher = _Watcher(guard.ns)  # and its own imports, checked after every statement
        exc = _execute(guard, cell_id, part, watcher)
        swapped = sorted({*watcher.swapped, *(name for name, value in held.items()
                                             if guard.ns.get(name, _MISSING) is not value)})
        during = guard.restore()
        guard.note(cell_id, during, "during")
        swapped += [name for name in guard.rebound(part) if name not in swapped]
        if swapped:  # e.g. an answer's ``global expect_close`` while the check called it
            raise CheckFailed(label + "tampered: the answer rebound the check's own names "
                              "while it ran: " + ", ".join(swapped[:5]))
        if during:  # named first: what the check raised may be the replacement's doing
            raise CheckFailed(label + "trusted code was replaced while the check ran: "
                              + ", ".join(during[:5]))
        if exc is not None:
            earned = _certified_fraction(guard, cell_id, exc)
            if earned is not None:  # a partial check's share, certified like a pass
                guard.stdout.write(f"{PARTIAL} {nonce} {earned}\n")
                guard.stdout.flush()
            title = getattr(exc, "title", None) if label else None
            if isinstance(title, str) and title.strip():  # the property the hidden check tests
                label += f"[property: {' '.join(title.split())[:80].replace(']', ')')}] "
            raise CheckFailed(label + _describe(exc)) from None
    guard.stdout.write(f"{MARKER} {nonce}\n")
    guard.stdout.flush()
