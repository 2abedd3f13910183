"""Feedback in the student's language: a Portuguese lab, graded in English, told in Portuguese.

The grader runs the instructor's English check cells, so a check's message names the English
title and hints (``theta1 in every quadrant: ... Hint: use atan2(y, x), not atan(y / x)``). The
lab's catalogue holds the same check cells in Portuguese with the same program, so their string
literals pair up one to one; each pair is an entry for :func:`jerimun.i18n.translate`, beside the
kit's own catalogue. :func:`translate_feedback` rewrites the feedback file of every submission
released in another language (``metadata.jerimun.lang``) with them; ``grades.csv``, the
instructor's file, stays in English.

>>> import ast
>>> pairs = string_pairs('check("the rest pose", hint=f"{n} points")',
...                      'check("a pose de repouso", hint=f"{n} pontos")')
>>> pairs
[('the rest pose', 'a pose de repouso'), ('{n} points', '{n} pontos')]
"""

from __future__ import annotations

import ast
import io
import json
import re
import tokenize
from collections.abc import Callable
from pathlib import Path
from typing import Any

from jerimun.i18n import Template, normalize, translate

__all__ = ["lab_templates", "string_pairs", "submission_language", "translate_feedback"]

_SAFE = re.compile(r"[^A-Za-z0-9._-]+")  # as jerimun.grade names the feedback files


def _literals(source: str) -> list[str]:
    """The string expressions of ``source`` in order, adjacent literals joined ("a" "b")."""
    try:
        tokens = list(tokenize.generate_tokens(io.StringIO(source).readline))
    except (tokenize.TokenError, IndentationError, SyntaxError):
        return []
    out: list[list[str]] = []
    last = None
    for tok in tokens:
        if tok.type in (tokenize.NL, tokenize.COMMENT):
            continue
        if tok.type == tokenize.STRING:
            if last == tokenize.STRING:
                out[-1].append(tok.string)
            else:
                out.append([tok.string])
        last = tok.type
    return ["(" + " ".join(parts) + ")" for parts in out]


def string_pairs(english: str, translated: str) -> list[tuple[str, str]]:
    """(English template, translated template) for each string literal that differs between two
    versions of one code cell (the same program:
    :func:`jerimun.course.i18n.notebooks.code_skeleton`)."""
    from jerimun.course.i18n.extract import template_of

    en, pt = _literals(english), _literals(translated)
    if len(en) != len(pt):
        return []
    pairs = []
    for a, b in zip(en, pt, strict=True):
        try:
            ta = template_of(ast.parse(a, mode="eval").body)
            tb = template_of(ast.parse(b, mode="eval").body)
        except SyntaxError:
            continue
        if ta != tb and re.search(r"[A-Za-z]{2,}", ta):
            pairs.append((ta, tb))
    return pairs


def lab_templates(solution: dict[str, Any], catalog: Any) -> tuple[Template, ...]:
    """Entries that say a lab's English check titles, hints and messages as its catalogue does
    (cells whose translation is stale are left out: their English is shown)."""
    entries = {m.context: m for m in catalog if m.id and m.context and m.string and not m.fuzzy}
    found: dict[str, Template] = {}
    for cell in solution.get("cells", []):
        meta = cell.get("metadata", {}).get("jerimun", {})
        entry = entries.get(meta.get("id"))
        english = "".join(cell.get("source", ""))
        if cell.get("cell_type") != "code" or entry is None or entry.id != english:
            continue
        for msgid, msgstr in string_pairs(english, entry.string):
            try:
                found.setdefault(msgid, Template.make(msgid, msgstr))
            except ValueError:  # the translation moved fields apart: leave it in English
                continue
    return tuple(found[k] for k in sorted(found))


def submission_language(path: Path | None) -> str:
    """The language a submission was released in (``metadata.jerimun.lang``), else English."""
    if path is None:
        return "en"
    try:
        meta = json.loads(Path(path).read_text(encoding="utf-8")).get("metadata", {})
        return normalize(meta.get("jerimun", {}).get("lang", "en"))
    except (OSError, UnicodeDecodeError, ValueError, AttributeError, TypeError):
        return "en"


def translate_feedback(folder: Path, submissions: list[Any], course: str | Path, *,
                       student_folder: Callable[[str], str]) -> list[Path]:
    """Rewrite, in its language, the feedback file of each submission released in another
    language; return the files rewritten. ``course``: the solutions folder (or one notebook);
    ``student_folder``: a student's folder in ``folder`` (the grader's own naming, handed in:
    translation imports nothing of the grader)."""
    from jerimun.course.i18n.notebooks import catalogue_for, read_catalogue

    course = Path(course)
    folder_of_solutions = course if course.is_dir() else course.parent
    rewritten: list[Path] = []
    cache: dict[tuple[str, str], tuple[Template, ...]] = {}
    for sub in submissions:
        lang = submission_language(getattr(sub, "path", None))
        target = Path(folder) / student_folder(sub.student) / f"{_SAFE.sub('_', sub.lab)}.md"
        if lang == "en" or not target.is_file():
            continue
        if (sub.lab, lang) not in cache:
            solution_path = folder_of_solutions / f"{sub.lab}.ipynb"
            try:
                solution = json.loads(solution_path.read_text(encoding="utf-8"))
                catalog = read_catalogue(catalogue_for(solution_path, lang), lang)
                cache[sub.lab, lang] = lab_templates(solution, catalog)
            except (OSError, ValueError):
                cache[sub.lab, lang] = ()
        text = target.read_text(encoding="utf-8")
        said = "\n".join(translate(line, lang, extra=cache[sub.lab, lang])
                         for line in text.split("\n"))  # fmt: skip
        if said != text:
            target.write_text(said, encoding="utf-8")
            rewritten.append(target)
    return rewritten
