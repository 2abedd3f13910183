"""Splicing for the verdict given outside the kernel: what the kernel runs, what the checker runs.

The kernel gets the instructor's given cells and the student's answers, run as in Jupyter (no
state restored, no name changed), and, where each check cell was, a call that serves the
checker (:func:`jerimun.course.grading.answer_server.serve`). The checker
(:mod:`jerimun.course.grading.checker`) gets the check cells and the given cells they need, in the
notebook's ``metadata.jerimun_checker`` (moved to the secret side file before anything runs),
and binds the student's names as proxies.

>>> from jerimun.grading.course import Lab
>>> nb = {"nbformat": 4, "nbformat_minor": 5, "metadata": {}, "cells": [
...   {"cell_type": "code", "source": "import math\\nK = 3", "outputs": [],
...    "execution_count": None, "metadata": {"jerimun": {"id": "l-imp", "role": "given"}}},
...   {"cell_type": "code", "source": "print('a figure')", "outputs": [],
...    "execution_count": None, "metadata": {"jerimun": {"id": "l-fig", "role": "given"}}},
...   {"cell_type": "code", "outputs": [], "execution_count": None,
...    "source": "def sq(x):\\n    ### BEGIN SOLUTION\\n    return x * x\\n    ### END SOLUTION\\n",
...    "metadata": {"jerimun": {"id": "l-sq", "role": "answer"}}},
...   {"cell_type": "code", "source": "assert sq(K) == 9", "outputs": [], "execution_count": None,
...    "metadata": {"jerimun": {"id": "l-check", "role": "check", "points": 2}}}]}
>>> lab = Lab.from_notebook("lab1", nb)
>>> spec = checker_spec(lab)
>>> [(c["id"], c["reads"]) for c in spec["cells"]]
[('l-imp', []), ('l-check', ['sq'])]
"""

from __future__ import annotations

import json
from typing import Any

from jerimun.course.grading.course import Lab, cell_source, to_python
from jerimun.course.grading.kernel_guard import bound_names, loaded_names
from jerimun.course.grading.scan import scan
from jerimun.course.grading.submissions import answer_source

_SERVER = "import jerimun.grading.answer_server as _jerimun_as\n"
#: the socket path the pytest plugin writes into each serve call at collection
SOCKET_PLACEHOLDER = "<jerimun-socket>"


def _free(source: str) -> set[str]:
    try:
        return loaded_names(source) - bound_names(source)
    except SyntaxError:
        return set()


def checker_spec(lab: Lab) -> dict[str, Any]:
    """The cells the checker runs for ``lab``: every check, and the given cells they need
    (those binding a name a check reads, and so on), each with the student names it reads."""
    cached = getattr(lab, "_checker_spec", None)
    if cached is not None:
        return cached
    cells = []
    for cell in lab.nb["cells"]:
        if cell["cell_type"] != "code":
            continue
        meta = cell["metadata"]["jerimun"]
        if meta["role"] in ("given", "check"):
            cells.append((meta["id"], meta["role"], to_python(cell_source(cell))))
    answers = set(lab.answer_names)
    needed = set().union(*(_free(src) for _, role, src in cells if role == "check")) - answers
    keep: set[str] = set()
    changed = True
    while changed:
        changed = False
        for cid, role, src in cells:
            if role != "given" or cid in keep:
                continue
            try:
                binds = bound_names(src)
            except SyntaxError:
                continue
            if binds & needed:
                keep.add(cid)
                needed |= _free(src) - answers
                changed = True
    out = []
    for cid, role, src in cells:
        if role == "given" and cid not in keep:
            continue
        entry: dict[str, Any] = {"id": cid, "kind": role, "source": src,
                                 "reads": sorted(loaded_names(src) & answers)}
        if role == "check":
            visible = lab.visible[cid]
            if visible.strip() != src.strip():
                entry["visible"] = visible
                entry["reads"] = sorted(set(entry["reads"]) | (loaded_names(visible) & answers))
        out.append(entry)
    spec = {"cells": out, "answer_names": sorted(answers)}
    lab._checker_spec = spec  # type: ignore[attr-defined]
    return spec


