"""The exercises added with the labs' figures and hints: lab 2 derives its DH table (either
convention), lab 5 the segment-segment distance; wrong answers fail, right ones pass. In every
lab the hints stay out of sight (and out of every failure) until asked for."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from test_lab7 import run_until

from jerimun.checking import CheckFailed

ROOT = Path(__file__).resolve().parent.parent
LAB2, LAB5 = "lab2-chain.ipynb", "lab5-safety.ipynb"

DH = ("DH_CONVENTION = {conv!r}\n\n\ndef my_dh_table():\n"
      "    a1, a2, a3, a4 = arm.a1, arm.a2, arm.a3, arm.a4\n"
      "    rows = {rows}\n"
      "    return [dict(offset=o, d=d, a=a, alpha=al) for o, d, a, al in rows]\n")
STANDARD = "[(0, a1, 0, -90), (-90, 0, a2, 0), (90, 0, a3, 0), (90, 0, 0, 90), (0, a4, 0, 0)]"
MODIFIED = "[(0, a1, 0, 0), (-90, 0, 0, -90), (90, 0, a2, 0), (90, 0, a3, 0), (0, a4, 0, 90)]"

DH_WRONG = {
    "a1 taken as a link length a": DH.format(conv="standard", rows=STANDARD.replace(
        "(0, a1, 0, -90)", "(0, 0, a1, -90)")),
    "no offset at the shoulder (a2 starts level)": DH.format(conv="standard", rows=STANDARD.replace(
        "(-90, 0, a2, 0)", "(0, 0, a2, 0)")),
    "the elbow's +90 left out": DH.format(conv="standard", rows=STANDARD.replace(
        "(90, 0, a3, 0)", "(0, 0, a3, 0)")),
    "the base's twist the wrong way": DH.format(conv="standard", rows=STANDARD.replace(
        "(0, a1, 0, -90)", "(0, a1, 0, 90)")),
    "no turn of z onto a4 at the wrist": DH.format(conv="standard", rows=STANDARD.replace(
        "(90, 0, 0, 90)", "(90, 0, 0, 0)")),
    "a modified table declared standard": DH.format(conv="standard", rows=MODIFIED),
    "a standard table declared modified": DH.format(conv="modified", rows=STANDARD),
    "four rows (the gripper left out)": DH.format(conv="standard", rows=STANDARD.replace(
        ", (0, a4, 0, 0)]", "]")),
}
DH_RIGHT = {
    "standard": DH.format(conv="standard", rows=STANDARD),
    "modified (Craig)": DH.format(conv="modified", rows=MODIFIED),
}


@pytest.mark.parametrize("mistake", DH_WRONG)
def test_the_dh_table_check_fails_a_wrong_table(mistake):
    failure = run_until(LAB2, "lab2-check-dh-table", {"lab2-dh-table-yours": DH_WRONG[mistake]})
    assert isinstance(failure, CheckFailed), f"'{mistake}' passed ({failure!r})"
    assert "not answered yet" not in str(failure)


@pytest.mark.parametrize("convention", DH_RIGHT)
def test_the_dh_table_check_passes_either_convention(convention):
    answer = {"lab2-dh-table-yours": DH_RIGHT[convention]}
    assert run_until(LAB2, "lab2-check-dh-table", answer) is None


SEG = "def segment_distance(a, b, c, d):\n    a, b, c, d = (np.asarray(v, dtype=float) for v in (a, b, c, d))\n"  # noqa: E501
TO_SEG = ("    def to_seg(p, e, f):\n        ef = f - e\n"
          "        t = 0.0 if ef @ ef == 0 else np.clip((p - e) @ ef / (ef @ ef), 0, 1)\n"
          "        return float(np.linalg.norm(p - e - t * ef))\n")
SEG_WRONG = {
    "only the four ends": SEG + TO_SEG +
        "    return min(to_seg(a, c, d), to_seg(b, c, d), to_seg(c, a, b), to_seg(d, a, b))\n",
    "the two lines, not the segments": SEG +
        "    u, v, w = b - a, d - c, a - c\n    n = np.cross(u, v)\n"
        "    return float(abs(w @ n) / np.linalg.norm(n))\n",
    "s and t clamped each on its own": SEG +
        "    u, v, w = b - a, d - c, a - c\n"
        "    A, B, C, D, E = u @ u, u @ v, v @ v, u @ w, v @ w\n"
        "    den = A * C - B * B\n"
        "    s = np.clip((B * E - C * D) / den, 0, 1) if den > 1e-9 else 0.0\n"
        "    t = np.clip((A * E - B * D) / den, 0, 1) if den > 1e-9 else 0.0\n"
        "    return float(np.linalg.norm(w + s * u - t * v))\n",
}  # fmt: skip
SEG_RIGHT = {
    "Ericson's clamped closest points": SEG +
        "    u, v, w = b - a, d - c, a - c\n"
        "    A, B, C, D, E = u @ u, u @ v, v @ v, u @ w, v @ w\n"
        "    den = A * C - B * B\n"
        "    par = den <= 1e-12 * max(A * C, 1e-300)\n"
        "    s = 0.0 if par else np.clip((B * E - C * D) / den, 0, 1)\n"
        "    t = (B * s + E) / C if C > 0 else 0.0\n"
        "    if C == 0:  # cd is a point\n"
        "        s = float(np.clip(-D / A, 0, 1)) if A > 0 else 0.0\n"
        "    elif t < 0 or t > 1:\n"
        "        t = float(np.clip(t, 0, 1))\n"
        "        s = float(np.clip((B * t - D) / A, 0, 1)) if A > 0 else 0.0\n"
        "    return float(np.linalg.norm(w + s * u - t * v))\n",
}  # fmt: skip


@pytest.mark.parametrize("mistake", SEG_WRONG)
def test_the_segment_check_fails_a_wrong_distance(mistake):
    failure = run_until(LAB5, "lab5-check-segment-distance",
                        {"lab5-segment-distance": SEG_WRONG[mistake]})
    assert isinstance(failure, CheckFailed), f"'{mistake}' passed ({failure!r})"


@pytest.mark.parametrize("way", SEG_RIGHT)
def test_the_segment_check_passes_another_right_distance(way):
    answer = {"lab5-segment-distance": SEG_RIGHT[way]}
    assert run_until(LAB5, "lab5-check-segment-distance", answer) is None


def hints_of(name: str) -> dict[str, list[str]]:
    nb = json.loads((ROOT / "solutions" / name).read_text(encoding="utf-8"))
    block = next("".join(c["source"]) for c in nb["cells"]
                 if c["metadata"]["jerimun"]["id"].endswith("-hints"))
    return json.loads(block.split("declare_hints(", 1)[1].rsplit(")", 1)[0])


LABS = sorted(p.name for p in (ROOT / "solutions").glob("lab*.ipynb")
              if p.name[3] in "12357")


@pytest.mark.parametrize("name", LABS)
def test_every_code_answer_has_hints_and_none_is_readable_in_the_released_lab(name):
    hints = hints_of(name)
    sol = json.loads((ROOT / "solutions" / name).read_text(encoding="utf-8"))
    answers = [c["metadata"]["jerimun"]["id"] for c in sol["cells"]
               if c["metadata"]["jerimun"]["role"] == "answer" and c["cell_type"] == "code"]
    assert set(answers) <= set(hints), set(answers) - set(hints)
    assert all(1 <= len(h) <= 3 for h in hints.values())
    released = (ROOT / "labs" / name).read_text(encoding="utf-8")
    for texts in hints.values():
        for text in texts:
            assert json.dumps(text, ensure_ascii=False)[1:-1] not in released, text


def blank_failures(name: str) -> dict[str, str]:
    """Run the released (blank) lab in-process; each check's failure message, by id."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from jerimun import hints

    hints.reset()
    namespace: dict = {"__name__": "__lab__"}
    out = {}
    try:
        for c in json.loads((ROOT / "labs" / name).read_text(encoding="utf-8"))["cells"]:
            if c["cell_type"] != "code":
                continue
            code = "\n".join(ln for ln in "".join(c["source"]).splitlines()
                             if not ln.startswith("%"))
            try:
                exec(compile(code, c["metadata"]["jerimun"]["id"], "exec"), namespace)
            except CheckFailed as exc:
                out[c["metadata"]["jerimun"]["id"]] = str(exc)
    finally:
        plt.close("all")
    return out


@pytest.mark.parametrize("name", LABS)
def test_no_check_of_a_blank_lab_shows_a_hint_that_was_not_asked_for(name):
    hints = hints_of(name)
    failures = blank_failures(name)
    assert failures, "the blank lab's checks should fail"
    for cid, message in failures.items():
        for texts in hints.values():
            assert not any(text in message for text in texts), (cid, message)
