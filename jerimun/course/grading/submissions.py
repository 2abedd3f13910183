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
import os
import re
import secrets
import stat
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from jerimun.course.grading import kernel_guard, lms
from jerimun.course.grading.course import Lab, cell_source, to_python
from jerimun.course.grading.reading import MAX_BYTES, Unreadable, file_kind, load_notebook
from jerimun.course.grading.scan import scan


@dataclass
class Submission:
    """One student's notebook for one lab (``path`` is None when they handed none in).

    ``refused``: why the file found for this lab is not read (a symbolic link, a FIFO, ...);
    its rows are ``corrupt`` with that reason.
    """

    student: str
    lab: str
    path: Path | None
    notes: list[str] = field(default_factory=list)
    #: what the LMS said (jerimun.grading.lms): its user id, "canvas"/"moodle", late marker, time
    user_id: str = ""
    lms: str = ""
    late: bool = False
    submitted: Any = None
    #: why the file was not read (a symbolic link, a FIFO, ...): its rows are ``corrupt``
    refused: str = ""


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


#: how deep inside a student's folder notebooks are looked for, and how many entries at most
MAX_DEPTH = 12
MAX_ENTRIES = 20_000


@dataclass
class _Found:
    path: Path
    depth: int
    kind: str  # "" for a regular file, else what it is (a symbolic link, a FIFO, ...)


def _walk(top: Path) -> tuple[dict[str, list[_Found]], list[str]]:
    """Files under ``top`` by name (hidden names skipped, no link followed); and what was odd."""
    by_name: dict[str, list[_Found]] = {}
    odd: list[str] = []
    stack: list[tuple[Path, int]] = [(top, 0)]
    seen = 0
    while stack:
        folder, depth = stack.pop()
        try:
            entries = sorted(os.scandir(folder), key=lambda e: e.name)
        except OSError as exc:
            odd.append(f"{folder.name}: not read ({exc.strerror})")
            continue
        for entry in entries:
            seen += 1
            if seen > MAX_ENTRIES:
                odd.append(f"more than {MAX_ENTRIES} entries: the rest not looked at")
                return by_name, odd
            if entry.name.startswith("."):
                continue
            path = Path(entry.path)
            try:
                mode = entry.stat(follow_symlinks=False).st_mode
            except OSError:
                continue
            if stat.S_ISDIR(mode):
                if depth + 1 < MAX_DEPTH:
                    stack.append((path, depth + 1))
                continue
            kind = "" if stat.S_ISREG(mode) else file_kind(mode)
            if kind and not entry.name.endswith(".ipynb"):
                if stat.S_ISLNK(mode):
                    odd.append(f"{path.relative_to(top).as_posix()}: a symbolic link, not "
                               "followed")
                continue
            by_name.setdefault(entry.name, []).append(_Found(path, depth, kind))
    return by_name, odd


def _refusal(found: _Found, root: Path) -> str:
    from jerimun.course.grading.reading import _link_text

    if not found.kind:
        return ""
    shown = found.path.relative_to(root).as_posix()
    if found.kind == "a symbolic link":
        return f"refused: {shown} is a symbolic link{_link_text(str(found.path))}, not followed"
    return f"refused: {shown} is {found.kind}, not a regular file"


