"""The release: solution notebook -> student lab (jerimun.release, `jerimun release`)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from jerimun import InvalidInput
from jerimun.cli import main
from jerimun.release import dumps, fill_metadata, release, release_notebook, validate

ROOT = Path(__file__).resolve().parent.parent


def cell(cid, role, source, *, kind="code", points=None, outputs=None, **meta):
    jm = {"id": cid, "role": role}
    if points is not None:
        jm["points"] = points
    c = {
        "cell_type": kind,
        "id": cid,
        "metadata": {"jerimun": jm, **meta},
        "source": source,
    }
    if kind == "code":
        c["execution_count"] = 7
        c["outputs"] = (
            outputs
            if outputs is not None
            else [{"output_type": "stream", "name": "stdout", "text": ["42\n"]}]
        )
    return c


def notebook(*cells, **meta):
    return {
        "nbformat": 4,
        "nbformat_minor": 5,
        "metadata": {
            "kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"},
            "widgets": {"state": {}},
            **meta,
        },
        "cells": list(cells),
    }


ANSWER = (
    "def theta1(x, y):\n"
    '    """Base angle."""\n'
    "    ### BEGIN SOLUTION: use atan2, not atan(y / x)\n"
    "    import math\n"
    "    return math.degrees(math.atan2(y, x))\n"
    "    ### END SOLUTION\n"
    "\n"
    "def w(x, y):\n"
    "    ### BEGIN SOLUTION\n"
    "    return (x * x + y * y) ** 0.5 - 110\n"
    "    ### END SOLUTION"
)
CHECK = (
    "assert abs(theta1(0, 1) - 90) < 1e-9\n"
    "### BEGIN HIDDEN TESTS\n"
    "assert abs(theta1(-1, 0) - 180) < 1e-9\n"
    "### END HIDDEN TESTS"
)


def sample():
    return notebook(
        cell("lab9-intro", "given", "# Lab 9\nWrite *theta1*.", kind="markdown"),
        cell("lab9-theta1", "answer", ANSWER, collapsed=True, ExecuteTime={"start": "x"}),
        cell("lab9-check", "check", CHECK, points=3, tags=["nbval-check-output"]),
        cell(
            "lab9-why",
            "answer",
            "Why atan2?\n\n### BEGIN SOLUTION\nQuadrants.\n### END SOLUTION",
            kind="markdown",
        ),
        jerimun={"lab": 9, "title": "Test"},
    )


def src(c):
    return "".join(c["source"])


def test_solution_regions_become_stubs_with_the_hint_and_the_cell_id():
    student = release_notebook(sample(), name="lab9.ipynb")
    assert src(student["cells"][1]) == (
        "def theta1(x, y):\n"
        '    """Base angle."""\n'
        "    # YOUR CODE HERE\n"
        '    raise NotImplementedError("lab9-theta1: use atan2, not atan(y / x)")\n'
        "\n"
        "def w(x, y):\n"
        "    # YOUR CODE HERE\n"
        '    raise NotImplementedError("lab9-theta1: write your answer here")'
    )
    assert src(student["cells"][3]) == "Why atan2?\n\nYOUR ANSWER HERE"


def test_the_stub_is_valid_python_that_raises_the_hint():
    student = release_notebook(sample(), name="lab9.ipynb")
    namespace: dict = {}
    exec(src(student["cells"][1]), namespace)
    with pytest.raises(NotImplementedError, match="lab9-theta1: use atan2"):
        namespace["theta1"](0, 1)


def test_a_hint_with_quotes_still_gives_valid_python():
    nb = notebook(
        cell(
            "a",
            "answer",
            'def f():\n    ### BEGIN SOLUTION use "atan2" \\ here\n'
            "    return 1\n    ### END SOLUTION",
        )
    )
    namespace: dict = {}
    exec(src(release_notebook(nb)["cells"][0]), namespace)
    with pytest.raises(NotImplementedError) as info:
        namespace["f"]()
    assert str(info.value) == 'a: use "atan2" \\ here'


def test_a_long_hint_is_split_over_lines_of_at_most_100_characters():
    hint = "use math.atan2(y, x), which keeps the quadrant, then math.degrees; " * 3
    nb = notebook(
        cell("lab9-long", "answer", f"def f():\n    ### BEGIN SOLUTION: {hint}\n    return 1\n"
             "    ### END SOLUTION")
    )  # fmt: skip
    text = src(release_notebook(nb)["cells"][0])
    assert max(len(line) for line in text.splitlines()) <= 100
    assert text.count("\n") > 4
    namespace: dict = {}
    exec(text, namespace)
    with pytest.raises(NotImplementedError) as info:
        namespace["f"]()
    assert str(info.value) == "lab9-long: " + hint.strip()


def test_hidden_tests_are_removed_and_visible_checks_kept():
    student = release_notebook(sample(), name="lab9.ipynb")
    assert src(student["cells"][2]) == "assert abs(theta1(0, 1) - 90) < 1e-9"
    text = dumps(student)
    for secret in ("HIDDEN", "180", "SOLUTION", "math.atan2", "Quadrants"):
        assert secret not in text


def test_outputs_cleared_ids_kept_metadata_trimmed():
    solution = sample()
    student = release_notebook(solution, name="some/dir/lab9.ipynb")
    for before, after in zip(solution["cells"], student["cells"], strict=True):
        assert after["id"] == before["id"]
        assert after["metadata"]["jerimun"] == before["metadata"]["jerimun"]
        if after["cell_type"] == "code":
            assert after["outputs"] == [] and after["execution_count"] is None
    answer, check = student["cells"][1]["metadata"], student["cells"][2]["metadata"]
    assert "collapsed" not in answer and "ExecuteTime" not in answer
    assert answer["deletable"] is False and "editable" not in answer
    assert check["editable"] is False and check["deletable"] is False
    assert check["tags"] == ["nbval-check-output"]
    assert set(student["metadata"]) == {"kernelspec", "jerimun"}  # widget state dropped
    assert student["metadata"]["jerimun"] == {
        "lab": 9,
        "title": "Test",
        "released_from": "lab9.ipynb",
    }


def test_release_does_not_change_its_input_and_is_deterministic():
    solution = sample()
    before = json.dumps(solution, sort_keys=True)
    a = dumps(release_notebook(solution, name="lab9.ipynb"))
    b = dumps(release_notebook(json.loads(before), name="lab9.ipynb"))
    assert json.dumps(solution, sort_keys=True) == before
    assert a == b and a.endswith("}\n")


def test_given_cells_are_copied_verbatim():
    nb = notebook(cell("g", "given", "x = 1\n\n\n", outputs=[]))
    assert src(release_notebook(nb)["cells"][0]) == "x = 1\n\n\n"


@pytest.mark.parametrize(
    "cells, message",
    [
        (
            [{"cell_type": "code", "metadata": {}, "source": "x", "outputs": []}],
            "no metadata.jerimun",
        ),
        ([cell("a b", "given", "x")], "must be 1-64 letters"),
        ([cell("a", "given", "x"), cell("a", "given", "y")], "already used by cell 0"),
        ([cell("a", "teacher", "x")], "role must be one of answer, check, given"),
        ([cell("a", "check", "x")], "integer points >= 0, got None"),
        ([cell("a", "check", "x", points=1.5)], "integer points"),
        ([cell("a", "check", "x", points=True)], "integer points"),
        ([cell("a", "given", "x", points=2)], "only check cells carry points"),
        ([cell("a", "answer", "x = 1")], "no ### BEGIN SOLUTION"),
        ([cell("a", "given", "### BEGIN SOLUTION\nx\n### END SOLUTION")], "only answer cells"),
        ([cell("a", "answer", "### BEGIN HIDDEN TESTS\n### END HIDDEN TESTS")], "only check cells"),
        ([cell("a", "answer", "### BEGIN SOLUTION\nx = 1")], "never closed"),
        ([cell("a", "answer", "x\n### END SOLUTION")], "never opened"),
        (
            [cell("a", "answer", "### BEGIN SOLUTION\n### BEGIN SOLUTION\n### END SOLUTION")],
            "inside another one",
        ),
        (
            [
                cell(
                    "a",
                    "check",
                    "### BEGIN HIDDEN TESTS\nassert f()\n### END HIDDEN TESTS",
                    points=1,
                )
            ],
            "the check is all hidden",
        ),
    ],
)
def test_contract_violations_name_the_cell_and_the_rule(cells, message):
    with pytest.raises(InvalidInput, match=message) as info:
        release_notebook(notebook(*cells), name="labX.ipynb")
    assert str(info.value).startswith("labX.ipynb: cell ")


def test_not_a_notebook():
    with pytest.raises(InvalidInput, match="not an nbformat 4 notebook"):
        validate({"cells": []}, name="x.ipynb")


# ---- folders and the command line ------------------------------------------------------------
def write(path: Path, nb) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(nb), encoding="utf-8")
    return path


def test_release_folder_then_check_is_clean(tmp_path):
    write(tmp_path / "sol" / "lab9.ipynb", sample())
    report = release(tmp_path / "sol", tmp_path / "labs")
    assert [p.name for p in report.written] == ["lab9.ipynb"]
    again = release(tmp_path / "sol", tmp_path / "labs", check=True)
    assert again.clean and [p.name for p in again.unchanged] == ["lab9.ipynb"]


def test_check_mode_reports_a_hand_edit_and_an_orphan_without_writing(tmp_path):
    write(tmp_path / "sol" / "lab9.ipynb", sample())
    release(tmp_path / "sol", tmp_path / "labs")
    lab = tmp_path / "labs" / "lab9.ipynb"
    edited = lab.read_text(encoding="utf-8").replace("YOUR CODE HERE", "my answer")
    lab.write_text(edited, encoding="utf-8")
    (tmp_path / "labs" / "lab8.ipynb").write_text(lab.read_text(encoding="utf-8"), encoding="utf-8")
    report = release(tmp_path / "sol", tmp_path / "labs", check=True)
    assert not report.clean
    assert [p.name for p in report.differs] == ["lab9.ipynb"]
    assert [p.name for p in report.orphans] == ["lab8.ipynb"]
    assert lab.read_text(encoding="utf-8") == edited  # nothing written


def test_refuses_to_write_into_the_solutions_folder(tmp_path):
    write(tmp_path / "sol" / "lab9.ipynb", sample())
    for dest in (tmp_path / "sol", tmp_path / "sol" / "labs"):
        with pytest.raises(InvalidInput, match="outside the solutions folder"):
            release(tmp_path / "sol", dest)
    assert json.loads((tmp_path / "sol" / "lab9.ipynb").read_text())["cells"][1]["outputs"]


def test_refuses_to_overwrite_a_file_it_did_not_write(tmp_path):
    write(tmp_path / "sol" / "lab9.ipynb", sample())
    mine = write(tmp_path / "labs" / "lab9.ipynb", notebook())
    with pytest.raises(InvalidInput, match="not written by a release"):
        release(tmp_path / "sol", tmp_path / "labs")
    assert json.loads(mine.read_text()) == notebook()


def test_cli_release_and_check(tmp_path, capsys):
    sol = write(tmp_path / "sol" / "lab9.ipynb", sample()).parent
    labs = tmp_path / "labs"
    assert main(["release", str(sol), str(labs)]) == 0
    assert "1 written" in capsys.readouterr().out
    assert main(["release", str(sol), str(labs), "--check"]) == 0
    (labs / "lab9.ipynb").write_text("{}", encoding="utf-8")
    assert main(["release", str(sol), str(labs), "--check"]) == 1
    assert "out of date" in capsys.readouterr().out


def test_cli_bad_input_exits_2(tmp_path, capsys):
    write(tmp_path / "sol" / "bad.ipynb", notebook(cell("a", "answer", "x = 1")))
    assert main(["release", str(tmp_path / "sol"), str(tmp_path / "labs")]) == 2
    assert (
        "bad.ipynb: cell 0 (a) has role 'answer' but no ### BEGIN SOLUTION"
        in capsys.readouterr().err
    )
    assert main(["release", str(tmp_path / "nowhere"), str(tmp_path / "labs")]) == 2


# ---- the course itself -------------------------------------------------------------------------
def test_labs_folder_matches_a_fresh_release(tmp_path):
    """labs/ is generated: edit solutions/ and run `jerimun release solutions/ labs/` instead."""
    fresh = release(ROOT / "solutions", tmp_path)
    names = sorted(p.name for p in fresh.written)
    assert names == sorted(p.name for p in (ROOT / "labs").glob("*.ipynb"))
    for name in names:
        expected = (tmp_path / name).read_text(encoding="utf-8")
        actual = (ROOT / "labs" / name).read_text(encoding="utf-8")
        assert actual == expected, f"labs/{name} differs from a fresh release of solutions/{name}"


# ---- helping an instructor start a lab ---------------------------------------------------------
GRIP = "def grip(w):\n    ### BEGIN SOLUTION\n    return w / 2\n    ### END SOLUTION"


def bare(kind, source, outputs=None):
    c = {"cell_type": kind, "metadata": {}, "source": source}
    if kind == "code":
        c["execution_count"], c["outputs"] = 1, outputs or []
    return c


def test_fill_metadata_infers_roles_ids_and_points_and_keeps_what_exists():
    kept = cell("lab7-mine", "given", "x = 1")
    nb = notebook(
        bare("markdown", "# Lab 7"),
        kept,
        bare(
            "code", "def grip(w):\n    ### BEGIN SOLUTION\n    return w / 2\n    ### END SOLUTION"
        ),
        bare("code", "# points: 3\nwith check('grip'):\n    expect_close(grip(2), 1, 'grip(2)')"),
        bare("code", "with check('grip again'):\n    expect_close(grip(4), 2, 'grip(4)')"),
        bare("code", "print(grip(1))"),
    )
    added = fill_metadata(nb, name="lab7-gripper.ipynb")
    assert added == [
        "lab7-cell-0 (given)",
        "lab7-grip (answer)",
        "lab7-check-grip (check, 3 points)",
        "lab7-check-grip-2 (check, 1 point)",
        "lab7-cell-5 (given)",
    ]
    assert nb["cells"][1] == kept
    assert [c["id"] for c in nb["cells"]][2:4] == ["lab7-grip", "lab7-check-grip"]
    validate(nb, name="lab7-gripper.ipynb")
    assert fill_metadata(nb, name="lab7-gripper.ipynb") == []  # a second run changes nothing


def test_cli_fill_metadata_writes_in_place_and_keeps_outputs(tmp_path, capsys):
    out = [{"output_type": "stream", "name": "stdout", "text": ["✓ grip\n"]}]
    nb = notebook(
        bare(
            "code", "def grip(w):\n    ### BEGIN SOLUTION\n    return w / 2\n    ### END SOLUTION"
        ),
        bare("code", "with check('grip'):\n    assert grip(2) == 1", outputs=out),
    )
    path = write(tmp_path / "sol" / "lab7-gripper.ipynb", nb)
    assert main(["release", "--fill-metadata", str(path)]) == 0
    assert "lab7-grip (answer), lab7-check-grip (check, 1 point)" in capsys.readouterr().out
    filled = json.loads(path.read_text(encoding="utf-8"))
    assert filled["cells"][1]["outputs"] == out
    assert main(["release", str(tmp_path / "sol"), str(tmp_path / "labs")]) == 0
    assert main(["release", "--fill-metadata", str(path), str(tmp_path / "labs")]) == 2
    assert main(["release", str(tmp_path / "sol")]) == 2


def test_released_notebooks_are_valid_nbformat(tmp_path):
    import nbformat

    nb = sample()
    del nb["cells"][0]["id"]  # a cell without its nbformat id still gets one (4.5 wants it)
    student = release_notebook(nb, name="lab9.ipynb")
    assert student["cells"][0]["id"] == "lab9-intro"
    nbformat.validate(nbformat.from_dict(student))
    for path in sorted((ROOT / "labs").glob("*.ipynb")):
        nbformat.validate(nbformat.read(path, as_version=nbformat.NO_CONVERT))


def test_the_released_labs_keep_every_checks_forbidden_calls():
    """What an answer may not call is declared in the solution's check cell (check(forbid=...)):
    the student's copy of the check carries the same declaration, so they see it when they run
    it."""
    import re

    root = Path(__file__).resolve().parents[1]
    declared = 0
    for solution in sorted((root / "solutions").glob("lab*.ipynb")):
        ours = json.loads(solution.read_text(encoding="utf-8"))
        theirs = json.loads((root / "labs" / solution.name).read_text(encoding="utf-8"))
        released = {c["metadata"]["jerimun"]["id"]: "".join(c["source"]) for c in theirs["cells"]}
        for c in ours["cells"]:
            src = "".join(c["source"]).split("### BEGIN HIDDEN TESTS")[0]
            for forbid in re.findall(r"forbid=\{[^}]*\}", src):
                declared += 1
                assert forbid in released[c["metadata"]["jerimun"]["id"]], (solution.name, forbid)
    assert declared >= 20
