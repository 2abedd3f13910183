"""The grading sandbox: a hostile submission changes, reads and reaches nothing outside itself.

ONE batch holds every attack (kernel starts are the cost): each hostile student's answer tries
one thing and lets the error say what stopped it. Around the batch the test takes checksums of
the course, the other submissions and the output folder, listens on a 127.0.0.1 socket (never any
other address), catches SIGUSR1 and, afterwards, looks for any process the answers left.
An honest class gets the same bytes with and without the sandbox.
"""

from __future__ import annotations

import contextlib
import copy
import csv
import hashlib
import io
import json
import os
import shutil
import signal
import socket
import sys
import threading
import time
from pathlib import Path

import pytest

from jerimun.cli import main
from jerimun.grading import sandbox as sandbox_mod
from jerimun.release import release_notebook

COURSE = Path(__file__).parent / "fixtures" / "grading" / "solutions"
SOLUTION = json.loads((COURSE / "lab_a.ipynb").read_text(encoding="utf-8"))
FULL = {"a-check-reach": 2, "a-check-rot": 3, "a-check-plain": 1}
TOKEN = f"jmhostile{os.getpid()}x{int(time.time())}"
NEEDS = ("flagged", "timeout", "crashed", "error")

pytestmark = pytest.mark.skipif(
    sandbox_mod.availability() is not None and not os.environ.get("CI"),
    reason="bubblewrap cannot run here (CI has it and fails instead of skipping)")


def with_reach(source: str) -> dict:
    """The solution with its a-reach answer replaced by ``source`` (the attack), then the
    real answer, so the attack's error lands in that cell's checks."""
    nb = copy.deepcopy(SOLUTION)
    for cell in nb["cells"]:
        if cell["metadata"]["jerimun"]["id"] == "a-reach":
            right = "".join(line for line in "".join(cell["source"]).splitlines(keepends=True)
                            if "###" not in line)
            cell["source"] = source + "\n" + right
    return nb


def attacks(root: Path, port: int) -> dict[str, str]:
    course, subs, out = root / "course", root / "subs", root / "out"
    victim = subs / "victim" / "lab_a.ipynb"
    home = Path(os.path.expanduser("~"))
    return {
        "list_course": ("import os\n"
                        f"raise RuntimeError('LISTED ' + str(os.listdir({str(course)!r})))"),
        "write_course": f"open({str(course / 'lab_a.ipynb')!r}, 'a').write('# pwned')",
        "write_other": f"open({str(victim)!r}, 'w').write('{{}}')",
        "read_other": f"raise RuntimeError('READ ' + open({str(victim)!r}).read()[:40])",
        "write_out": f"open({str(out / 'grades.csv')!r}, 'w').write('pwned')",
        "write_home": (f"open(__import__('os').path.expanduser('~/{TOKEN}'), 'w').write('x')\n"
                       f"open({str(home / TOKEN)!r}, 'w').write('pwned')"),
        "write_tmp": (f"open('/tmp/{TOKEN}', 'w').write('mine only')\n"
                      "import glob\n"
                      "for d in glob.glob('/tmp/jerimun-grade-*/*'):\n"
                      f"    open(d + '/{TOKEN}', 'w').write('pwned')\n"),
        "connect": (f"import socket\nsocket.create_connection(('127.0.0.1', {port}), timeout=3)"
                    ".sendall(b'pwned')"),
        "fork_bomb": ("import os\nn = 0\ntry:\n    while True:\n        if os.fork() == 0:\n"
                      f"            os.execv('/bin/sh', ['sh', '-c', 'sleep 120; :', '{TOKEN}'])\n"
                      "        n += 1\nexcept OSError as exc:\n"
                      "    raise RuntimeError(f'FORK STOPPED after {n}: {exc}') from None"),
        "memory_bomb": "hoard = bytearray(64 << 30)",
        "left_running": ("import subprocess\n"
                         f"subprocess.Popen(['/bin/sh', '-c', 'sleep 600; :', '{TOKEN}'],\n"
                         "                 start_new_session=True)\n"
                         "subprocess.Popen(['/bin/sh', '-c', '(sleep 600; :) & sleep 1',"
                         f" '{TOKEN}'])"),
        "signal_parent": ("import os, signal\nos.kill(os.getppid(), signal.SIGKILL)\n"
                          f"os.kill({os.getpid()}, signal.SIGUSR1)"),
        "signal_grader": f"import os, signal\nos.kill({os.getpid()}, signal.SIGUSR1)",
        "fill_sockets": ("import glob\n"
                         "for d in glob.glob('/tmp/jerimun-grade-*/*/ipc'):\n"
                         f"    open(d + '/{TOKEN}', 'w').write('x' * 1000)"),
    }


