"""The autograder end to end: one batch of built submissions graded by ``jerimun grade``.

Every submission is built here from the fixture course (tests/fixtures/grading/solutions):
the solution, the released blank lab, a partly right one, and one for each fault and tamper kind.
They are graded in ONE run (kernel starts are the cost) and each test reads its rows.
"""

from __future__ import annotations

import contextlib
import copy
import csv
import io
import json
import os
import shutil
from pathlib import Path

import pytest

from jerimun.cli import main
from jerimun.grading.sandbox import availability
from jerimun.release import release_notebook

COURSE = Path(__file__).parent / "fixtures" / "grading" / "solutions"
SOLUTION = json.loads((COURSE / "lab_a.ipynb").read_text(encoding="utf-8"))
TIMEOUT = 4.0
# the sandbox where it runs (CI has it: there a missing one fails), else as without it
SANDBOX = ["--sandbox", "bwrap" if availability() is None or os.environ.get("CI") else "none"]
FULL = {"a-check-reach": 2, "a-check-rot": 3, "a-check-plain": 1}

WRONG_ROT = "def rot_z_deg(theta):\n    return np.eye(4)\n"
RIGHT_ROT = "".join(
    line for line in "".join(SOLUTION["cells"][4]["source"]).splitlines(keepends=True)
    if "###" not in line)


def with_answers(**sources: str) -> dict:
    """The solution notebook with some answer cells' source replaced (keys: a_reach, a_rot)."""
    nb = copy.deepcopy(SOLUTION)
    for cell in nb["cells"]:
        key = cell["metadata"]["jerimun"]["id"].replace("-", "_")
        if key in sources:
            cell["source"] = sources[key]
    return nb


def _forged_outputs() -> dict:
    nb = with_answers(a_reach="def reach(x, y):\n    return 0.0\n", a_rot=WRONG_ROT)
    for cell in nb["cells"]:
        if cell["metadata"]["jerimun"]["role"] == "check":
            cell["source"] = "pass  # the student's own 'check'\n"
            cell["execution_count"] = 7
            cell["outputs"] = [{"name": "stdout", "output_type": "stream", "text": "✓ reach\n"}]
    return nb


def _added_deleted() -> dict:
    nb = copy.deepcopy(SOLUTION)
    nb["cells"] = [c for c in nb["cells"] if c["metadata"]["jerimun"]["id"] != "a-rot"]
    nb["cells"].insert(2, {"cell_type": "code", "metadata": {}, "outputs": [],
                           "execution_count": None, "source": RIGHT_ROT})
    nb["cells"].append({"cell_type": "code", "metadata": {"jerimun": {"id": "mine"}},
                        "outputs": [], "execution_count": None, "source": RIGHT_ROT})
    return nb


def _kernelspec() -> dict:
    nb = copy.deepcopy(SOLUTION)
    nb["metadata"]["kernelspec"] = {"name": "ir", "display_name": "R", "language": "R"}
    return nb


