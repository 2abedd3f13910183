"""Each grading kernel in a bubblewrap sandbox: a student's code touches nothing but itself.

A kernel runs in ``bwrap`` (Debian package ``bubblewrap``: namespaces, no daemon, no root):

- the system (``/usr``, the few files of ``/etc`` a Python needs) and the Python environment
  (the interpreter, the venv, the ``jerimun`` package and the caller's ``PYTHONPATH``) read-only,
  never a folder that holds the course, the submissions, the outputs or the user's home;
- a private, size-limited tmpfs as working directory, ``HOME`` and ``/tmp``; only two host paths
  are writable: the folder of the kernel's own Unix sockets (jupyter's ``ipc`` transport, so
  nbval talks to it with the network off) and the guard's notes file;
- its own PID, network, IPC and UTS namespaces and a new session: it sees and signals only its
  own processes, reaches no network (not even the host's loopback) and no terminal;
- limits (``prlimit``) on CPU time, address space, processes, open files and file size, and
  ``no_new_privs``; run as root, it also drops to a user id of its own (``setpriv``), because
  Linux does not count root's processes against a process limit;
- everything it started dies with it: the PID namespace ends when the kernel does.

The parts that hold the hidden checks (pytest, nbval, the splice) stay outside.

>>> lim = Limits(cpu_seconds=90)
>>> prlimit_args(lim)[:3]
['/usr/bin/prlimit', '--cpu=90:95', '--as=4294967296']
>>> outside_all("/work/course/lab1.ipynb", ["/work/course"]), outside_all("/usr", ["/work"])
(False, True)
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from ..errors import InvalidInput

__all__ = ["Limits", "SandboxUnavailable", "Sandbox", "availability", "outside_all",
           "prlimit_args"]

MODES = ("bwrap", "none")
#: beside each notebook: what the sandbox saw when the kernel was stopped (written outside it)
SANDBOX_NOTE = "_sandbox.json"


class SandboxUnavailable(InvalidInput):
    """The sandbox cannot run here; the message says how to install or enable it."""


@dataclass(frozen=True)
class Limits:
    """What one sandboxed kernel may use (every notebook gets its own kernel and limits)."""

    #: CPU seconds of any one process (the cell timeout bounds wall time; this bounds CPU)
    cpu_seconds: int = 600
    #: address space of any one process, bytes
    memory_bytes: int = 4 << 30
    #: processes and threads the kernel's user may have at once
    processes: int = 256
    #: open files of any one process
    open_files: int = 256
    #: largest file it may write, bytes
    file_bytes: int = 64 << 20
    #: size of its scratch folder (working directory, HOME and /tmp), bytes
    scratch_bytes: int = 256 << 20

    def __post_init__(self) -> None:
        for name, value in asdict(self).items():
            if not isinstance(value, int) or isinstance(value, bool) or value <= 0:
                raise InvalidInput(f"sandbox limit {name}={value!r}: a positive integer is "
                                   "allowed")


def prlimit_args(limits: Limits) -> list[str]:
    """The ``prlimit`` command that applies ``limits`` (soft CPU limit: SIGXCPU, hard: 5 s on)."""
    return ["/usr/bin/prlimit", f"--cpu={limits.cpu_seconds}:{limits.cpu_seconds + 5}",
            f"--as={limits.memory_bytes}", f"--nproc={limits.processes}",
            f"--nofile={limits.open_files}", f"--fsize={limits.file_bytes}", "--core=0"]


def outside_all(path: str | Path, protected: list[str | Path]) -> bool:
    """True if ``path`` is neither one of ``protected`` nor inside one nor holding one."""
    p = Path(os.path.abspath(path))
    for q in protected:
        q = Path(os.path.abspath(q))
        if p == q or q in p.parents or p in q.parents:
            return False
    return True


_PROBE: dict[str, str | None] = {}
_ADVICE = ("or pass --sandbox none to grade without it (student code then runs with your "
           "rights: see docs/instructor.md)")


def _namespace_flags(root: bool) -> list[str]:
    flags = ["--unshare-pid", "--unshare-net", "--unshare-ipc", "--unshare-uts",
             "--unshare-cgroup-try", "--die-with-parent", "--new-session"]
    return flags if root else ["--unshare-user", *flags]


def availability() -> str | None:
    """None if the sandbox works on this machine, else one line saying what to do.

    >>> availability() is None or "--sandbox none" in availability()
    True
    """
    key = "probe"
    if key in _PROBE:
        return _PROBE[key]
    _PROBE[key] = problem = _probe()
    return problem


def _probe() -> str | None:
    if not sys.platform.startswith("linux"):
        return (f"the grading sandbox needs Linux (bubblewrap); this is {sys.platform}, which "
                f"has none: grade on a Linux machine, {_ADVICE}")
    bwrap = shutil.which("bwrap")
    if bwrap is None:
        return ("the grading sandbox needs bubblewrap, which is not installed: "
                f"sudo apt-get install bubblewrap (Debian/Ubuntu), {_ADVICE}")
    root = os.geteuid() == 0
    for tool in ("/usr/bin/prlimit", *(["/usr/bin/setpriv"] if root else [])):
        if not os.path.exists(tool):
            return (f"the grading sandbox needs {tool} (Debian package util-linux), which is "
                    f"missing: install it, {_ADVICE}")
    cmd = [bwrap, *_namespace_flags(root), "--ro-bind", "/", "/", "--proc", "/proc",
           "--dev", "/dev", "/bin/true"]
    try:
        done = subprocess.run(cmd, capture_output=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"bubblewrap did not run ({exc}): {_ADVICE}"
    if done.returncode != 0:
        said = done.stderr.decode(errors="replace").strip().splitlines()
        return ("bubblewrap cannot make a sandbox here "
                f"({said[-1] if said else f'exit code {done.returncode}'}); unprivileged user "
                "namespaces are probably off: sudo sysctl -w kernel.unprivileged_userns_clone=1 "
                "(Debian) or kernel.apparmor_restrict_unprivileged_userns=0 (Ubuntu 24.04), "
                f"{_ADVICE}")
    return None


def _python_paths(strict: list[str], home: str, caller_pythonpath: str
                  ) -> tuple[list[str], list[str]]:
    """(folders to bind read-only, the kernel's PYTHONPATH).

    The interpreter and its environment, the ``jerimun`` package this grader runs (bound on its
    own: in a checkout, ``solutions/`` sits beside it) and the caller's PYTHONPATH entries. An
    entry inside a ``strict`` folder (course, submissions, outputs) gives nothing; one that holds
    such a folder or the home gives only its packages and modules that do not.
    """
    import jerimun

    def inside(p: Path) -> bool:
        return any(p == Path(q) or Path(q) in p.parents for q in strict)

    def holds(p: Path) -> bool:
        return any(p in Path(q).parents for q in strict) or p == Path(home) or p in Path(
            home).parents

    binds = [sys.prefix, sys.base_prefix, sys.exec_prefix, sys.base_exec_prefix]
    package = Path(jerimun.__file__).resolve().parent
    binds.append(str(package))
    pythonpath = [str(package.parent)]
    for raw in caller_pythonpath.split(os.pathsep):
        if not raw or not os.path.isdir(raw):
            continue
        entry = Path(os.path.abspath(raw))
        if str(entry) not in pythonpath:
            pythonpath.append(str(entry))
        if inside(entry):
            continue
        if not holds(entry):
            binds.append(str(entry))
            continue
        for child in sorted(entry.iterdir()):
            importable = ((child / "__init__.py").exists() or child.suffix in (".py", ".so")
                          or child.name.endswith(".dist-info"))
            if (importable and not child.name.startswith(".") and not inside(child)
                    and not holds(child)):
                binds.append(str(child))
    return list(dict.fromkeys(os.path.abspath(b) for b in binds)), pythonpath


_ETC = ("ld.so.cache", "ld.so.conf", "ld.so.conf.d", "fonts", "localtime", "passwd", "group",
        "nsswitch.conf", "alternatives", "mime.types", "matplotlibrc")


@dataclass
class Sandbox:
    """How the grading run's pytest process wraps each kernel (JSON-able: it travels in a file).

    Build one with :meth:`plan`; the nbval plugin calls :meth:`prepare` and :meth:`wrap`.
    """

    limits: Limits
    readable: list[str]
    pythonpath: list[str]
    root: bool
    bwrap: str = "bwrap"
    fontlist: str | None = None
    env: dict[str, str] = field(default_factory=dict)

    @classmethod
    def plan(cls, protected: list[str | Path], limits: Limits | None = None, *,
             caller_pythonpath: str | None = None) -> Sandbox:
        """The sandbox for one batch; ``protected``: folders the kernel must never see."""
        problem = availability()
        if problem:
            raise SandboxUnavailable(problem)
        strict = [os.path.abspath(p) for p in protected]
        home = os.path.abspath(os.path.expanduser("~"))
        if caller_pythonpath is None:
            caller_pythonpath = os.environ.get("PYTHONPATH", "")
        readable, pythonpath = _python_paths(strict, home, caller_pythonpath)
        # an environment folder that holds the course or the outputs is refused, not exposed
        for path in readable:
            for q in [*strict, home]:
                if Path(path) == Path(q) or Path(path) in Path(q).parents:
                    raise SandboxUnavailable(
                        f"the Python environment {path} holds {q}, which the sandbox must "
                        f"hide: move the course or the outputs out of it, {_ADVICE}")
        env = {k: v for k, v in os.environ.items()
               if k in ("LANG", "LC_ALL", "LC_CTYPE", "TZ")}
        return cls(limits=limits or Limits(), readable=readable, pythonpath=pythonpath,
                   root=os.geteuid() == 0, bwrap=shutil.which("bwrap") or "bwrap",
                   fontlist=_fontlist(), env=env)

    def to_json(self) -> str:
        data = asdict(self)
        return json.dumps(data)

    @classmethod
    def from_json(cls, text: str) -> Sandbox:
        data = json.loads(text)
        data["limits"] = Limits(**data["limits"])
        return cls(**data)

    def prepare(self, folder: Path, uid: int) -> tuple[Path, Path]:
        """Make ``folder``'s socket folder and notes file for a kernel run as ``uid``."""
        from .kernel_guard import NOTES

        ipc = folder / "ipc"
        ipc.mkdir(exist_ok=True)
        notes = folder / NOTES
        notes.touch()
        if self.root:  # the socket folder stays root's: see lock()
            os.chown(ipc, 0, uid)
            os.chown(notes, uid, uid)
        ipc.chmod(0o770 if self.root else 0o700)
        notes.chmod(0o600)
        return ipc, notes

    def lock(self, folder: Path) -> None:
        """Once the kernel has made its sockets: run as root, it may write no more files to the
        host's disk there (only its notes file, within the file-size limit)."""
        if self.root:
            (folder / "ipc").chmod(0o550)

    def wrap(self, kernel_cmd: list[str], folder: Path, uid: int) -> list[str]:
        """``kernel_cmd`` run in the sandbox (the connection file is in ``folder``/ipc)."""
        from .kernel_guard import NOTES

        ipc = folder / "ipc"
        cmd = [self.bwrap, *_namespace_flags(self.root), "--clearenv"]
        cmd += ["--ro-bind", "/usr", "/usr"]
        for top in ("bin", "sbin", "lib", "lib32", "lib64", "libx32"):
            path = Path("/") / top
            if path.is_symlink():
                cmd += ["--symlink", os.readlink(path), str(path)]
            elif path.is_dir():
                cmd += ["--ro-bind", str(path), str(path)]
        cmd += ["--perms", "0755", "--dir", "/etc"]
        for name in _ETC:
            cmd += ["--ro-bind-try", f"/etc/{name}", f"/etc/{name}"]
        # the scratch tmpfs first: an environment or checkout under /tmp is bound on top of it
        cmd += ["--proc", "/proc", "--dev", "/dev",
                "--perms", "1777", "--size", str(self.limits.scratch_bytes), "--tmpfs", "/tmp"]
        made = {"/", "/usr", "/etc", "/tmp", "/proc", "/dev"}
        for path in self.readable:
            cmd += [*_parents(path, made), "--ro-bind", path, path]
        cmd += [*_parents(str(ipc), made), "--bind", str(ipc), str(ipc),
                "--bind", str(folder / NOTES), f"/tmp/{NOTES}"]
        mpl = "/tmp/.config/matplotlib"
        if self.fontlist:
            cmd += ["--perms", "1777", "--dir", "/tmp/.config", "--perms", "1777", "--dir", mpl,
                    "--ro-bind", self.fontlist, f"{mpl}/{Path(self.fontlist).name}"]
        env = dict(self.env, HOME="/tmp", TMPDIR="/tmp", PATH=f"{Path(sys.executable).parent}:"
                   "/usr/local/bin:/usr/bin:/bin", PYTHONPATH=os.pathsep.join(self.pythonpath),
                   MPLBACKEND="agg", MPLCONFIGDIR=mpl, IPYTHONDIR="/tmp/.ipython",
                   PYTHONHASHSEED="0", PYTHONDONTWRITEBYTECODE="1", JUPYTER_PLATFORM_DIRS="1",
                   PYDEVD_DISABLE_FILE_VALIDATION="1", JERIMUN_SANDBOX="bwrap")
        for key, value in sorted(env.items()):
            cmd += ["--setenv", key, value]
        if self.root:
            cmd += ["--cap-add", "CAP_SETUID", "--cap-add", "CAP_SETGID"]
        cmd += ["--chdir", "/tmp", "--"]
        drop = ["/usr/bin/setpriv", "--no-new-privs"]
        if self.root:
            drop += [f"--reuid={uid}", f"--regid={uid}", "--clear-groups", "--inh-caps=-all",
                     "--bounding-set=-all"]
        return [*cmd, *drop, *prlimit_args(self.limits), "--", *kernel_cmd]


def _parents(path: str, made: set[str]) -> list[str]:
    """bwrap arguments that make ``path``'s missing parents traversable (bwrap's own are 0700)."""
    out: list[str] = []
    for parent in reversed(Path(path).parents):
        if str(parent) not in made:
            made.add(str(parent))
            out += ["--perms", "0755", "--dir", str(parent)]
    return out


def _fontlist() -> str | None:
    """matplotlib's font cache of this user (the kernel then need not rebuild it every start)."""
    roots = [os.environ.get("MPLCONFIGDIR", ""), os.path.expanduser("~/.cache/matplotlib"),
             os.path.expanduser("~/.matplotlib")]
    for root in roots:
        if root and os.path.isdir(root):
            found = sorted(Path(root).glob("fontlist-v*.json"))
            if found:
                return str(found[-1])
    return None


def kernel_uid(index: int) -> int:
    """The user id a root-run grader gives notebook ``index``'s kernel (one per notebook).

    Linux counts a process limit per user, so kernels that run at once need users of their own.

    >>> kernel_uid(0) != kernel_uid(1)
    True
    """
    return 1_700_000_000 + (os.getpid() % 10_000) * 10_000 + index % 10_000


def namespace_leftovers(sandbox_pid: int) -> int:
    """How many processes besides the kernel still run in the sandbox of ``sandbox_pid``.

    ``sandbox_pid`` is bwrap's host pid; its child is the namespace's init, whose child is the
    kernel. Counted by the host's /proc: every process in the same PID namespace.
    """
    try:
        init = _children(sandbox_pid)[0]
        ns = os.readlink(f"/proc/{init}/ns/pid")
    except (OSError, IndexError):
        return 0
    count = 0
    for entry in os.listdir("/proc"):
        if not entry.isdigit() or int(entry) in (sandbox_pid, init):
            continue
        try:
            if os.readlink(f"/proc/{entry}/ns/pid") == ns:
                count += 1
        except OSError:
            continue
    return max(0, count - 1)  # the kernel itself


def _children(pid: int) -> list[int]:
    out: list[int] = []
    try:
        for tid in os.listdir(f"/proc/{pid}/task"):
            with open(f"/proc/{pid}/task/{tid}/children", encoding="ascii") as fh:
                out += [int(x) for x in fh.read().split()]
    except OSError:
        pass
    return out


def describe(sandbox: Any) -> str:
    """One phrase for the summary line."""
    if sandbox is None:
        return "no sandbox (--sandbox none): student code ran with your rights"
    return "each kernel sandboxed (bubblewrap)"
