"""The kit in Brazilian Portuguese: messages, catalogues, stale translations, the released labs.

The slow half (the pt-BR labs under nbval, and graded by the English course) is in
tests/test_labs_pt_br.py; everything here runs in-process in a few seconds.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from i18n_kit import NAMES, PT, ROOT, english_words, load

from jerimun import Arm, i18n
from jerimun.checking import (
    CheckFailed,
    check,
    expect_agree,
    expect_angle,
    expect_bool,
    expect_close,
    expect_equal,
    expect_raises,
    expect_rotation,
    expect_true,
)
from jerimun.errors import InvalidInput, Unreachable
from jerimun.i18n_extract import is_term, student_facing_templates
from jerimun.i18n_notebooks import (
    catalogue_for,
    code_skeleton,
    read_catalogue,
    release_language,
    translate_notebook,
    write_catalogue,
)


@pytest.fixture
def pt_br():
    i18n.set_language("pt-BR")
    yield
    i18n.set_language(None)


# ---- the detector itself can fail ------------------------------------------------------------
def test_the_english_detector_finds_an_untranslated_paragraph_and_passes_portuguese():
    english = "Write code only where it says `# YOUR CODE HERE`; each check prints ✓."
    portuguese = "Escreva código só onde diz `# SEU CÓDIGO AQUI`; cada verificação imprime ✓."
    assert len(english_words(english)) >= 2
    assert english_words(portuguese) == []
    assert english_words("o ponto `the_point(x)` e $\\theta$ com is_rotation(R)") == []


# ---- library messages ------------------------------------------------------------------------
def failures_of_the_check_helpers() -> list[CheckFailed]:
    """Every way the helpers fail (a student's wrong answers), inside a check as in a lab."""
    cases = [
        lambda: expect_close([1.0, 2.5], [1, 2], "v", tol=0.1, hint="uma dica"),
        lambda: expect_close(7, 5.0, "hypot(3, 4)", unit=" mm"),
        lambda: expect_close(None, 1.0, "f(1)"),
        lambda: expect_close("7", 1.0, "f(1)"),
        lambda: expect_close(np.eye(3), np.eye(4), "T"),
        lambda: expect_close([np.nan], [1.0], "g(0)"),
        lambda: expect_angle(3, 4, "theta1(0, 1)"),
        lambda: expect_equal(244.0, 244, "crc8(b'123456789')"),
        lambda: expect_equal(None, 3, "n"),
        lambda: expect_bool(1, True, "is_rotation(I)"),
        lambda: expect_bool(False, True, "is_rotation(I)"),
        lambda: expect_rotation(np.diag([1.0, 1.0, -1.0]), "m"),
        lambda: expect_rotation(np.diag([2.0, 0.5, 1.0]), "m"),
        lambda: expect_rotation(np.ones((4, 4)), "T"),
        lambda: expect_raises(ValueError, abs, 4.0, what="abs(4)"),
        lambda: expect_raises(ValueError, lambda: 1 / 0, what="f()"),
        lambda: expect_agree(abs, lambda x: x, [(1,), (-3,)]),
        lambda: expect_true(False, "x > 0"),
    ]

    def not_written():
        raise NotImplementedError("lab3-theta1: escreva sua resposta aqui")

    def raises_inside():
        return {}["missing"]

    cases += [not_written, raises_inside, lambda: Arm().ik([900, 0, 0])]
    out = []
    for case in cases:
        try:
            with check("título"):
                case()
        except CheckFailed as exc:
            out.append(exc)
        else:
            raise AssertionError(f"{case} did not fail")
    return out


def test_every_failure_of_a_check_helper_is_shown_in_portuguese(pt_br):
    for exc in failures_of_the_check_helpers():
        lines = exc._render_traceback_()
        shown = "\n".join(lines[:3])  # the message (then, for a raise, the header of the frames)
        assert shown.startswith("✗ título: "), shown
        assert not english_words(shown), f"English left in {shown!r}"
    nothing = failures_of_the_check_helpers()[-3]
    assert "ainda sem resposta" in nothing._render_traceback_()[0]


def test_in_english_the_messages_are_untouched():
    i18n.set_language("en")
    try:
        shown = [exc._render_traceback_()[0] for exc in failures_of_the_check_helpers()]
    finally:
        i18n.set_language(None)
    assert any("should be" in s for s in shown) and any("not answered yet" in s for s in shown)


def test_the_validators_reasons_and_refusals_are_in_portuguese(pt_br):
    arm = Arm()
    for q in ([0, 60, 30, 0, 0], [0, 120, 90, 0, 0], [0, -100, -150, 0, 0], [170, 0, 0, 0, 0]):
        reasons = arm.check(q).reasons
        assert reasons and all(not english_words(r) for r in reasons), reasons
    assert arm.check([0, 60, 30, 0, 0]).reasons[0] == "punho 34,5 mm abaixo da bancada"
    path = arm.check_path([0, 0, 0, 0, 0], [0, 100, 60, 0, 0]).reasons
    assert path[0].startswith("pose final: ombro"), path
    heavy = arm.check([0, 0, 0, 0, 0], payload=2).reasons
    assert "com uma carga de 2 kg" in heavy[0], heavy  # held at 60 % of the stall torque:
    assert "5,1 kgf·cm que um MG995 pode sustentar" in heavy[0] and "8,5 kgf·cm" in heavy[0], heavy
    for point in ([900, 0, 0], [0, 0, 63], [100, 0, -50]):
        with pytest.raises(ValueError) as info:
            arm.ik(point, valid_only=True)
        assert not english_words(str(info.value)), str(info.value)
    with pytest.raises(Unreachable, match="fora do alcance: o punho ficaria a 792,508 mm"):
        arm.ik([900, 0, 0])
    with pytest.raises(InvalidInput, match="recebeu"):
        arm.check([0, 0, 0])


def test_a_message_the_catalogue_does_not_hold_falls_back_to_english(pt_br):
    assert i18n.translate("a sentence nobody wrote") == "a sentence nobody wrote"
    assert str(InvalidInput("brand new message")) == "brand new message"
    assert i18n.gettext("no such label") == "no such label"


def test_the_language_comes_from_set_language_then_the_environment(monkeypatch):
    i18n.set_language(None)
    monkeypatch.delenv(i18n.ENV, raising=False)
    assert i18n.get_language() == "en"
    monkeypatch.setenv(i18n.ENV, "pt_BR")
    assert i18n.get_language() == "pt-BR"
    with pytest.raises(Unreachable, match="^o ponto"):
        Arm().ik([900, 0, 0])
    i18n.set_language("en")
    assert i18n.get_language() == "en"
    i18n.set_language(None)
    monkeypatch.setenv(i18n.ENV, "klingon")  # a bad environment never breaks a message
    assert i18n.get_language() == "en"
    with pytest.raises(InvalidInput, match="pt-BR"):
        i18n.set_language("klingon")


def test_every_student_facing_message_of_the_kit_has_a_portuguese_entry():
    """Walks the source: a message added or reworded in checking/kinematics/safety/... with no
    entry fails here, naming it (python -m jerimun.i18n_extract pt-BR adds it to translate)."""
    catalog = read_catalogue(i18n.catalogue_path("pt-BR"), "pt-BR")
    have = {m.id: m for m in catalog if m.id}
    wanted = student_facing_templates()
    missing = [
        f"{where[0][0]}:{where[0][1]}: {msgid!r}"
        for msgid, where in wanted.items()
        if msgid not in have or not have[msgid].string or have[msgid].fuzzy
    ]
    assert not missing, "untranslated kit messages:\n" + "\n".join(missing)
    stale = [m for m, e in have.items() if m not in wanted and not is_term(e)]
    assert not stale, f"entries for messages no longer in the source: {stale}"
    assert len(wanted) > 50  # the walk finds the messages at all


def test_every_catalogue_entry_keeps_its_fields():
    for entry in i18n.templates("pt-BR"):
        i18n.check_runs(entry.msgid, entry.msgstr)
    with pytest.raises(ValueError, match="side by side"):
        i18n.check_runs("{a}{b} is {c}", "{b} é {a}")


# ---- notebook catalogues ---------------------------------------------------------------------
def copy_course(tmp_path: Path, names: list[str] = NAMES) -> Path:
    course = tmp_path / "solutions"
    (course / "i18n" / "pt-BR").mkdir(parents=True)
    for name in names:
        (course / name).write_bytes((ROOT / "solutions" / name).read_bytes())
        po = catalogue_for(ROOT / "solutions" / name, "pt-BR")
        (course / "i18n" / "pt-BR" / po.name).write_bytes(po.read_bytes())
    return course


def edit_cell(path: Path, cell_id: str, change) -> None:
    nb = load(path)
    for cell in nb["cells"]:
        if cell["metadata"]["jerimun"]["id"] == cell_id:
            cell["source"] = change("".join(cell["source"]))
    path.write_text(json.dumps(nb), encoding="utf-8")


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "jerimun.cli", "release", *args],
        cwd=ROOT, capture_output=True, text=True, timeout=120,
    )  # fmt: skip


