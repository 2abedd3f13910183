"""The kit as a newcomer finds it: the README's shell lines, the Python claim, `jerimun lab`,
the start-here notebook after Run All, and one-line answers to the first mistakes."""

from __future__ import annotations

import json
import os
import re
import shlex
import signal
import socket
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest

from jerimun.cli import main

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text(encoding="utf-8")
NOTEBOOK = ROOT / "notebooks" / "00-start-here.ipynb"


def shell_section() -> list[str]:
    """The command lines of the README's "From the shell" block, comments dropped."""
    part = README.split("## From the shell", 1)[1].split("\n## ", 1)[0]
    lines = [x.strip() for x in part.splitlines() if x.startswith("    jerimun ")]
    return [x.split("  #", 1)[0].strip() for x in lines]


def test_the_readme_says_how_to_reach_the_command_after_the_install():
    part = README.split("## From the shell", 1)[1].split("\n## ", 1)[0]
    assert ". .venv/bin/activate" in part and ".venv/bin/jerimun" in part
    assert len(shell_section()) >= 9


def jerimun_script() -> Path:
    name = "jerimun.exe" if os.name == "nt" else "jerimun"
    return Path(sys.executable).parent / name


NO_ARM = [x for x in shell_section() if x.split()[1] in ("fk", "ik", "check")]


@pytest.mark.parametrize("line", NO_ARM)
def test_the_readmes_shell_lines_run_as_written(line):
    """What `pip install -r environment.txt` installs (the `jerimun` script beside this Python)
    runs the README's lines that need no arm, with the exit codes the README gives."""
    script = jerimun_script()
    if not script.exists():
        if os.environ.get("CI"):
            pytest.fail(f"no {script}: the install did not make the jerimun command")
        pytest.skip(f"no {script} in this environment (run from the kit's .venv)")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run([str(script), *shlex.split(line)[1:]], capture_output=True,
                          text=True, timeout=120, env=env, cwd=ROOT)
    want = 1 if "(exit 1)" in README.split(line, 1)[1].split("\n", 1)[0] else 0
    assert proc.returncode == want, proc.stderr
    assert proc.stdout.strip() and not proc.stderr.strip()


def test_the_python_claim_is_the_packages_and_what_runs_here():
    claim = re.search(r"Python (3\.\d+) or newer", README)
    assert claim, "the README names the oldest Python"
    oldest = claim.group(1)
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    assert meta["project"]["requires-python"] == f">={oldest}"
    assert f"CI tests {oldest}" in README
    assert sys.version_info >= tuple(int(v) for v in oldest.split("."))
    if os.environ.get("CI"):  # CI's Python is the oldest claimed: the claim is what it tested
        assert f"{sys.version_info[0]}.{sys.version_info[1]}" == oldest


# ---- one-line answers to first mistakes ----------------------------------------------------------
def test_send_to_a_port_that_does_not_exist_is_one_short_line():
    proc = subprocess.run(
        [sys.executable, "-m", "jerimun.cli", "send", "--port", "/dev/nonexistent",
         "--angles", "0", "0", "0", "0", "0"],
        capture_output=True, text=True, timeout=60, env=dict(os.environ, PYTHONPATH=str(ROOT)),
    )  # fmt: skip
    assert proc.returncode != 0 and proc.stdout == ""
    err = proc.stderr
    assert err.count("\n") == 1 and len(err) < 200, err
    assert "'/dev/nonexistent': no such port" in err and "Errno" not in err


