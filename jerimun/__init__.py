"""Jeri-Mun Lab Kit: kinematics, safety, link and courseware for the Jeri-Mun 5-DOF arm.

>>> from jerimun import Arm
>>> Arm().fk([0, 0, 0, 0, 0])[:3, 3].round(6).tolist()
[280.0, 0.0, 208.0]

Only numpy is imported with the package; everything else (pyserial, matplotlib,
ipywidgets) is imported by the module that needs it, on first use.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

from jerimun import _moved
from jerimun import i18n as _i18n  # noqa: F401 - hands the errors their translation
from jerimun.errors import (
    ArmFault,
    ArmNotFound,
    ArmNotResponding,
    CalibrationError,
    FrameError,
    InvalidInput,
    JerimunError,
    LinkError,
    LinkLost,
    NoSafeSolution,
    Rejected,
    Unreachable,
    WrongArm,
)

__version__ = "0.1.0"

_moved.install()  # the old module paths (jerimun.kinematics, ...): see jerimun/_moved.py

# name -> module that defines it; imported on first attribute access (PEP 562)
_LAZY = {
    "Arm": "jerimun.arm.model",
    "connect": "jerimun.link.connecting",
    "Link": "jerimun.link.driver",
    "Motion": "jerimun.link.replies",
    "ArmState": "jerimun.link.replies",
    "SimArm": "jerimun.link.sim",
}

__all__ = [
    "ArmFault",
    "ArmNotFound",
    "ArmNotResponding",
    "CalibrationError",
    "FrameError",
    "InvalidInput",
    "JerimunError",
    "LinkError",
    "LinkLost",
    "NoSafeSolution",
    "Rejected",
    "Unreachable",
    "WrongArm",
    *_LAZY,
]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        if f"jerimun.{name}" in _moved.MOVED:  # an old module path: jerimun.kinematics, ...
            return import_module(f"jerimun.{name}")
        raise AttributeError(f"module 'jerimun' has no attribute {name!r}")
    value = getattr(import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
