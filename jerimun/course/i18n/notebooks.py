"""Notebooks in another language, from the one English source and a catalogue per notebook.

A notebook ``solutions/lab3-ik.ipynb`` is translated by ``solutions/i18n/pt-BR/lab3-ik.po``, a
gettext catalogue with one entry per cell that holds text: ``msgctxt`` is the cell's id
(``metadata.jerimun.id``, or the nbformat id for a notebook without the kit's metadata),
``msgid`` the cell's whole English source, ``msgstr`` the same cell in the other language. Code
cells are translated too (comments, hints after ``### BEGIN SOLUTION:``, check titles and
messages, printed text, figure labels), and must stay the same program: only comments and the
text inside string literals may differ, and the solution/hidden-test markers must stay where
they were. Everything else about a cell (its id, role, points, tags) comes from the English
notebook, so the translated lab has the same cells, ids and points and one grader grades both.

Because each entry carries the English it was written for, a cell edited since is *stale*: its
``msgid`` no longer equals the cell's source (or the entry is marked ``fuzzy``). A release in
that language names the stale cells and fails, as it does for cells with no translation;
``jerimun release solutions/ --lang pt-BR --update-catalogues`` rewrites the catalogues with the
new English, keeping each old translation marked fuzzy, with the English it translated in a
comment above it (as gettext's msgmerge keeps a previous msgid), for the translator to compare.

>>> nb = {"nbformat": 4, "nbformat_minor": 5, "metadata": {}, "cells": [
...     {"cell_type": "markdown", "id": "a", "metadata": {}, "source": "# Rotations"}]}
>>> from babel.messages.catalog import Catalog
>>> cat = Catalog(locale="pt_BR")
>>> cat.add("# Rotations", "# Rotações", context="a")  # doctest: +ELLIPSIS
<Message ...>
>>> out, problems = translate_notebook(nb, cat)
>>> out["cells"][0]["source"], problems
(['# Rotações'], [])
>>> nb["cells"][0]["source"] = "# Rotations about x"
>>> translate_notebook(nb, cat)[1]
[Problem(cell='a', kind='stale', detail='the English changed since it was translated')]
"""

from __future__ import annotations

import ast
import copy
import io
import json
import re
import tokenize
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from jerimun.errors import InvalidInput
from jerimun.i18n import normalize, translate

__all__ = [
    "LanguageReport",
    "Problem",
    "catalogue_for",
    "code_skeleton",
    "needs_translation",
    "release_language",
    "translate_notebook",
    "translated_notebook",
    "update_catalogue",
]

_MARKER = re.compile(r"^\s*(### (?:BEGIN|END) (?:SOLUTION|HIDDEN TESTS))")
# words a student reads: "a sentence", "words:", and "@ a point" (a one-letter word, then one)
_WORDS = re.compile(r"[A-Za-z]{3,}[ :?!]|[A-Za-z]{2,} [A-Za-z]|\b[A-Za-z] [A-Za-z]{3,}")
_DIRECTIVE = re.compile(r"#\s*(noqa|fmt:|type:|pragma)")


@dataclass(frozen=True)
class Problem:
    """Why one cell cannot be released in a language."""

    cell: str
    kind: str  # "stale", "missing", "code differs", "markers differ"
    detail: str

    def __str__(self) -> str:
        return f"cell {self.cell}: {self.kind} ({self.detail})"


def _text(source: str | list[str]) -> str:
    return "".join(source) if isinstance(source, list) else source


def cell_key(cell: dict[str, Any], index: int) -> str:
    """The id a catalogue entry is filed under: the kit's id, else the nbformat id."""
    meta = cell.get("metadata", {}).get("jerimun")
    if isinstance(meta, dict) and isinstance(meta.get("id"), str):
        return meta["id"]
    if isinstance(cell.get("id"), str):
        return cell["id"]
    raise InvalidInput(f"cell {index} has no id (metadata.jerimun.id or an nbformat 4.5 id)")


def _tokens(source: str) -> list[tokenize.TokenInfo] | None:
    try:
        return list(tokenize.generate_tokens(io.StringIO(source).readline))
    except (tokenize.TokenError, IndentationError, SyntaxError):
        return None