# ---- jerimun lab ---------------------------------------------------------------------------------
def test_lab_help_gives_voilas_real_port(capsys):
    from voila.app import Voila

    real = Voila.port.default_value
    with pytest.raises(SystemExit):
        main(["lab", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert f"{real} for Voila" in out and "8888 for JupyterLab" in out


def children(pid: int) -> list[int]:
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc (Linux)")
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP])
def test_a_signal_to_jerimun_lab_stops_its_server_too(sig, tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT), JUPYTER_CONFIG_DIR=str(tmp_path / "cfg"),
               JUPYTER_RUNTIME_DIR=str(tmp_path / "run"), JUPYTER_DATA_DIR=str(tmp_path / "d"))
    port = free_port()
    log = open(tmp_path / "lab.log", "w+")  # noqa: SIM115 - read below
    proc = subprocess.Popen(
        [sys.executable, "-m", "jerimun.cli", "lab", "--no-browser", "--port", str(port)],
        stdout=log, stderr=subprocess.STDOUT, env=env, cwd=ROOT, start_new_session=True,
    )
    server = []
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            text = (tmp_path / "lab.log").read_text()
            server = children(proc.pid)
            if server and f":{port}/" in text:
                break
            time.sleep(0.5)
        assert server and proc.poll() is None, (tmp_path / "lab.log").read_text()[-2000:]
        proc.send_signal(sig)
        code = proc.wait(timeout=60)
        assert code == 128 + sig
        t0 = time.monotonic()
        while any(alive(p) for p in server) and time.monotonic() - t0 < 30:
            time.sleep(0.2)
        assert not any(alive(p) for p in server), "the server outlived jerimun lab"
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        for p in server:
            if alive(p):
                os.kill(p, signal.SIGKILL)
        log.close()


def test_a_server_that_will_not_stop_is_killed(monkeypatch, tmp_path):
    """The stand-in server ignores SIGTERM: after the grace period it is killed, not left."""
    from jerimun import cli_lab

    monkeypatch.setattr(cli_lab, "STOP_GRACE_S", 1.0)
    pid_file = tmp_path / "pid"
    child = ("import os, signal, time; signal.signal(signal.SIGTERM, signal.SIG_IGN); "
             f"open({str(pid_file)!r}, 'w').write(str(os.getpid())); time.sleep(120)")
    code = (f"import signal, sys, threading, os, time; sys.path.insert(0, {str(ROOT)!r}); "
            "from jerimun import cli_lab; cli_lab.STOP_GRACE_S = 1.0; "
            f"sys.exit(cli_lab.serve([sys.executable, '-c', {child!r}]))")
    proc = subprocess.Popen([sys.executable, "-c", code])
    try:
        t0 = time.monotonic()
        while not pid_file.exists() or not pid_file.read_text():
            assert time.monotonic() - t0 < 60 and proc.poll() is None
            time.sleep(0.1)
        pid = int(pid_file.read_text())
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=60) == 128 + signal.SIGTERM
        assert not alive(pid)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


# ---- the start-here notebook after Run All -------------------------------------------------------
def test_after_run_all_the_start_here_panel_is_in_joints_mode_and_valid():
    nb = json.loads(NOTEBOOK.read_text(encoding="utf-8"))
    ns: dict = {}
    for cell in nb["cells"]:
        if cell["cell_type"] == "code":
            exec(compile("".join(cell["source"]), "<start-here>", "exec"), ns)  # noqa: S102
    panel = ns["panel"]
    try:
        assert panel.mode.value == "joints"  # as in docs/img/panel.png
        assert panel.result is not None and bool(panel.result)
        assert [round(v) for v in panel.q] == [16, -5, 25, -20, 0]
    finally:
        panel.close() if hasattr(panel, "close") else None
        link = getattr(panel, "link", None)
        if link is not None and hasattr(link, "close"):
            link.close()


def test_the_start_here_text_does_not_tell_a_voila_reader_to_run_all():
    nb = json.loads(NOTEBOOK.read_text(encoding="utf-8"))
    shown = " ".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")
    assert "Run All" not in shown and "Run it" not in shown
    first_code = next(c for c in nb["cells"] if c["cell_type"] == "code")
    assert "Run All Cells" in "".join(first_code["source"])  # Voila hides code: Lab shows it