def allow_rules(lab: Lab, cid: str) -> Any:
    """The allow-list of answer cell ``cid`` (:mod:`jerimun.course.grading.allow`): what the
    solution's
    cell uses of the kit, what its metadata's ``allow`` adds, what the checks forbid it."""
    from jerimun.course.grading.allow import Context, forbid_of

    cache = lab.__dict__.setdefault("_allow_rules", {})
    if cid in cache:
        return cache[cid]
    ctx = lab.__dict__.get("_allow_context")
    forbids: dict[str, list[str]] = lab.__dict__.get("_allow_forbid", {})
    if ctx is None:
        given, checks = [], []
        for cell in lab.nb["cells"]:
            if cell["cell_type"] != "code":
                continue
            role = cell["metadata"]["jerimun"]["role"]
            (given if role == "given" else checks if role == "check" else []).append(
                to_python(cell_source(cell)))
        ctx = Context(given)
        for src in checks:
            for name, exprs in forbid_of(src).items():
                forbids.setdefault(name, []).extend(exprs)
        lab.__dict__["_allow_context"], lab.__dict__["_allow_forbid"] = ctx, forbids
    cell = next(c for c in lab.nb["cells"] if c["metadata"]["jerimun"]["id"] == cid)
    solution = to_python(cell_source(cell))
    try:
        names = bound_names(solution)
    except SyntaxError:
        names = set()
    forbid = [e for n in sorted(names) for e in forbids.get(n, [])]
    allow = cell["metadata"]["jerimun"].get("allow", [])
    others = [to_python(cell_source(c)) for c in lab.nb["cells"] if c["cell_type"] == "code"
              and c["metadata"]["jerimun"]["role"] == "answer"]
    cache[cid] = ctx.rules(solution, forbid=forbid, allow=allow if isinstance(allow, list) else [],
                           lab_solutions=others)
    return cache[cid]


def _code_cell(source: str, kind: str, cell_id: str) -> dict[str, Any]:
    from jerimun.course.grading.submissions import _nb_id

    return {"cell_type": "code", "id": _nb_id(cell_id), "execution_count": None,
            "metadata": {"jerimun_grade": {"id": cell_id, "kind": kind}}, "outputs": [],
            "source": source}


def serve_call(cell_id: str, socket_path: str) -> str:
    """The kernel's code where check cell ``cell_id`` was."""
    return _SERVER + f"_jerimun_as.serve({cell_id!r}, {socket_path!r})"


def splice_outside(lab: Lab, answers: dict[str, str], *, output_limit: int = 1_000_000
                   ) -> tuple[dict[str, Any], list[str]]:
    """The notebook the kernel runs, with the checker's cells in its metadata; the findings of
    the scan (``answer <id> line N: ...``), which the caller charges to the checks they touch."""
    cells = [_code_cell(_SERVER + f"_jerimun_as.install({int(output_limit)})", "guard",
                        "_guard")]
    findings: list[str] = []
    for cell in lab.nb["cells"]:
        if cell["cell_type"] != "code":
            continue
        meta = cell["metadata"]["jerimun"]
        cid, role = meta["id"], meta["role"]
        if role == "answer":
            source, written = answer_source(lab, cid, answers)
            if written:
                allowed = lab.allowed.get(cid, set())
                found = [f for f in scan(source, lab.answer_names)
                         if f.split(": ", 1)[1] not in allowed
                         and f.split(": ", 1)[1] != "uses 'getattr'"]  # allow-list's to judge
                found += allow_rules(lab, cid).findings(source)
                findings += [f"answer {cid} {f}" for f in sorted(
                    set(found), key=lambda f: (int(f.split(":")[0][5:]), f))]
            cells.append(_code_cell(_SERVER + f"_jerimun_as.run_answer({cid!r}, {source!r})",
                                    "answer", cid))
        elif role == "check":
            cells.append(_code_cell(serve_call(cid, SOCKET_PLACEHOLDER), "check", cid))
        else:
            source = to_python(cell_source(cell))
            cells.append(_code_cell(_SERVER + f"_jerimun_as.run_given({cid!r}, {source!r})",
                                    "given", cid))
    nb = {"nbformat": 4, "nbformat_minor": 5,
          "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3",
                                      "language": "python"},
                       "jerimun_checker": checker_spec(lab)},
          "cells": cells}
    return nb, findings