def test_an_edited_english_cell_makes_its_translation_stale_and_the_release_fails(tmp_path):
    course = copy_course(tmp_path, ["lab3-ik.ipynb"])
    report = release_language(course, tmp_path / "labs", "pt-BR")
    assert not report.problems and len(report.written) == 1
    edit_cell(course / "lab3-ik.ipynb", "lab3-check-theta1", lambda s: s.replace("37.5", "37.75"))
    edit_cell(course / "lab3-ik.ipynb", "lab3-theory-top", lambda s: s + "\nOne more line.")
    before = (tmp_path / "labs" / "pt-BR" / "lab3-ik.ipynb").read_bytes()
    report = release_language(course, tmp_path / "labs", "pt-BR")
    assert {(p.cell, p.kind) for p in report.problems["lab3-ik.ipynb"]} == {
        ("lab3-check-theta1", "stale"), ("lab3-theory-top", "stale"),
    }  # fmt: skip
    assert (tmp_path / "labs" / "pt-BR" / "lab3-ik.ipynb").read_bytes() == before  # not written
    proc = run_cli(str(course), str(tmp_path / "labs"), "--lang", "pt-BR")
    assert proc.returncode == 1
    assert "lab3-ik.ipynb: cell lab3-check-theta1: stale" in proc.stderr, proc.stderr
    assert "not released" in proc.stderr
    proc = run_cli(str(course), str(tmp_path / "labs"), "--lang", "pt-BR", "--check")
    assert proc.returncode == 1 and "lab3-theory-top: stale" in proc.stderr


