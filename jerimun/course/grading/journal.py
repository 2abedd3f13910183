"""Each graded notebook's raw results, written as they arrive, so a stopped run can resume.

``jerimun grade ... --resume`` reads ``<out>.journal.jsonl`` (beside ``grades.csv``) and regrades
only the notebooks it does not hold. A notebook is known by a key made of everything its result
depends on (student, lab, the answers' source, the instructor's notebook, timeout, output limit,
sandbox and limits), so a changed answer or course is graded again. A run that finishes removes
its journal. Paths of the run's scratch folder are stored as a placeholder.

>>> k1 = job_key("ann", "lab1", {"a": "x = 1"}, {"cells": []}, {"timeout": 30})
>>> k1 == job_key("ann", "lab1", {"a": "x = 1"}, {"cells": []}, {"timeout": 30})
True
>>> k1 == job_key("ann", "lab1", {"a": "x = 2"}, {"cells": []}, {"timeout": 30})
False
>>> swap({"e": ["/tmp/w1/00003/x", 2]}, "/tmp/w1", "/tmp/w2")
{'e': ['/tmp/w2/00003/x', 2]}
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

PLACEHOLDER = "\x00workdir\x00"


def job_key(student: str, lab: str, answers: dict[str, str], lab_nb: dict[str, Any],
            settings: dict[str, Any]) -> str:
    """A digest of everything one notebook's result depends on."""
    blob = json.dumps([student, lab, answers, lab_nb, settings], sort_keys=True, default=str)
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()


def swap(obj: Any, old: str, new: str) -> Any:
    """``obj`` with ``old`` replaced by ``new`` in every string inside it."""
    if isinstance(obj, str):
        return obj.replace(old, new)
    if isinstance(obj, list):
        return [swap(x, old, new) for x in obj]
    if isinstance(obj, dict):
        return {k: swap(v, old, new) for k, v in obj.items()}
    return obj


class Journal:
    """The append-only results file of one run (``path``); ``workdir``: its scratch folder."""

    def __init__(self, path: Path, workdir: Path) -> None:
        self.path = path
        self.workdir = str(workdir)

    @staticmethod
    def beside(out: Path) -> Path:
        return out.with_name(out.name + ".journal.jsonl")

    def load(self) -> dict[str, dict[str, Any]]:
        """Key -> result of every notebook a previous run finished (a torn last line is dropped)."""
        found: dict[str, dict[str, Any]] = {}
        try:
            text = self.path.read_text(encoding="utf-8", errors="replace")
        except OSError:
            return found
        for line in text.splitlines():
            try:
                rec = json.loads(line)
                found[str(rec["key"])] = swap(rec["result"], PLACEHOLDER, self.workdir)
            except (ValueError, KeyError, TypeError):
                continue
        return found

    def start(self, resume: bool) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if not resume:
            self.path.unlink(missing_ok=True)

    def append(self, key: str, result: dict[str, Any]) -> None:
        line = json.dumps({"key": key, "result": swap(result, self.workdir, PLACEHOLDER)})
        with open(self.path, "a", encoding="utf-8") as fh:
            fh.write(line + "\n")
            fh.flush()
            os.fsync(fh.fileno())

    def finish(self) -> None:
        self.path.unlink(missing_ok=True)