def needs_translation(cell: dict[str, Any]) -> bool:
    """True when a student reads words in the cell: prose, a comment, a sentence in a string.

    >>> needs_translation({"cell_type": "code", "source": "x = np.eye(4)"})
    False
    >>> needs_translation({"cell_type": "code", "source": "print('valid:', ok)"})
    True
    """
    source = _text(cell.get("source", ""))
    if not source.strip():
        return False
    if cell.get("cell_type") != "code":
        return True
    tokens = _tokens(source)
    if tokens is None:
        return bool(_WORDS.search(source))
    for tok in tokens:
        if tok.type == tokenize.COMMENT and not _DIRECTIVE.match(tok.string):
            return True
        if tok.type == tokenize.STRING and _WORDS.search(tok.string):
            return True
    return False


def _fstring_fields(literal: str) -> tuple[str, ...]:
    """The expressions inside an f-string literal (they are code, so they must not change)."""
    try:
        node = ast.parse(literal.strip(), mode="eval").body
    except SyntaxError:
        return ("<unparsable>",)
    if not isinstance(node, ast.JoinedStr):
        return ()
    return tuple(
        ast.unparse(v.value) + (f"!{chr(v.conversion)}" if v.conversion > 0 else "")
        for v in node.values
        if isinstance(v, ast.FormattedValue)
    )


def code_skeleton(source: str) -> list[tuple[str, ...]]:
    """The program in ``source`` with the words taken out: tokens without comments, and string
    literals reduced to their prefix and f-string expressions. Two cells with the same skeleton
    run the same code, whatever language their comments and messages are in (a string that is
    a bare name, like a dict key, counts as code).

    >>> code_skeleton("x = f'{a} is {b:.1f} mm'  # a comment") == code_skeleton(
    ...     "x = f'{a} é {b:.1f} mm'  # um comentário")
    True
    >>> code_skeleton("x = 1") == code_skeleton("x = 2")
    False
    >>> code_skeleton("row['offset']") == code_skeleton("row['deslocamento']")  # a name: code
    False
    """
    tokens = _tokens(source)
    if tokens is None:  # not Python (a cell magic, say): only the words after '#' may change
        return [("LINE", re.sub(r"#.*", "", ln).rstrip()) for ln in source.splitlines()]
    out: list[tuple[str, ...]] = []
    for tok in tokens:
        if tok.type in (tokenize.COMMENT, tokenize.NL):
            continue
        if tok.type in (tokenize.NEWLINE, tokenize.ENDMARKER):
            out.append((tokenize.tok_name[tok.type],))  # with or without a final "\n"
            continue
        if tok.type == tokenize.STRING and out and out[-1][0] == "STRING" and len(out[-1]) == 2:
            continue  # "a" "b" is one string (a long hint split over lines)
        if tok.type == tokenize.STRING:
            prefix = re.match(r"[A-Za-z]*", tok.string).group(0).lower()
            if "f" in prefix:
                out.append(("STRING", prefix, *_fstring_fields(tok.string)))
                continue
            try:
                value = ast.literal_eval(tok.string)
            except (ValueError, SyntaxError):
                value = None
            # a name in quotes (a dict key, a marker style, a keyword) is code: it stays
            kept = (value,) if isinstance(value, str) and value.isidentifier() else ()
            out.append(("STRING", prefix, *kept))
        else:
            out.append((tokenize.tok_name[tok.type], tok.string))
    return out


def _markers(source: str) -> list[str]:
    return [m.group(1) for ln in source.splitlines() if (m := _MARKER.match(ln))]


def _check_same_program(english: str, translated: str, cell_type: str) -> str | None:
    if _markers(english) != _markers(translated):
        return "markers differ"
    if cell_type == "code" and code_skeleton(english) != code_skeleton(translated):
        return "code differs"
    return None


def _entries(catalog: Any) -> dict[str, Any]:
    found: dict[str, Any] = {}
    for message in catalog:
        if message.id and message.context:
            found[message.context] = message
    return found


