"""Running ``jerimun`` as an ordinary user from a test that runs as root (CI's case).

CI runs as root with its Python under a mode-700 ``/root``: a plain ``setpriv`` to another uid
cannot even start the interpreter. :func:`as_user_command` runs the grader as a fresh uid inside
a private mount namespace (``unshare --mount``) in which each folder that uid cannot enter is a
tmpfs with only the children the run needs bound back (the interpreter, its prefix, the
checkout). Nothing outside that namespace changes.

>>> blocked_ancestors([Path("/usr/bin")])  # every folder on the way is open to everyone
[]
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def fresh_uid() -> int:
    """A user id of this test run's own, in no passwd file (so it owns nothing on the host)."""
    return 1_650_000_000 + os.getpid() % 100_000


def user_folder(prefix: str, uid: int) -> Path:
    """A scratch folder owned by ``uid`` that it can reach (pytest's own are root's, 0700).

    The caller removes it (``shutil.rmtree``)."""
    path = Path(tempfile.mkdtemp(prefix=prefix))
    os.chmod(path, 0o755)
    os.chown(path, uid, uid)
    return path


def chown_tree(root: Path, uid: int) -> None:
    """``root`` and everything in it owned by ``uid`` (links themselves, not their targets)."""
    for path in [root, *root.rglob("*")]:
        os.lchown(path, uid, uid)


def blocked_ancestors(paths: list[Path]) -> list[tuple[Path, list[Path]]]:
    """Folders another user cannot enter on the way to ``paths`` (e.g. a Python under /root),
    each with the children of it that must show (bound back over a tmpfs)."""
    out: dict[Path, set[Path]] = {}
    for path in paths:
        path = path.resolve()
        for parent in [*reversed(path.parents), path]:
            if parent == Path("/"):
                continue
            mode = os.stat(parent).st_mode
            if not mode & 0o001:
                child = path.relative_to(parent).parts
                out.setdefault(parent, set()).add(parent / child[0] if child else parent)
                break
    return [(p, sorted(c)) for p, c in out.items()]


def as_user_command(uid: int, home: Path, args: list[str], stash: Path) -> list[str]:
    """``jerimun`` ``args`` run as user ``uid`` in a private mount namespace in which a folder
    only root may enter (a Python under /root) is a tmpfs with the needed children bound back.

    ``stash``: an empty folder of the caller's, where the children are bound while their
    parent is covered. The environment is ``env -i`` plus HOME, USER, PATH, LANG and a
    matplotlib cache under ``home``."""
    env = {"HOME": str(home), "USER": "jmgrader", "LOGNAME": "jmgrader",
           "PATH": f"{Path(sys.executable).parent}:/usr/bin:/bin", "LANG": "C.UTF-8",
           "MPLCONFIGDIR": str(home / ".cache" / "matplotlib")}
    steps = []
    real = [Path(sys.executable), Path(sys.prefix), Path(sys.base_prefix), REPO]
    for n, (blocked, children) in enumerate(blocked_ancestors(real)):
        for m, child in enumerate(children):
            keep = stash / f"{n}-{m}"
            keep.mkdir(parents=True, exist_ok=True)
            steps.append(f"mount --bind '{child}' '{keep}'")
        steps.append(f"mount -t tmpfs -o mode=0755 jm '{blocked}'")
        for m, child in enumerate(children):
            steps += [f"mkdir -p '{child}'", f"mount --bind '{stash / f'{n}-{m}'}' '{child}'"]
    run = ["setpriv", f"--reuid={uid}", f"--regid={uid}", "--clear-groups", "env", "-i",
           *[f"{k}={v}" for k, v in env.items()], sys.executable, "-m", "jerimun.cli", *args]
    script = " && ".join([*steps, 'exec "$@"'])
    return ["unshare", "--mount", "--propagation", "private", "sh", "-c", script, "sh", *run]
