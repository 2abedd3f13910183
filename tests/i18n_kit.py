"""What the Portuguese tests share: the course's paths, and a detector of English prose left in a
translated text."""

from __future__ import annotations

import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SOLUTIONS = sorted((ROOT / "solutions").glob("lab*.ipynb"))
NAMES = [p.name for p in SOLUTIONS]
PT = ROOT / "labs" / "pt-BR"


def load(path: Path) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))

# Words of English prose that Portuguese never uses (so a hit is an untranslated sentence).
ENGLISH = {
    "the", "and", "of", "should", "your", "you", "this", "that", "which", "when", "from",
    "into", "returned", "got", "are", "with", "its", "was", "will", "than", "every", "each",
    "must", "can", "has", "have", "does", "here", "there", "write", "only", "would", "not",
    "but", "what", "why", "how", "where", "answered", "yet", "past", "below", "above",
    "too", "close", "hits", "refused", "within", "hint", "out", "one", "two",
}  # fmt: skip
CODE = re.compile(r"`[^`]*`|\$\$.*?\$\$|\$[^$]*\$|https?://\S+|\b\w+\([^()]*\)", re.DOTALL)


def english_words(text: str) -> list[str]:
    """The English prose words in ``text``, outside code spans, math, calls and URLs."""
    prose = CODE.sub(" ", text)
    words = re.findall(r"[A-Za-z][A-Za-z_-]*", prose)  # a_name or a-cell-id is one word: code
    return [w for w in words if w.lower() in ENGLISH]