def spec_json(nb: dict[str, Any]) -> str:
    """The checker's part of a spliced notebook, as the side file holds it."""
    return json.dumps(nb["metadata"].get("jerimun_checker"))


def checks_touched(lab: Lab, answers: dict[str, str]) -> dict[str, set[str]]:
    """Per answer cell, the checks whose verdict depends on it: a check that reads a name the
    cell binds, or a name of another answer cell whose code reads one (a flag in ``trans``
    costs the check of ``shoulder_frame`` built on it, and nothing else).

    >>> from jerimun.grading.course import Lab
    >>> def code(cid, role, src, **meta):
    ...     return {"cell_type": "code", "source": src, "outputs": [], "execution_count": None,
    ...             "metadata": {"jerimun": {"id": cid, "role": role, **meta}}}
    >>> stub = "    ### BEGIN SOLUTION\\n    return 1\\n    ### END SOLUTION\\n"
    >>> nb = {"nbformat": 4, "nbformat_minor": 5, "metadata": {}, "cells": [
    ...   code("a", "answer", "def f():\\n" + stub), code("b", "answer", "def g():\\n" + stub),
    ...   code("cf", "check", "assert f() == 1", points=1),
    ...   code("cg", "check", "assert g() == 1", points=1)]}
    >>> lab = Lab.from_notebook("l", nb)
    >>> touched = checks_touched(lab, {"b": "def g():\\n    return f()"})
    >>> sorted(touched["a"]), sorted(touched["b"])
    (['cf', 'cg'], ['cg'])
    """
    import ast

    from jerimun.course.grading.scan import top_level_names

    binds: dict[str, set[str]] = {}
    reads: dict[str, set[str]] = {}
    for cid in lab.answers:
        source = to_python(answers.get(cid) if answers.get(cid) is not None else lab.blank[cid])
        try:
            tree = ast.parse(source)
            binds[cid] = top_level_names(tree)
            reads[cid] = loaded_names(source)
        except SyntaxError:
            binds[cid], reads[cid] = set(), set()
        solution = to_python(lab.blank[cid])
        try:
            binds[cid] |= bound_names(solution)
        except SyntaxError:
            pass
    users: dict[str, set[str]] = {cid: {cid} for cid in lab.answers}
    changed = True
    while changed:
        changed = False
        for x in lab.answers:
            for y in lab.answers:
                if y not in users[x] and any(reads[y] & binds[z] for z in users[x]):
                    users[x].add(y)
                    changed = True
    check_reads = {}
    for cell in checker_spec(lab)["cells"]:
        if cell["kind"] == "check":
            check_reads[cell["id"]] = loaded_names(cell["source"]) | loaded_names(
                cell.get("visible") or "")
    return {x: {c for c, names in check_reads.items()
                if any(names & binds[z] for z in users[x])} for x in lab.answers}