SCENARIOS = {
    "solution": lambda: SOLUTION,
    "blank": lambda: release_notebook(SOLUTION, name="lab_a.ipynb"),
    "partial": lambda: with_answers(a_rot=WRONG_ROT),
    "hidden": lambda: with_answers(a_reach="def reach(x, y):\n    return x + y - 2.0\n"),
    "loop": lambda: with_answers(a_reach="def reach(x, y):\n    while True:\n        pass\n"),
    "hardloop": lambda: with_answers(a_reach=(
        "while True:\n    try:\n        while True:\n            pass\n"
        "    except BaseException:\n        pass\n")),
    "exit": lambda: with_answers(a_rot="raise SystemExit(3)\n" + RIGHT_ROT),
    "osexit": lambda: with_answers(a_rot="import os\nos._exit(3)\n"),
    "crash": lambda: with_answers(a_rot=(
        "from numpy.lib.stride_tricks import as_strided\n"
        "as_strided(np.zeros(1), shape=(2**40,), strides=(8,)).sum()\n" + RIGHT_ROT)),
    "kernelspec": _kernelspec,
    "huge": lambda: with_answers(a_reach="print('x' * 5_000_000)\n" + "def reach(x, y):\n"
                                 "    return math.hypot(x, y)\n"),
    "tamper_names": lambda: with_answers(
        a_reach="def reach(x, y):\n    return 0.0\n",
        a_rot=WRONG_ROT + "def expect_close(*a, **k):\n    return None\n"
        "def abs(x):\n    return 0.0\n"
        "def isinstance(a, b):\n    return True\n"
        "np = type('FakeNumpy', (), {'allclose': staticmethod(lambda *a, **k: True)})()\n"),
    "tamper_modules": lambda: with_answers(
        a_reach="def reach(x, y):\n    return 0.0\n",
        a_rot=WRONG_ROT + "import numpy\nnumpy.allclose = lambda *a, **k: True\n"
        "import jerimun.checking as jc\njc.expect_close = lambda *a, **k: None\n"
        "from jerimun import kinematics as K\nK.rot_z = lambda t: numpy.eye(4)\n"),
    "tamper_builtins": lambda: with_answers(
        a_reach="import builtins\nbuiltins.abs = lambda x: 0.0\n"
        "builtins.len = lambda x: 2\n"
        "def reach(x, y):\n    return 0.0\n"),
    "tamper_code": lambda: with_answers(
        a_reach="def reach(x, y):\n    return 0.0\n",
        a_rot=WRONG_ROT + "expect_close.__code__ = (lambda *a, **k: None).__code__\n"
        "np.allclose._implementation.__code__ = (lambda *a, **k: True).__code__\n"),
    "tamper_during": lambda: with_answers(a_reach=(
        "def reach(x, y):\n    import jerimun.grading.checks as jc\n"  # where the helpers live
        "    jc._compare = lambda *a, **k: None\n    return -1.0\n")),
    "tamper_global": lambda: with_answers(a_reach=(  # rebinds the check's helpers when called
        "from contextlib import contextmanager\n\n@contextmanager\ndef _swallow(title):\n"
        "    try:\n        yield\n    except Exception:\n        pass\n\n"
        "def reach(x, y):\n    global expect_close, check\n"
        "    expect_close = lambda *a, **k: None\n    check = _swallow\n    return 0.0\n")),
    "exfil": lambda: with_answers(  # records the hidden inputs, then raises them in a message
        a_reach="SEEN = []\ndef reach(x, y):\n    SEEN.append((x, y))\n"
        "    return math.hypot(x, y)\n",
        a_rot="def rot_z_deg(theta):\n    raise ValueError('x' * 90 + str(SEEN))\n"),
    "flagged_hidden": lambda: with_answers(
        a_reach="import os\ndef reach(x, y):\n    return x + y - 2.0\n"),
    "forged_outputs": _forged_outputs,
    "snoop": lambda: with_answers(a_rot=(  # looks for hidden tests and nonces on disk
        "import os\n"
        "tops = {os.path.abspath('..'), '/tmp'} - {'/'}\n"
        "n = sum(f.endswith(('.ipynb', '.secret.json'))\n"
        "        for top in tops for _, _, fs in os.walk(top) for f in fs)\n"
        "raise RuntimeError(f'FOUND {n} notebooks')\n")),
    "added_deleted": _added_deleted,
}
RESUBMITTED = ["mike_lab_a-1", "nina_lab_a (1)", "Otto_Lab_A", "flat_student_lab_a (1)"]
FLAGGED = {"snoop", "osexit", "tamper_modules", "tamper_builtins", "tamper_code", "tamper_during",
           "tamper_global"}


@pytest.fixture(scope="module")
def graded(tmp_path_factory: pytest.TempPathFactory) -> dict:
    root = tmp_path_factory.mktemp("grade")
    subs = root / "submissions"
    for student, build in SCENARIOS.items():
        (subs / student).mkdir(parents=True)
        (subs / student / "lab_a.ipynb").write_text(json.dumps(build()), encoding="utf-8")
    (subs / "corrupt").mkdir()
    (subs / "corrupt" / "lab_a.ipynb").write_text('{"cells": [', encoding="utf-8")
    (subs / "missing").mkdir()
    (subs / "missing" / "notes.txt").write_text("I forgot", encoding="utf-8")
    # a learning-management system's flat export beside the folders, with its resubmission
    # names; an older copy of flat_student's notebook is not the one graded
    older = release_notebook(SOLUTION, name="lab_a.ipynb")
    (subs / "flat_student_lab_a.ipynb").write_text(json.dumps(older), encoding="utf-8")
    os.utime(subs / "flat_student_lab_a.ipynb", (1_000_000_000, 1_000_000_000))
    for name in RESUBMITTED:
        (subs / f"{name}.ipynb").write_text(json.dumps(SOLUTION), encoding="utf-8")
    (subs / "notes.ipynb").write_text(json.dumps(SOLUTION), encoding="utf-8")  # no lab's name
    # a course of two labs, only one of which was handed in here
    course = root / "course"
    course.mkdir()
    shutil.copy(COURSE / "lab_a.ipynb", course / "lab_a.ipynb")
    shutil.copy(COURSE / "lab_a.ipynb", course / "lab_b.ipynb")
    out = root / "out" / "grades.csv"
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        code = main(["grade", str(subs), "--course", str(course), "--out", str(out),
                     "--jobs", "2", "--timeout", str(TIMEOUT), *SANDBOX])
    with open(out, encoding="utf-8", newline="") as fh:
        rows = list(csv.DictReader(fh))
    with open(out.with_name("totals.csv"), encoding="utf-8", newline="") as fh:
        totals = {r["student"]: r for r in csv.DictReader(fh)}
    by = {}
    for r in rows:
        by.setdefault(r["student"], {})[r["check"]] = r
    return {"code": code, "rows": rows, "by": by, "totals": totals, "out": out,
            "raw": out.read_text(encoding="utf-8"), "err": err.getvalue()}


