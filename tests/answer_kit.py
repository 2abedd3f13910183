"""Run one candidate answer against the check cells that follow its answer cell, in-process.

The solution notebook's code cells run in one namespace (matplotlib on Agg, no kernel): the cells
before the answer once (cached), then the candidate in place of the answer cell, the given cells
up to the answer's checks, and the checks. Used by the wrong-answer suite and the mutation score.
"""

from __future__ import annotations

import json
import os
from functools import cache
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ANSWERS = ROOT / "tests" / "answers"
LABS = {"lab1": "lab1-rotations.ipynb", "lab2": "lab2-chain.ipynb", "lab3": "lab3-ik.ipynb",
        "lab4": "lab4-round-trip.ipynb", "lab5": "lab5-safety.ipynb", "lab6": "lab6-driving.ipynb"}


@cache
def notebook_cells(name: str) -> tuple[tuple[str, str, str], ...]:
    """(id, role, code) of every code cell of the solution notebook ``name``, magics dropped."""
    nb = json.loads((ROOT / "solutions" / name).read_text(encoding="utf-8"))
    out = []
    for c in nb["cells"]:
        if c["cell_type"] != "code":
            continue
        meta = c["metadata"]["jerimun"]
        code = "\n".join(ln for ln in "".join(c["source"]).splitlines() if not ln.startswith("%"))
        out.append((meta["id"], meta["role"], code))
    return tuple(out)


def cells(lab: str) -> tuple[tuple[str, str, str], ...]:
    """(id, role, code) of every code cell of lab ``lab``'s solution (``lab1`` ...)."""
    return notebook_cells(LABS[lab])


def graded_answers(lab: str) -> list[str]:
    """The ids of the answer cells of ``lab`` that a check cell follows."""
    found, last = [], None
    for cid, role, _ in cells(lab):
        if role == "answer":
            last = cid
        elif role == "check" and last is not None and last not in found:
            found.append(last)
    return found


def checks_of(lab: str, answer_id: str) -> list[str]:
    """The check cells between answer ``answer_id`` and the next answer cell."""
    out, inside = [], False
    for cid, role, _ in cells(lab):
        if cid == answer_id:
            inside = True
        elif role == "answer":
            inside = False
        elif inside and role == "check":
            out.append(cid)
    return out


def solution_source(lab: str, answer_id: str) -> str:
    return next(code for cid, _, code in cells(lab) if cid == answer_id)


@cache
def namespace_before(name: str, answer_id: str) -> dict:
    """The namespace of the solution notebook ``name`` just before answer cell ``answer_id``
    (every cell above it run, check cells left out)."""
    import matplotlib

    matplotlib.use("Agg")
    ns: dict = {"__name__": "__lab__"}
    for cid, role, code in notebook_cells(name):
        if cid == answer_id:
            return ns
        if role != "check":
            exec(compile(code, cid, "exec"), ns)
    raise AssertionError(f"{name} has no answer {answer_id}")


def copy_namespace(cached: dict) -> dict:
    """A copy of a cached namespace whose functions see the copy as their globals (as one
    notebook's functions share one namespace), so a check that rebinds ``arm`` reaches them."""
    import types

    ns = dict(cached)
    for name, value in cached.items():
        if isinstance(value, types.FunctionType) and value.__globals__ is cached:
            f = types.FunctionType(value.__code__, ns, value.__name__, value.__defaults__,
                                   value.__closure__)
            f.__kwdefaults__, f.__dict__ = value.__kwdefaults__, dict(value.__dict__)
            ns[name] = f
    return ns


def verdicts(lab: str, answer_id: str, answer: str, seed: int | None = None) -> dict[str, object]:
    """{check id: None when it passes, else the exception it raised} for ``answer`` in place of
    answer cell ``answer_id`` (the other answers are the solution's)."""
    import matplotlib.pyplot as plt

    wanted = set(checks_of(lab, answer_id))
    ns = copy_namespace(namespace_before(LABS[lab], answer_id))
    out: dict[str, object] = {}
    old = os.environ.get("JERIMUN_CHECK_SEED")
    if seed is not None:
        os.environ["JERIMUN_CHECK_SEED"] = str(seed)
    try:
        started = False
        for cid, role, code in cells(lab):
            if cid == answer_id:
                started = True
                try:
                    exec(compile(answer, cid, "exec"), ns)
                except Exception as exc:  # noqa: BLE001 - an answer that does not even run
                    return {c: exc for c in wanted}
                continue
            if not started or role == "answer":
                if started and role == "answer":
                    break
                continue
            if role == "check":
                if cid in wanted:
                    try:
                        exec(compile(code, cid, "exec"), ns)
                    except BaseException as exc:  # noqa: BLE001 - the verdict is the point
                        out[cid] = exc
                    else:
                        out[cid] = None
                    if set(out) == wanted:
                        break
            else:
                try:
                    exec(compile(code, cid, "exec"), ns)
                except Exception:  # noqa: BLE001 - a given cell that uses a broken answer
                    pass
    finally:
        plt.close("all")
        if seed is not None:
            if old is None:
                os.environ.pop("JERIMUN_CHECK_SEED", None)
            else:
                os.environ["JERIMUN_CHECK_SEED"] = old
    return out


def suite() -> list[tuple[str, str, str, Path]]:
    """(lab, answer id, kind 'wrong' or 'right', file) for every answer of the suite."""
    out = []
    for lab_dir in sorted(p for p in ANSWERS.iterdir() if p.is_dir()):
        for cell_dir in sorted(p for p in lab_dir.iterdir() if p.is_dir()):
            for f in sorted(cell_dir.glob("*.py")):
                kind = f.stem.split("_", 1)[0]
                out.append((lab_dir.name, cell_dir.name, kind, f))
    return out
