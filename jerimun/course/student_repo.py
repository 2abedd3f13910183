"""A copy of the course for students: the labs without the solutions, for nbgitpuller or a hub.

``jerimun release solutions/ --student-repo ../course-student`` writes into that folder:

- ``labs/<lab>.ipynb`` and ``labs/<lang>/<lab>.ipynb``: the released labs, in English and in every
  language ``solutions/i18n/`` has a catalogue for (stubs for the answers, no hidden tests);
- ``notebooks/00-start-here.ipynb`` and its translations;
- ``jerimun/`` (the kit's package, without caches), ``pyproject.toml`` and ``environment.txt``, so
  ``pip install -r environment.txt`` and ``pip install -e .`` work there;
- ``README.md``: what the copy is, for students.

Nothing of ``solutions/`` goes in: not a solution notebook, not a catalogue (they hold the whole
solution cells, hidden tests included), not the course file or a roster. The folder may be a git
checkout: a second run replaces what the first wrote and keeps ``.git``.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from jerimun.errors import InvalidInput

__all__ = ["MARKER", "write_student_repo"]

MARKER = ".jerimun-student-repo"
KIT = Path(__file__).resolve().parents[2]  # the course repository (a checkout of the kit)
README = """# {title}: the labs

The lab notebooks of the course, for students. Open `notebooks/00-start-here.ipynb` first
(`notebooks/pt-BR/` in Portuguese), then a lab in `labs/` (`labs/pt-BR/`).

- In each lab, write your answers in the answer cells and run the check cells below them; the
  checks you see here are part of the grading, which has more (hidden) checks.
- Hand in the notebook as your instructor says (the LMS, or leave it in your hub folder).
- To work on your own machine: `pip install -r environment.txt`, then `pip install -e .`
  here, then `jupyter lab`.

This folder is written by `jerimun release ... --student-repo`: edit your own copy of a lab, not
this one (a new release replaces it).
"""


def _ignore(_folder: str, names: list[str]) -> list[str]:
    return [n for n in names if n == "__pycache__" or n.endswith((".pyc", ".pyo"))]


def write_student_repo(solutions: str | Path, dest: str | Path, *, title: str = "Jeri-Mun Lab Kit",
                       kit: Path = KIT) -> list[Path]:
    """Write the student copy of the course into ``dest``; the files written."""
    from jerimun.course.i18n.notebooks import release_language
    from jerimun.course.release import release

    solutions, dest = Path(solutions).resolve(), Path(dest).resolve()
    if not solutions.is_dir():
        raise InvalidInput(f"{solutions}: the solutions folder is needed (--student-repo releases "
                           "every lab of it)")
    if dest == kit or dest in solutions.parents or dest == solutions or solutions in dest.parents:
        raise InvalidInput(f"{dest}: the student copy must be a folder of its own, outside the "
                           "course repository's solutions (e.g. ../course-student)")
    if dest.exists() and any(p.name != ".git" for p in dest.iterdir()) and not (
            dest / MARKER).is_file():
        raise InvalidInput(f"{dest}: exists and was not written by --student-repo; give an empty "
                           "or new folder")
    if dest.exists():  # a new release replaces the last one (a git checkout keeps its .git)
        for entry in dest.iterdir():
            if entry.name == ".git":
                continue
            shutil.rmtree(entry) if entry.is_dir() and not entry.is_symlink() else entry.unlink()
    dest.mkdir(parents=True, exist_ok=True)
    release(solutions, dest / "labs")
    langs = sorted(p.name for p in (solutions / "i18n").iterdir()
                   if p.is_dir()) if (solutions / "i18n").is_dir() else []
    for lang in langs:
        report = release_language(solutions, dest / "labs", lang)
        if report.problems:
            raise InvalidInput(f"{lang}: the labs cannot be released in this language: "
                               + "; ".join(f"{k}: {v[0]}" for k, v in report.problems.items()))
    start = kit / "notebooks"
    for path in sorted(start.glob("*.ipynb")) + sorted(start.glob("*/*.ipynb")):
        if path.parent.name == "i18n" or path.parent.parent.name == "i18n":
            continue
        target = dest / "notebooks" / path.relative_to(start)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(path, target)
    shutil.copytree(kit / "jerimun", dest / "jerimun", ignore=_ignore)
    for name in ("pyproject.toml", "environment.txt"):
        if (kit / name).is_file():
            shutil.copyfile(kit / name, dest / name)
    (dest / "README.md").write_text(README.format(title=title), encoding="utf-8")
    (dest / MARKER).write_text("written by jerimun release --student-repo; a new one replaces "
                               "everything here but .git\n", encoding="utf-8")
    return sorted(p for p in dest.rglob("*") if p.is_file() and ".git" not in p.parts)