def test_update_catalogues_keeps_the_old_translation_fuzzy_until_it_is_revised(tmp_path):
    course = copy_course(tmp_path, ["lab1-rotations.ipynb"])
    nb_path = course / "lab1-rotations.ipynb"
    edit_cell(nb_path, "lab1-end", lambda s: s + " See you in lab 2.")
    nb = load(nb_path)
    nb["cells"].insert(3, {"cell_type": "markdown", "id": "lab1-new", "source": "A new cell.",
                           "metadata": {"jerimun": {"id": "lab1-new", "role": "given"}}})
    nb["cells"] = [c for c in nb["cells"] if c["metadata"]["jerimun"]["id"] != "lab1-wrapup"]
    nb_path.write_text(json.dumps(nb), encoding="utf-8")
    proc = run_cli(str(course), "--lang", "pt-BR", "--update-catalogues")
    assert proc.returncode == 0, proc.stderr
    assert "lab1-end: the English changed" in proc.stdout and "lab1-new: new" in proc.stdout
    assert "lab1-wrapup: the cell is gone" in proc.stdout
    catalog = read_catalogue(catalogue_for(nb_path, "pt-BR"), "pt-BR")
    end = next(m for m in catalog if m.context == "lab1-end")
    assert end.fuzzy and end.id.endswith("See you in lab 2.") and "Antes de entregar" in end.string
    previous = " ".join(end.user_comments)  # the old English, for the translator to compare
    assert previous.startswith("was written for this English")
    assert "## Before you hand in" in previous and "See you" not in previous
    problems = {(p.cell, p.kind) for p in release_language(course, tmp_path / "l", "pt-BR")
                .problems["lab1-rotations.ipynb"]}  # fmt: skip
    assert problems == {("lab1-end", "stale"), ("lab1-new", "missing")}
    end.string += " Até o lab 2."  # the translator revises both and clears the flag
    end.flags.discard("fuzzy")
    new = next(m for m in catalog if m.context == "lab1-new")
    new.string = "Uma célula nova."
    write_catalogue(catalog, catalogue_for(nb_path, "pt-BR"))
    report = release_language(course, tmp_path / "l", "pt-BR")
    assert not report.problems
    released = load(tmp_path / "l" / "pt-BR" / "lab1-rotations.ipynb")
    texts = {c["metadata"]["jerimun"]["id"]: "".join(c["source"]) for c in released["cells"]}
    assert texts["lab1-new"] == "Uma célula nova." and texts["lab1-end"].endswith("Até o lab 2.")


