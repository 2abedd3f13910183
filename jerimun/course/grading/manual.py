"""Written answers, graded by hand: collected into a review file per lab, scored from a CSV.

A *written* answer is a markdown answer cell whose metadata carries the points the instructor
gives by hand (``manual``), and optionally the question as the review should show it::

    {"id": "lab5-premise2", "role": "answer", "manual": 3,
     "question": "Is premise 2 (lifting 1 kg) met?"}

The release turns its solution region into ``YOUR ANSWER HERE`` as for any markdown answer.
``jerimun grade`` then, for every lab that has written answers:

1. collects each student's text into ``review/<lab>.md`` (to read: per question, every student's
   answer, shown verbatim in a fence so that nothing in it is rendered) and ``review/<lab>.csv``
   (student, lab, question, max_points, points, comment, answer: the sheet to fill in);
2. adds one row per student and written answer to ``grades.csv`` with status ``manual``: 0 points
   until scored; a blank answer is 0 and says so;
3. with ``--manual scores.csv`` (the filled sheet, or any CSV with the columns student, lab,
   question, points and optionally comment) gives those rows the instructor's points, so
   ``totals.csv`` and the feedback files include them. A score for an unknown student, lab or
   question, or outside 0..max, stops the run before anything is graded (exit 2).

>>> nb = {"cells": [
...   {"cell_type": "markdown", "source": "**Question.** Why atan2?",
...    "metadata": {"jerimun": {"id": "l-q", "role": "given"}}},
...   {"cell_type": "markdown", "source": "### BEGIN SOLUTION\\nSigns.\\n### END SOLUTION",
...    "metadata": {"jerimun": {"id": "l-why", "role": "answer", "manual": 2}}}]}
>>> [(w.id, w.points, w.question) for w in written_cells(nb)]
[('l-why', 2, '**Question.** Why atan2?')]
"""

from __future__ import annotations

import csv
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from jerimun.course.grading.similar import similar_groups
from jerimun.errors import InvalidInput

__all__ = [
    "REVIEW_COLUMNS",
    "Written",
    "add_manual_rows",
    "read_scores",
    "read_written",
    "written_cells",
]

STATUS = "manual"
REVIEW_COLUMNS = ("student", "lab", "question", "max_points", "points", "comment", "answer")
MAX_ANSWER_CHARS = 20_000
_QUESTION_CHARS = 300


@dataclass(frozen=True)
class Written:
    """One written answer of a lab: its cell id, points, question and position in the notebook."""

    id: str
    points: int
    question: str
    index: int
    #: the instructor's answer (the solution region), and the rubric: ((points, text), ...)
    model: str = ""
    rubric: tuple[tuple[float, str], ...] = ()


def _model(text: str) -> str:
    """The text between ``### BEGIN SOLUTION`` and ``### END SOLUTION`` (every region)."""
    out, inside = [], False
    for line in text.splitlines():
        if line.strip().startswith("### BEGIN SOLUTION"):
            inside = True
        elif line.strip().startswith("### END SOLUTION"):
            inside = False
        elif inside:
            out.append(line)
    return "\n".join(out).strip()


def _rubric(meta: Mapping[str, Any], where: str) -> tuple[tuple[float, str], ...]:
    items = meta.get("rubric", [])
    if not isinstance(items, list):
        raise InvalidInput(f"{where}: 'rubric' is a list of {{\"points\": 1, \"text\": "
                           f"\"...\"}} items; got {items!r}")
    out = []
    for item in items:
        points = item.get("points") if isinstance(item, dict) else None
        text = item.get("text") if isinstance(item, dict) else None
        if (isinstance(points, bool) or not isinstance(points, (int, float)) or points < 0
                or not isinstance(text, str) or not text.strip()):
            raise InvalidInput(f"{where}: a rubric item needs points >= 0 and a text; got "
                               f"{item!r}")
        out.append((points, " ".join(text.split())))
    return tuple(out)


def _text(cell: Mapping[str, Any]) -> str:
    src = cell.get("source", "")
    return "".join(str(s) for s in src) if isinstance(src, list) else str(src)


