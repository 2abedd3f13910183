"""The arm: the paper's mathematics of the Jeri-Mun arm, pure functions on numpy arrays.

Nothing here talks to hardware or draws: no pyserial, no widgets, no matplotlib. It imports
only :mod:`jerimun.errors` and :mod:`jerimun.i18n` (the validator's reasons are translated).

- :mod:`~jerimun.arm.kinematics`: the link chain (forward kinematics, the paper's equations
  with their numbers), the inverse-kinematics triangles, the Jacobian, rotations.
- :mod:`~jerimun.arm.calibration`: servo zero, direction and limits per joint.
- :mod:`~jerimun.arm.collision`, :mod:`~jerimun.arm.statics`: the body, the table, the loads.
- :mod:`~jerimun.arm.safety`: the validator (is a pose or a path safe, and why not).
- :mod:`~jerimun.arm.workspace`, :mod:`~jerimun.arm.trajectory`: reach maps, timed paths.
- :mod:`~jerimun.arm.model`: :class:`Arm`, the thin class over all of them.

>>> from jerimun.arm import Arm
>>> Arm().fk([0, 0, 0, 0, 0])[:3, 3].round(6).tolist()
[280.0, 0.0, 208.0]
"""

from __future__ import annotations

from jerimun.arm.model import Arm

__all__ = ["Arm"]
