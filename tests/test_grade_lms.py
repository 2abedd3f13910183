"""Canvas's and Moodle's download names and zips: one person is one student, the LMS's late
marker and newest submission kept, names that differ only in case or accents reported.

The names are as the LMSs write them: Canvas's "Download Submissions" zip holds
``lastfirst[_LATE]_<userid>_<submissionid>_<file>`` (the field notes, and Canvas's guides), a
re-uploaded file gets ``-1``; Moodle's "Download all submissions" writes
``Full Name_<id>_assignsubmission_file_<file>``, or a folder per student with "Download
submissions in folders". No kernel runs here.
"""

from __future__ import annotations

import os
import zipfile
from datetime import datetime

from jerimun.grading.lms import CLASH, parse_name, unpack
from jerimun.grading.submissions import discover

LABS = ["lab1-rotations", "lab3-ik"]


def touch(path, when=0):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("{}")
    os.utime(path, (when, when))


def test_canvas_download_late_and_resubmitted_is_one_student_graded_on_the_newest(tmp_path):
    touch(tmp_path / "smithbob_12345_67890_lab1-rotations.ipynb", when=2_000_000_000)
    touch(tmp_path / "smithbob_LATE_12345_67999_lab1-rotations-1.ipynb", when=1)
    touch(tmp_path / "smithbob_12345_67001_lab3-ik.ipynb")
    touch(tmp_path / "leeann_12399_67100_Lab3-IK.ipynb")
    subs, warnings = discover(tmp_path, LABS)
    got = {(s.student, s.lab): s for s in subs}
    assert sorted({s.student for s in subs}) == ["leeann", "smithbob"]
    bob = got["smithbob", "lab1-rotations"]
    assert bob.path.name == "smithbob_LATE_12345_67999_lab1-rotations-1.ipynb"  # not the mtime
    assert bob.late and bob.lms == "canvas" and bob.user_id == "12345"
    assert any("the newer Canvas submission (67999 after 67890)" in n for n in bob.notes)
    assert not got["smithbob", "lab3-ik"].late
    assert got["leeann", "lab1-rotations"].path is None
    assert warnings == []


def test_moodle_files_and_folders_are_read_with_their_participant_id(tmp_path):
    touch(tmp_path / "Ana Souza_4321_assignsubmission_file_lab1-rotations.ipynb")
    touch(tmp_path / "Bruno Lima_4322_assignsubmission_file_" / "work" / "Lab3-IK.ipynb")
    touch(tmp_path / "Bruno Lima_4322_assignsubmission_file_" / "lab1-rotations (1).ipynb")
    subs, warnings = discover(tmp_path, LABS)
    got = {(s.student, s.lab): s for s in subs}
    assert got["Ana Souza", "lab1-rotations"].user_id == "4321"
    assert got["Bruno Lima", "lab3-ik"].path.name == "Lab3-IK.ipynb"
    assert got["Bruno Lima", "lab1-rotations"].lms == "moodle"
    assert got["Ana Souza", "lab3-ik"].path is None and warnings == []


def test_names_differing_in_case_are_one_student_and_accents_are_reported(tmp_path):
    touch(tmp_path / "Frank_lab1-rotations.ipynb")
    touch(tmp_path / "frank_lab3-ik.ipynb")
    touch(tmp_path / "José Silva_501_assignsubmission_file_lab1-rotations.ipynb")
    touch(tmp_path / "Jose Silva_502_assignsubmission_file_lab1-rotations.ipynb")
    subs, warnings = discover(tmp_path, LABS)
    frank = [s for s in subs if s.student.casefold() == "frank"]
    assert {s.student for s in frank} == {"Frank"} and all(s.path for s in frank)  # no missing
    assert len([w for w in warnings if CLASH in w]) == 2
    assert any("'Frank' and 'frank'" in w and "one student" in w for w in warnings)
    assert any("'Jose Silva' and 'José Silva'" in w and "2 students" in w for w in warnings)


def test_a_zip_is_unpacked_safely_and_its_times_kept(tmp_path):
    archive = tmp_path / "submissions.zip"
    with zipfile.ZipFile(archive, "w") as zf:
        info = zipfile.ZipInfo("smithbob_LATE_12345_67999_lab1-rotations.ipynb",
                               (2026, 3, 2, 10, 30, 0))
        zf.writestr(info, "{}")
        zf.writestr("../evil_1_2_lab1-rotations.ipynb", "{}")
        zf.writestr("/abs_1_2_lab1-rotations.ipynb", "{}")
        zf.writestr("notes.txt", "hello")
    into = tmp_path / "out"
    times = unpack(archive, into)
    assert [p.name for p in into.rglob("*")] == ["smithbob_LATE_12345_67999_lab1-rotations.ipynb"]
    assert not (tmp_path / "evil_1_2_lab1-rotations.ipynb").exists()
    subs, _ = discover(into, LABS, times=times)
    bob = next(s for s in subs if s.lab == "lab1-rotations")
    assert bob.submitted == datetime(2026, 3, 2, 10, 30) and bob.late


def test_plain_names_still_read():
    assert parse_name("bob_smith_lab3-ik.ipynb", LABS).student == "bob_smith"
    assert parse_name("lab3-ik.ipynb", LABS) is None