def written_cells(nb: Mapping[str, Any], name: str = "") -> list[Written]:
    """The written answers of solution notebook ``nb``, in order; raises InvalidInput on a
    ``manual`` key that is not a positive whole number or sits on another kind of cell."""
    found = []
    previous = ""
    for index, cell in enumerate(nb.get("cells", [])):
        meta = cell.get("metadata", {}).get("jerimun", {})
        if "manual" in meta:
            where = f"{name + ': ' if name else ''}cell {index} ({meta.get('id')})"
            points = meta["manual"]
            if isinstance(points, bool) or not isinstance(points, int) or points < 1:
                raise InvalidInput(f"{where}: 'manual' is the points given by hand, a whole "
                                   f"number >= 1; got {points!r}")
            if meta.get("role") != "answer" or cell.get("cell_type") != "markdown":
                raise InvalidInput(f"{where}: only markdown answer cells are graded by hand "
                                   f"('manual'); this one is a {cell.get('cell_type')} "
                                   f"{meta.get('role')} cell")
            question = meta.get("question") or previous or meta.get("id")
            found.append(Written(str(meta["id"]), points, str(question)[:_QUESTION_CHARS], index,
                                 _model(_text(cell)), _rubric(meta, where)))
        if cell.get("cell_type") == "markdown" and meta.get("role") == "given":
            previous = " ".join(_text(cell).split())
    return found


def _blank_texts(nb: Mapping[str, Any]) -> dict[str, str]:
    from jerimun.course.release import release_notebook

    student = release_notebook(dict(nb, nbformat=4))
    return {c["metadata"]["jerimun"]["id"]: _text(c).strip() for c in student["cells"]}


def read_written(path: Path, written: Sequence[Written], *, root: str | Path | None = None
                 ) -> dict[str, str]:
    """The student's text of each written answer (by id) in notebook ``path``; an answer whose
    cell is missing, or is no longer markdown, is left out. Text is cut to 20,000 characters.
    The file is read as :func:`~jerimun.course.grading.reading.load_notebook` reads it (``root``:
    the
    submissions folder); one it refuses gives no answers."""
    from jerimun.course.grading.reading import Unreadable, load_notebook

    try:
        nb = load_notebook(path, root)
    except Unreadable:
        return {}
    wanted = {w.id for w in written}
    out: dict[str, str] = {}
    for cell in nb.get("cells", []) if isinstance(nb, dict) else []:
        if not isinstance(cell, dict) or cell.get("cell_type") != "markdown":
            continue
        meta = cell.get("metadata", {})
        jm = meta.get("jerimun", {}) if isinstance(meta, dict) else {}
        cid = jm.get("id") if isinstance(jm, dict) else None
        if cid in wanted and cid not in out:
            out[cid] = _text(cell)[:MAX_ANSWER_CHARS]
    return out


# ---- the instructor's scores -------------------------------------------------------------------
PRECISION_WORDS = {"whole": "a whole number", "half": "a multiple of 0.5",
                   "hundredths": "a number with at most two decimals"}


def _score(raw: str, precision: str) -> int | float | None:
    """``raw`` as points at ``precision`` (whole, half, hundredths), or None if it is not."""
    from decimal import Decimal, InvalidOperation

    if not re.fullmatch(r"\d+(?:[.,]\d+)?", raw):
        return None
    try:
        value = Decimal(raw.replace(",", "."))
    except InvalidOperation:
        return None
    step = {"whole": Decimal(1), "half": Decimal("0.5"), "hundredths": Decimal("0.01")}[precision]
    if value % step:
        return None
    return int(value) if value == value.to_integral_value() else float(value)


