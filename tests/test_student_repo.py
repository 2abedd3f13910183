"""The students' copy of the course (``jerimun release solutions/ --student-repo DIR``) holds
the labs, the start-here notebooks and the kit, and no hidden check and no solution: every file
of it is searched for every hidden-test block and every solution region of every lab, in English
and as the Portuguese catalogues say them."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from jerimun.cli import main
from jerimun.errors import InvalidInput
from jerimun.i18n_notebooks import catalogue_for, read_catalogue
from jerimun.release import BEGIN_HIDDEN, BEGIN_SOLUTION, END_HIDDEN, END_SOLUTION
from jerimun.student_repo import write_student_repo

ROOT = Path(__file__).resolve().parent.parent
SOLUTIONS = ROOT / "solutions"


def regions(text: str, begin: str, end: str) -> list[str]:
    """The lines between each begin and end marker, as one text per region."""
    out, inside, lines = [], False, []
    for line in text.splitlines():
        if line.strip().startswith(begin):
            inside, lines = True, []
        elif line.strip().startswith(end):
            inside = False
            out.append("\n".join(lines))
        elif inside:
            lines.append(line)
    return out


def secrets() -> list[tuple[str, str]]:
    """(where, text) of every hidden-test block and solution region, English and Portuguese."""
    found = []
    for path in sorted(SOLUTIONS.glob("*.ipynb")):
        nb = json.loads(path.read_text(encoding="utf-8"))
        sources = ["".join(c["source"]) for c in nb["cells"]]
        po = catalogue_for(path, "pt-BR")
        if po.is_file():
            sources += [m.string for m in read_catalogue(po, "pt-BR") if m.id and m.string]
        for text in sources:
            for begin, end, kind in ((BEGIN_HIDDEN, END_HIDDEN, "hidden tests"),
                                     (BEGIN_SOLUTION, END_SOLUTION, "solution")):
                found += [(f"{path.name}: {kind}", r) for r in regions(text, begin, end)]
    return found


def public_lines() -> set[str]:
    """Lines students see by design: the solutions' text outside the marked regions (given
    cells, visible checks, markdown; a later lab gives an earlier lab's answer as a given cell)
    and the kit's own package source; and the hints after ``### BEGIN SOLUTION:``, which the
    released stub shows (lab 6's ``go_to`` hint spells its answer line out)."""
    seen: set[str] = set()
    for path in sorted(SOLUTIONS.glob("*.ipynb")):
        texts = ["".join(cell["source"])
                 for cell in json.loads(path.read_text(encoding="utf-8"))["cells"]]
        po = catalogue_for(path, "pt-BR")  # the same cells as the Portuguese lab shows them
        if po.is_file():
            texts += [m.string for m in read_catalogue(po, "pt-BR") if m.id and m.string]
        for text in texts:
            inside = False
            for line in text.splitlines():
                if line.strip().startswith((BEGIN_HIDDEN, BEGIN_SOLUTION)):
                    inside = True
                    seen.add("hint: " + line.strip())  # the stub's message, shown by design
                elif line.strip().startswith((END_HIDDEN, END_SOLUTION)):
                    inside = False
                elif not inside:
                    seen.add(line.strip())
    for path in (ROOT / "jerimun").rglob("*.py"):
        seen |= {line.strip() for line in path.read_text(encoding="utf-8").splitlines()}
    return seen | set(NOT_SECRET)


#: hidden-test lines that give nothing away, each with why (any other hidden line found in the
#: students' copy fails the test)
NOT_SECRET = {
    # lab 6's hidden CRC cases start from the standard check input, which the visible check and
    # every CRC catalogue show with its value
    '"the standard check value": [(b"123456789",)],': "the CRC's published check input",
    '"o valor de verificação padrão": [(b"123456789",)],': "the same, in Portuguese",
    # the kit's documented call (README, labs 5 and 9 use it in given cells)
    "arm.ik(p, valid_only=True)": "the kit's own documented call",
}


def meaningful(block: str) -> list[str]:
    """The lines of a block that only it would hold (not a bare `return x`, a comment, a bracket).
    """
    return [ln.strip() for ln in block.splitlines()
            if len(re.sub(r"\s", "", ln)) >= 24 and not ln.strip().startswith("#")
            and not ln.strip().startswith(("from ", "import "))]  # an import gives nothing away


@pytest.fixture(scope="module")
def copy(tmp_path_factory) -> Path:
    dest = tmp_path_factory.mktemp("student") / "course-student"
    (dest / ".git").mkdir(parents=True)  # a checkout: kept
    (dest / ".git" / "HEAD").write_text("ref: refs/heads/main\n")
    assert main(["release", str(SOLUTIONS), "--student-repo", str(dest)]) == 0
    assert main(["release", str(SOLUTIONS), "--student-repo", str(dest)]) == 0  # again: replaced
    return dest


def test_the_copy_has_what_students_need(copy):
    names = {p.relative_to(copy).as_posix() for p in copy.rglob("*") if p.is_file()}
    labs = {p.name for p in SOLUTIONS.glob("*.ipynb")}
    assert {f"labs/{n}" for n in labs} <= names and {f"labs/pt-BR/{n}" for n in labs} <= names
    assert {"notebooks/00-start-here.ipynb", "notebooks/pt-BR/00-start-here.ipynb",
            "environment.txt", "pyproject.toml", "README.md", "jerimun/__init__.py",
            "jerimun/course/grading/checks.py", ".git/HEAD"} <= names
    assert not [n for n in names if "solutions" in n or n.endswith(".po") and "locale" not in n]
    assert not [n for n in names if "__pycache__" in n or n.endswith(".toml") and n !=
                "pyproject.toml"]


def leaks(folder: Path) -> tuple[list[str], int]:
    """Every secret line found in a file of ``folder``; and how many secret lines were sought."""
    found = secrets()
    assert len([w for w, _ in found if "hidden" in w]) > 20  # the search has something to find
    lines = {(where, line) for where, block in found for line in meaningful(block)}
    public = public_lines()
    hints = "\n".join(p for p in public if p.startswith("hint: "))
    secret = {(where, line) for where, line in lines if line not in public and line not in hints}
    assert len(secret) > 0.9 * len(lines)  # few lines are public anyway
    texts = {p.relative_to(folder).as_posix(): p.read_text(encoding="utf-8", errors="replace")
             for p in folder.rglob("*") if p.is_file() and ".git" not in p.parts}
    # a notebook holds its source as JSON strings: search those as the source reads, too
    for name in [n for n in texts if n.endswith(".ipynb")]:
        nb = json.loads(texts[name])
        texts[name] += "\n".join("".join(c["source"]) for c in nb["cells"])
    return [f"{where} -> {name}: {line}" for where, line in sorted(secret)
            for name, text in texts.items() if line in text], len(secret)


def test_no_hidden_check_or_solution_reaches_the_copy(copy):
    found, sought = leaks(copy)
    assert sought > 200 and not found, "\n".join(found[:20])


def test_the_search_finds_a_solution_or_catalogue_put_in(tmp_path):
    (tmp_path / "lab3-ik.ipynb").write_bytes((SOLUTIONS / "lab3-ik.ipynb").read_bytes())
    (tmp_path / "x.po").write_bytes(catalogue_for(SOLUTIONS / "lab5-safety.ipynb",
                                                  "pt-BR").read_bytes())
    found, _ = leaks(tmp_path)
    assert any("lab3-ik.ipynb: hidden tests -> lab3-ik.ipynb" in f for f in found)
    assert any("lab5-safety.ipynb: hidden tests -> x.po" in f for f in found)


def test_the_start_here_notebook_never_sends_a_student_to_the_solutions(copy):
    for path in (copy / "notebooks").rglob("*.ipynb"):
        assert "solutions" not in path.read_text(encoding="utf-8"), path


def test_a_folder_that_is_not_a_student_copy_is_refused(tmp_path):
    (tmp_path / "mine.txt").write_text("keep")
    with pytest.raises(InvalidInput, match="not written by --student-repo"):
        write_student_repo(SOLUTIONS, tmp_path)
    with pytest.raises(InvalidInput, match="outside the course"):
        write_student_repo(SOLUTIONS, SOLUTIONS / "student")
