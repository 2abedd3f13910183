"""``Arm``: one physical Jeri-Mun (its geometry and calibration) over the pure kinematics.

A thin class, as in spatialmath: every method hands its arrays to the functions in
:mod:`jerimun.arm.kinematics` (the paper's equations) or :mod:`jerimun.arm.safety` (the validator).

>>> arm = Arm()
>>> arm.fk([0, 0, 0, 0, 0])[:3, 3].tolist()
[280.0, 0.0, 208.0]
>>> arm.ik([280, 0, 208]).round(9).tolist()
[0.0, 0.0, 0.0, 0.0, 0.0]
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from jerimun.arm import kinematics as kin
from jerimun.errors import InvalidInput

JOINT_NAMES = ("base", "shoulder", "elbow", "wrist", "gripper")


class Arm:
    """A Jeri-Mun arm: link lengths a1..a4 in mm (the paper's by default) and a calibration.

    ``Arm(a1=..., a2=..., a3=..., a4=...)`` describes another build; ``calibration`` is a
    path to a calibration file (or a loaded calibration); None means the kit's default.

    >>> Arm(a4=90).fk([0, 0, 0, 0, 0])[:3, 3].tolist()
    [260.0, 0.0, 208.0]
    """

    joint_names = JOINT_NAMES

    def __init__(
        self,
        a1: float | None = None,
        a2: float | None = None,
        a3: float | None = None,
        a4: float | None = None,
        *,
        calibration: Any = None,
    ) -> None:
        given = {"a1": a1, "a2": a2, "a3": a3, "a4": a4}
        values = []
        for name, value in given.items():
            if value is None:
                value = getattr(kin.PAPER_LENGTHS, name)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
                raise InvalidInput(f"{name} must be a length in mm (a number); got {value!r}")
            if not math.isfinite(value) or value <= 0:
                raise InvalidInput(f"{name} must be a positive, finite length in mm; got {value!r}")
            values.append(float(value))
        self.lengths = kin.Lengths(*values)
        self.calibration_source = calibration
        self._calibration: Any = None

    # geometry ----------------------------------------------------------------------------------
    @property
    def a1(self) -> float:
        return self.lengths.a1

    @property
    def a2(self) -> float:
        return self.lengths.a2

    @property
    def a3(self) -> float:
        return self.lengths.a3

    @property
    def a4(self) -> float:
        return self.lengths.a4

    @property
    def calibration(self) -> Any:
        """The arm's calibration (joint limits, servo offsets), loaded on first use."""
        if self._calibration is None:
            from jerimun.arm.calibration import load

            self._calibration = load(self.calibration_source)
        return self._calibration

    def __repr__(self) -> str:
        a = self.lengths
        text = f"Arm(a1={a.a1:g}, a2={a.a2:g}, a3={a.a3:g}, a4={a.a4:g}"
        if self.calibration_source is not None:
            text += f", calibration={self.calibration_source!r}"
        return text + ")"

    # kinematics --------------------------------------------------------------------------------
    def fk(self, q: Any) -> np.ndarray:
        """Tool frame (4, 4) for 5 joint angles in degrees; (N, 5) gives (N, 4, 4). Eq. 5."""
        return kin.fk(q, self.lengths)

    def joint_positions(self, q: Any) -> np.ndarray:
        """Base, shoulder, elbow, wrist and tool origins in mm: (5, 3) or (N, 5, 3)."""
        return kin.joint_positions(q, self.lengths)

    def ik(
        self,
        p: Any,
        elbow: str | None = None,
        reach: str | None = None,
        *,
        tool: str | None = None,
        theta5: float | None = None,
        valid_only: bool = False,
        near: Any = None,
        pitch: float = 0.0,
    ) -> np.ndarray:
        """Joint angles (degrees) that put the tool at ``p`` (mm), a4 parallel to the bench.

        Up to eight solutions: ``reach`` ``"front"`` (default) or ``"back"`` (the base half a
        turn round), ``elbow`` ``"up"`` (the paper's, the default) or ``"down"``, ``tool``
        ``"forward"`` (the paper's, the default) or ``"backward"`` (a4 points back along the
        arm's plane).  See :func:`jerimun.arm.kinematics.ik`.

        With ``valid_only=True`` (or ``near=`` given) the validator chooses: among every
        branch allowed by ``elbow``/``reach``/``tool`` (None = any: all eight), the valid
        solution nearest ``near`` (the current pose; default the rest pose).  A point
        reachable only by poses the validator refuses raises
        :class:`~jerimun.errors.NoSafeSolution`, distinct from
        :class:`~jerimun.errors.Unreachable`; either names the branches not asked for that
        would have a valid pose.  θ5 (the gripper) is ``theta5``; when None, 0 — or, with
        ``near``, kept from ``near`` so moving never opens the gripper.  On the base axis
        (x = y = 0) θ1 is ``near``'s, else 0.  ``pitch`` (degrees, 0: level) tips a4 that
        many degrees below the bench (90: the tool straight down), on every branch.

        >>> Arm().ik([200, 0, 150], elbow="down").round(3).tolist()
        [0.0, 123.573, 135.985, 100.442, 0.0]
        >>> Arm().ik([-255, 0, 320], valid_only=True).round(3).tolist()   # behind the base
        [0.0, -51.688, -48.897, -79.415, 0.0]
        >>> Arm().ik([200, 0, 60], pitch=90, valid_only=True).round(3).tolist()  # pointing down
        [0.0, 13.339, -1.771, 78.433, 0.0]
        """
        if valid_only or near is not None:
            from jerimun.arm.safety import choose_ik

            return choose_ik(
                self, p, elbow=elbow, reach=reach, tool=tool, near=near, theta5=theta5,
                pitch=pitch,
            )
        t5 = 0.0 if theta5 is None else theta5
        return kin.ik(p, self.lengths, elbow=elbow or "up", reach=reach or "front",
                      tool=tool or "forward", theta5=t5, pitch=pitch)

    def ik_all(
        self, p: Any, *, theta5: float = 0.0, near: Any = None, pitch: float = 0.0
    ) -> list[np.ndarray]:
        """Every IK solution for one point with a4 level (up to eight): a list of (5,) arrays.

        See :func:`jerimun.arm.kinematics.ik_branches` for the branches and their order;
        ``pitch`` tips a4 that many degrees below the bench.
        """
        return kin.ik_all(p, self.lengths, theta5=theta5, near=near, pitch=pitch)

    def ik_branches(
        self, p: Any, *, theta5: float = 0.0, near: Any = None, pitch: float = 0.0
    ) -> kin.Branches:
        """Every IK solution for one point by branch name (``"reach/elbow/tool"``)."""
        return kin.ik_branches(p, self.lengths, theta5=theta5, near=near, pitch=pitch)

    def jacobian(self, q: Any) -> np.ndarray:
        """The geometric Jacobian (6, 5) at pose ``q``: mm/° over °/°.  See
        :func:`jerimun.arm.kinematics.jacobian`."""
        return kin.jacobian(q, self.lengths)

    def manipulability(self, q: Any) -> Any:
        """Yoshikawa's manipulability with a4's pitch held (0 at a singularity).  See
        :func:`jerimun.arm.kinematics.manipulability`."""
        return kin.manipulability(q, self.lengths)

    def round_trip(self, q: Any) -> kin.RoundTrip:
        """The paper's §2.1.3 validation for one pose; ``.max_error_mm`` is the position error."""
        return kin.round_trip(q, self.lengths)

    # safety (jerimun.safety) -------------------------------------------------------------------
    def check(self, q: Any, *, payload: float = 0.0, reasons: bool = False) -> Any:
        """Is the pose valid (joint limits, bench, self-collision, holding torque)?

        Returns a result that is truthy only when valid, with ``.ok`` and ``.reasons``.
        """
        return (_SAFETY or _safety()).check(self, q, payload=payload, reasons=reasons)

    def check_path(self, q0: Any, q1: Any, *, payload: float = 0.0) -> Any:
        """Is the joint-space motion from ``q0`` to ``q1`` valid all the way?"""
        return (_SAFETY or _safety()).check_path(self, q0, q1, payload=payload)


# jerimun.safety, imported on first use (an import statement per call costs more than a whole
# one-pose check: the live slider and the link check every pose)
_SAFETY: Any = None


def _safety() -> Any:
    global _SAFETY
    from jerimun.arm import safety

    _SAFETY = safety
    return safety
