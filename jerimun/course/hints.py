"""Progressive hints: up to three per answer, shown one at a time, only when the student asks.

The instructor declares them once, in the solution notebook, in a given code cell (the *hints
block*) that holds nothing but this::

    from jerimun.hints import declare_hints, for_check, hint, hint_button

    declare_hints({
        "lab3-ik-up": [
            "Which of the triangle's angles does the paper use for θ2, and which for θ3?",
            "θ2 is measured from the vertical; α and γ from the shoulder's horizontal.",
            "Eq. 1.9 is printed garbled: what must θ4 be for a4 to stay level?",
        ],
    })

Each key is the id of an answer cell; each answer gets one to three hints, and none may repeat
a line of the answer's solution (the release refuses the notebook otherwise). ``jerimun release``
writes the block into the student's lab encoded (:func:`released_source`), so the hints are not
read before they are asked for; the grader runs the instructor's block and never asks.

In the lab the student asks with ``hint("lab3-ik-up")`` (each call shows the next one) or with a
button, ``hint_button("lab3-ik-up")``. A check cell that wants to repeat what was asked passes
``hint=for_check("lab3-ik-up")``: before any hint was asked that is only the pointer
``hint("lab3-ik-up") gives a first hint``, never a hint.

>>> declare_hints({"demo-sq": ["What is x times x?", "Python writes powers with **."]})
>>> for_check("demo-sq")
'hint("demo-sq") gives a first hint'
>>> hint("demo-sq")
Hint 1 of 2 (demo-sq): What is x times x?
>>> for_check("demo-sq")
'What is x times x?'
>>> hint("demo-sq"); hint("demo-sq")
Hint 2 of 2 (demo-sq): Python writes powers with **.
No more hints for demo-sq (2 of 2 shown): ask your instructor.
>>> reset("demo-sq")
"""

from __future__ import annotations

import ast
import base64
import json
import zlib
from collections.abc import Mapping, Sequence
from typing import Any

from jerimun.errors import InvalidInput
from jerimun.i18n import translate

__all__ = [
    "MAX_HINTS",
    "declare_hints",
    "for_check",
    "hint",
    "hint_button",
    "hints_shown",
    "released_source",
    "reset",
    "validate_hints",
]

MAX_HINTS = 3
#: The comment a released hints block starts with (in a translated lab, in its language).
RELEASED_NOTE = (
    f"# Hints: hint(\"<answer id>\") shows the next one (up to {MAX_HINTS} per answer),\n"
    "# or hint_button(\"<answer id>\") makes a button. They are stored encoded so that\n"
    "# you read each one only when you ask for it.\n"
)
_ENCODED_PREFIX = "jmh1:"

_HINTS: dict[str, list[str]] = {}
_SHOWN: dict[str, int] = {}


# ---- declaring ------------------------------------------------------------------------------
def _decode(blob: str) -> dict[str, list[str]]:
    try:
        if not blob.startswith(_ENCODED_PREFIX):
            raise ValueError("no prefix")
        raw = zlib.decompress(base64.b64decode(blob[len(_ENCODED_PREFIX):], validate=True))
        return json.loads(raw.decode("utf-8"))
    except (ValueError, zlib.error, UnicodeDecodeError) as exc:
        raise InvalidInput(
            "declare_hints() takes a dict {answer id: [hints]} or the encoded text a release "
            f"wrote; this text is neither ({exc})"
        ) from None


def _encode(spec: Mapping[str, Sequence[str]]) -> str:
    raw = json.dumps({k: list(v) for k, v in spec.items()}, ensure_ascii=False, sort_keys=True)
    return _ENCODED_PREFIX + base64.b64encode(zlib.compress(raw.encode("utf-8"), 9)).decode()


