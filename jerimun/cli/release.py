"""``jerimun release SOLUTIONS LABS``: write the student versions of the solution notebooks.

    jerimun release solutions/ labs/            # write labs/<name>.ipynb for each solution
    jerimun release solutions/ labs/ --check    # write nothing; exit 1 if labs/ is out of date
    jerimun release --fill-metadata solutions/lab7-gripper.ipynb
                                                # give new cells their ids and roles, in place
    jerimun release solutions/ labs/ --lang pt-BR   # the labs in Portuguese, into labs/pt-BR/
    jerimun release solutions/ --lang pt-BR --update-catalogues
                                                # new/changed cells into solutions/i18n/pt-BR/*.po
    jerimun release solutions/ --student-repo ../course-student
                                                # the students' copy: labs, start-here, the kit

The rules (markers, cell metadata) are in :mod:`jerimun.course.release`; languages, catalogues and
stale translations in :mod:`jerimun.course.i18n.notebooks`.
"""

from __future__ import annotations

import argparse
import sys


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("source", help="the solutions folder (or one solution .ipynb)")
    parser.add_argument("dest", nargs="?", help="the folder for the student versions, e.g. labs/")
    parser.add_argument(
        "--check",
        action="store_true",
        help="write nothing; exit 1 when DEST differs from a fresh release (for CI)",
    )
    parser.add_argument(
        "--fill-metadata",
        action="store_true",
        help="instead of releasing: give every cell of SOURCE without metadata.jerimun an id and "
        "a role (answer / check with '# points: N' / given), writing SOURCE in place",
    )


    parser.add_argument(
        "--lang",
        default=None,
        help="release in this language (pt-BR) into DEST/<lang>/, from the catalogues in "
        "SOURCE/i18n/<lang>/; stale or missing translations are named and nothing is written",
    )
    parser.add_argument(
        "--student-repo",
        default=None,
        metavar="DIR",
        help="instead of releasing into DEST: write the students' copy of the course into DIR "
        "(the labs in every language, the start-here notebooks, the kit's package, "
        "environment.txt, a README; nothing of SOURCE), for nbgitpuller or a hub",
    )
    parser.add_argument(
        "--update-catalogues",
        action="store_true",
        help="with --lang, instead of releasing: add new cells to the catalogues and mark the "
        "translations of changed cells fuzzy (the translator's to-do list)",
    )


def run(args: argparse.Namespace) -> int:
    from jerimun.course.release import release

    if args.fill_metadata:
        return _fill(args)
    if args.student_repo is not None:
        return _student_repo(args)
    if args.lang is not None or args.update_catalogues:
        return _language(args)
    if args.dest is None:
        print("jerimun release: error: DEST is required (e.g. labs/)", file=sys.stderr)
        return 2
    report = release(args.source, args.dest, check=args.check)
    for path in report.written:
        print(f"wrote {path}")
    for path in report.differs:
        print(f"out of date: {path} (run: jerimun release {args.source} {args.dest})")
    for path in report.orphans:
        print(f"stale: {path} has no solution in {args.source} any more", file=sys.stderr)
    if args.check:
        if report.clean:
            print(f"{args.dest}: {len(report.unchanged)} labs match a fresh release")
            return 0
        return 1
    print(f"{len(report.written)} written, {len(report.unchanged)} unchanged")
    return 0


def _student_repo(args: argparse.Namespace) -> int:
    from jerimun.course.student_repo import write_student_repo

    if args.dest is not None or args.check or args.lang is not None:
        print("jerimun release: error: --student-repo takes only SOURCE (the solutions folder)",
              file=sys.stderr)
        return 2
    written = write_student_repo(args.source, args.student_repo)
    print(f"wrote {len(written)} files into {args.student_repo}: the students' copy, without "
          f"{args.source}; point nbgitpuller or the hub at it")
    return 0


def _fill(args: argparse.Namespace) -> int:
    import json
    from pathlib import Path

    from jerimun.course.release import dumps, fill_metadata, solution_notebooks, validate

    if args.dest is not None or args.check:
        print("jerimun release: error: --fill-metadata takes only SOURCE", file=sys.stderr)
        return 2
    for path in solution_notebooks(Path(args.source)):
        nb = json.loads(path.read_text(encoding="utf-8"))
        added = fill_metadata(nb, name=path.name)
        validate(nb, name=path.name)  # a marker in the wrong place still stops here
        if added:
            path.write_text(dumps(nb), encoding="utf-8")
        print(f"{path}: " + (", ".join(added) if added else "every cell already has its metadata"))
    return 0


def _language(args: argparse.Namespace) -> int:
    from jerimun.course.i18n.notebooks import release_language, update_catalogues

    if args.lang is None:
        print("jerimun release: error: --update-catalogues needs --lang", file=sys.stderr)
        return 2
    if args.update_catalogues:
        if args.dest is not None or args.check:
            print("jerimun release: error: --update-catalogues takes only SOURCE", file=sys.stderr)
            return 2
        for path, changes in update_catalogues(args.source, args.lang).items():
            print(f"{path}: " + ("; ".join(changes) if changes else "up to date"))
        return 0
    if args.dest is None:
        print("jerimun release: error: DEST is required (e.g. labs/)", file=sys.stderr)
        return 2
    report = release_language(args.source, args.dest, args.lang, check=args.check)
    if report.problems:
        for name, problems in report.problems.items():
            for problem in problems:
                print(f"{name}: {problem}", file=sys.stderr)
        print(
            f"jerimun release: {report.lang} not released: translate the cells above in the "
            f"catalogues (jerimun release {args.source} --lang {report.lang} "
            "--update-catalogues lists them), then release again",
            file=sys.stderr,
        )
        return 1
    for path in report.written:
        print(f"wrote {path}")
    for path in report.differs:
        print(f"out of date: {path} (run: jerimun release {args.source} {args.dest} "
              f"--lang {report.lang})")  # fmt: skip
    if args.check:
        if report.clean:
            print(f"{args.dest}: {len(report.unchanged)} {report.lang} labs match a fresh release")
            return 0
        return 1
    print(f"{len(report.written)} written, {len(report.unchanged)} unchanged ({report.lang})")
    return 0
