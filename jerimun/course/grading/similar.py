"""Answers that are the same, or nearly, across students: listed for the instructor to look at.

Nothing is decided here: two students may well write the same short answer. The review file
lists the groups, the instructor reads them.

Written answers are compared after :func:`normal_text` (case, accents, punctuation and spacing
set aside); code answers after :func:`normal_code` (comments, blank lines and spacing set aside,
names kept). Two answers are *nearly* the same when their normal forms agree to 90 % or more
(``difflib``'s ratio); very short answers (under 40 characters once normalised) only count when
identical.

>>> normal_text("Signs,  of X & y!")
'signs of x y'
>>> normal_code("def f(x):  # mine\\n\\n    return  x+1\\n")
'def f(x):\\nreturn x+1'
>>> [(g.students, g.how) for g in similar_groups({"ann": "The signs of x and y are lost.",
...     "bob": "the signs of X and Y are lost", "cyd": "Something else entirely here."})]
[(('ann', 'bob'), 'the same text')]
"""

from __future__ import annotations

import difflib
import io
import re
import tokenize
import unicodedata
from collections.abc import Callable, Mapping
from dataclasses import dataclass

__all__ = ["Group", "normal_code", "normal_text", "similar_groups"]

NEAR = 0.9
SHORT = 40


@dataclass(frozen=True)
class Group:
    """Students whose answers are alike, and how (``the same text`` or ``nearly the same``)."""

    students: tuple[str, ...]
    how: str


def normal_text(text: str) -> str:
    """Text without case, accents, punctuation or repeated spaces."""
    text = unicodedata.normalize("NFKD", text)
    text = "".join(ch for ch in text if not unicodedata.combining(ch)).casefold()
    return " ".join(re.sub(r"[^\w\s]", " ", text).split())


def normal_code(source: str) -> str:
    """Code without comments, blank lines or spacing differences (one line per statement line)."""
    try:
        tokens = [t for t in tokenize.generate_tokens(io.StringIO(source).readline)
                  if t.type != tokenize.COMMENT]
        source = tokenize.untokenize(tokens)
    except (tokenize.TokenError, IndentationError, SyntaxError):
        pass
    lines = []
    for line in source.splitlines():
        line = " ".join(line.split())
        if line:
            lines.append(re.sub(r" ?([^\w ]) ?", r"\1", line))
    return "\n".join(lines)


def similar_groups(answers: Mapping[str, str], normal: Callable[[str], str] = normal_text,
                   ignore: tuple[str, ...] = ()) -> list[Group]:
    """Groups of students (sorted) whose answers are the same or nearly, once normalised.

    ``ignore``: texts that are no one's own answer (the released stub, the model answer).
    """
    skip = {normal(t) for t in ignore}
    forms = {s: normal(a) for s, a in sorted(answers.items())}
    forms = {s: f for s, f in forms.items() if f and f not in skip}
    groups: list[Group] = []
    by_form: dict[str, list[str]] = {}
    for student, form in forms.items():
        by_form.setdefault(form, []).append(student)
    same = [tuple(v) for v in by_form.values() if len(v) > 1]
    groups += [Group(g, "the same text") for g in same]
    reps = sorted(by_form)
    seen: set[tuple[str, ...]] = set()
    for i, a in enumerate(reps):
        for b in reps[i + 1:]:
            if min(len(a), len(b)) < SHORT:
                continue
            matcher = difflib.SequenceMatcher(None, a, b, autojunk=False)
            if matcher.real_quick_ratio() < NEAR or matcher.quick_ratio() < NEAR:
                continue
            ratio = matcher.ratio()
            if ratio >= NEAR:
                students = tuple(sorted(by_form[a] + by_form[b]))
                if students not in seen:
                    seen.add(students)
                    groups.append(Group(students, f"nearly the same ({ratio:.0%} alike)"))
    return sorted(groups, key=lambda g: g.students)
