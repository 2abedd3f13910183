"""Written answers graded by hand: collected into review files, rows with status ``manual``,
the instructor's points added with ``--manual`` and counted in the totals.

One small course (the grading fixture plus two written answers) and four students, graded twice
by ``jerimun grade``: without scores, then with the review sheet filled in.
"""

from __future__ import annotations

import contextlib
import copy
import csv
import io
import json
from pathlib import Path

import pytest

from jerimun.cli import main
from jerimun.errors import InvalidInput
from jerimun.grading.course import load_course
from jerimun.grading.manual import read_scores, written_cells
from jerimun.release import release_notebook

FIXTURE = Path(__file__).parent / "fixtures" / "grading" / "solutions" / "lab_a.ipynb"
AUTO = 6  # the fixture's checks: 2 + 3 + 1


def written(cid, points, answer, question=None):
    meta = {"id": cid, "role": "answer", "manual": points}
    if question:
        meta["question"] = question
    return {"cell_type": "markdown", "metadata": {"jerimun": meta},
            "source": f"### BEGIN SOLUTION: a few sentences\n{answer}\n### END SOLUTION\n"}


def course_notebook() -> dict:
    nb = json.loads(FIXTURE.read_text(encoding="utf-8"))
    question = {"cell_type": "markdown", "metadata": {"jerimun": {"id": "a-q-why", "role":
                                                                  "given"}},
                "source": "**Question.** Why does atan(y/x) lose the quadrant?\n"}
    nb["cells"][3:3] = [question, written("a-why", 3, "y/x forgets the signs of x and y.")]
    nb["cells"].insert(-1, written("a-premise", 2, "No: the wrist needs 11 kgf·cm.",
                                   question="Is premise 2 met?"))
    return nb


def student(nb: dict, **texts: str) -> dict:
    out = copy.deepcopy(nb)
    for cell in out["cells"]:
        cid = cell["metadata"]["jerimun"]["id"]
        if cid in texts:
            cell["source"] = texts[cid]
    return out


def grade(root: Path, *extra: str) -> tuple[int, list[dict], dict, str]:
    out = root / "out" / "grades.csv"
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(["grade", str(root / "subs"), "--course", str(root / "course"), "--out",
                     str(out), "--jobs", "2", "--timeout", "10", *extra])
    with open(out, encoding="utf-8", newline="") as fh:
        rows = list(csv.DictReader(fh))
    with open(out.with_name("totals.csv"), encoding="utf-8", newline="") as fh:
        totals = {r["student"]: r for r in csv.DictReader(fh)}
    return code, rows, totals, err.getvalue()


@pytest.fixture(scope="module")
def course(tmp_path_factory) -> dict:
    root = tmp_path_factory.mktemp("manual")
    nb = course_notebook()
    (root / "course").mkdir()
    (root / "course" / "lab_a.ipynb").write_text(json.dumps(nb), encoding="utf-8")
    blank = release_notebook(nb, name="lab_a.ipynb")
    hostile = "```\n</pre><script>alert(1)</script>\n````\nsee above"
    subs = {
        "ann": student(nb),  # the solution itself: full auto marks, written text present
        "bob": student(blank, **{"a-why": "Because of the signs.\n", "a-premise": hostile}),
        "cyd": blank,  # hands in the blank lab
        "dan": student(blank, **{"a-why": "I think atan2."}),
    }
    dan = subs["dan"]
    dan["cells"] = [c for c in dan["cells"] if c["metadata"]["jerimun"]["id"] != "a-premise"]
    for name, sub in subs.items():
        (root / "subs" / name).mkdir(parents=True)
        (root / "subs" / name / "lab_a.ipynb").write_text(json.dumps(sub), encoding="utf-8")
    (root / "subs" / "eve").mkdir()  # a student folder without the notebook
    first = grade(root)
    sheet = root / "out" / "review" / "lab_a.csv"
    with open(sheet, encoding="utf-8", newline="") as fh:
        review = list(csv.DictReader(fh))
    filled = root / "scores.csv"
    marks = {("ann", "a-why"): "3", ("ann", "a-premise"): "2", ("bob", "a-why"): "1",
             ("bob", "a-premise"): "0", ("dan", "a-why"): "2"}
    with open(filled, "w", encoding="utf-8", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(review[0]))
        writer.writeheader()
        for row in map(dict, review):
            row["points"] = marks.get((row["student"], row["question"]), "")
            row["comment"] = "see me" if row["student"] == "bob" else ""
            writer.writerow(row)
    second = grade(root, "--manual", str(filled))
    return {"root": root, "first": first, "second": second, "review": review,
            "filled": filled, "hostile": hostile}


def rows_of(rows, name):
    return {r["check"]: r for r in rows if r["student"] == name}


def test_written_answers_are_rows_with_status_manual_in_notebook_order(course):
    _, rows, _, _ = course["first"]
    ann = [r["check"] for r in rows if r["student"] == "ann"]
    assert ann == ["a-why", "a-check-reach", "a-check-rot", "a-check-plain", "a-premise"]
    for name in ("ann", "bob", "cyd", "dan"):
        got = rows_of(rows, name)
        assert got["a-why"]["status"] == got["a-premise"]["status"] == "manual"
        assert got["a-why"]["max_points"] == "3" and got["a-premise"]["max_points"] == "2"
        assert got["a-why"]["points"] == "0"  # nothing until the instructor scores it
    assert "to be graded by hand" in rows_of(rows, "ann")["a-why"]["message"]
    assert "not answered" in rows_of(rows, "cyd")["a-why"]["message"]
    assert "cell is missing" in rows_of(rows, "dan")["a-premise"]["message"]
    assert {r["status"] for r in rows if r["student"] == "eve"} == {"missing"}


