"""A recording kept in the notebook's outputs is handed in with it (jerimun.recording.kept).

Students who hand in only the notebook (one upload on Canvas or Moodle) still hand in their
recording: the lab's session cell keeps a copy in its output, and the grader reads it there when
no file is beside the notebook. The released lab keeps none (no recording is given away).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from jerimun.grading.recording import grade_recording, kept_copy
from jerimun.recording import MIME, kept

ROOT = Path(__file__).resolve().parents[1]
SOLUTION = ROOT / "solutions" / "lab7-real-arm.ipynb"


def test_the_notebook_alone_hands_in_its_recording(tmp_path):
    nb = tmp_path / "lab7-real-arm.ipynb"
    shutil.copy(SOLUTION, nb)  # executed: its session cell kept the recording
    assert not (tmp_path / "lab7-recording.jsonl").exists()
    rows = grade_recording(nb)
    assert [r[3] for r in rows] == ["passed"] * 4, rows
    assert sum(r[1] for r in rows) == sum(r[2] for r in rows) == 6


def test_the_file_beside_wins_and_a_notebook_without_either_gets_missing(tmp_path):
    data = json.loads(SOLUTION.read_text(encoding="utf-8"))
    for cell in data["cells"]:
        for out in cell.get("outputs", []):
            out.get("data", {}).pop(MIME, None)
    nb = tmp_path / "lab7-real-arm.ipynb"
    nb.write_text(json.dumps(data), encoding="utf-8")
    assert kept_copy(nb) is None
    rows = grade_recording(nb)
    assert {r[3] for r in rows} == {"missing"} and "nor kept in its outputs" in rows[0][4]
    (tmp_path / "lab7-recording.jsonl").write_text("not a recording\n", encoding="utf-8")
    assert {r[3] for r in grade_recording(nb)} == {"corrupt"}  # the file beside is read first


def test_the_released_lab_keeps_no_recording():
    for lab in (ROOT / "labs" / "lab7-real-arm.ipynb", ROOT / "labs/pt-BR/lab7-real-arm.ipynb"):
        assert MIME not in lab.read_text(encoding="utf-8"), lab


def test_a_recording_too_large_is_not_kept(tmp_path, monkeypatch):
    import jerimun.recording as rec

    path = tmp_path / "r.jsonl"
    path.write_text("x" * 50, encoding="utf-8")
    monkeypatch.setattr(rec, "KEEP_BYTES", 10)
    bundle = kept(path)._repr_mimebundle_()
    assert MIME not in bundle and "hand the file in" in bundle["text/plain"]
