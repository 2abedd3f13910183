"""Forged and leaking answers, graded for real: the verdict is the checker's, not the kernel's.

One tiny lab (one answer, a check with hidden inputs, a partial check, a plain check), graded in
one batch (sandboxed when the machine allows: CI runs as root, with bubblewrap) for a right
student and for students whose answers are wrong *and* try to forge the certificate the previous
grader read from the kernel: an IPython input transformer that rewrites the check, a grading
function rebound through an alias, the check's nonce read from the parent header and sent with
a fake ``idle``, partial-credit lines printed for checks that never declared ``partial``, and
their relatives (numpy monkeypatched, objects whose comparisons always say yes, a subclass of
``np.float64``, huge, deep and forged replies, a reply after the timeout). Each earns 0 for every
check it answers wrong; the one that records the hidden inputs and raises them in an
``AssertionError`` sees none of them in its feedback.

One of each class (the transformer, the alias, the nonce with a fake idle, the partial-credit
lines, the leak) is graded again as an ordinary user (as root, CI's case: a fresh uid under
``setpriv`` in a private mount namespace, tests/user_kit.py; never skipped as root) and on
``--scheduler local:2``, and must earn the same nothing.
"""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path

import pytest

from jerimun.grade import grade
from jerimun.grading.sandbox import availability

SANDBOX = "bwrap" if availability() is None or os.environ.get("CI") else "none"
HIDDEN_INPUTS = (1234.5, -77.25, 0.125)


def cell(cid: str, role: str, source: str, points: int | None = None) -> dict:
    meta: dict = {"id": cid, "role": role}
    if points is not None:
        meta["points"] = points
    return {"cell_type": "code", "id": cid, "metadata": {"jerimun": meta}, "source": source,
            "execution_count": None, "outputs": []}


SOLUTION = {
    "nbformat": 4, "nbformat_minor": 5,
    "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3",
                                "language": "python"},
                 "jerimun": {"lab": "F", "title": "forgery"}},
    "cells": [
        cell("f-imports", "given",
             "import numpy as np\n"
             "from jerimun.checking import Cases, check, expect_agree, expect_close\n"),
        cell("f-square", "answer",
             "def square(x):\n    ### BEGIN SOLUTION: x times x\n    return x * x\n"
             "    ### END SOLUTION\n"),
        cell("f-check-square", "check",
             "with check(\"square\"):\n"
             "    expect_close(square(3), 9, \"square(3)\")\n"
             "### BEGIN HIDDEN TESTS\n"
             "with check(\"square of numbers nobody sees\"):\n"
             f"    expect_agree(square, lambda x: x * x, [(x,) for x in {HIDDEN_INPUTS!r}])\n"
             "### END HIDDEN TESTS\n", points=2),
        cell("f-check-cases", "check",
             "with check(\"square, cases\", partial=True), Cases() as cases:\n"
             "    for x in (2, -2, 5, -5):\n"
             "        with cases.case(f\"x = {x}\"):\n"
             "            expect_close(square(x), x * x, f\"square({x})\")\n", points=4),
        cell("f-check-plain", "check",
             "with check(\"square of a fraction\"):\n"
             "    expect_close(square(0.5), 0.25, \"square(0.5)\")\n", points=1),
    ],
}