def validate_hints(spec: Any, *, answers: Mapping[str, str] | None = None,
                   where: str = "declare_hints") -> dict[str, list[str]]:
    """``spec`` checked: answer ids mapped to 1..3 non-empty hints; with ``answers`` (id ->
    solution text), every id must be an answer and no hint may contain a line of its solution.

    >>> validate_hints({"lab1-sq": ["one", "two", "three", "four"]})
    Traceback (most recent call last):
    ...
    jerimun.errors.InvalidInput: declare_hints: lab1-sq has 4 hints; 1 to 3 are allowed
    >>> validate_hints({"lab1-sq": ["return x * x"]}, answers={"lab1-sq": "    return x * x\\n"})
    Traceback (most recent call last):
    ...
    jerimun.errors.InvalidInput: declare_hints: hint 1 of lab1-sq gives the answer away: \
it contains the solution line 'return x * x'
    """
    if not isinstance(spec, Mapping) or not spec:
        raise InvalidInput(f"{where}: hints are a dict {{answer id: [1 to {MAX_HINTS} hints]}}; "
                           f"got {type(spec).__name__}")
    out: dict[str, list[str]] = {}
    for key, hints in spec.items():
        if not isinstance(key, str) or not key:
            raise InvalidInput(f"{where}: a key must be an answer cell's id; got {key!r}")
        if isinstance(hints, str) or not isinstance(hints, Sequence):
            raise InvalidInput(f"{where}: {key} must map to a list of hints; got {hints!r:.60}")
        if not 1 <= len(hints) <= MAX_HINTS:
            raise InvalidInput(f"{where}: {key} has {len(hints)} hints; 1 to {MAX_HINTS} are "
                               "allowed")
        for n, text in enumerate(hints, start=1):
            if not isinstance(text, str) or not text.strip():
                raise InvalidInput(f"{where}: hint {n} of {key} must be some text; got {text!r}")
        if answers is not None:
            if key not in answers:
                known = ", ".join(sorted(answers)) or "none"
                raise InvalidInput(f"{where}: {key} is not an answer cell of this notebook "
                                   f"(answers: {known})")
            _not_the_answer(key, hints, answers[key], where)
        out[key] = [t.strip() for t in hints]
    return out


def _not_the_answer(key: str, hints: Sequence[str], solution: str, where: str) -> None:
    lines = [ln.strip() for ln in solution.splitlines()]
    lines = [ln for ln in lines if len(ln) >= 8 and not ln.startswith("#")]
    for n, text in enumerate(hints, start=1):
        squashed = " ".join(text.split())
        for line in lines:
            if " ".join(line.split()) in squashed:
                raise InvalidInput(f"{where}: hint {n} of {key} gives the answer away: it "
                                   f"contains the solution line {line!r}")


def declare_hints(spec: Mapping[str, Sequence[str]] | str) -> None:
    """Make hints available to :func:`hint`: a dict {answer id: [hints]} or a release's text.

    Declaring again keeps how many of an answer's hints were already shown (re-running the
    cell does not hide them again).
    """
    data = _decode(spec) if isinstance(spec, str) else spec
    for key, hints in validate_hints(data).items():
        _HINTS[key] = hints
        _SHOWN[key] = min(_SHOWN.get(key, 0), len(hints))


def reset(answer_id: str | None = None) -> None:
    """Forget which hints were shown (of one answer, or of all)."""
    if answer_id is None:
        _SHOWN.clear()
    else:
        _SHOWN.pop(answer_id, None)


def _hints_of(answer_id: Any) -> list[str]:
    if not isinstance(answer_id, str) or answer_id not in _HINTS:
        known = ", ".join(sorted(_HINTS)) or "none yet: run the lab's hints cell first"
        raise InvalidInput(f"no hints for {answer_id!r}; hints exist for: {known}")
    return _HINTS[answer_id]


def hints_shown(answer_id: str) -> list[str]:
    """The hints of ``answer_id`` shown so far, in order."""
    return _hints_of(answer_id)[: _SHOWN.get(answer_id, 0)]


def for_check(answer_id: str) -> str:
    """What a check cell puts after "Hint:": the hints asked for so far, or, before any was
    asked, only how to ask (never a hint the student did not ask for)."""
    shown = hints_shown(answer_id) if answer_id in _HINTS else []
    if not shown:
        return translate(f'hint("{answer_id}") gives a first hint')
    return " / ".join(shown)


def next_hint(answer_id: str) -> str:
    """Reveal the next hint of ``answer_id`` and return the sentence that shows it."""
    hints = _hints_of(answer_id)
    n = _SHOWN.get(answer_id, 0)
    if n >= len(hints):
        return translate(
            f"No more hints for {answer_id} ({n} of {len(hints)} shown): ask your instructor."
        )
    _SHOWN[answer_id] = n + 1
    return translate(f"Hint {n + 1} of {len(hints)} ({answer_id}): ") + hints[n]