def translate_notebook(
    nb: dict[str, Any], catalog: Any, *, name: str = ""
) -> tuple[dict[str, Any], list[Problem]]:
    """``nb`` with every cell's source from ``catalog``; and the cells that could not be.

    A cell without words needs no entry. A stale, missing or unsafe entry leaves that cell in
    English and is listed in the problems (a release refuses to go out with any).
    """
    out = copy.deepcopy(nb)
    entries = _entries(catalog)
    problems: list[Problem] = []
    for index, cell in enumerate(out.get("cells", [])):
        key = cell_key(cell, index)
        english = _text(cell.get("source", ""))
        entry = entries.get(key)
        if entry is None or not entry.string:
            if needs_translation(cell):
                problems.append(Problem(key, "missing", "no translation in the catalogue"))
            continue
        if entry.id != english or entry.fuzzy:
            problems.append(Problem(key, "stale", "the English changed since it was translated"))
            continue
        why = _check_same_program(english, entry.string, cell.get("cell_type", ""))
        if why:
            problems.append(
                Problem(key, why, "only comments and the words in strings may differ")
            )
            continue
        cell["source"] = entry.string.splitlines(keepends=True)
    return out, problems


def catalogue_for(notebook: str | Path, lang: str) -> Path:
    """Where the catalogue of ``notebook`` in ``lang`` lives: ``<its folder>/i18n/<lang>/``.

    >>> catalogue_for("solutions/lab3-ik.ipynb", "pt_BR").as_posix()
    'solutions/i18n/pt-BR/lab3-ik.po'
    """
    path = Path(notebook)
    return path.parent / "i18n" / normalize(lang) / f"{path.stem}.po"


def read_catalogue(path: Path, lang: str) -> Any:
    """The catalogue at ``path`` (an empty one when there is no file yet)."""
    from babel.messages.catalog import Catalog
    from babel.messages.pofile import read_po

    if not path.is_file():
        return Catalog(locale=normalize(lang).replace("-", "_"))
    with path.open("rb") as handle:
        try:
            return read_po(handle, abort_invalid=True)
        except Exception as exc:  # babel's PoFileError and friends: name the file
            raise InvalidInput(f"{path}: not a readable gettext catalogue ({exc})") from None


def write_catalogue(catalog: Any, path: Path) -> None:
    """Write ``catalog`` as a .po file, without dates, so the same catalogue is the same bytes."""
    from babel.messages.pofile import write_po

    catalog.header_comment = (
        f"# {path.stem}.ipynb in {path.parent.name}: msgctxt is a cell's id, msgid its English\n"
        "# source, msgstr the same cell translated (only comments and the words in strings may\n"
        "# differ in code). Kept up to date with the English by\n"
        f"#     jerimun release SOURCE --lang {path.parent.name} --update-catalogues\n"
        "# which marks the translation of a changed cell fuzzy (stale) until it is revised."
    )
    for message in catalog:
        message.flags.discard("python-format")
        message.flags.discard("python-brace-format")

    import datetime

    catalog.creation_date = catalog.revision_date = datetime.datetime(
        2000, 1, 1, tzinfo=datetime.UTC
    )  # the dates are taken out below
    buffer = io.BytesIO()
    write_po(buffer, catalog, width=0, omit_header=False, include_previous=False,
             no_location=True)  # fmt: skip
    text = buffer.getvalue().decode("utf-8")
    text = re.sub(r'"(POT-Creation-Date|PO-Revision-Date|Generated-By): [^"]*\\n"\n', "", text)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")


_PREVIOUS = "was written for this English (revise, then delete this comment):"