def test_the_review_sheet_holds_each_students_answer_verbatim(course):
    review = {(r["student"], r["question"]): r for r in course["review"]}
    assert set(review) == {(s, q) for s in ("ann", "bob", "cyd", "dan")
                           for q in ("a-why", "a-premise")}
    assert "\ny/x forgets the signs of x and y.\n" in review["ann", "a-why"]["answer"]
    assert review["bob", "a-why"]["answer"] == "Because of the signs."
    assert review["bob", "a-premise"]["answer"] == course["hostile"]
    assert review["cyd", "a-why"]["answer"].startswith("YOUR ANSWER HERE")
    assert all(r["points"] == "" for r in course["review"])


def test_the_review_text_groups_answers_by_question_and_renders_none_of_them(course):
    text = (course["root"] / "out" / "review" / "lab_a.md").read_text(encoding="utf-8")
    assert "## a-why (3 points)" in text and "> **Question.** Why does atan(y/x)" in text
    assert "> Is premise 2 met?" in text  # the question from the metadata
    assert text.index("### ann") < text.index("### bob")
    # the hostile answer sits inside a fence longer than any fence it holds
    block = text.split("### bob", 2)[2]
    assert "`````text\n" + course["hostile"] + "\n`````" in block


def test_scores_are_added_and_the_totals_include_them(course):
    code, rows, totals, err = course["second"]
    assert rows_of(rows, "ann")["a-why"]["points"] == "3"
    assert rows_of(rows, "ann")["a-premise"]["points"] == "2"
    assert rows_of(rows, "bob")["a-why"]["message"] == "graded by hand: 1 / 3: see me"
    assert rows_of(rows, "dan")["a-why"]["points"] == "2"
    assert rows_of(rows, "cyd")["a-why"]["points"] == "0"
    first_totals = course["first"][2]
    assert int(first_totals["ann"]["total"]) == AUTO
    assert int(totals["ann"]["total"]) == AUTO + 5
    assert int(totals["bob"]["total"]) == int(first_totals["bob"]["total"]) + 1
    assert int(totals["dan"]["total"]) == int(first_totals["dan"]["total"]) + 2
    # the regenerated sheet keeps the points, so the loop can go round again
    with open(course["root"] / "out" / "review" / "lab_a.csv", encoding="utf-8") as fh:
        again = {(r["student"], r["question"]): r["points"] for r in csv.DictReader(fh)}
    assert again["ann", "a-why"] == "3" and again["cyd", "a-why"] == ""


def test_feedback_shows_the_hand_score(course):
    text = (course["root"] / "out" / "feedback" / "bob" / "lab_a.md").read_text(encoding="utf-8")
    assert "| a-why | 1 / 3 | manual |" in text
    ann = (course["root"] / "out" / "feedback" / "ann" / "lab_a.md").read_text(encoding="utf-8")
    assert f"**Score: {AUTO + 5} / {AUTO + 5}**" in ann


@pytest.mark.parametrize(
    "line, says",
    [
        ("ann,lab_a,a-why,4,", "from 0 to 3"),
        ("ann,lab_a,a-why,1.5,", "whole number"),
        ("ann,lab_a,a-how,1,", "no written answer 'a-how'"),
        ("ann,lab_z,a-why,1,", "in lab 'lab_z'"),
        (",lab_a,a-why,1,", "no student"),
    ],
)
def test_a_bad_score_is_refused_before_grading_naming_the_line(course, tmp_path, line, says):
    sheet = tmp_path / "bad.csv"
    sheet.write_text("student,lab,question,points,comment\n" + line + "\n", encoding="utf-8")
    labs = load_course(course["root"] / "course")
    with pytest.raises(InvalidInput, match=says) as info:
        read_scores(sheet, labs)
    assert "line 2" in str(info.value)


def test_a_score_twice_or_without_the_columns_is_refused(course, tmp_path):
    labs = load_course(course["root"] / "course")
    sheet = tmp_path / "twice.csv"
    sheet.write_text("student,lab,question,points\nann,lab_a,a-why,1\nann,lab_a,a-why,2\n",
                     encoding="utf-8")
    with pytest.raises(InvalidInput, match="scored twice"):
        read_scores(sheet, labs)
    sheet.write_text("name,score\nann,3\n", encoding="utf-8")
    with pytest.raises(InvalidInput, match="student, lab, question, points"):
        read_scores(sheet, labs)


def test_a_score_for_a_student_who_handed_nothing_in_stops_the_run(course, tmp_path):
    sheet = tmp_path / "ghost.csv"
    sheet.write_text("student,lab,question,points\nzed,lab_a,a-why,1\n", encoding="utf-8")
    code, *_ = grade_code(course["root"], "--manual", str(sheet))
    assert code == 2


def grade_code(root: Path, *extra: str):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(["grade", str(root / "subs"), "--course", str(root / "course"), "--out",
                     str(root / "ghost" / "grades.csv"), "--jobs", "2", *extra])
    return code, err.getvalue()


def test_manual_marks_only_markdown_answer_cells():
    nb = course_notebook()
    nb["cells"][2]["metadata"]["jerimun"]["manual"] = 2  # a code answer cell
    with pytest.raises(InvalidInput, match="only markdown answer cells"):
        written_cells(nb, "lab_a")
    nb = course_notebook()
    nb["cells"][4]["metadata"]["jerimun"]["manual"] = 0
    with pytest.raises(InvalidInput, match="whole number >= 1"):
        written_cells(nb, "lab_a")