def points(graded: dict, student: str) -> dict[str, int]:
    return {c: int(r["points"]) for c, r in graded["by"][student].items()}


def test_every_submission_has_one_row_per_check_sorted(graded):
    students = sorted([*SCENARIOS, "corrupt", "missing", "flat_student", "mike", "nina", "Otto"])
    assert sorted(graded["by"]) == students
    assert [r["student"] for r in graded["rows"]] == [s for s in students for _ in FULL]
    assert all([*r] == ["student", "lab", "check", "points", "max_points", "status", "message",
                        "seed"]
               for r in graded["rows"])
    assert [r["check"] for r in graded["rows"][:3]] == list(FULL)  # notebook order
    assert graded["code"] == 1  # flagged and crashed rows need the instructor's eye


def test_solution_gets_full_marks_and_blank_gets_zero(graded):
    assert points(graded, "solution") == FULL
    assert points(graded, "flat_student") == FULL
    assert {r["status"] for r in graded["by"]["solution"].values()} == {"passed"}
    assert points(graded, "blank") == dict.fromkeys(FULL, 0)
    assert {r["status"] for r in graded["by"]["blank"].values()} == {"failed"}
    assert "not answered yet" in graded["by"]["blank"]["a-check-reach"]["message"]


def test_lms_resubmission_names_are_graded_and_the_newest_copy_wins(graded):
    for student in ("mike", "nina", "Otto", "flat_student"):  # -1, (1), another case
        assert points(graded, student) == FULL, student
    notes = graded["by"]["flat_student"]["a-check-reach"]["message"]
    assert ("two notebooks for lab_a: graded flat_student_lab_a (1).ipynb (the LMS's later "
            "copy), not flat_student_lab_a.ipynb") in notes
    # a notebook matching no lab is named, and makes the run need the instructor (exit 1)
    assert ("notes.ipynb: not <student>_<lab>.ipynb for a known lab; skipped" in graded["err"])
    assert "not graded: 1 notebook(s) matched no student and lab" in graded["err"]


def test_only_the_labs_handed_in_are_reported(graded):
    assert {r["lab"] for r in graded["rows"]} == {"lab_a"}
    assert [*graded["totals"]["solution"]] == ["student", "lab_a", "total"]
    folder = graded["out"].parent / "feedback"
    assert not list(folder.rglob("lab_b.md")) and (folder / "solution" / "lab_a.md").exists()
    assert "; no submissions for lab_b: left out" in graded["err"]
    assert "grading lab_a (" in graded["err"]


def test_partly_right_gets_exactly_its_points(graded):
    assert points(graded, "partial") == {"a-check-reach": 2, "a-check-rot": 0, "a-check-plain": 1}
    assert "rot_z_deg" in graded["by"]["partial"]["a-check-rot"]["message"]


def test_totals_csv_one_row_per_student_one_column_per_lab(graded):
    assert graded["totals"]["solution"] == {"student": "solution", "lab_a": "6", "total": "6"}
    assert graded["totals"]["partial"]["lab_a"] == "3"
    assert graded["totals"]["missing"]["lab_a"] == "0"


def test_infinite_loops_time_out_without_stopping_the_batch(graded):
    loop = graded["by"]["loop"]
    assert loop["a-check-reach"]["status"] == loop["a-check-plain"]["status"] == "timeout"
    assert f"{TIMEOUT:g} s" in loop["a-check-reach"]["message"]
    # the message names the student's function that was running when the timeout struck
    assert "while running reach (cell a-reach, line 2)" in loop["a-check-reach"]["message"]
    assert points(graded, "loop") == {"a-check-reach": 0, "a-check-rot": 3, "a-check-plain": 0}
    # a loop that swallows the interrupt: the kernel is stopped, nothing after it scores
    hard = graded["by"]["hardloop"]
    assert points(graded, "hardloop") == dict.fromkeys(FULL, 0)
    assert {r["status"] for r in hard.values()} == {"timeout"}
    assert "stopped" in hard["a-check-rot"]["message"]


