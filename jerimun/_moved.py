"""The kit's old module paths, kept working after the library moved into its five parts.

Until December 2026 every module sat in one flat ``jerimun/`` folder (``jerimun.kinematics``,
``jerimun.grading.batch``, ``jerimun.cli_link``...). Released labs, instructors' scripts and the
docs of last term import those paths, so each old path is an alias of the module's new home:
the *same* module object under both names (a patch, a pickle or the grading kernel's guard sees
one module, never a copy).

>>> import jerimun.kinematics, jerimun.arm.kinematics
>>> jerimun.kinematics is jerimun.arm.kinematics
True
>>> new_home("jerimun.grading.checker")
'jerimun.course.grading.checker'
>>> new_home("jerimun.arm") is None  # a path that did not move
True

This module imports nothing of the kit: it is installed by ``jerimun/__init__.py`` before any
part is imported.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
from types import ModuleType

# old path -> new path; a package's old path covers every module inside it
MOVED: dict[str, str] = {
    # the arm (jerimun.arm): pure math on numpy
    "jerimun.kinematics": "jerimun.arm.kinematics",
    "jerimun.collision": "jerimun.arm.collision",
    "jerimun.statics": "jerimun.arm.statics",
    "jerimun.safety": "jerimun.arm.safety",
    "jerimun.calibration": "jerimun.arm.calibration",
    # (the old module sampled and drew: both are at the view, the sampling by import)
    "jerimun.workspace": "jerimun.views.workspace_map",
    "jerimun.trajectory": "jerimun.arm.trajectory",
    # the link (jerimun.link): the wire, the driver, the simulated arm, sessions on the wire
    "jerimun.protocol": "jerimun.link.protocol",
    "jerimun.ports": "jerimun.link.ports",
    "jerimun.sim": "jerimun.link.sim",
    "jerimun.sim_hardware": "jerimun.link.sim_hardware",
    "jerimun.transports": "jerimun.link.transports",
    "jerimun.recording": "jerimun.link.recording",
    "jerimun.replay": "jerimun.link.replay",
    "jerimun.arm_stream": "jerimun.link.arm_stream",
    # the views (jerimun.views)
    "jerimun.plot": "jerimun.views.plot",
    "jerimun.figures": "jerimun.views.figures",
    "jerimun.widgets": "jerimun.views.widgets",
    "jerimun.view3d": "jerimun.views.view3d",
    "jerimun.interactive": "jerimun.views.interactive",
    "jerimun.motion_views": "jerimun.views.motion_views",
    "jerimun.panel_recording": "jerimun.views.panel_recording",
    # the course (jerimun.course)
    "jerimun.release": "jerimun.course.release",
    "jerimun.hints": "jerimun.course.hints",
    "jerimun.student_repo": "jerimun.course.student_repo",
    "jerimun.lab7": "jerimun.course.lab7",
    "jerimun.i18n_extract": "jerimun.course.i18n.extract",
    "jerimun.i18n_notebooks": "jerimun.course.i18n.notebooks",
    "jerimun.i18n_feedback": "jerimun.course.i18n.feedback",
    "jerimun.grading": "jerimun.course.grading",
    "jerimun.grade": "jerimun.course.grading",  # (its re-export file went)
    "jerimun.checking": "jerimun.course.grading.checks",
    # the commands (jerimun.cli)
    "jerimun.cli_grade": "jerimun.cli.grade",
    "jerimun.cli_gradebook": "jerimun.cli.gradebook",
    "jerimun.cli_kinematics": "jerimun.cli.kinematics",
    "jerimun.cli_lab": "jerimun.cli.lab",
    "jerimun.cli_link": "jerimun.cli.link",
    "jerimun.cli_record": "jerimun.cli.record",
    "jerimun.cli_release": "jerimun.cli.release",
    "jerimun.cli_safety": "jerimun.cli.safety",
}


_OLD_OF = {new: old for old, new in MOVED.items()
           if old not in ("jerimun.grade", "jerimun.checking")}  # (two names of one module)


def new_home(name: str) -> str | None:
    """The new path of the old module path ``name``, or None if it did not move."""
    if name in MOVED:
        return MOVED[name]
    head, _, tail = name.rpartition(".")
    while head:
        if head in MOVED:
            return MOVED[head] + name[len(head):]
        head, _, _ = head.rpartition(".")
    return None


# a module's name in messages (what the labs call it), where it differs from the old path
_SHOWN = {"jerimun.arm.model": "jerimun.arm", "jerimun.link.driver": "jerimun.link",
          "jerimun.course.grading.checks": "jerimun.checking",
          "jerimun.arm.workspace": "jerimun.workspace"}


def public_name(name: str) -> str:
    """The name a student knows the kit module ``name`` by (its old path), for messages.

    >>> public_name("jerimun.arm.kinematics"), public_name("jerimun.course.grading.wire")
    ('jerimun.kinematics', 'jerimun.grading.wire')
    >>> public_name("jerimun.arm.model"), public_name("numpy.linalg")
    ('jerimun.arm', 'numpy.linalg')
    """
    if name in _SHOWN:
        return _SHOWN[name]
    best = max((new for new in _OLD_OF if name == new or name.startswith(new + ".")),
               key=len, default=None)
    return name if best is None else _OLD_OF[best] + name[len(best):]


class _OldPaths(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds an old path and loads it as the module at its new home (one object, two names)."""

    def find_spec(self, fullname: str, path: object = None, target: object = None):
        new = new_home(fullname)
        if new is None:
            return None
        real = importlib.util.find_spec(new)
        if real is None:
            return None
        # origin: the new home's file (``python -m <old path>`` runs with it as ``__file__``)
        return importlib.machinery.ModuleSpec(
            fullname, self, origin=real.origin, loader_state=new,
            is_package=real.submodule_search_locations is not None)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        return importlib.import_module(spec.loader_state)

    def exec_module(self, module: ModuleType) -> None:
        """Nothing to run: the module ran once, under its new name."""

    def get_code(self, fullname: str):
        """``python -m <old path>``: the new module's code (runpy asks the loader)."""
        new = new_home(fullname)
        spec = importlib.util.find_spec(new) if new else None
        return spec.loader.get_code(new) if spec and spec.loader else None


def install() -> None:
    """Put the finder first on ``sys.meta_path`` (once): before the path finder, which would
    load a second copy of a module inside a moved package under its old name."""
    if not any(isinstance(f, _OldPaths) for f in sys.meta_path):
        sys.meta_path.insert(0, _OldPaths())
