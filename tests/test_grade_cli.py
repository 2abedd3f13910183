"""``jerimun grade``'s summary and exit status, from reports built here (no kernels run)."""

from __future__ import annotations

from pathlib import Path

import pytest

import jerimun.grade as grade_mod
from jerimun.cli import main
from jerimun.cli_grade import EXIT_CODES, NEEDS_A_LOOK
from jerimun.grade import GradeReport, Row

COURSE = Path(__file__).parent / "fixtures" / "grading" / "solutions"


def report(tmp_path: Path, *statuses: str, interrupted: str = "") -> GradeReport:
    rows = [Row("ann", "lab1", f"c{i}", 1 if s == "passed" else 0, 1, s, "why")
            for i, s in enumerate(statuses)]
    return GradeReport(rows=rows, labs=["lab1"], students=["ann"],
                       files=[tmp_path / "g.csv", tmp_path / "t.csv"], notebooks=1,
                       scope="grading lab1 (1 submissions)", sandbox="each kernel sandboxed",
                       interrupted=interrupted)


@pytest.mark.parametrize("statuses, code, needing", [
    (("passed", "failed", "missing", "corrupt"), 0, 0),   # low marks need no look
    (("passed", "timeout"), 1, 1),
    (("flagged", "crashed", "error", "failed"), 1, 3),
])
def test_summary_counts_rows_that_need_a_look_and_the_exit_status_says_so(
        monkeypatch, capsys, tmp_path, statuses, code, needing):
    monkeypatch.setattr(grade_mod, "grade", lambda *a, **k: report(tmp_path, *statuses))
    assert main(["grade", str(tmp_path), "--course", str(COURSE)]) == code
    out, err = capsys.readouterr()
    assert f"; {needing} rows need a look; each kernel sandboxed" in out
    assert err.count("needs a look: ") == needing


def test_an_interrupted_run_exits_3_and_says_to_resume(monkeypatch, capsys, tmp_path):
    lost = "the dask scheduler tcp://127.0.0.1:1 was lost after 2 of 5 notebooks"
    monkeypatch.setattr(grade_mod, "grade",
                        lambda *a, **k: report(tmp_path, "passed", interrupted=lost))
    assert main(["grade", str(tmp_path), "--course", str(COURSE)]) == 3
    assert f"stopped: {lost}" in capsys.readouterr().err


def test_help_lists_every_exit_code(capsys):
    with pytest.raises(SystemExit):
        main(["grade", "--help"])
    shown = " ".join(capsys.readouterr().out.split())
    for code, text in EXIT_CODES.items():
        assert f"{code} {' '.join(text.split())}" in shown
    assert set(NEEDS_A_LOOK) == {"flagged", "timeout", "crashed", "error"}


@pytest.mark.parametrize("bad, said", [("local:0", "local:N"), ("lab01", "tcp://host:8786")])
def test_a_bad_scheduler_is_refused_before_any_work(capsys, tmp_path, bad, said):
    (tmp_path / "ann").mkdir()
    assert main(["grade", str(tmp_path), "--course", str(COURSE), "--scheduler", bad]) == 2
    assert said in capsys.readouterr().err


@pytest.mark.parametrize("raised, code, said", [
    (KeyboardInterrupt, 130, "interrupted: the notebooks graded so far are kept in "),
    (RuntimeError("boom"), 4, "jerimun grade: crashed: RuntimeError: boom (at "),
])
def test_ctrl_c_prints_the_resume_line_and_a_crash_has_its_own_exit(monkeypatch, capsys,
                                                                    tmp_path, raised, code, said):
    def grade(*a, **k):
        raise raised

    monkeypatch.setattr(grade_mod, "grade", grade)
    out = tmp_path / "o" / "grades.csv"
    assert main(["grade", str(tmp_path), "--course", str(COURSE), "--out", str(out)]) == code
    err = capsys.readouterr().err
    assert said in err and f"{out}.journal.jsonl: run the same command with --resume" in err
    assert len(err.strip().splitlines()) == 1
    assert code not in (0, 1, 2, 3) and code in EXIT_CODES


def test_the_exit_codes_are_in_help(capsys):
    with pytest.raises(SystemExit):
        main(["grade", "--help"])
    text = capsys.readouterr().out
    for code in EXIT_CODES:
        assert f"  {code}  " in text
    assert "the grader crashed" in text and "--resume" in text


def test_relative_paths_from_the_working_folder_grade_as_absolute_ones(tmp_path):
    """``jerimun grade subs --course course`` run in the class's folder, as the guide says: the
    submissions and the course given relative to where the command runs (a run that read them
    against the absolute path of each file marked every notebook corrupt)."""
    import shutil
    import subprocess
    import sys

    root = Path(__file__).resolve().parent.parent
    (tmp_path / "course").mkdir()
    shutil.copy(root / "solutions" / "lab1-rotations.ipynb", tmp_path / "course")
    (tmp_path / "subs" / "ann").mkdir(parents=True)
    shutil.copy(root / "solutions" / "lab1-rotations.ipynb", tmp_path / "subs" / "ann")
    done = subprocess.run([sys.executable, "-m", "jerimun.cli", "grade", "subs", "--course",
                           "course", "--out", "out/grades.csv", "--sandbox", "none"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode in (0, 1), done.stderr[-2000:]
    rows = (tmp_path / "out" / "grades.csv").read_text(encoding="utf-8").splitlines()[1:]
    assert rows and not [r for r in rows if ",corrupt," in r], rows[:3]
    totals = (tmp_path / "out" / "totals.csv").read_text(encoding="utf-8").splitlines()
    assert totals[1].split(",")[:2] == ["ann", "10"], totals