def read_scores(paths: str | Path | Iterable[str | Path] | None, labs: Sequence[Any],
                precision: str = "whole") -> dict[tuple[str, str, str], tuple[int | float, str]]:
    """``{(student, lab, question id): (points, comment)}`` from one or more score CSVs.

    Each needs the columns student, lab, question and points (comment optional; other columns,
    such as the review sheet's answer, are ignored). A row with empty points is not scored yet.
    Labs and questions are checked against the course ``labs`` (:class:`~jerimun.course.grading.
    course.Lab`), points against 0..max at the course file's ``precision`` ("whole", "half":
    1.5, "hundredths": 1.25; a decimal comma is read too), here, before any grading starts.
    """
    if paths is None:
        return {}
    if isinstance(paths, (str, Path)):
        paths = [paths]
    maxima = {(lab.name, w.id): w.points for lab in labs
              for w in written_cells(lab.nb, lab.name)}
    scores: dict[tuple[str, str, str], tuple[int | float, str]] = {}
    for path in paths:
        path = Path(path)
        try:
            with open(path, newline="", encoding="utf-8-sig") as fh:
                reader = csv.DictReader(fh)
                header = list(reader.fieldnames or [])
                rows = list(reader)
        except (OSError, UnicodeDecodeError, csv.Error) as exc:
            raise InvalidInput(f"{path}: cannot read the scores CSV ({exc})") from None
        missing = [c for c in ("student", "lab", "question", "points") if c not in header]
        if missing:
            raise InvalidInput(f"{path}: the scores CSV needs the columns student, lab, question, "
                               f"points (and may have comment); {', '.join(missing)} missing")
        for n, row in enumerate(rows, start=2):
            where = f"{path}, line {n}"
            from jerimun.course.grading.results import uncell_text

            student = uncell_text((row.get("student") or "").strip())
            lab = (row.get("lab") or "").strip()
            qid, raw = (row.get("question") or "").strip(), (row.get("points") or "").strip()
            if not raw:
                continue  # not scored yet
            if (lab, qid) not in maxima:
                known = ", ".join(f"{la} {q}" for la, q in sorted(maxima)) or "none"
                raise InvalidInput(f"{where}: no written answer {qid!r} in lab {lab!r}; the "
                                   f"course has: {known}")
            most = maxima[lab, qid]
            value = _score(raw, precision)
            if value is None or value > most:
                raise InvalidInput(f"{where}: points for {student} {lab} {qid} must be "
                                   f"{PRECISION_WORDS[precision]} from 0 to {most} (the course "
                                   f"file's grading.manual_precision is {precision!r}); "
                                   f"got {raw!r}")
            if not student:
                raise InvalidInput(f"{where}: no student named")
            key = (student, lab, qid)
            if key in scores:
                raise InvalidInput(f"{where}: {student} {lab} {qid} is scored twice")
            comment = uncell_text(" ".join((row.get("comment") or "").split()))
            scores[key] = (value, comment[:400])
    return scores


# ---- rows and review files ---------------------------------------------------------------------
def _blank(text: str, stub: str) -> bool:
    body = text.strip()
    return not body or body == stub