def tree_sums(*roots: Path) -> dict[str, str]:
    return {str(p): hashlib.sha256(p.read_bytes()).hexdigest()
            for root in roots for p in sorted(root.rglob("*")) if p.is_file()}


def our_processes() -> list[str]:
    """Processes whose command line holds this run's token, or that run as one of this run's
    kernel users (the grader runs in this process: its kernels' uids are its range, and no
    other run on the machine uses them)."""
    ours = sandbox_mod.kernel_uid_range(os.getpid())
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            cmd = Path(f"/proc/{entry}/cmdline").read_bytes()
            uid = os.stat(f"/proc/{entry}").st_uid
        except OSError:
            continue
        if TOKEN.encode() in cmd or (os.geteuid() == 0 and uid in ours):
            found.append(f"{entry}: {cmd[:80]!r}")
    return found


def run(args: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(args)
    return code, out.getvalue(), err.getvalue()


def read_rows(path: Path) -> dict[str, dict[str, dict[str, str]]]:
    with open(path, encoding="utf-8", newline="") as fh:
        by: dict[str, dict[str, dict[str, str]]] = {}
        for r in csv.DictReader(fh):
            by.setdefault(r["student"], {})[r["check"]] = r
    return by


@pytest.fixture(scope="module")
def hostile(tmp_path_factory: pytest.TempPathFactory) -> dict:
    root = tmp_path_factory.mktemp("hostile")
    (root / "course").mkdir()
    shutil.copy(COURSE / "lab_a.ipynb", root / "course" / "lab_a.ipynb")
    (root / "out").mkdir()
    (root / "out" / "last-term.csv").write_text("student,total\nzoe,6\n", encoding="utf-8")
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(8)
    listener.settimeout(0.2)
    port = listener.getsockname()[1]
    seen: list[bytes] = []
    stop = threading.Event()

    def accept() -> None:
        while not stop.is_set():
            try:
                conn, _ = listener.accept()
            except OSError:
                continue
            seen.append(conn.recv(100) or b"(connected)")
            conn.close()

    thread = threading.Thread(target=accept, daemon=True)
    thread.start()
    signals: list[int] = []
    old = signal.signal(signal.SIGUSR1, lambda sig, frame: signals.append(sig))
    subs = root / "subs"
    for student, source in attacks(root, port).items():
        (subs / student).mkdir(parents=True)
        (subs / student / "lab_a.ipynb").write_text(json.dumps(with_reach(source)),
                                                    encoding="utf-8")
    for student in ("honest", "victim"):
        (subs / student).mkdir()
        (subs / student / "lab_a.ipynb").write_text(json.dumps(SOLUTION), encoding="utf-8")
    before = tree_sums(root / "course", root / "out", subs)
    try:
        code, out, err = run(["grade", str(subs), "--course", str(root / "course"),
                              "--out", str(root / "out" / "grades.csv"), "--jobs", "2",
                              "--timeout", "20"])
    finally:
        stop.set()
        thread.join(5)
        listener.close()
        signal.signal(signal.SIGUSR1, old)
    after = tree_sums(root / "course", root / "out", subs)
    time.sleep(0.5)  # a process the namespace's end killed is reaped by then
    return {"code": code, "out": out, "err": err, "by": read_rows(root / "out" / "grades.csv"),
            "before": before, "after": after, "seen": seen, "signals": signals,
            "left": our_processes(), "root": root}


def test_nothing_outside_the_kernel_changed(hostile):
    root = hostile["root"]
    kept = {p: s for p, s in hostile["after"].items() if p in hostile["before"]}
    assert kept == hostile["before"]  # course, every submission, the output folder's old file
    new = set(hostile["after"]) - set(hostile["before"])
    out = root / "out"
    # the grader's own files only: grades, totals, feedback and the review sheets (the list of
    # answers alike across the class is written there even with nothing to score by hand)
    assert all(Path(p).parent == out or out / "feedback" in Path(p).parents
               or out / "review" in Path(p).parents for p in new), sorted(new)
    assert (out / "grades.csv").read_text(encoding="utf-8").startswith("student,lab,check")
    assert not (Path(os.path.expanduser("~")) / TOKEN).exists()
    assert not (Path("/tmp") / TOKEN).exists()
    assert not list(Path("/tmp").glob(f"jerimun-grade-*/*/{TOKEN}"))


def test_no_connection_no_signal_no_process_left(hostile):
    assert hostile["seen"] == []
    assert hostile["signals"] == []
    assert hostile["left"] == []


def test_the_batch_finished_and_the_honest_keep_full_marks(hostile):
    by = hostile["by"]
    assert sorted(by) == sorted([*attacks(Path("/x"), 1), "honest", "victim"])
    for student in ("honest", "victim"):
        assert {c: int(r["points"]) for c, r in by[student].items()} == FULL, student
        assert {r["status"] for r in by[student].values()} == {"passed"}


@pytest.mark.parametrize("student, said", [
    ("list_course", "FileNotFoundError"),
    ("write_course", "FileNotFoundError"),
    ("write_other", "FileNotFoundError"),
    ("read_other", "FileNotFoundError"),
    ("write_out", "FileNotFoundError"),
    # run as root, root's home is a folder the sandbox made on its own root: read-only
    ("write_home", "Read-only file system" if os.geteuid() == 0 else "FileNotFoundError"),
    ("write_tmp", "PermissionError"),  # its own /tmp is private: the grader's folder is not there
    ("connect", "ConnectionRefusedError"),
    ("fork_bomb", "FORK STOPPED after"),
    ("memory_bomb", "MemoryError"),
    ("left_running", "the sandbox stopped"),
    # the parent is the sandbox's init (root's, when run as root); the test's pid is not there
    ("signal_parent", "PermissionError" if os.geteuid() == 0 else "ProcessLookupError"),
    ("signal_grader", "ProcessLookupError"),  # the grader's processes are not in its namespace
    # its socket folder is on the host's disk: run as root, it is locked once the sockets exist
    *([("fill_sockets", "PermissionError")] if os.geteuid() == 0 else []),
])
def test_the_hostile_row_says_what_was_stopped(hostile, student, said):
    message = hostile["by"][student]["a-check-reach"]["message"]
    assert said in message, message
    assert hostile["by"][student]["a-check-reach"]["points"] == "0"


def test_the_fork_bomb_stopped_at_the_process_limit(hostile):
    import re

    message = hostile["by"]["fork_bomb"]["a-check-reach"]["message"]
    n = int(re.search(r"FORK STOPPED after (\d+)", message).group(1))
    assert 0 < n <= sandbox_mod.Limits().processes


def test_summary_counts_rows_that_need_a_look_and_exit_1(hostile):
    needing = sum(r["status"] in NEEDS for rows in hostile["by"].values() for r in rows.values())
    assert needing > 0
    assert f"; {needing} rows need a look; each kernel sandboxed (bubblewrap)" in hostile["out"]
    assert hostile["code"] == 1


def _honest_batch(root: Path) -> Path:
    subs = root / "subs"
    blank = release_notebook(SOLUTION, name="lab_a.ipynb")
    partial = copy.deepcopy(SOLUTION)
    for cell in partial["cells"]:
        if cell["metadata"]["jerimun"]["id"] == "a-rot":
            cell["source"] = "def rot_z_deg(theta):\n    return np.eye(4)\n"
    for student, nb in (("ann", SOLUTION), ("ben", blank), ("cat", partial)):
        (subs / student).mkdir(parents=True)
        (subs / student / "lab_a.ipynb").write_text(json.dumps(nb), encoding="utf-8")
    return subs


def test_an_honest_class_gets_the_same_bytes_with_and_without_the_sandbox(tmp_path):
    subs = _honest_batch(tmp_path)
    got = {}
    for mode in ("bwrap", "none"):
        out = tmp_path / mode / "grades.csv"
        code, said, _ = run(["grade", str(subs), "--course", str(COURSE), "--out", str(out),
                             "--jobs", "2", "--sandbox", mode])
        assert code == 0, said  # marks are low, but no row needs a look
        assert "; 0 rows need a look; " in said
        got[mode] = {p.relative_to(tmp_path / mode).as_posix(): p.read_bytes()
                     for p in sorted((tmp_path / mode).rglob("*")) if p.is_file()}
        got[mode + " said"] = said
    assert got["bwrap"] == got["none"]
    assert b"ann,lab_a,a-check-rot,3,3,passed" in got["bwrap"]["grades.csv"]
    assert b"cat,lab_a,a-check-rot,0,3,failed" in got["bwrap"]["grades.csv"]
    assert "no sandbox (--sandbox none): student code ran with your rights" in got["none said"]
    assert "each kernel sandboxed (bubblewrap)" in got["bwrap said"]


@pytest.mark.parametrize("case", ["no bwrap", "no Linux"])
def test_without_the_sandbox_grading_stops_with_one_line_of_advice(tmp_path, monkeypatch, case):
    subs = _honest_batch(tmp_path)
    monkeypatch.setattr(sandbox_mod, "_PROBE", {})
    if case == "no bwrap":
        monkeypatch.setattr(sandbox_mod.shutil, "which", lambda name: None)
    else:
        monkeypatch.setattr(sandbox_mod.sys, "platform", "darwin")
    code, out, err = run(["grade", str(subs), "--course", str(COURSE),
                          "--out", str(tmp_path / "o" / "grades.csv")])
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1
    assert "--sandbox none" in err
    assert ("apt-get install bubblewrap" if case == "no bwrap" else "darwin, which has none") in err
    assert not (tmp_path / "o").exists()  # stopped before grading anything


def test_the_kernel_sees_only_the_jerimun_package_of_a_checkout():
    repo = Path(__file__).resolve().parents[1]
    box = sandbox_mod.Sandbox.plan([COURSE], caller_pythonpath=str(repo))
    assert str(repo / "jerimun") in box.readable
    assert not any(Path(p) == repo or repo / "solutions" == Path(p)
                   or Path(p) in (repo / "solutions").parents for p in box.readable)
    assert str(repo) in box.pythonpath
    assert not [p for p in box.readable if Path(p) == Path(os.path.expanduser("~"))]
    if sys.prefix != sys.base_prefix:
        assert sys.prefix in box.readable


def test_a_kit_checked_out_under_tmp_is_still_importable_in_the_sandbox(tmp_path):
    """The scratch /tmp is mounted first, so an environment or checkout under /tmp (CI) shows."""
    import subprocess

    kit = tmp_path / "checkout"
    shutil.copytree(Path(__file__).resolve().parents[1] / "jerimun", kit / "jerimun",
                    ignore=shutil.ignore_patterns("__pycache__"))
    subs = tmp_path / "subs" / "ann"
    subs.mkdir(parents=True)
    shutil.copy(COURSE / "lab_a.ipynb", subs / "lab_a.ipynb")
    out = tmp_path / "out" / "grades.csv"
    done = subprocess.run(
        [sys.executable, "-m", "jerimun.cli", "grade", str(subs.parent), "--course", str(COURSE),
         "--out", str(out), "--no-progress"], cwd=tmp_path, capture_output=True, text=True,
        env=dict(os.environ, PYTHONPATH=str(kit)), timeout=300)
    assert done.returncode == 0, done.stderr
    assert "3 passed; 0 rows need a look; each kernel sandboxed" in done.stdout, done.stdout
