"""The students' side of grading: find each submission, take its answer cells, splice them in.

Two layouts are read: one folder per student (``alice/lab1.ipynb``, at any depth inside the
folder), or a flat folder of ``<student>_<lab>.ipynb`` files as a learning-management system
exports them (the lab is matched as the longest known lab name at the end of the file name).

>>> split_flat_name("bob_smith_lab1_fk", ["lab1", "lab1_fk"])
('bob_smith', 'lab1_fk')
>>> split_flat_name("notes", ["lab1"]) is None
True
"""

from __future__ import annotations

import copy
import json
import re
import secrets
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from . import kernel_guard
from .course import Lab, cell_source, to_python
from .scan import scan


@dataclass
class Submission:
    """One student's notebook for one lab (``path`` is None when they handed none in)."""

    student: str
    lab: str
    path: Path | None
    notes: list[str] = field(default_factory=list)


class Unreadable(Exception):
    """A submission that is not a notebook; ``status`` is ``corrupt``."""


_COPY = re.compile(r"(?:-\d+| ?\(\d+\))$")


def split_flat_name(stem: str, labs: list[str]) -> tuple[str, str] | None:
    """``(student, lab)`` for an LMS file name ``<student>_<lab>``, or None.

    The lab matches whatever its case, and a resubmission's ``-1`` or `` (1)`` is dropped:

    >>> split_flat_name("nina_lab7-test (1)", ["lab7-test"]), split_flat_name("Otto_Lab7-Test-2",
    ...                                                                       ["lab7-test"])
    (('nina', 'lab7-test'), ('Otto', 'lab7-test'))
    """
    folded = stem.casefold()
    for candidate in (folded, _COPY.sub("", folded)):
        for lab in sorted(labs, key=len, reverse=True):
            if candidate.endswith("_" + lab.casefold()) and len(candidate) > len(lab) + 1:
                return stem[: len(candidate) - len(lab) - 1], lab
    return None


def _hidden(path: Path) -> bool:
    return any(part.startswith(".") for part in path.parts)


def discover(root: str | Path, labs: list[str], exclude: Iterable[str | Path] = ()
             ) -> tuple[list[Submission], list[str]]:
    """Every student x lab in ``root`` (missing ones included), sorted; and warnings.

    ``exclude``: the grader's own outputs (a feedback folder inside ``root`` is no student).
    A warning that ends in ``skipped`` names a notebook that was not graded.
    """
    root = Path(root)
    found: dict[tuple[str, str], Path] = {}
    notes: dict[tuple[str, str], list[str]] = {}
    warnings: list[str] = []
    students: set[str] = set()
    own = {Path(p).resolve() for p in exclude}
    for entry in sorted(root.iterdir()):
        if entry.name.startswith(".") or entry.resolve() in own:
            continue
        if entry.is_dir():
            students.add(entry.name)
            for lab in labs:
                hits = sorted(p for p in entry.rglob(f"{lab}.ipynb")
                              if not _hidden(p.relative_to(entry)))
                if hits:
                    hits.sort(key=lambda p: (len(p.relative_to(entry).parts), str(p)))
                    found[(entry.name, lab)] = hits[0]
                    if len(hits) > 1:
                        notes.setdefault((entry.name, lab), []).append(
                            f"{len(hits)} copies of {lab}.ipynb; graded "
                            f"{hits[0].relative_to(root).as_posix()}")
        elif entry.suffix == ".ipynb":
            pair = split_flat_name(entry.stem, labs)
            if pair is None:
                warnings.append(f"{entry.name}: not <student>_<lab>.ipynb for a known lab; skipped")
                continue
            students.add(pair[0])
            if pair in found:  # a resubmission (or a folder beside it): the newest is graded
                old, new = sorted((found[pair], entry), key=lambda p: (p.stat().st_mtime, str(p)))
                notes.setdefault(pair, []).append(
                    f"two notebooks for {pair[1]}: graded the newer "
                    f"{new.relative_to(root).as_posix()}, not {old.relative_to(root).as_posix()}")
                found[pair] = new
                continue
            found[pair] = entry
    subs = [Submission(s, lab, found.get((s, lab)), notes.get((s, lab), []))
            for s in sorted(students) for lab in labs]
    return subs, warnings


MAX_BYTES = 50_000_000