def update_catalogue(nb: dict[str, Any], catalog: Any, lang: str) -> tuple[Any, list[str]]:
    """A catalogue for ``nb`` as it is now, and what changed in it.

    New cells get an empty entry; a cell whose English changed keeps its old translation,
    marked fuzzy, with the English it was written for in a comment above it; entries of cells
    that are gone are dropped. Entries still current are kept as they are.
    """
    from babel.messages.catalog import Catalog, Message

    old = _entries(catalog)
    new = Catalog(locale=normalize(lang).replace("-", "_"), project="jerimun",
                  fuzzy=False)  # fmt: skip
    changes: list[str] = []
    seen: set[str] = set()
    for index, cell in enumerate(nb.get("cells", [])):
        if not needs_translation(cell):
            continue
        key = cell_key(cell, index)
        seen.add(key)
        english = _text(cell["source"])
        entry = old.get(key)
        if entry is None:
            new[english] = Message(english, "", context=key)
            changes.append(f"{key}: new, to translate")
        elif entry.id == english:
            new[english] = Message(english, entry.string, flags=entry.flags, context=key,
                                   user_comments=entry.user_comments)  # fmt: skip
        else:
            was = entry.user_comments if entry.fuzzy else [_PREVIOUS, *entry.id.splitlines()]
            new[english] = Message(english, entry.string, flags={"fuzzy"}, context=key,
                                   user_comments=was)  # fmt: skip
            changes.append(f"{key}: the English changed; the old translation is marked fuzzy")
    changes += [f"{key}: the cell is gone; entry dropped" for key in old if key not in seen]
    return new, changes


# ---- releasing a language --------------------------------------------------------------------
def _is_lab(nb: dict[str, Any]) -> bool:
    return all(isinstance(c.get("metadata", {}).get("jerimun"), dict) for c in nb["cells"])


def _set_language_lines(lines: list[str], lang: str) -> list[str]:
    """``lines`` of the first code cell with ``import jerimun.i18n`` put where isort puts it and
    ``jerimun.i18n.set_language(lang)`` after the imports, so the kernel speaks ``lang``."""
    body = [ln.rstrip("\n") for ln in lines]
    end = 0  # the end of the leading import block (imports, comments, blanks, magics)
    for i, ln in enumerate(body):
        s = ln.strip()
        if s.startswith(("import ", "from ")):
            end = i + 1
        elif s and not s.startswith(("#", "%")):
            break
    first_party = [i for i in range(end) if re.match(r"(import|from) jerimun\b", body[i])]
    straight = [i for i in first_party if body[i].startswith("import jerimun")]
    if straight:
        at = straight[-1] + 1
        insert = ["import jerimun.i18n"]
    elif first_party:
        at = first_party[0]
        while at > 0 and body[at - 1].lstrip().startswith("#"):
            at -= 1  # the comment above the import stays with it, a blank line apart (isort)
        insert = ["import jerimun.i18n"] + ([""] if body[at].lstrip().startswith("#") else [])
    else:
        at, insert = end, ["", "import jerimun.i18n"]
    body[at:at] = insert
    end += len(insert)
    call = f'jerimun.i18n.set_language("{lang}")'
    rest = body[end:]
    while rest and not rest[0].strip():
        rest.pop(0)
    body = body[:end] + ["", call] + ([""] + rest if rest else [])
    return [ln + "\n" for ln in body[:-1]] + [body[-1]]


def translated_notebook(path: Path, lang: str) -> tuple[dict[str, Any], list[Problem]]:
    """The notebook at ``path`` in ``lang`` (for a lab: the translated *solution*), set up to
    speak ``lang`` in its first code cell, with ``metadata.jerimun.lang``; and its problems."""
    lang = normalize(lang)
    try:
        nb = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InvalidInput(f"{path}: cannot read it as a notebook ({exc})") from None
    catalog = read_catalogue(catalogue_for(path, lang), lang)
    out, problems = translate_notebook(nb, catalog, name=path.name)
    for cell in out["cells"]:
        if cell.get("cell_type") == "code":
            cell["source"] = _set_language_lines(cell["source"], lang)
            break
    out.setdefault("metadata", {}).setdefault("jerimun", {})["lang"] = lang
    return out, problems


@dataclass
class LanguageReport:
    """What a release in one language wrote, or would change, or why it cannot go out."""

    lang: str
    written: list[Path] = field(default_factory=list)
    unchanged: list[Path] = field(default_factory=list)
    differs: list[Path] = field(default_factory=list)
    problems: dict[str, list[Problem]] = field(default_factory=dict)  # notebook -> problems

    @property
    def clean(self) -> bool:
        return not (self.written or self.differs or self.problems)


