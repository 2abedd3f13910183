"""The six labs: every solution passes nbval; every released lab runs and every check fails on it.

All twelve notebooks (six solutions, six released labs) run once, in one
`pytest --nbval-lax --nbval-current-env` subprocess, each in its own kernel; the per-cell results
come back through nbval's JUnit report ("Cell N" = the N-th code cell) and are mapped to the
cells' stable ids. labs/ itself is never collected by the suite: the blank labs fail by design.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from nbval_kit import run_nbval

ROOT = Path(__file__).resolve().parent.parent
SOLUTIONS = sorted((ROOT / "solutions").glob("lab*.ipynb"))
NAMES = [p.name for p in SOLUTIONS]
MACHINE_PATHS = re.compile(r"(/work/|/home/|/root/|/tmp/|/Users/|[A-Z]:\\\\)")


def load(path: Path) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))


def roles(nb: dict) -> dict[str, str]:
    return {c["metadata"]["jerimun"]["id"]: c["metadata"]["jerimun"]["role"] for c in nb["cells"]}


@pytest.fixture(scope="module")
def nbval(tmp_path_factory) -> dict[tuple[str, str], dict[str, tuple[str, str]]]:
    """{(solutions|labs, name): {cell id: (outcome, message)}} from ONE nbval run of all twelve.

    One pytest process for every notebook (each still gets its own kernel) costs far less than
    a process per notebook; run serially, it is also the fastest on a busy two-core machine.
    """
    report = tmp_path_factory.mktemp("nbval") / "nbval.xml"
    notebooks = [f"{kind}/{name}" for kind in ("solutions", "labs") for name in NAMES]
    return run_nbval(ROOT, notebooks, report, cell_timeout=30, timeout=600)


COURSE = (
    "lab1-rotations",
    "lab2-chain",
    "lab3-ik",
    "lab4-round-trip",
    "lab5-safety",
    "lab6-driving",
    "lab7-real-arm",
    "lab8-velocity",
    "lab9-trajectories",
)


def test_the_course_labs_exist_with_released_versions():
    assert set(f"{n}.ipynb" for n in COURSE) <= set(NAMES), NAMES
    assert sorted(p.name for p in (ROOT / "labs").glob("*.ipynb")) == NAMES


@pytest.mark.parametrize("name", NAMES)
def test_solution_passes_nbval(name, nbval):
    results = nbval["solutions", name]
    bad = {cid: msg[-600:] for cid, (outcome, msg) in results.items() if outcome != "passed"}
    assert not bad, f"solutions/{name}: cells that did not pass under nbval: {bad}"


@pytest.mark.parametrize("name", NAMES)
def test_blank_lab_runs_to_the_end_and_every_check_fails(name, nbval):
    results = nbval["labs", name]
    role = roles(load(ROOT / "labs" / name))
    for cid, (outcome, message) in results.items():
        if role[cid] == "check":
            assert outcome == "failure", f"labs/{name}: check {cid} passes on the blank lab"
            assert "not answered yet" in message, (
                f"labs/{name}: check {cid} fails for another reason than the blank answer:\n"
                + message[-800:]
            )
        else:
            assert outcome == "passed", f"labs/{name}: {role[cid]} {cid} fails:\n{message[-800:]}"


@pytest.mark.parametrize("name", NAMES)
def test_solution_structure(name):
    """Goals, the paper section, >= 3 graded checks plus hidden ones, a figure, run in order."""
    nb = load(ROOT / "solutions" / name)
    cells = nb["cells"]
    meta = [c["metadata"]["jerimun"] for c in cells]
    checks = [m for m in meta if m["role"] == "check"]
    assert len(checks) >= 3 and all(m["points"] > 0 for m in checks)
    assert any(m["role"] == "answer" for m in meta)
    sources = ["".join(c["source"]) for c in cells]
    assert any("### BEGIN HIDDEN TESTS" in s for s in sources), "no hidden checks"
    intro = sources[0]
    assert "**Follows:**" in intro and "**You will learn to**" in intro
    code = [c for c in cells if c["cell_type"] == "code"]
    counts = [c["execution_count"] for c in code]
    assert counts == list(range(1, len(code) + 1)), "not executed top to bottom in one run"
    outputs = [o for c in code for o in c["outputs"]]
    assert any("image/png" in o.get("data", {}) for o in outputs), "no figure"
    for c, m in zip(cells, meta, strict=True):
        if m["role"] == "check":
            text = "".join("".join(o.get("text", "")) for o in c["outputs"])
            assert "✓" in text and not any(o["output_type"] == "error" for o in c["outputs"])


@pytest.mark.parametrize("name", NAMES)
def test_no_machine_paths_no_stderr_no_addresses(name):
    nb = load(ROOT / "solutions" / name)
    for c in nb["cells"]:
        cid = c["metadata"]["jerimun"]["id"]
        assert not MACHINE_PATHS.search("".join(c["source"])), f"{cid}: a machine path"
        for o in c.get("outputs", []):
            assert not (o["output_type"] == "stream" and o["name"] == "stderr"), f"{cid}: stderr"
            text = "".join(o.get("text", "")) + "".join(o.get("data", {}).get("text/plain", ""))
            assert not MACHINE_PATHS.search(text), f"{cid}: a machine path in the output"
            assert " at 0x" not in text, f"{cid}: an object address in the output"


@pytest.mark.parametrize("name", NAMES)
def test_student_cells_are_short(name):
    """Cells of about ten lines: a long cell is hard to read and to debug for a student."""
    nb = load(ROOT / "labs" / name)
    for c in nb["cells"]:
        if c["cell_type"] == "code":
            lines = [ln for ln in "".join(c["source"]).splitlines() if ln.strip()]
            assert len(lines) <= 12, f"{c['metadata']['jerimun']['id']}: {len(lines)} lines"


# ---- the checks catch the paper's mistakes ---------------------------------------------------
def run_until(name: str, check_id: str, answers: dict[str, str]) -> BaseException | None:
    """Run lab ``name``'s solution in-process (no kernel), with some answer cells replaced, up to
    and including check ``check_id``; return what that check raised (None if it passed)."""
    import matplotlib

    matplotlib.use("Agg")
    namespace: dict = {"__name__": "__lab__"}
    for c in load(ROOT / "solutions" / name)["cells"]:
        if c["cell_type"] != "code":
            continue
        cid = c["metadata"]["jerimun"]["id"]
        source = answers.get(cid, "".join(c["source"]))
        code = "\n".join(ln for ln in source.splitlines() if not ln.startswith("%"))
        if cid != check_id:
            exec(compile(code, cid, "exec"), namespace)
            continue
        try:
            exec(compile(code, cid, "exec"), namespace)
        except BaseException as exc:  # noqa: BLE001 - the verdict is the point
            return exc
        return None
    raise AssertionError(f"{name} has no check {check_id}")


SIDE_VIEW_WITH_ATAN = (
    "def side_view(w, z):\n"
    "    a1, a2, a3 = arm.a1, arm.a2, arm.a3\n"
    "    h = z - a1\n"
    "    k = math.hypot(w, h)\n"
    "    alpha = math.degrees(math.atan(h / w))\n"
    "    beta = math.degrees(math.acos((a2**2 + a3**2 - k**2) / (2 * a2 * a3)))\n"
    "    gamma = math.degrees(math.acos((a2**2 + k**2 - a3**2) / (2 * a2 * k)))\n"
    "    return k, alpha, beta, gamma\n"
)
IK_UP = (
    "def ik_up(x, y, z):\n"
    "    if not reachable(x, y, z):\n"
    "        raise ValueError('out of reach')\n"
    "    k, alpha, beta, gamma = side_view(top_view(x, y), z)\n"
    "    t2, t3 = 90 - alpha - gamma, 90 - beta\n"
    "    return np.array([theta1(x, y), t2, t3, -t2 - t3, 0.0])\n"
)

PAPER_MISTAKES = {
    "alpha = atan(h / w), the wrist behind the shoulder": (
        "lab3-ik.ipynb", "lab3-side-view", "lab3-check-side-view-behind", SIDE_VIEW_WITH_ATAN,
    ),
    "alpha = atan(h / w) inside ik_up": (
        "lab3-ik.ipynb", "lab3-ik-up", "lab3-check-ik-up", SIDE_VIEW_WITH_ATAN + IK_UP,
    ),
    "theta1 = atan(y / x), eq. 1.2": (
        "lab3-ik.ipynb", "lab3-theta1", "lab3-check-theta1",
        "def theta1(x, y):\n    return math.degrees(math.atan(y / x))",
    ),
    "eq. 1.9 read as printed, theta4 = theta3": (
        "lab3-ik.ipynb", "lab3-ik-up", "lab3-check-ik-up",
        "def ik_up(x, y, z):\n"
        "    k, alpha, beta, gamma = side_view(top_view(x, y), z)\n"
        "    t2, t3 = 90 - alpha - gamma, 90 - beta\n"
        "    return np.array([theta1(x, y), t2, t3, t3, 0.0])",
    ),
    "acos out of range gives NaN, not an error": (
        "lab3-ik.ipynb", "lab3-ik-up", "lab3-check-ik-up",
        "def ik_up(x, y, z):\n"
        "    w, h = top_view(x, y), z - 63\n"
        "    k = np.hypot(w, h)\n"
        "    with np.errstate(invalid='ignore'):\n"
        "        gamma = np.degrees(np.arccos((145**2 + k**2 - 170**2) / (2 * 145 * k)))\n"
        "        beta = np.degrees(np.arccos((145**2 + 170**2 - k**2) / (2 * 145 * 170)))\n"
        "    t2, t3 = 90 - np.degrees(np.arctan2(h, w)) - gamma, 90 - beta\n"
        "    return np.array([theta1(x, y), t2, t3, -t2 - t3, 0.0])",
    ),
    "only the elbow-up branch": (
        "lab4-round-trip.ipynb", "lab4-all-solutions", "lab4-check-all-solutions",
        "def all_solutions(p):\n"
        "    try:\n        return [kin.ik(p)]\n    except Unreachable:\n        return []",
    ),
    "the sign of Ry flipped": (
        "lab1-rotations.ipynb", "lab1-rot-yz", "lab1-check-rot-yz",
        "def rot_y(theta):\n"
        "    c, s = np.cos(np.radians(theta)), np.sin(np.radians(theta))\n"
        "    return np.array([[c, 0, -s, 0], [0, 1, 0, 0], [s, 0, c, 0], [0, 0, 0, 1.0]])\n"
        "rot_z = kin.rot_z",
    ),
    "only the target pose is checked, not the path": (
        "lab5-safety.ipynb", "lab5-first-refused", "lab5-check-first-refused",
        "def first_refused(q0, q1, n=200):\n    return None if arm.check(q1) else 1.0",
    ),
    "a one-way link believes any reply": (
        "lab6-driving.ipynb", "lab6-parse-reply", "lab6-check-parse-reply",
        "def parse_reply(line):\n"
        "    body = line.decode().rstrip().rpartition('*')[0]\n"
        "    seq, *words = body[1:].split(' ')\n"
        "    return int(seq), words",
    ),
    "Python's round() on the wire (half to even)": (
        "lab6-driving.ipynb", "lab6-to-wire", "lab6-check-to-wire",
        "def to_wire(q):\n    return tuple(round(x * 10) for x in q)",
    ),
}  # fmt: skip


@pytest.mark.parametrize("mistake", PAPER_MISTAKES)
def test_a_check_fails_an_answer_that_repeats_the_papers_mistake(mistake):
    name, answer_id, check_id, wrong = PAPER_MISTAKES[mistake]
    assert run_until(name, check_id, {}) is None, f"{check_id} fails even on the solution"
    from jerimun.checking import CheckFailed

    failure = run_until(name, check_id, {answer_id: wrong})
    assert isinstance(failure, CheckFailed), f"{check_id} let '{mistake}' pass ({failure!r})"
    assert "not answered yet" not in str(failure)


def test_the_side_view_check_says_why_atan_fails_behind_the_shoulder():
    """The failure names the case to try; why (the quadrant) comes with the hints, once asked."""
    from jerimun import hints

    hints.reset()  # which hints were shown is kept for the session: start from none
    answer = {"lab3-side-view": SIDE_VIEW_WITH_ATAN}
    failure = run_until("lab3-ik.ipynb", "lab3-check-side-view-behind", answer)
    assert "side_view(-80, 330)" in str(failure) and "quadrant" not in str(failure), failure
    asked = 'hint("lab3-side-view")\nhint("lab3-side-view")\n' + SIDE_VIEW_WITH_ATAN
    failure = run_until("lab3-ik.ipynb", "lab3-check-side-view-behind", {"lab3-side-view": asked})
    hints.reset()
    assert "side_view(-80, 330)" in str(failure) and "quadrant" in str(failure), failure


IS_ROTATION = (
    "def is_rotation(m, tol=1e-9):\n"
    "    m = np.asarray(m, dtype=float)\n"
    "    return {}\n"
)


@pytest.mark.parametrize(
    "returns",
    [
        "np.allclose(m.T @ m, np.eye(3), atol=tol) and abs(np.linalg.det(m) - 1) < tol",  # np.True_
        "np.allclose(m.T @ m, np.eye(3), atol=tol) and np.isclose(np.linalg.det(m), 1, atol=tol)",
        "bool(np.allclose(m.T @ m, np.eye(3), atol=tol) and abs(np.linalg.det(m) - 1) < tol)",
    ],
)
def test_the_is_rotation_check_takes_a_numpy_bool(returns):
    answer = {"lab1-is-rotation": IS_ROTATION.format(returns)}
    assert run_until("lab1-rotations.ipynb", "lab1-check-is-rotation", answer) is None


def test_the_is_rotation_check_names_the_type_when_it_is_not_a_bool():
    from jerimun.checking import CheckFailed

    answer = {"lab1-is-rotation": IS_ROTATION.format("int(np.allclose(m.T @ m, np.eye(3)))")}
    failure = run_until("lab1-rotations.ipynb", "lab1-check-is-rotation", answer)
    assert isinstance(failure, CheckFailed) and "(a bool), got int 1" in str(failure), failure


@pytest.mark.parametrize(
    "returns, says",
    [
        ("bool(abs(np.linalg.det(m) - 1) <= tol)", "not unit length"),  # the determinant alone
        ("np.allclose(m.T @ m, np.eye(3), atol=tol)", "a mirror"),  # orthonormal alone
    ],
)
def test_the_is_rotation_check_fails_half_of_the_test_visibly(returns, says):
    answer = {"lab1-is-rotation": IS_ROTATION.format(returns)}
    failure = run_until("lab1-rotations.ipynb", "lab1-check-is-rotation", answer)
    assert failure is not None and says in str(failure), failure