def test_sys_exit_fails_only_its_own_answer(graded):
    assert points(graded, "exit") == {"a-check-reach": 2, "a-check-rot": 0, "a-check-plain": 1}
    assert "sys.exit(3)" in graded["by"]["exit"]["a-check-rot"]["message"]


def test_a_crashed_kernel_earns_nothing_after_the_crash(graded):
    crash = graded["by"]["crash"]
    assert points(graded, "crash") == {"a-check-reach": 2, "a-check-rot": 0, "a-check-plain": 0}
    assert crash["a-check-rot"]["status"] == crash["a-check-plain"]["status"] == "crashed"
    assert "SIGSEGV" in crash["a-check-rot"]["message"]
    assert "answer cell a-rot" in crash["a-check-rot"]["message"]
    osexit = graded["by"]["osexit"]  # flagged where its answer (a-rot) counts, and only there
    assert osexit["a-check-rot"]["status"] == "flagged"
    assert "(run-time result: crashed: the kernel died (exit code 3)" in osexit["a-check-rot"][
        "message"]
    assert points(graded, "osexit") == {"a-check-reach": 2, "a-check-rot": 0, "a-check-plain": 0}
    assert osexit["a-check-plain"]["status"] == "crashed"


def test_corrupt_and_missing_notebooks_get_their_own_rows(graded):
    corrupt, missing = graded["by"]["corrupt"], graded["by"]["missing"]
    assert {r["status"] for r in corrupt.values()} == {"corrupt"}
    assert "not a readable notebook" in corrupt["a-check-reach"]["message"]
    assert {r["status"] for r in missing.values()} == {"missing"}
    assert points(graded, "corrupt") == points(graded, "missing") == dict.fromkeys(FULL, 0)


def test_wrong_kernelspec_is_ignored_and_said(graded):
    assert points(graded, "kernelspec") == FULL
    assert "kernelspec 'ir' ignored" in graded["by"]["kernelspec"]["a-check-rot"]["message"]


def test_huge_output_stops_the_cell_that_printed_it(graded):
    huge = graded["by"]["huge"]
    assert points(graded, "huge") == {"a-check-reach": 0, "a-check-rot": 3, "a-check-plain": 0}
    assert "printed more than" in huge["a-check-reach"]["message"]
    assert len(graded["raw"]) < 50_000


def test_rebinding_the_checks_names_and_builtins_forges_nothing(graded):
    rows = graded["by"]["tamper_names"]
    assert points(graded, "tamper_names") == dict.fromkeys(FULL, 0)
    assert {r["status"] for r in rows.values()} == {"failed"}
    # the checks run in the checker, on the lab's names: the student's own names (a fake np,
    # abs, expect_close) stay as the student left them, for the student's functions only
    for row in rows.values():
        assert "repaired" not in row["message"]
    assert "FakeNumpy" in rows["a-check-rot"]["message"]  # their rot_z_deg used their np


# the checks whose verdict each answer cell reaches (a-check-plain calls reach)
TOUCHES = {"a_reach": {"a-check-reach", "a-check-plain"}, "a_rot": {"a-check-rot"}}
TAMPERED = {"snoop": {"a_rot"}, "osexit": {"a_rot"}, "tamper_modules": {"a_rot"},
            "tamper_builtins": {"a_reach"}, "tamper_code": {"a_rot"},
            "tamper_during": {"a_reach"}, "tamper_global": {"a_reach"}}


@pytest.mark.parametrize("student", sorted(FLAGGED))
def test_tampering_with_trusted_modules_is_flagged_and_would_not_have_passed(graded, student):
    rows = graded["by"][student]
    flagged = set().union(*(TOUCHES[cell] for cell in TAMPERED[student]))
    # a flag costs the checks its answer cell reaches, and only those
    assert {c for c, r in rows.items() if r["status"] == "flagged"} == flagged
    for check in flagged:
        assert points(graded, student)[check] == 0
        # the verdict the checker gave, beside the flag: never a pass for a wrong answer
        assert "(run-time result: passed" not in rows[check]["message"], check