def _stub_line(line: str, lang: str) -> str:
    """A line the release wrote into a stub, in ``lang``: ``# YOUR CODE HERE``, ``YOUR ANSWER
    HERE`` and the default hint. The hint after the cell's id is already the translated one."""
    from jerimun.i18n import gettext, translate

    text = line.strip()
    if text.startswith(("# YOUR CODE HERE", "YOUR ANSWER HERE")):
        return translate(line, lang)
    if text.startswith("raise NotImplementedError(") or text.startswith('"'):
        default = "write your answer here"
        return line.replace(default, gettext(default, lang))
    return line


def _hints_note(lines: list[str], lang: str) -> list[str]:
    """A released hints block's opening comment (:data:`jerimun.hints.RELEASED_NOTE`) in
    ``lang``; any other cell unchanged."""
    from jerimun.course.hints import RELEASED_NOTE

    if "".join(lines).startswith(RELEASED_NOTE):
        note = translate(RELEASED_NOTE, lang)
        return [*note.splitlines(keepends=True), *lines[len(RELEASED_NOTE.splitlines()) :]]
    return lines


def released_text(path: Path, lang: str) -> tuple[str, list[Problem]]:
    """The released file for ``path`` in ``lang``: a student lab for a solution notebook (stubs,
    no hidden tests, by :func:`jerimun.course.release.release_notebook`), a stripped copy
    otherwise."""
    from jerimun.course.release import dumps, release_notebook

    nb, problems = translated_notebook(path, lang)
    if _is_lab(nb):
        student = release_notebook(nb, name=path.name)
        for cell in student["cells"]:
            if cell["metadata"]["jerimun"]["role"] == "answer":
                cell["source"] = [_stub_line(ln, lang) for ln in cell["source"]]
            elif cell["cell_type"] == "code":
                cell["source"] = _hints_note(cell["source"], lang)
    else:
        student = nb
        for cell in student["cells"]:
            if cell.get("cell_type") == "code":
                cell["outputs"], cell["execution_count"] = [], None
    return dumps(student), problems


def release_language(
    source: str | Path, dest: str | Path, lang: str, *, check: bool = False
) -> LanguageReport:
    """Write ``source``'s notebooks in ``lang`` into ``dest/<lang>/`` (``labs/pt-BR/``).

    Nothing is written when any notebook has a stale or missing translation: the report's
    ``problems`` name the notebook and the cells. With ``check=True`` nothing is written either;
    the report lists what differs from a fresh release.
    """
    from jerimun.course.release import solution_notebooks

    lang = normalize(lang)
    if lang == "en":
        raise InvalidInput("English is the source language: jerimun release SOURCE DEST")
    out_dir = Path(dest) / lang
    report = LanguageReport(lang)
    texts: dict[Path, str] = {}
    for path in solution_notebooks(Path(source)):
        text, problems = released_text(path, lang)
        if problems:
            report.problems[path.name] = problems
        texts[out_dir / path.name] = text
    if report.problems:
        return report
    for target, text in texts.items():
        old = target.read_text(encoding="utf-8") if target.is_file() else None
        if old == text:
            report.unchanged.append(target)
        elif check:
            report.differs.append(target)
        else:
            out_dir.mkdir(parents=True, exist_ok=True)
            target.write_text(text, encoding="utf-8")
            report.written.append(target)
    return report


def update_catalogues(source: str | Path, lang: str) -> dict[Path, list[str]]:
    """Bring the catalogues of ``source``'s notebooks in ``lang`` up to date with the English
    (see :func:`update_catalogue`); return what changed in each."""
    from jerimun.course.release import solution_notebooks

    lang = normalize(lang)
    changed: dict[Path, list[str]] = {}
    for path in solution_notebooks(Path(source)):
        nb = json.loads(path.read_text(encoding="utf-8"))
        po = catalogue_for(path, lang)
        catalog, changes = update_catalogue(nb, read_catalogue(po, lang), lang)
        write_catalogue(catalog, po)
        changed[po] = changes
    return changed