def discover(root: str | Path, labs: list[str], exclude: Iterable[str | Path] = (),
             times: dict[Path, Any] | None = None) -> tuple[list[Submission], list[str]]:
    """Every student x lab in ``root`` (missing ones included), sorted; and warnings.

    ``exclude``: the grader's own outputs (a feedback folder inside ``root`` is no student).
    ``times``: the LMS's submission time of files unpacked from its zip (:func:`lms.unpack`).
    Whose each file is, and which copy is graded: :mod:`~jerimun.course.grading.lms`.
    A warning that ends in ``skipped`` names a notebook that was not graded. No symbolic link is
    followed: a student folder or notebook that is one, or a notebook that is no regular file
    (a FIFO, a device), is a :class:`Submission` whose ``refused`` says so.
    """
    root = Path(root)
    found: dict[tuple[str, str], list[lms.Found]] = {}
    kinds: dict[Path, str] = {}  # a notebook that is no regular file: what it is
    extra: dict[tuple[str, str], list[str]] = {}
    warnings: list[str] = []
    names: dict[str, set[str]] = {}
    linked: dict[str, str] = {}  # student folders that are symbolic links: why refused
    own = {Path(os.path.abspath(p)) for p in exclude}
    own |= {Path(p).resolve() for p in own}
    times = {Path(k).resolve(): v for k, v in (times or {}).items()}
    try:
        entries = sorted(os.scandir(root), key=lambda e: e.name)
    except OSError as exc:
        raise Unreadable(f"{root}: cannot list the submissions ({exc.strerror})") from None
    for entry in entries:
        path = Path(entry.path)
        if entry.name.startswith(".") or Path(os.path.abspath(path)) in own:
            continue
        try:
            mode = entry.stat(follow_symlinks=False).st_mode
        except OSError:
            continue
        is_link = stat.S_ISLNK(mode)
        if stat.S_ISDIR(mode) or (is_link and not entry.name.endswith(".ipynb")):
            student, system, uid = lms.parse_folder(entry.name)
            who = lms.identity(student, system, uid)
            names.setdefault(who, set()).add(student)
            if is_link:
                from jerimun.course.grading.reading import _link_text

                linked[who] = (f"refused: the folder {entry.name} is a symbolic link"
                               f"{_link_text(entry.path)}, not followed")
                continue
            by_name, odd = _walk(path)
            warnings += [f"{entry.name}/{o}" for o in odd]
            links = [o.split(": ", 1)[0] for o in odd
                     if o.endswith("a symbolic link, not followed")]
            if links:  # said on the student's rows too: the folder had more than was read
                shown_links = ", ".join(links[:3]) + (", …" if len(links) > 3 else "")
                for lab in labs:
                    extra.setdefault((who, lab), []).append(
                        f"symbolic link(s) not followed: {shown_links}")
            for fname in sorted(n for n in by_name if n.endswith(".ipynb")):
                named = lms.parse_name(fname, labs)
                lab = lms._lab_of(fname[: -len(".ipynb")], labs) \
                    if named is None or named.system else None
                if lab is not None:  # a folder holds the files as the student named them
                    named = lms.LmsName(student, lab[0], system, uid, copy=lab[1])
                elif named is None or named.student.casefold() != student.casefold():
                    continue
                for hit in by_name[fname]:
                    kinds[hit.path] = hit.kind
                    found.setdefault((who, named.lab), []).append(lms.Found(
                        hit.path, named, hit.depth + 1, times.get(hit.path.resolve())))
        elif entry.name.endswith(".ipynb"):
            named = lms.parse_name(entry.name, labs)
            if named is None:
                warnings.append(f"{entry.name}: not <student>_<lab>.ipynb for a known lab; skipped")
                continue
            who = lms.identity(named.student, named.system, named.user_id)
            kinds[path] = "" if stat.S_ISREG(mode) else file_kind(mode)
            found.setdefault((who, named.lab), []).append(
                lms.Found(path, named, 0, times.get(path.resolve())))
    for who in {w for w, _ in found}:
        names.setdefault(who, set())
    shown, chosen, notes = lms.merge(found, names)
    for key, more in extra.items():
        notes.setdefault(key, []).extend(more)
    warnings += lms.clashes(shown, names)
    handed = {lab for _, lab in found} or set(labs)
    subs = []
    for who in sorted(shown, key=lambda w: (shown[w], w)):
        for lab in labs:
            got = chosen.get((who, lab))
            path_of = got.path if got else None
            why = ""
            if who in linked and lab in handed:
                path_of, why = root / shown[who] / f"{lab}.ipynb", linked[who]
            elif got is not None and kinds.get(got.path):
                why = _refusal(_Found(got.path, got.depth, kinds[got.path]), root)
            subs.append(Submission(
                shown[who], lab, path_of, notes.get((who, lab), []),
                user_id=who.split(":", 1)[1] if not who.startswith("name:") else "",
                lms=got.name.system if got else "", late=bool(got and got.name.late),
                submitted=got.submitted if got else None, refused=why))
    return subs, warnings


def read_answers(path: Path, lab: Lab, *, root: str | Path | None = None,
                 limit: int | None = None) -> tuple[dict[str, str], list[str]]:
    """The student's answer cells of ``lab`` by id, plus notes on what was odd about the file.

    The file is read by :func:`~jerimun.course.grading.reading.load_notebook` (``root``: the
    submissions folder it must be inside of, with no symbolic link on the way); anything wrong
    with it raises :class:`Unreadable` with the reason.
    """
    nb = load_notebook(path, root, MAX_BYTES if limit is None else limit)
    try:
        return _answers(nb, lab)
    except (RecursionError, MemoryError, TypeError, AttributeError, KeyError) as exc:
        raise Unreadable(f"not a readable notebook: {type(exc).__name__}") from None


def _answers(nb: Any, lab: Lab) -> tuple[dict[str, str], list[str]]:
    if not isinstance(nb, dict) or not isinstance(nb.get("cells"), list):
        raise Unreadable("not a notebook: no list of cells")
    notes: list[str] = []
    meta = nb.get("metadata")
    kernel = meta.get("kernelspec", {}) if isinstance(meta, dict) else {}
    if isinstance(kernel, dict) and kernel.get("name") not in (None, "python3", "python"):
        notes.append(f"kernelspec {str(kernel.get('name'))[:40]!r} ignored: graded with the "
                     "course's Python")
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
        if not isinstance(cid, str) or cid not in known:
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

    :mod:`~jerimun.course.grading.nbval_plugin` reads the secrets back at collection and deletes
    both files before the kernel starts, so answer code finds neither hidden tests nor nonces on
    disk.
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


def answer_source(lab: Lab, cid: str, answers: dict[str, str]) -> tuple[str, bool]:
    """Answer cell ``cid`` as the kernel runs it (the blank stub where none was handed in), and
    whether the student wrote anything in it (only then is it scanned)."""
    given = answers.get(cid)
    source = to_python(given if given is not None else lab.blank[cid])
    return source, given is not None and given.strip() != lab.blank[cid].strip()


def splice(lab: Lab, answers: dict[str, str], *,
           output_limit: int = 1_000_000) -> tuple[dict, list[str]]:
    """The instructor's notebook with the student's answers in it, and the scan's findings.

    Every cell becomes one call into :mod:`~jerimun.course.grading.kernel_guard`; check cells carry
    a fresh nonce as their reference output, so nbval passes a check only if it printed it.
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
            source, written = answer_source(lab, cid, answers)
            if written:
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