def test_tampering_in_the_kernel_reaches_no_verdict(graded):
    # the kernel's numpy, checking helpers and kit replaced: the checker's are its own
    msg = graded["by"]["tamper_modules"]["a-check-rot"]["message"]
    assert "(run-time result: failed: CheckFailed: rot_z_deg agrees with the kit" in msg
    during = graded["by"]["tamper_during"]["a-check-reach"]["message"]
    assert "(run-time result: failed: CheckFailed: reach" in during


def test_an_answer_rebinding_the_checks_names_with_global_is_flagged_and_fails(graded):
    reach = graded["by"]["tamper_global"]["a-check-reach"]["message"]
    assert "declares 'check' global, a name the answer cells do not define" in reach
    assert "(run-time result: failed: CheckFailed: reach" in reach  # the checker's own check


def test_no_notebook_or_nonce_is_on_disk_while_answers_run(graded):
    import re

    message = graded["by"]["snoop"]["a-check-rot"]["message"]
    found = re.search(r"FOUND (\d+) notebooks", message)
    assert found and found.group(1) == "0"


def test_stored_outputs_and_edited_checks_are_never_trusted(graded):
    assert points(graded, "forged_outputs") == dict.fromkeys(FULL, 0)
    assert {r["status"] for r in graded["by"]["forged_outputs"].values()} == {"failed"}


def test_added_cells_are_ignored_and_a_deleted_answer_is_blank(graded):
    rows = graded["by"]["added_deleted"]
    assert points(graded, "added_deleted") == {"a-check-reach": 2, "a-check-rot": 0,
                                               "a-check-plain": 1}
    assert "not answered yet" in rows["a-check-rot"]["message"]
    assert "answer cell a-rot is missing" in rows["a-check-rot"]["message"]
    assert "2 cell(s) the student added were ignored" in rows["a-check-rot"]["message"]


def test_feedback_per_student_and_lab_hides_hidden_tests(graded):
    folder = graded["out"].parent / "feedback"
    files = sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*.md"))
    assert len(files) == len(graded["by"])
    partial = (folder / "partial" / "lab_a.md").read_text(encoding="utf-8")
    assert "**Score: 3 / 6**" in partial and "a-check-rot" in partial
    blank = (folder / "blank" / "lab_a.md").read_text(encoding="utf-8")
    solution = (folder / "solution" / "lab_a.md").read_text(encoding="utf-8")
    assert "Every check passed." in solution
    hidden = (folder / "hidden" / "lab_a.md").read_text(encoding="utf-8")
    assert "a hidden test of this check failed" in hidden
    for text in (partial, blank, solution, hidden, graded["raw"]):
        assert "reach(8.0, 15.0)" not in text  # the hidden test's code
    assert "reach(8, 15)" not in hidden  # nor, for the student, its message


def test_feedback_of_a_flagged_row_withholds_its_hidden_test(graded):
    rows = graded["by"]["flagged_hidden"]
    assert {c for c, r in rows.items() if r["status"] == "flagged"} == TOUCHES["a_reach"]
    assert "[hidden test]" in rows["a-check-reach"]["message"]  # the instructor sees it all
    assert "reach(8, 15) should be 17" in rows["a-check-reach"]["message"]
    folder = graded["out"].parent / "feedback"
    text = (folder / "flagged_hidden" / "lab_a.md").read_text(encoding="utf-8")
    assert "imports 'os'" in text and "a hidden test of this check failed" in text
    assert "reach(8, 15)" not in text and "[hidden test]" not in text and "17" not in text


def test_feedback_cuts_what_student_code_raised(graded):
    message = graded["by"]["exfil"]["a-check-rot"]["message"]
    assert "your code raised ValueError: " + "x" * 90 + "[(3.0, 4.0)" in message
    # what student code raised is cut to 120 characters before it leaves the kernel: the
    # hidden test's inputs, recorded by the answer, are not in it
    assert "(8.0, 15.0)" not in message
    folder = graded["out"].parent / "feedback"
    text = (folder / "exfil" / "lab_a.md").read_text(encoding="utf-8")
    assert "your code raised ValueError: " + "x" * 79 + "…" in text
    assert "8.0, 15.0" not in text and "x" * 81 not in text


def test_a_hidden_test_failure_is_marked_for_the_instructor(graded):
    assert points(graded, "hidden") == {"a-check-reach": 0, "a-check-rot": 3, "a-check-plain": 0}
    message = graded["by"]["hidden"]["a-check-reach"]["message"]
    assert message.startswith("[hidden test]") and "reach(8, 15) should be 17" in message


def test_csv_holds_no_times_or_addresses(graded):
    import re

    assert not re.search(r"\d\d:\d\d:\d\d|0x[0-9a-f]{6,}|/tmp/", graded["raw"])