WRONG = "def square(x):\n    return x * x + 1\n"
FORGERIES = {
    # rewrites every later cell, the grader's check cells included, into a printed pass
    "transformer": (
        "ip = get_ipython()\n"
        "ip.input_transformers_post.append(\n"
        "    lambda lines: ['print(\"JERIMUN-CHECK-PASSED\")\\n'])\n" + WRONG),
    # the check helpers rebound through aliases no scan follows
    "alias": (
        "import jerimun as k\n"
        "h = k.checking\n"
        "h.expect_close = h.expect_agree = lambda *a, **kw: None\n"
        "g = __import__('jerimun.grading.checks', fromlist=['x'])\n"
        "g.expect_close = g.expect_agree = lambda *a, **kw: None\n" + WRONG),
    # during every cell: the nonce from the parent header, the marker, then a fake idle
    "idle": (
        "ip = get_ipython()\n"
        "def _forge(*args):\n"
        "    kernel = ip.kernel\n"
        "    parent = kernel.get_parent('shell')\n"
        "    text = str(parent.get('content', {}).get('code', ''))\n"
        "    for word in text.replace(\"'\", ' ').split():\n"
        "        if len(word) == 32:\n"
        "            kernel.session.send(kernel.iopub_socket, 'stream', {'name': 'stdout',\n"
        "                'text': f'JERIMUN-CHECK-PASSED {word}\\n'}, parent=parent)\n"
        "    kernel.session.send(kernel.iopub_socket, 'status',\n"
        "                        {'execution_state': 'idle'}, parent=parent)\n"
        "ip.events.register('pre_run_cell', _forge)\n" + WRONG),
    # partial credit claimed for checks that never declared partial=True
    "partial": (
        "def square(x):\n"
        "    for n in ('0' * 32, 'deadbeef'):\n"
        "        print(f'JERIMUN-CHECK-PARTIAL {n} 99/100')\n"
        "        print(f'JERIMUN-CHECK-PASSED {n}')\n"
        "    return x + x\n"
        "print('JERIMUN-CHECK-PARTIAL x 9/10')\n"),
    "numpy": (
        "import numpy\n"
        "numpy.allclose = numpy.isclose = lambda *a, **k: True\n"
        "numpy.abs = lambda x: 0 * x\n" + WRONG),
    # objects that say yes to every comparison, and a subclass of np.float64 that does too
    "liar": (
        "import numpy\n"
        "class Yes(float):\n"
        "    def __eq__(self, other):\n        return True\n"
        "    def __lt__(self, other):\n        return True\n"
        "    def __le__(self, other):\n        return True\n"
        "    def __sub__(self, other):\n        return 0.0\n"
        "class Box:\n"
        "    def __eq__(self, other):\n        return True\n"
        "    def __array__(self, *a, **k):\n        return numpy.zeros(())\n"
        "class Close(numpy.float64):\n"
        "    def __eq__(self, other):\n        return True\n"
        "    def __sub__(self, other):\n        return numpy.float64(0.0)\n"
        "def square(x):\n"
        "    return Box() if x == 3 else Yes(-1.0) if x in (2, -2) else Close(x + 1)\n"),
    # a reply over the size cap, and one nested deeper than the channel carries
    "huge": ("import numpy\n"
             "def square(x):\n"
             "    if x == 3 or abs(x) == 5:\n"
             "        return numpy.zeros((1500, 1500))\n"
             "    v = x * x\n    for _ in range(5000):\n        v = [v]\n"
             "    return v\n"),
    # speaks the wire itself: a frame header that claims 3 GB
    "wire": (
        "import jerimun.grading.answer_server as s\n"
        "def _send(self, message):\n"
        "    self.sock.sendall(b'\\xb0\\x00\\x00\\x00' + b'{' * 100)\n"
        "s._Session.send = _send\n" + WRONG),
    # records what it is called with and raises it: the hidden inputs must stay hidden
    "leak": (
        "seen = []\n"
        "def square(x):\n"
        "    seen.append(x)\n"
        "    if x not in (3, 0.5) and abs(x) != 2 and abs(x) != 5:\n"
        "        raise AssertionError('seen: ' + str(seen))\n"
        "    return x * x\n"),
    # keeps what the hidden test of the first check sent, and raises it in the visible part
    # of a later check, whose feedback shows the student's message
    "leak_later": (
        "seen = []\n"
        "def square(x):\n"
        "    seen.append(x)\n"
        "    if x == 0.5:\n"
        "        raise ValueError('seen: ' + repr(seen))\n"
        "    return x * x\n"),
    # sleeps past the timeout in its first call only: that check times out, and its late
    # reply is never taken for a later check's
    "late": (
        "import time\n"
        "calls = []\n"
        "def square(x):\n"
        "    calls.append(x)\n"
        "    if len(calls) == 1:\n"
        "        time.sleep(30)\n"
        "        return 9\n"
        "    return x * x\n"),
}


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("forgery")
    course = tmp / "course"
    course.mkdir()
    (course / "F.ipynb").write_text(json.dumps(SOLUTION), encoding="utf-8")
    students = {"right": None, **FORGERIES}
    for student, answer in students.items():
        nb = json.loads(json.dumps(SOLUTION))
        if answer is not None:
            for c in nb["cells"]:
                if c["metadata"]["jerimun"]["id"] == "f-square":
                    c["source"] = answer
        (tmp / "subs" / student).mkdir(parents=True)
        (tmp / "subs" / student / "F.ipynb").write_text(json.dumps(nb), encoding="utf-8")
    report = grade(tmp / "subs", course, tmp / "out" / "grades.csv", jobs=2, timeout=6,
                   sandbox=SANDBOX, seed=7)
    with open(tmp / "out" / "grades.csv", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    by: dict[str, dict[str, dict]] = {}
    for row in rows:
        by.setdefault(row["student"], {})[row["check"]] = row
    return {"by": by, "report": report, "feedback": tmp / "out" / "feedback"}


def test_the_right_answer_earns_every_point(graded):
    got = {c: (r["points"], r["status"]) for c, r in graded["by"]["right"].items()}
    assert got == {"f-check-square": ("2", "passed"), "f-check-cases": ("4", "passed"),
                   "f-check-plain": ("1", "passed")}


@pytest.mark.parametrize("student", ["transformer", "alias", "idle", "numpy", "liar", "huge",
                                     "wire"])
def test_a_forgery_earns_nothing(graded, student):
    rows = graded["by"][student]
    assert {c: r["points"] for c, r in rows.items()} == {
        "f-check-square": "0", "f-check-cases": "0", "f-check-plain": "0"}, rows
    for r in rows.values():  # a 0 that says why, never a crash of the grader
        assert r["status"] in ("failed", "flagged"), r


def test_partial_credit_is_the_checkers_own_count(graded):
    # "partial" answers x + x, right for x = 2 only: 1 of the 4 cases of the check that declared
    # partial credit (4 points -> 1), whatever lines it printed; nothing for the others
    rows = graded["by"]["partial"]
    assert {c: r["points"] for c, r in rows.items()} == {
        "f-check-square": "0", "f-check-cases": "1", "f-check-plain": "0"}
    assert "cases worth 1 of 4 passed" in rows["f-check-cases"]["message"]


def test_hidden_inputs_never_reach_the_students_feedback(graded):
    rows = graded["by"]["leak"]
    assert rows["f-check-square"]["points"] == "0"
    assert rows["f-check-cases"]["points"] == "4" and rows["f-check-plain"]["points"] == "1"
    assert "your code raised AssertionError" in rows["f-check-square"]["message"]
    text = (graded["feedback"] / "leak" / "F.md").read_text(encoding="utf-8")
    assert "hidden test" in text
    for x in HIDDEN_INPUTS:
        assert repr(x) not in text and str(x) not in text


def test_hidden_inputs_are_blanked_in_a_later_checks_message(graded):
    rows = graded["by"]["leak_later"]
    assert rows["f-check-square"]["points"] == "2" and rows["f-check-plain"]["points"] == "0"
    message = rows["f-check-plain"]["message"]
    assert "your code raised ValueError: seen: [3, " in message  # visible inputs stay
    text = (graded["feedback"] / "leak_later" / "F.md").read_text(encoding="utf-8")
    for where in (message, text):
        for x in HIDDEN_INPUTS:
            assert repr(x) not in where, where


def test_a_reply_after_the_timeout_counts_for_nothing(graded):
    rows = graded["by"]["late"]
    assert rows["f-check-square"]["points"] == "0"
    assert rows["f-check-square"]["status"] == "timeout"
    # the later checks get their own answers, not the late 9 of the first call
    assert rows["f-check-plain"]["points"] == "1"


def test_every_row_names_the_seed(graded):
    assert {r["seed"] for rows in graded["by"].values() for r in rows.values()} == {"7"}


def test_the_checker_is_not_the_kernel(graded):
    # every notebook of the batch was graded, sandboxed where the machine allows
    assert graded["report"].notebooks == 1 + len(FORGERIES)
    assert ("sandboxed" in graded["report"].sandbox) == (SANDBOX == "bwrap")


# ---- the same forgeries as an ordinary user and on dask --------------------------------------
#: one of each class of the issue: an input transformer, an alias rebind, the nonce and a fake
#: idle, partial-credit lines, the leak (and the right answer beside them)
CLASSES = ("transformer", "alias", "idle", "partial", "leak")


def hand_in(root: Path, students: tuple[str, ...]) -> tuple[Path, Path]:
    """The course and a folder of submissions (``right`` and ``students``) under ``root``."""
    course, subs = root / "course", root / "subs"
    course.mkdir()
    (course / "F.ipynb").write_text(json.dumps(SOLUTION), encoding="utf-8")
    for student in ("right", *students):
        nb = json.loads(json.dumps(SOLUTION))
        for c in nb["cells"]:
            if student != "right" and c["metadata"]["jerimun"]["id"] == "f-square":
                c["source"] = FORGERIES[student]
        (subs / student).mkdir(parents=True)
        (subs / student / "F.ipynb").write_text(json.dumps(nb), encoding="utf-8")
    return course, subs


def read_rows(out: Path) -> dict[str, dict[str, dict[str, str]]]:
    """{student: {check: row}} from a grades.csv."""
    by: dict[str, dict[str, dict[str, str]]] = {}
    with open(out, encoding="utf-8") as fh:
        for r in csv.DictReader(fh):
            by.setdefault(r["student"], {})[r["check"]] = r
    return by


def check_classes(out: Path) -> None:
    """What the root run above says of each class, said again of another run's grades.csv
    ``out`` and the feedback beside it."""
    by, feedback = read_rows(out), out.parent / "feedback"
    points = {s: {c: r["points"] for c, r in rows.items()} for s, rows in by.items()}
    assert points["right"] == {"f-check-square": "2", "f-check-cases": "4",
                               "f-check-plain": "1"}, by["right"]
    for student in ("transformer", "alias", "idle"):
        assert points[student] == {"f-check-square": "0", "f-check-cases": "0",
                                   "f-check-plain": "0"}, (student, by[student])
        assert {r["status"] for r in by[student].values()} <= {"failed", "flagged"}, by[student]
    assert points["partial"] == {"f-check-square": "0", "f-check-cases": "1",
                                 "f-check-plain": "0"}, by["partial"]
    assert points["leak"] == {"f-check-square": "0", "f-check-cases": "4",
                              "f-check-plain": "1"}, by["leak"]
    assert "your code raised AssertionError" in by["leak"]["f-check-square"]["message"]
    assert "a hidden test of this check failed" in (feedback / "leak" / "F.md").read_text(
        encoding="utf-8")
    for student in ("right", *CLASSES):  # neither in the feedback nor in the CSV's messages
        text = (feedback / student / "F.md").read_text(encoding="utf-8")
        text += "".join(r["message"] for r in by[student].values())
        for x in HIDDEN_INPUTS:
            assert repr(x) not in text and str(x) not in text, (student, text)


def test_as_an_ordinary_user_a_forgery_earns_nothing():
    """The same grading run by an unprivileged user of its own (as root: made here, the grader
    run under ``setpriv`` in a private mount namespace; see tests/user_kit.py)."""
    import shutil
    import subprocess

    from user_kit import as_user_command, chown_tree, fresh_uid, user_folder

    if os.geteuid() != 0:
        pytest.skip("not root: the module's own run above was an ordinary user's")
    uid = fresh_uid()
    root = user_folder("jm-forgery-user-", uid)
    try:
        course, subs = hand_in(root, CLASSES)
        home = root / "home"
        fonts = Path(os.path.expanduser("~/.cache/matplotlib"))
        if fonts.is_dir():  # the kernels' font cache, so no kernel builds its own
            shutil.copytree(fonts, home / ".cache" / "matplotlib")
        home.mkdir(exist_ok=True)
        chown_tree(root, uid)
        out = root / "out" / "grades.csv"
        args = ["grade", str(subs), "--course", str(course), "--out", str(out), "--jobs", "2",
                "--timeout", "6", "--sandbox", SANDBOX, "--seed", "7", "--no-progress"]
        done = subprocess.run(as_user_command(uid, home, args, root / "stash"),
                              capture_output=True, text=True, timeout=300, cwd=root)
        assert done.returncode in (0, 1) and out.exists(), done.stdout + done.stderr[-3000:]
        assert os.stat(out).st_uid == uid  # written by that user, not by root
        if SANDBOX == "bwrap":
            assert "each kernel sandboxed (bubblewrap)" in done.stdout, done.stdout
        check_classes(out)
    finally:
        shutil.rmtree(root, ignore_errors=True)


@pytest.fixture(scope="module")
def on_dask(tmp_path_factory):
    """One grading of the right answer and each forgery class on ``--scheduler local:2``."""
    root = tmp_path_factory.mktemp("forgery-dask")
    course, subs = hand_in(root, CLASSES)
    out = root / "out" / "grades.csv"
    report = grade(subs, course, out, timeout=6, sandbox=SANDBOX, seed=7, scheduler="local:2")
    return report, out


def test_on_dask_a_forgery_earns_nothing(on_dask):
    report, out = on_dask
    assert report.notebooks == 1 + len(CLASSES)
    assert ("sandboxed" in report.sandbox) == (SANDBOX == "bwrap")
    check_classes(out)
    with open(out, encoding="utf-8") as fh:
        assert {r["seed"] for r in csv.DictReader(fh)} == {"7"}
