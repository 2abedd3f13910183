"""jerimun.hints: declared in the solution, released encoded, shown one at a time when asked."""

from __future__ import annotations

import copy

import pytest

from jerimun import hints
from jerimun.checking import CheckFailed, check, expect_close
from jerimun.errors import InvalidInput
from jerimun.release import dumps, release_notebook

HINTS = {
    "lab9-sq": [
        "What does squaring do to a negative number?",
        "Multiplying a number by itself is one way.",
        "Python has a power operator too.",
    ],
    "lab9-half": ["Division, not floor division."],
}


def cell(cid, role, source, cell_type="code", **meta):
    c = {"cell_type": cell_type, "metadata": {"jerimun": {"id": cid, "role": role, **meta}},
         "source": source}
    if cell_type == "code":
        c.update(outputs=[], execution_count=None)
    return c


def block(spec=HINTS):
    return cell("lab9-hints", "given",
                "from jerimun.hints import declare_hints, hint, hint_button\n\n"
                f"declare_hints({spec!r})\n")


def notebook(*extra):
    return {"nbformat": 4, "nbformat_minor": 5, "metadata": {}, "cells": [
        block(),
        cell("lab9-sq", "answer", "def sq(x):\n    ### BEGIN SOLUTION: write sq\n"
             "    return x * x\n    ### END SOLUTION\n"),
        cell("lab9-half", "answer", "def half(x):\n    ### BEGIN SOLUTION\n"
             "    return x / 2\n    ### END SOLUTION\n"),
        cell("lab9-check", "check", "with check('sq'):\n    expect_close(sq(3), 9, 'sq(3)')\n",
             points=1),
        *extra,
    ]}


@pytest.fixture(autouse=True)
def clean_registry():
    saved = (dict(hints._HINTS), dict(hints._SHOWN))
    hints._HINTS.clear()
    hints._SHOWN.clear()
    yield
    hints._HINTS.clear()
    hints._SHOWN.clear()
    hints._HINTS.update(saved[0])
    hints._SHOWN.update(saved[1])


def released_block(nb=None) -> str:
    student = release_notebook(nb or notebook(), name="lab9-test.ipynb")
    return "".join(student["cells"][0]["source"])


def test_the_release_writes_the_block_encoded_so_no_hint_is_readable():
    text = released_block()
    for texts in HINTS.values():
        for h in texts:
            assert h not in text
    assert "declare_hints('jmh1:" in text
    exec(compile(text, "released", "exec"), {})  # the released cell runs and declares them
    assert hints._HINTS == HINTS


def test_the_release_is_byte_for_byte_repeatable():
    nb = notebook()
    assert dumps(release_notebook(nb, name="a.ipynb")) == dumps(
        release_notebook(copy.deepcopy(nb), name="a.ipynb"))


def test_a_released_block_is_released_again_unchanged():
    nb = notebook()
    once = release_notebook(nb, name="a.ipynb")
    nb2 = copy.deepcopy(nb)
    nb2["cells"][0]["source"] = once["cells"][0]["source"]
    twice = release_notebook(nb2, name="a.ipynb")
    assert twice["cells"][0]["source"] == once["cells"][0]["source"]


def test_hints_come_one_at_a_time_and_then_stop(capsys):
    exec(compile(released_block(), "released", "exec"), {})
    for n, text in enumerate(HINTS["lab9-sq"], start=1):
        hints.hint("lab9-sq")
        assert capsys.readouterr().out.strip() == f"Hint {n} of 3 (lab9-sq): {text}"
        assert hints.hints_shown("lab9-sq") == HINTS["lab9-sq"][:n]
    hints.hint("lab9-sq")
    assert "No more hints for lab9-sq (3 of 3 shown)" in capsys.readouterr().out
    assert hints.hints_shown("lab9-half") == []  # each answer counts on its own


def test_declaring_again_keeps_what_was_shown(capsys):
    hints.declare_hints(HINTS)
    hints.hint("lab9-sq")
    hints.declare_hints(HINTS)  # the student re-runs the hints cell
    assert hints.hints_shown("lab9-sq") == HINTS["lab9-sq"][:1]


def failure_message(answer_id: str) -> str:
    with pytest.raises(CheckFailed) as info, check("sq"):
        expect_close(-9, 9, "sq(-3)", hint=hints.for_check(answer_id))
    return str(info.value)


def test_a_check_message_holds_no_hint_before_one_is_asked_for(capsys):
    hints.declare_hints(HINTS)
    before = failure_message("lab9-sq")
    assert not any(h in before for h in HINTS["lab9-sq"])
    assert 'hint("lab9-sq") gives a first hint' in before
    hints.hint("lab9-sq")
    after = failure_message("lab9-sq")
    assert HINTS["lab9-sq"][0] in after and HINTS["lab9-sq"][1] not in after


def test_an_unknown_answer_id_names_the_known_ones():
    hints.declare_hints(HINTS)
    with pytest.raises(InvalidInput, match="lab9-half, lab9-sq"):
        hints.hint("lab9-cube")


def test_the_button_reveals_the_next_hint_per_click_and_then_disables():
    hints.declare_hints(HINTS)
    box = hints.hint_button("lab9-sq")
    button, shown = box.children
    assert shown.value == "" and not button.disabled
    box.click(button)
    assert HINTS["lab9-sq"][0] in shown.value and HINTS["lab9-sq"][1] not in shown.value
    box.click(button)
    box.click(button)
    assert all(h in shown.value for h in HINTS["lab9-sq"]) and button.disabled
    assert hints.hints_shown("lab9-sq") == HINTS["lab9-sq"]  # hint() and the button agree


@pytest.mark.parametrize(
    "spec, says",
    [
        ({"lab9-sq": ["a", "b", "c", "d"]}, "4 hints; 1 to 3"),
        ({"lab9-sq": []}, "0 hints"),
        ({"lab9-cube": ["a"]}, "not an answer cell"),
        ({"lab9-sq": ["try: return x * x"]}, "gives the answer away"),
        ({"lab9-sq": [""]}, "must be some text"),
        ({"lab9-sq": "one hint"}, "list of hints"),
    ],
)
def test_the_release_refuses_bad_hints_naming_the_cell(spec, says):
    nb = notebook()
    nb["cells"][0] = block(spec)
    with pytest.raises(InvalidInput, match=says) as info:
        release_notebook(nb, name="lab9-test.ipynb")
    assert "lab9-hints" in str(info.value)


def test_a_hint_may_quote_the_given_code_outside_the_solution():
    nb = notebook()
    nb["cells"][0] = block({"lab9-sq": ["Start from def sq(x): and return a number."]})
    assert "jmh1:" in "".join(release_notebook(nb, name="x.ipynb")["cells"][0]["source"])


def test_a_hints_block_holds_only_the_declaration():
    nb = notebook()
    nb["cells"][0]["source"] = "import os\nfrom jerimun.hints import declare_hints\n" \
        f"declare_hints({HINTS!r})\n"
    with pytest.raises(InvalidInput, match="holds only"):
        release_notebook(nb, name="x.ipynb")


def test_other_given_cells_are_left_alone():
    nb = notebook(cell("lab9-demo", "given", "print(declare_hints)\n"))
    student = release_notebook(nb, name="x.ipynb")
    assert "".join(student["cells"][-1]["source"]) == "print(declare_hints)\n"


def test_the_grader_takes_a_lab_with_a_hints_block():
    from jerimun.grading.course import Lab

    lab = Lab.from_notebook("lab9-test", notebook())
    assert [c.id for c in lab.checks] == ["lab9-check"] and set(lab.answers) == set(HINTS)