def hint(answer_id: str) -> None:
    """Show the next hint for answer ``answer_id`` (each call, one more; at most three)."""
    print(next_hint(answer_id))


def hint_button(answer_id: str) -> Any:
    """A button that shows the next hint of ``answer_id`` under it at each click (ipywidgets)."""
    import ipywidgets as w

    hints = _hints_of(answer_id)
    button = w.Button(description=translate(f"Hint ({len(hints)} available)"), icon="lightbulb-o",
                      layout=w.Layout(width="auto"))
    shown = w.HTML("")
    for n in range(_SHOWN.get(answer_id, 0)):
        shown.value += f"<p><b>{translate(f'Hint {n + 1}:')}</b> {_escape(hints[n])}</p>"

    def click(_: Any) -> None:
        n = _SHOWN.get(answer_id, 0)
        text = next_hint(answer_id)
        if n < len(hints):
            shown.value += f"<p><b>{translate(f'Hint {n + 1}:')}</b> {_escape(hints[n])}</p>"
        else:
            shown.value += f"<p><i>{_escape(text)}</i></p>"
        left = len(hints) - _SHOWN.get(answer_id, 0)
        button.description = (
            translate(f"Hint ({left} left)") if left else translate("No more hints")
        )
        button.disabled = not left

    button.on_click(click)
    box = w.VBox([button, shown])
    box.click = click  # for tests and for a keyboard shortcut: the same as a click
    return box


def _escape(text: str) -> str:
    import html

    return html.escape(text)


# ---- the release: the block goes out encoded ------------------------------------------------
def _block_spec(source: str) -> Any:
    """The dict literal of a hints block's ``declare_hints({...})``; None if not a hints block."""
    if "declare_hints" not in source:
        return None
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return None
    calls = [n for n in tree.body if isinstance(n, ast.Expr) and isinstance(n.value, ast.Call)
             and isinstance(n.value.func, ast.Name) and n.value.func.id == "declare_hints"]
    if len(calls) != 1 or len(calls[0].value.args) != 1:
        return None
    others = [n for n in tree.body if n is not calls[0]]
    names = ("jerimun.hints", "jerimun.course.hints")  # the released labs' path, and its home
    if not all(isinstance(n, ast.ImportFrom) and n.module in names for n in others):
        raise InvalidInput("a hints block holds only `from jerimun.hints import ...` and one "
                           "declare_hints({...}) call")
    arg = calls[0].value.args[0]
    if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
        return None  # already released
    try:
        return ast.literal_eval(arg)
    except ValueError:
        raise InvalidInput("declare_hints({...}) in a hints block takes a literal dict of "
                           "literal texts (no names or calls)") from None


def _solution_lines(source: str) -> str:
    """The lines inside an answer's ``### BEGIN SOLUTION`` ... ``### END SOLUTION`` regions."""
    keep, inside = [], False
    for line in source.splitlines():
        mark = line.strip()
        if mark.startswith("### BEGIN SOLUTION"):
            inside = True
        elif mark.startswith("### END SOLUTION"):
            inside = False
        elif inside:
            keep.append(line)
    return "\n".join(keep)


def released_source(lines: list[str], nb: Mapping[str, Any], where: str = "") -> list[str]:
    """The student version of a given cell: a hints block is checked and written encoded; any
    other cell comes back unchanged. For :func:`jerimun.course.release.release_notebook`."""
    source = "".join(lines)
    try:
        spec = _block_spec(source)
    except InvalidInput as exc:
        raise InvalidInput(f"{where}: {exc}") from None
    if spec is None:
        return lines
    answers = {}
    for cell in nb.get("cells", []):
        meta = cell.get("metadata", {}).get("jerimun", {})
        if meta.get("role") == "answer":
            text = cell.get("source", "")
            answers[meta.get("id")] = _solution_lines("".join(text) if isinstance(text, list)
                                                      else text)
    checked = validate_hints(spec, answers=answers, where=where or "hints block")
    out = [
        *RELEASED_NOTE.splitlines(keepends=True),
        "from jerimun.hints import declare_hints, for_check, hint, hint_button\n",
        "\n",
        f"declare_hints({_encode(checked)!r})",
    ]
    return out