def add_manual_rows(rows: list[Any], labs: Sequence[Any], subs: Sequence[Any],
                    scores: Mapping[tuple[str, str, str], tuple[int | float, str]],
                    review: Path | None, *, root: str | Path | None = None,
                    unread: Iterable[tuple[str, str]] = ()) -> tuple[list[Any], list[Path]]:
    """``rows`` (grades.csv's, sorted) with one ``manual`` row per student and written answer
    merged in at the answer's place in the notebook; and the review files written.

    ``subs``: the :class:`~jerimun.course.grading.submissions.Submission` list of this run;
    ``scores`` from :func:`read_scores`. A score for a student this run does not know raises
    InvalidInput.
    """
    from jerimun.course.grading.results import Row

    unread = set(unread)  # (student, lab) whose file was refused or corrupt: not read again
    graded = {lab.name for lab in labs}
    known = {(s.student, s.lab) for s in subs}
    for student, lab, _qid in scores:
        if lab in graded and (student, lab) not in known:
            raise InvalidInput(f"the scores name student {student!r} for {lab}, who handed "
                               f"nothing in here (students: "
                               f"{', '.join(sorted({s for s, _ in known})) or 'none'})")
    position: dict[tuple[str, str], int] = {}
    new_rows: list[Any] = []
    reviews: list[Path] = []
    for lab in labs:
        written = written_cells(lab.nb, lab.name)
        for c in lab.checks:
            position[lab.name, c.id] = c.index
        if not written:
            continue
        for w in written:
            position[lab.name, w.id] = w.index
        stubs = _blank_texts(lab.nb)
        sheet: list[dict[str, Any]] = []
        for sub in (s for s in subs if s.lab == lab.name):
            bad = getattr(sub, "refused", "") or (sub.student, lab.name) in unread
            texts = read_written(sub.path, written, root=root) if (
                sub.path is not None and not bad) else {}
            for w in written:
                text = texts.get(w.id, "")
                points, comment = scores.get((sub.student, lab.name, w.id), (None, ""))
                told = None  # the student's feedback says the same, but no instructor's paths
                if sub.path is None:
                    status, message = "missing", "no notebook handed in"
                elif bad:
                    status, message = "corrupt", "the notebook was not read (see its other rows)"
                elif w.id not in texts:
                    status, message = STATUS, "the written answer's cell is missing: not answered"
                elif _blank(text, stubs.get(w.id, "")):
                    status, message = STATUS, "not answered (the cell is as released)"
                else:
                    status, message = STATUS, (f"to be graded by hand: see review/{lab.name}.md, "
                                               f"score it in review/{lab.name}.csv")
                    told = "to be graded by hand"
                if points is not None and status == STATUS:  # the instructor's word is final
                    message = f"graded by hand: {points} / {w.points}" + (
                        f": {comment}" if comment else "")
                    told = None
                got = points if (points is not None and status == STATUS) else 0
                new_rows.append(Row(sub.student, lab.name, w.id, got, w.points, status, message,
                                    feedback=told))
                if sub.path is not None:
                    sheet.append({"student": sub.student, "lab": lab.name, "question": w.id,
                                  "max_points": w.points, "points": "" if points is None
                                  else points, "comment": comment, "answer": text.strip(),
                                  "_title": w.question})
        if review is not None:
            reviews += _write_review(Path(review), lab.name, written, sheet)
    merged = sorted([*rows, *new_rows],
                    key=lambda r: (r.student, r.lab, position.get((r.lab, r.check), 10**9)))
    return merged, reviews


def points_text(value: float) -> str:
    from jerimun.course.grading.results import points_text as text

    return text(value)


def _fence(text: str) -> str:
    longest = max((len(m) for m in re.findall(r"`+|~+", text)), default=0)
    fence = "`" * max(3, longest + 1)
    return f"{fence}text\n{text}\n{fence}"


def _write_review(folder: Path, lab: str, written: Sequence[Written],
                  sheet: list[dict[str, Any]]) -> list[Path]:
    from jerimun.course.grading.results import cell_text, md_text

    folder.mkdir(parents=True, exist_ok=True)
    table = folder / f"{lab}.csv"
    with open(table, "w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh, lineterminator="\n")
        writer.writerow(REVIEW_COLUMNS)
        for row in sheet:
            writer.writerow([cell_text(row[c]) for c in REVIEW_COLUMNS])
    lines = [f"# {lab}: written answers to grade by hand", "",
             f"Fill in the points (and a comment if you like) in `{table.name}`, then grade again "
             f"with `--manual {table.as_posix()}`. Answers are shown as the students wrote them, "
             "unrendered.", ""]
    for w in written:
        lines += [f"## {w.id} ({w.points} points)", "", f"> {w.question}", ""]
        if w.model:
            lines += ["**Model answer** (from the solution):", "", _fence(w.model), ""]
        if w.rubric:
            lines += ["**Rubric:**", "", *(f"- [{points_text(p)}] {t}" for p, t in w.rubric), ""]
        looks = similar_groups({r["student"]: r["answer"] for r in sheet
                                if r["question"] == w.id and str(r["answer"]).strip()
                                and not str(r["answer"]).startswith("YOUR ANSWER HERE")})
        if looks:
            lines += ["**Answers alike, for a look** (the same text once case, accents, "
                      "punctuation and spacing are set aside, or nearly):", ""]
            lines += [f"- {', '.join(g.students)}: {g.how}" for g in looks] + [""]
        for row in (r for r in sheet if r["question"] == w.id):
            score = f" — scored {row['points']} / {w.points}" if row["points"] != "" else ""
            lines += [f"### {md_text(row['student'])}{score}", "",
                      _fence(row["answer"] or "(blank)"), ""]
    text_path = folder / f"{lab}.md"
    text_path.write_text("\n".join(lines), encoding="utf-8")
    return [text_path, table]