def test_a_translation_that_changes_the_code_or_the_markers_is_refused():
    nb = load(ROOT / "solutions" / "lab3-ik.ipynb")
    catalog = read_catalogue(catalogue_for(ROOT / "solutions" / "lab3-ik.ipynb", "pt-BR"), "pt-BR")
    assert translate_notebook(nb, catalog)[1] == []
    entries = {m.context: m for m in catalog if m.context}
    original = {k: m.string for k, m in entries.items()}
    entries["lab3-theta1"].string = original["lab3-theta1"].replace("atan2(y, x)", "atan(y / x)")
    entries["lab3-check-theta1"].string = original["lab3-check-theta1"].replace(
        "### BEGIN HIDDEN TESTS", "### BEGIN HIDDEN")
    entries["lab3-figure"].string = original["lab3-figure"].replace('"up"', '"cima"')
    kinds = {(p.cell, p.kind) for p in translate_notebook(nb, catalog)[1]}
    assert kinds == {("lab3-theta1", "code differs"), ("lab3-check-theta1", "markers differ"),
                     ("lab3-figure", "code differs")}  # fmt: skip


def test_a_cell_with_words_and_no_translation_is_missing_one_without_words_needs_none():
    nb = {"nbformat": 4, "nbformat_minor": 5, "metadata": {}, "cells": [
        {"cell_type": "code", "id": "a", "metadata": {}, "source": "x = np.eye(4)"},
        {"cell_type": "code", "id": "b", "metadata": {}, "source": "x = 1  # one"},
        {"cell_type": "markdown", "id": "c", "metadata": {}, "source": "Some text"}]}
    from babel.messages.catalog import Catalog

    problems = translate_notebook(nb, Catalog(locale="pt_BR"))[1]
    assert [(p.cell, p.kind) for p in problems] == [("b", "missing"), ("c", "missing")]


# ---- the released Portuguese labs --------------------------------------------------------------
def test_the_portuguese_labs_are_a_fresh_release():
    report = release_language(ROOT / "solutions", ROOT / "labs", "pt-BR", check=True)
    assert not report.problems, report.problems
    assert report.clean, f"out of date: {report.differs} (run jerimun release solutions/ labs/ " \
        "--lang pt-BR)"
    assert sorted(p.name for p in PT.glob("*.ipynb")) == NAMES


@pytest.mark.parametrize("name", NAMES)
def test_a_portuguese_lab_has_the_english_labs_cells_ids_points_and_code(name):
    english, portuguese = load(ROOT / "labs" / name), load(PT / name)
    assert portuguese["metadata"]["jerimun"]["lang"] == "pt-BR"
    assert len(english["cells"]) == len(portuguese["cells"])
    first_code = True
    for en, pt in zip(english["cells"], portuguese["cells"], strict=True):
        assert en["metadata"] == pt["metadata"] and en["cell_type"] == pt["cell_type"]
        assert en.get("id") == pt.get("id")
        if en["cell_type"] != "code":
            continue
        en_src, pt_src = "".join(en["source"]), "".join(pt["source"])
        if first_code:  # the one addition: the kernel is told to speak Portuguese
            pt_src = pt_src.replace("import jerimun.i18n\n", "").replace(
                '\njerimun.i18n.set_language("pt-BR")', "")
            assert 'jerimun.i18n.set_language("pt-BR")' in "".join(pt["source"])
            first_code = False
        assert code_skeleton(en_src) == code_skeleton(pt_src), en["metadata"]["jerimun"]["id"]


