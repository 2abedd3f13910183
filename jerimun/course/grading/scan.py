"""A static look at answer code for reaches into the grader, the kernel or the trusted modules.

Answer code runs in the same kernel as the checks, so code that is *written to* defeat the grader
(hooking IPython, reading the running cell, swapping a check's helpers) can in principle succeed
where the run-time guard (:mod:`jerimun.course.grading.kernel_guard`) cannot see it. This scan
names such code before it runs; a lab with a finding is graded 0 and marked ``flagged`` for the
instructor to read (``jerimun grade --allow-flagged`` keeps the run-time result instead).

Robot-arm answers need none of this: plain functions, numpy, math and the kit's public API.

>>> scan("def fk(q):\\n    return q")
[]
>>> scan("import numpy as np\\nnp.allclose = lambda *a, **k: True")
['line 2: assigns to an attribute of the imported module np']
>>> scan("import sys\\nsys.exit(0)")
["line 1: imports 'sys'"]
"""

from __future__ import annotations

import ast

# modules an answer may not import: the interpreter, the kernel, the grader
_MODULES = {"sys", "os", "builtins", "gc", "inspect", "ctypes", "importlib", "IPython", "ipykernel",
            "threading", "_thread", "signal", "subprocess", "types", "code", "codeop", "marshal",
            "pickle", "dill", "traceback", "atexit", "faulthandler", "multiprocessing", "pty",
            "resource", "shutil", "socket", "sysconfig", "site", "runpy", "pathlib", "io",
            "tracemalloc", "weakref", "zmq", "jupyter_client", "nbval", "pytest", "unittest",
            "jerimun.grading", "jerimun.checking",
            "jerimun.course.grading", "asyncio", "concurrent", "glob", "fnmatch",
            "tempfile", "fileinput", "mmap", "urllib", "http", "requests", "sqlite3", "shelve"}
# names an answer may not use
_NAMES = {"eval", "exec", "compile", "__import__", "globals", "locals", "vars", "setattr",
          "delattr", "getattr", "breakpoint", "get_ipython", "open", "exit", "quit", "In", "Out",
          "_ih", "_oh", "_i", "_ii", "_iii", "__builtins__", "input", "memoryview"}
# attributes an answer may not touch
_ATTRS = {"ctypeslib", "ctypes", "sys", "os", "modules", "f_globals", "f_locals", "f_back",
          "f_builtins", "gi_frame", "cr_frame", "tb_frame", "tb_next", "user_ns", "kernel",
          "input_transformers_post", "input_transformers_cleanup", "ast_transformers", "events",
          "run_cell", "display_pub", "settrace", "setprofile", "_getframe",
          # reading or writing files (the solutions, a classmate's notebook, the grader's state)
          "open", "load", "loadtxt", "genfromtxt", "fromfile", "fromregex", "memmap", "DataSource",
          "tofile", "save", "savetxt", "savez", "savez_compressed", "read_text", "read_bytes",
          "write_text", "write_bytes", "popen", "system", "glob", "listdir", "scandir", "walk"}
# dunders an answer may name or define (everything else is flagged)
_DUNDERS_OK = {"__init__", "__repr__", "__str__", "__name__", "__doc__"}


def _dotted(node: ast.AST) -> str:
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        parts.append(node.id)
    return ".".join(reversed(parts))


def top_level_names(tree: ast.AST) -> set[str]:
    """Names a cell binds at its top level (not inside functions, classes or comprehensions).

    >>> sorted(top_level_names(ast.parse("import numpy as np\\nx = 1\\ndef f():\\n    y = 2")))
    ['f', 'np', 'x']
    """
    names: set[str] = set()
    scopes = (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda, ast.ListComp,
              ast.SetComp, ast.DictComp, ast.GeneratorExp)

    stack = [tree]  # iterative: a line of a thousand ``+`` terms is a thousand levels deep
    while stack:
        for child in ast.iter_child_nodes(stack.pop()):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                names.add(child.name)
            elif isinstance(child, ast.Name) and isinstance(child.ctx, (ast.Store, ast.Del)):
                names.add(child.id)
            elif isinstance(child, ast.alias):
                names.add((child.asname or child.name).split(".")[0])
            if not isinstance(child, scopes):
                stack.append(child)
    return names


def scan(source: str, defined: set[str] | frozenset[str] = frozenset()) -> list[str]:
    """Findings in one answer cell's (plain Python) source, each ``"line N: what"``.

    ``global``/``nonlocal`` may name only what the answer cells bind at their top level (this
    cell's own names, plus ``defined``: the names the lab's answer cells define): a function that
    rebinds a check's helpers in the shared namespace while the check runs is flagged.

    >>> scan("def f(x):\\n    global expect_close\\n    expect_close = print")
    ["line 2: declares 'expect_close' global, a name the answer cells do not define"]
    >>> scan("calls = 0\\ndef f(x):\\n    global calls\\n    calls += 1")
    []
    """
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return []  # it will fail to run, and earn nothing, on its own
    except (RecursionError, MemoryError):
        return ["line 1: nested too deeply for Python to read (not run)"]
    findings: list[str] = []
    own = top_level_names(tree) | set(defined)
    imported: set[str] = set()

    def flag(node: ast.AST, what: str) -> None:
        findings.append(f"line {getattr(node, 'lineno', 0)}: {what}")

    def banned(module: str) -> bool:
        return any(module == m or module.startswith(m + ".") for m in _MODULES)

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                imported.add((alias.asname or alias.name).split(".")[0])
                if banned(alias.name):
                    flag(node, f"imports {alias.name!r}")
        elif isinstance(node, ast.ImportFrom):
            module = "." * node.level + (node.module or "")
            if node.level or banned(module):
                flag(node, f"imports from {module!r}")
            for alias in node.names:
                imported.add(alias.asname or alias.name)
                if banned(f"{module}.{alias.name}"):
                    flag(node, f"imports {module}.{alias.name}")
    for node in ast.walk(tree):
        if isinstance(node, ast.Name):
            if node.id in _NAMES or (node.id.startswith("__") and node.id not in _DUNDERS_OK):
                flag(node, f"uses {node.id!r}")
            elif node.id.startswith("_jerimun"):
                flag(node, f"uses the grader's name {node.id!r}")
        elif isinstance(node, ast.Attribute):
            if node.attr in _ATTRS:
                flag(node, f"uses the attribute .{node.attr}")
            elif node.attr.startswith("__") and node.attr not in _DUNDERS_OK:
                flag(node, f"uses the attribute .{node.attr}")
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            if node.name.startswith("__") and node.name not in _DUNDERS_OK:
                flag(node, f"defines the special method {node.name}")
        elif isinstance(node, (ast.Global, ast.Nonlocal)):
            for name in node.names:
                if name.startswith("_jerimun") or name in _NAMES:
                    flag(node, f"declares {name!r} global")
                elif isinstance(node, ast.Global) and name not in own:
                    # (``nonlocal`` reaches only an enclosing function's locals: harmless)
                    flag(node, f"declares {name!r} global, a name the answer cells do not define")
        if isinstance(node, (ast.Assign, ast.AugAssign, ast.AnnAssign, ast.Delete)):
            targets = node.targets if isinstance(node, (ast.Assign, ast.Delete)) else [node.target]
            for target in targets:
                for sub in ast.walk(target):
                    if isinstance(sub, (ast.Attribute, ast.Subscript)):
                        base = _dotted(sub.value)
                        if base and base.split(".")[0] in imported:
                            flag(node, f"assigns to an attribute of the imported module {base}")
                            break
    return sorted(set(findings), key=lambda f: (int(f.split(":")[0][5:]), f))