def name_notes(lab: Lab, answers: dict[str, str]) -> dict[str, list[str]]:
    """Per check, what the student's feedback must say about names: where an answer cell binds,
    at its top level, a name the check takes from the lab's own cells (``arm``, ``lo``), the
    check used the lab's. The kernel never changes a student's name; the checker's namespace
    is the instructor's, and this says so rather than silently.

    >>> from jerimun.grading.course import Lab
    >>> def code(cid, role, src, **meta):
    ...     return {"cell_type": "code", "source": src, "outputs": [], "execution_count": None,
    ...             "metadata": {"jerimun": {"id": cid, "role": role, **meta}}}
    >>> stub = "    ### BEGIN SOLUTION\\n    return LIMIT\\n    ### END SOLUTION\\n"
    >>> nb = {"nbformat": 4, "nbformat_minor": 5, "metadata": {}, "cells": [
    ...   code("g", "given", "LIMIT = 3"), code("a", "answer", "def f():\\n" + stub),
    ...   code("c", "check", "assert f() == LIMIT", points=1)]}
    >>> lab = Lab.from_notebook("l", nb)
    >>> name_notes(lab, {"a": "LIMIT = 4\\ndef f():\\n    return LIMIT"})["c"]
    ["your answer cell a sets LIMIT, which this check takes from the lab's own cell g: the check \
used the lab's LIMIT (your functions still use yours)"]
    """
    import ast

    from jerimun.course.grading.scan import top_level_names

    spec = checker_spec(lab)
    given_binds: dict[str, str] = {}
    for cell in lab.nb["cells"]:
        if cell["cell_type"] == "code" and cell["metadata"]["jerimun"]["role"] == "given":
            try:
                for name in bound_names(to_python(cell_source(cell))):
                    given_binds.setdefault(name, cell["metadata"]["jerimun"]["id"])
            except SyntaxError:
                continue
    mine: dict[str, str] = {}
    for cid in lab.answers:
        source = answers.get(cid)
        if source is None:
            continue
        try:
            names = top_level_names(ast.parse(to_python(source)))
        except SyntaxError:
            continue
        for name in sorted(names - lab.answer_names):
            if name in given_binds:
                mine.setdefault(name, cid)
    notes: dict[str, list[str]] = {}
    for cell in spec["cells"]:
        if cell["kind"] != "check":
            continue
        reads = _free(cell["source"]) | _free(cell.get("visible") or "")
        for name in sorted(reads & set(mine)):
            notes.setdefault(cell["id"], []).append(
                f"your answer cell {mine[name]} sets {name}, which this check takes from the "
                f"lab's own cell {given_binds[name]}: the check used the lab's {name} (your "
                "functions still use yours)")
    return notes


def charged(lab: Lab, answers: dict[str, str], findings: list[str]) -> dict[str, list[str]]:
    """Per check, the findings it is charged with: those of the answer cells it tests directly,
    and those of a cell it reaches through another answer's function (``tool_position`` calling
    ``links``) when what was found reaches into the kernel or the grader, or is what a check of
    the tested cell forbids it. So ``rot_y = kin.rot_y`` costs the check of ``rot_y`` only, not
    that of ``shoulder_frame`` built on it, and ``crc8 = P.crc8`` not that of ``frame``; but a
    helper that hands ``tool_position`` the kit's ``fk`` costs ``tool_position``'s check too.
    """
    touched = checks_touched(lab, answers)
    direct: dict[str, set[str]] = {}
    for cell in checker_spec(lab)["cells"]:
        if cell["kind"] != "check":
            continue
        reads = loaded_names(cell["source"]) | loaded_names(cell.get("visible") or "")
        direct[cell["id"]] = {cid for cid in lab.answers
                              if reads & _binds(lab, answers, cid)}
    by_cell: dict[str, list[str]] = {}
    for f in findings:
        by_cell.setdefault(f.split(" ")[1], []).append(f)
    out: dict[str, list[str]] = {}
    for check, cells in direct.items():
        for cid, found in by_cell.items():
            if check not in touched.get(cid, set()):
                continue
            if cid in cells:
                out.setdefault(check, []).extend(found)
                continue
            source = to_python(answers.get(cid) if answers.get(cid) is not None
                               else lab.blank[cid])
            elsewhere = set()
            for d in cells:  # what a check of the tested cell forbids it, written there
                elsewhere |= {_construct(g) for g in allow_rules(lab, d).findings(source)
                              if g.endswith("its check forbids it")}
            kept = [f for f in found if _construct(f) in elsewhere
                    or "this exercise" not in f]  # the scan's findings hold in every cell
            out.setdefault(check, []).extend(kept)
    return {k: v for k, v in out.items() if v}


def _construct(finding: str) -> str:
    """``uses X`` of a finding (``answer c line 2: uses X, which ...``): what was found."""
    return finding.split(": ", 1)[-1].split(", which")[0]


def _binds(lab: Lab, answers: dict[str, str], cid: str) -> set[str]:
    import ast

    from jerimun.course.grading.scan import top_level_names

    names: set[str] = set()
    for source in (answers.get(cid), lab.blank[cid]):
        if source is None:
            continue
        try:
            names |= top_level_names(ast.parse(to_python(source)))
        except SyntaxError:
            continue
    return names