def read_answers(path: Path, lab: Lab) -> tuple[dict[str, str], list[str]]:
    """The student's answer cells of ``lab`` by id, plus notes on what was odd about the file."""
    try:
        if path.stat().st_size > MAX_BYTES:
            raise Unreadable(f"not graded: the file is over {MAX_BYTES // 1_000_000} MB")
        raw = path.read_bytes()
        nb = json.loads(raw.decode("utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise Unreadable(f"not a readable notebook: {exc}") from None
    if not isinstance(nb, dict) or not isinstance(nb.get("cells"), list):
        raise Unreadable("not a notebook: no list of cells")
    notes: list[str] = []
    meta = nb.get("metadata")
    kernel = meta.get("kernelspec", {}) if isinstance(meta, dict) else {}
    if isinstance(kernel, dict) and kernel.get("name") not in (None, "python3", "python"):
        notes.append(f"kernelspec {kernel.get('name')!r} ignored: graded with the course's Python")
    wanted = set(lab.answers)
    answers: dict[str, str] = {}
    known = {c["metadata"]["jerimun"]["id"] for c in lab.nb["cells"]}
    added = 0
    for cell in nb["cells"]:
        if not isinstance(cell, dict):
            continue
        meta = cell.get("metadata", {})
        jm = meta.get("jerimun", {}) if isinstance(meta, dict) else {}
        cid = jm.get("id") if isinstance(jm, dict) else None
        if cid not in known:
            added += 1
            continue
        if cid not in wanted:
            continue  # the student's copy of a given or check cell: never used
        if cell.get("cell_type") != "code":
            notes.append(f"answer cell {cid} is no longer a code cell: graded as blank")
            continue
        if cid in answers:
            notes.append(f"answer cell {cid} appears twice: the first one is graded")
            continue
        answers[cid] = cell_source(cell)
    if added:
        notes.append(f"{added} cell(s) the student added were ignored")
    for cid in lab.answers:
        if cid not in answers and not any("answer cell " + cid in n for n in notes):
            notes.append(f"answer cell {cid} is missing: graded as blank")
    return answers, notes


def _nb_id(cell_id: str) -> str:
    import hashlib

    return hashlib.sha1(cell_id.encode()).hexdigest()[:16]


def _code_cell(source: str, kind: str, cell_id: str, outputs: list[Any] | None = None) -> dict:
    cell: dict[str, Any] = {
        "cell_type": "code",
        "id": _nb_id(cell_id),
        "execution_count": 1 if outputs else None,
        "metadata": {"jerimun_grade": {"id": cell_id, "kind": kind}},
        "outputs": outputs or [],
        "source": source,
    }
    if outputs:
        cell["metadata"]["tags"] = ["nbval-check-output"]
    return cell


_IMPORT = "import jerimun.grading.kernel_guard as _jerimun_kg\n"


SECRET_SUFFIX = ".secret.json"
_PLACEHOLDER = "# the grader's pytest plugin puts the instructor's check here before it runs\n"


def write_spliced(nb: dict[str, Any], path: Path) -> None:
    """Write a spliced notebook as two files: the notebook without its check cells' code and
    nonces, and ``<path>.secret.json`` with them.

    :mod:`~jerimun.grading.nbval_plugin` reads the secrets back at collection and deletes both
    files before the kernel starts, so answer code finds neither hidden tests nor nonces on disk.
    """
    public = copy.deepcopy(nb)
    secrets_: dict[str, Any] = {}
    for cell in public["cells"]:
        meta = cell["metadata"]["jerimun_grade"]
        if meta["kind"] == "check":
            secrets_[meta["id"]] = {"source": cell["source"], "outputs": cell["outputs"]}
            cell["source"] = _PLACEHOLDER
            cell["outputs"] = []
    checker = public["metadata"].pop("jerimun_checker", None)  # the checks, run outside
    if checker is not None:
        secrets_["_checker"] = checker
    path.write_text(json.dumps(public, indent=1), encoding="utf-8")
    Path(str(path) + SECRET_SUFFIX).write_text(json.dumps(secrets_), encoding="utf-8")


def splice(lab: Lab, answers: dict[str, str], *,
           output_limit: int = 1_000_000) -> tuple[dict, list[str]]:
    """The instructor's notebook with the student's answers in it, and the scan's findings.

    Every cell becomes one call into :mod:`~jerimun.grading.kernel_guard`; check cells carry a
    fresh nonce as their reference output, so nbval passes a check only if it printed it.
    """
    config = dict(lab.guard_config, output_limit=output_limit)
    cells = [_code_cell(_IMPORT + f"_jerimun_kg.install({json.dumps(config, sort_keys=True)!r})",
                        "guard", "_guard")]
    findings: list[str] = []
    for cell in lab.nb["cells"]:
        if cell["cell_type"] != "code":
            continue
        meta = cell["metadata"]["jerimun"]
        cid, role = meta["id"], meta["role"]
        if role == "answer":
            given = answers.get(cid)
            source = to_python(given if given is not None else lab.blank[cid])
            if given is not None and given.strip() != lab.blank[cid].strip():
                allowed = lab.allowed.get(cid, set())  # what the instructor's answer does itself
                findings += [f"answer {cid} {f}" for f in scan(source, lab.answer_names)
                             if f.split(": ", 1)[1] not in allowed]
            cells.append(_code_cell(_IMPORT + f"_jerimun_kg.run_answer({cid!r}, {source!r})",
                                    "answer", cid))
        elif role == "check":
            nonce = secrets.token_hex(16)
            full = to_python(cell_source(cell))
            visible = lab.visible[cid]
            call = (f"_jerimun_kg.run_check({cid!r}, {full!r}, {nonce!r}, "
                    f"visible={visible!r})" if visible.strip() != full.strip()
                    else f"_jerimun_kg.run_check({cid!r}, {full!r}, {nonce!r})")
            out = [{"name": "stdout", "output_type": "stream",
                    "text": f"{kernel_guard.MARKER} {nonce}\n"}]
            cells.append(_code_cell(_IMPORT + call, "check", cid, out))
        else:
            source = to_python(cell_source(cell))
            binds = sorted(kernel_guard.bound_names(source) - lab.answer_names)
            cells.append(_code_cell(_IMPORT + f"_jerimun_kg.run_given({cid!r}, {source!r}, "
                                    f"{binds!r})", "given", cid))
    nb = {
        "nbformat": 4,
        "nbformat_minor": 5,
        "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3",
                                    "language": "python"}},
        "cells": cells,
    }
    return nb, findings