@pytest.mark.parametrize("name", NAMES)
def test_a_portuguese_stub_names_its_own_cell_and_says_where_to_write(name):
    for cell in load(PT / name)["cells"]:
        meta, text = cell["metadata"]["jerimun"], "".join(cell["source"])
        if meta["role"] != "answer":
            continue
        if cell["cell_type"] == "code":
            ids = re.findall(r'NotImplementedError\(\s*["\']([^"\':]+):', text)
            assert ids and set(ids) == {meta["id"]}, (meta["id"], ids)  # the grader's id, intact
            assert "# SEU CÓDIGO AQUI" in text and "YOUR CODE" not in text
        else:
            assert "SUA RESPOSTA AQUI" in text and "YOUR ANSWER" not in text


def test_a_term_is_never_translated_inside_a_name(pt_br):
    assert i18n.translate("the wrist") == "the punho"  # a word on its own
    for name in ("lab1-shoulder-frame", "shoulder_frame", "arm.wrist", "wrist-up"):
        assert i18n.translate(name) == name


@pytest.mark.parametrize("name", NAMES)
def test_no_english_is_left_in_a_portuguese_labs_text(name):
    nb = load(PT / name)
    for cell in nb["cells"]:
        cid, text = cell["metadata"]["jerimun"]["id"], "".join(cell["source"])
        if cell["cell_type"] == "markdown":
            assert not english_words(text), f"{name} {cid}: English in {text[:300]!r}"
        else:  # the comments and the sentences in strings (not the code, not the names)
            found = [w for w in words_in_code(text) if english_words(w)]
            allowed = [w for w in found if w in ("servo limit", "above the bench")]  # margin keys
            assert found == allowed, f"{name} {cid}: English in {found}"


def words_in_code(source: str) -> list[str]:
    """The comments and the string literals of a code cell (no markers), as text."""
    import ast
    import io
    import tokenize

    out = []
    lines = [ln for ln in source.splitlines() if not ln.lstrip().startswith("%")]
    for tok in tokenize.generate_tokens(io.StringIO("\n".join(lines)).readline):
        if tok.type == tokenize.COMMENT and "### " not in tok.string:
            out.append(tok.string.lstrip("# "))
        elif tok.type == tokenize.STRING:
            try:
                value = ast.literal_eval(tok.string)
            except (ValueError, SyntaxError):  # an f-string: its literal text
                value = re.sub(r"\{[^{}]*\}", " ", tok.string)
            if isinstance(value, str) and value.startswith("jmh1:"):  # a released hints block:
                from jerimun.hints import _decode  # its hints, read as the student will

                out += [h for hs in _decode(value).values() for h in hs]
                continue
            out.append(value if isinstance(value, str) else "")
    return out


# ---- the start-here notebook -------------------------------------------------------------------
START = ROOT / "notebooks" / "00-start-here.ipynb"
START_PT = ROOT / "notebooks" / "pt-BR" / "00-start-here.ipynb"


def test_the_portuguese_start_here_notebook_is_a_fresh_translation_of_the_english_one():
    report = release_language(START, ROOT / "notebooks", "pt-BR", check=True)
    assert not report.problems and report.clean, (report.problems, report.differs)
    english, portuguese = load(START), load(START_PT)
    assert [c["id"] for c in english["cells"]] == [c["id"] for c in portuguese["cells"]]
    for en, pt in zip(english["cells"], portuguese["cells"], strict=True):
        assert en["cell_type"] == pt["cell_type"]
        text = "".join(pt["source"])
        if pt["cell_type"] == "markdown":
            assert not english_words(text), f"{pt['id']}: English in {text[:300]!r}"
        else:
            assert pt["outputs"] == [] and pt["execution_count"] is None  # committed stripped
            found = [w for w in words_in_code(text) if english_words(w)]
            assert not found, f"{pt['id']}: English in {found}"
    assert 'jerimun.i18n.set_language("pt-BR")' in "".join(portuguese["cells"][1]["source"])


def test_jerimun_lab_lang_opens_the_portuguese_start_here_with_the_kernels_in_portuguese():
    proc = subprocess.run([sys.executable, "-m", "jerimun.cli", "lab", "--lang", "pt_BR",
                           "--dry-run"], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("JERIMUN_LANG=pt-BR ")
    assert "notebooks/pt-BR/00-start-here.ipynb" in proc.stdout
    assert f"--ServerApp.root_dir={ROOT}" in proc.stdout  # the kit's folder, not notebooks/pt-BR


def test_the_links_refusals_and_errors_are_in_portuguese(pt_br):
    import jerimun
    from jerimun.errors import ArmNotFound, Rejected

    with jerimun.connect("sim://?baud=0&time_scale=20") as link:
        link.enable()
        with pytest.raises(Rejected) as info:
            link.move([0, 90, 60, 0, 0])
    said = str(info.value)
    assert said.startswith("recusado: o movimento para (0, 90, 60, 0, 0) graus: pose final: ")
    assert not english_words(said), said
    assert info.value.reasons[0].startswith("pose final: ")
    with pytest.raises(ArmNotFound) as info:
        jerimun.connect("/dev/no-such-port-here")
    said = str(info.value).split("`jerimun ports`")[1]  # after the OS's own (English) words
    assert "lista as portas seriais" in said and not english_words(said), said


# ---- the panel -----------------------------------------------------------------------------------
def shown_text(value: str) -> str:
    """What a student reads in one of the panel's HTML widgets (tags dropped)."""
    import html

    return " ".join(html.unescape(re.sub(r"<[^>]+>", " ", value)).split())


class OffArm:
    """Stands in for a link to an arm that is off, keeping (12, 20, -10, 5, 30) deg."""

    url = "test://"

    def __init__(self):
        self.on, self.pose, self.streamed = False, (12.0, 20.0, -10.0, 5.0, 30.0), []

    def state(self, refresh=True):
        from types import SimpleNamespace

        return SimpleNamespace(state="IDLE" if self.on else "OFF", pose=self.pose)

    def enable(self, wait=True):
        self.on = True

    def stream(self, q):
        from jerimun.errors import ArmFault

        if not self.on:
            raise ArmFault("DISABLED OFF", "DISABLED", "OFF")
        self.streamed.append(list(q))

    def close(self):
        pass


@pytest.mark.parametrize("view", ["browser", "matplotlib"])
def test_the_panels_labels_light_and_status_are_in_portuguese(pt_br, view):
    from jerimun.widgets import ArmPanel

    link = OffArm()
    panel = ArmPanel(link=link, poll=0, view=view, confirm_enable=True)
    try:
        assert [s.description for s in panel.joint_sliders] == [
            "θ1 base", "θ2 ombro", "θ3 cotovelo", "θ4 punho", "θ5 garra"]  # fmt: skip
        assert panel.elbow.description == "cotovelo"
        assert panel.elbow.options == (("para cima", "up"), ("para baixo", "down"))
        assert panel.mode.options == (("juntas", "joints"), ("xyz", "xyz"))
        assert [b.description for b in panel.preset_buttons] == ["repouso", "alcance", "pegar"]
        assert panel.preset_buttons[0].tooltip == "pose repouso: 0.0, 0.0, 0.0, 0.0, 0.0 graus"
        assert panel.ports.description == "porta" and panel.ports.placeholder == "porta ou URL"
        assert panel.connect_button.description == "desconectar"  # connected
        assert panel.enable_button.description == "ligar…"
        # the offer: where the arm will drive to, in Portuguese, the pose still marked for tests
        assert panel.confirm_button.description == (
            "Confirmar: levar o braço até [12.0, 20.0, -10.0, 5.0, 30.0] graus")
        assert "<b class='jerimun-enable-pose'>[12.0, 20.0, -10.0, 5.0, 30.0] graus</b>" in (
            panel.enable_note.value)
        note = shown_text(panel.enable_note.value)
        assert note.strip().startswith("O braço está desligado") and not english_words(note)
        assert "o braço informa" in shown_text(panel.report.value)
        # off: a valid pose is not sent, the light says so and the status says why
        assert panel.set_joints([16, -5, 25, -20, 0])
        light = shown_text(panel.light.value)
        assert "válida — não enviada (veja o estado da conexão abaixo)" in light, light
        assert "o braço respondeu:" in shown_text(panel.status.value)
        panel.confirm_button.click()
        assert link.on and shown_text(panel.status.value).strip() == "● conectado a test://"
        assert panel.set_joints([16, -5, 25, -20, 0]) and link.streamed
        assert "válida — enviada" in shown_text(panel.light.value)
        assert not panel.set_joints([0, 80, 60, -40, 0])  # into the bench: refused
        light = shown_text(panel.light.value)
        assert "recusada — não enviada; o braço continua em [16.0, -5.0, 25.0, -20.0, 0.0]" in (
            light), light
        assert not english_words(light), light  # the headline and the validator's reasons
        assert panel.set_target([420, 420, 400], elbow="down") is None  # the values stay the API's
        assert panel.elbow.value == "down" and panel.mode.value == "xyz"
        light = shown_text(panel.light.value)
        assert "fora do alcance — não enviada" in light and "fora do alcance:" in light, light
        assert not english_words(light), light
        with pytest.raises(InvalidInput, match=r"^θ2 ombro = 120 graus está fora da sua faixa"):
            panel.set_joints([0, 120, 0, 0, 0])
        panel.disconnect()
        assert panel.connect_button.description == "conectar"
        assert shown_text(panel.status.value).strip() == "● desconectado"
    finally:
        panel.close()


def test_the_panel_speaks_english_by_default_and_a_label_never_changes_a_message():
    from jerimun.widgets import ArmPanel

    i18n.set_language("en")
    try:
        panel = ArmPanel(link=OffArm(), poll=0, view="matplotlib", confirm_enable=True)
        assert panel.elbow.options == (("up", "up"), ("down", "down"))
        assert [b.description for b in panel.preset_buttons] == ["rest", "reach", "pick"]
        assert panel.confirm_button.description.startswith("Confirm: drive to [12.0")
        panel.close()
    finally:
        i18n.set_language(None)
    # "up" and "reach" are labels (gettext), not terms: names and values in messages keep them
    assert i18n.gettext("up", "pt-BR") == "para cima"
    assert i18n.gettext("reach", "pt-BR") == "alcance"
    said = "branch 'front/up/forward' (reach/elbow/tool)"
    assert i18n.translate(said, "pt-BR") == said


def test_the_hints_speak_portuguese(pt_br):
    from jerimun import hints

    hints.declare_hints({"demo-pt": ["a primeira", "a segunda"]})
    hints.reset("demo-pt")
    try:
        assert hints.for_check("demo-pt") == 'hint("demo-pt") dá uma primeira dica'
        button = hints.hint_button("demo-pt")
        assert button.children[0].description == "Dica (2 disponíveis)"
        assert hints.next_hint("demo-pt") == "Dica 1 de 2 (demo-pt): a primeira"
        button.click(None)  # the second hint, under the button
        assert "<b>Dica 2:</b> a segunda" in button.children[1].value
        assert button.children[0].description == "Sem mais dicas"
        said = hints.next_hint("demo-pt")
        assert said.startswith("Não há mais dicas para demo-pt") and not english_words(said)
        with pytest.raises(InvalidInput) as info:
            hints.hint("no-such-answer")
        assert str(info.value).startswith("não há dicas para 'no-such-answer'"), str(info.value)
    finally:
        hints.reset("demo-pt")
    released = load(PT / "lab3-ik.ipynb")  # a released hints block opens in Portuguese
    block = next(c for c in released["cells"] if c["metadata"]["jerimun"]["id"] == "lab3-hints")
    assert "".join(block["source"]).startswith('# Dicas: hint("<id da resposta>") mostra')
