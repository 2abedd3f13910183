"""The simulated arm's physical side: servos that are not where the calibration file says, the
joints' printed angle scales, and the master bench's potentiometers (lab 7).

:class:`~jerimun.link.sim.SimArm` is the firmware: it turns the joint angles it receives into servo
angles with *its* calibration file. :class:`Hardware` is the metal and plastic: each servo's horn
sits ``zero_error_deg`` off the file's zero, some servos are mounted the other way round
(``flipped``), gears have ``backlash_deg`` of play, and the potentiometers of the master bench
read with ``pot_noise`` counts of noise. So a calibration can be measured, and graded, with no
arm on the desk::

    sim://?miscal=7&pot_noise=3     # a repeatable miscalibration from seed 7; noisy pots

``port.hardware`` (``link.port.hardware``) is this object; every ``sim://`` port has one
(perfect, unless ``miscal`` or ``pot_noise`` is given).

>>> hw = Hardware(zero_error_deg=(0, 4.0, 0, 0, 0), flipped=(False, False, True, False, False))
>>> hw.physical_pose([0, 10, 10, 0, 0]).tolist()   # the file's calibration: the kit's default
[0.0, 6.0, -10.0, 0.0, 0.0]
>>> hw.true_calibration()["shoulder"].zero_deg, hw.true_calibration()["elbow"].direction
(94.0, -1)
"""

from __future__ import annotations

import dataclasses
import math
import random
from collections.abc import Sequence
from typing import Any

import numpy as np

from jerimun.arm import calibration as _cal
from jerimun.errors import InvalidInput

__all__ = ["ADC_MAX", "Hardware", "hand_motion", "sim_of"]

ADC_MAX = 1023  # a 10-bit analogRead
SCALE_STEP_DEG = 0.5  # the printed scale on each joint is read to the nearest half degree


def sim_of(thing: Any) -> Any:
    """The :class:`~jerimun.link.sim.SimArm` behind a Link, a ``sim://`` port, or the SimArm
    itself."""
    from jerimun.link.sim import SimArm

    obj = getattr(thing, "port", thing)
    obj = getattr(obj, "sim", obj)
    if not isinstance(obj, SimArm):
        raise InvalidInput(f"expected a link or port to a simulated arm (sim://), or a SimArm; "
                           f"got {type(thing).__name__}: a real arm is read with your own eyes")
    return obj


def _five(values: Sequence[Any], name: str, kind: type) -> tuple[Any, ...]:
    vals = tuple(values)
    if len(vals) != 5:
        raise InvalidInput(f"{name} must have one value per joint (5); got {len(vals)}")
    return tuple(kind(v) for v in vals)


@dataclasses.dataclass
class Hardware:
    """What the simulated servos and potentiometers really do (see the module docstring).

    ``zero_error_deg``: per joint, how far the servo angle that really puts the joint at 0 is
    from 90° (the true zero is 90 + error); ``flipped``: the servo turns the joint the other way;
    ``backlash_deg``: a joint stops this much short of the commanded angle, on the side it came
    from;
    ``scale_noise_deg``: how far off a reading of a joint's printed scale may be (before it is
    rounded to half a degree); ``pot_noise``: each potentiometer reading is off by up to this
    many counts; ``seed``: makes every reading repeatable.
    """

    zero_error_deg: Sequence[float] = (0.0, 0.0, 0.0, 0.0, 0.0)
    flipped: Sequence[bool] = (False, False, False, False, False)
    backlash_deg: float = 0.0
    scale_noise_deg: float = 0.0
    pot_noise: int = 0
    seed: int = 0

    def __post_init__(self) -> None:
        self.zero_error_deg = _five(self.zero_error_deg, "zero_error_deg", float)
        self.flipped = _five(self.flipped, "flipped", bool)
        for name in ("backlash_deg", "scale_noise_deg"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise InvalidInput(f"{name} must be a finite number of degrees >= 0; got "
                                   f"{value!r}")
        if isinstance(self.pot_noise, bool) or not isinstance(self.pot_noise, int) or not (
                0 <= self.pot_noise <= 100):
            raise InvalidInput(f"pot_noise must be a whole number of counts 0..100; got "
                               f"{self.pot_noise!r}")
        self._rng = random.Random(self.seed)
        self._np_rng = np.random.default_rng(self.seed)

    @classmethod
    def miscalibrated(cls, seed: int, *, pot_noise: int = 3, backlash_deg: float = 0.4,
                      scale_noise_deg: float = 0.3) -> Hardware:
        """A repeatable, plausible miscalibration: every horn 1.5° to 8° off, one of the four
        arm servos mounted the other way round.

        >>> hw = Hardware.miscalibrated(7)
        >>> all(1.5 <= abs(e) <= 8 for e in hw.zero_error_deg), sum(hw.flipped)
        (True, 1)
        """
        rng = random.Random(f"jerimun-miscal-{seed}")
        errors = tuple(round(rng.choice((-1, 1)) * rng.uniform(1.5, 8.0), 1) for _ in range(5))
        flip = rng.randrange(4)
        return cls(errors, tuple(i == flip for i in range(5)), backlash_deg, scale_noise_deg,
                   pot_noise, seed)

    # ---- the servos ---------------------------------------------------------------------------
    def true_calibration(self, like: Any = None) -> _cal.Calibration:
        """The calibration that describes this hardware (what a perfect measurement finds): the
        file ``like`` (the kit's default) with each joint's zero and direction replaced."""
        base = _cal.load(like)
        joints = []
        for j in base.joints:
            if j.name in _cal.JOINTS:
                i = _cal.JOINTS.index(j.name)
                j = dataclasses.replace(j, zero_deg=90.0 + self.zero_error_deg[i],
                                        direction=-1 if self.flipped[i] else 1)
            joints.append(j)
        return _cal.Calibration(tuple(joints), name="true", source="<simulated hardware>")

    def physical_pose(self, commanded: Any, calibration: Any = None,
                      approach: Sequence[int] | None = None) -> np.ndarray:
        """Where the joints really are (deg) when the firmware, with ``calibration`` (its file;
        the kit's default if None), drives them to ``commanded``; ``approach``: per joint the
        sign (-1, 0, +1) of the last motion of its servo, for the backlash."""
        cal = _cal.load(calibration)
        servo = cal.joint_to_servo(np.asarray(commanded, dtype=float))
        truth = self.true_calibration(cal)
        q = truth.servo_to_joint(servo)
        if approach is not None and self.backlash_deg:
            dirs = np.array([-1.0 if f else 1.0 for f in self.flipped])
            q = q - dirs * np.asarray(approach, dtype=float) * self.backlash_deg / 2
        return q

    def _approach(self, sim: Any, cal: _cal.Calibration) -> list[int]:
        signs = [0] * 5
        for ex in sim.executed:
            for i in range(5):
                d = ex.target[i] - ex.start[i]
                if d:
                    signs[i] = (1 if d > 0 else -1) * int(cal[_cal.JOINTS[i]].direction)
        return signs

    def joints(self, link: Any) -> np.ndarray:
        """Where the simulated arm's joints really are now (deg): its setpoint, through the
        firmware's calibration, the true one and the backlash."""
        sim = sim_of(link)
        cal = sim.arm.calibration if sim.arm is not None else _cal.load(None)
        commanded = np.asarray(sim.pose(), dtype=float) / 10.0
        return self.physical_pose(commanded, cal, self._approach(sim, cal))

    def read_scale(self, link: Any, joint: str) -> float:
        """The angle (deg) a student reads on ``joint``'s printed scale, to the nearest 0.5°.

        >>> import jerimun
        >>> with jerimun.connect("sim://?baud=0&time_scale=20") as link:
        ...     _ = link.enable()
        ...     _ = link.move([0, 20, 0, 0, 0], duration=0.5)
        ...     link.port.hardware.read_scale(link, "shoulder")   # a perfect arm: as commanded
        20.0
        """
        if joint not in _cal.JOINTS:
            raise InvalidInput(f"joint must be one of {', '.join(_cal.JOINTS)}; got {joint!r}")
        true = float(self.joints(link)[_cal.JOINTS.index(joint)])
        seen = true + self._rng.uniform(-self.scale_noise_deg, self.scale_noise_deg)
        return round(seen / SCALE_STEP_DEG) * SCALE_STEP_DEG

    def tool_position(self, link: Any) -> np.ndarray:
        """Where the tool really is (mm): FK of the real joint angles, as a dial gauge would
        show it."""
        sim = sim_of(link)
        from jerimun.arm.model import Arm

        arm = sim.arm if sim.arm is not None else Arm()
        return arm.fk(self.joints(link))[:3, 3]

    # ---- the servo rail ---------------------------------------------------------------------
    def servo_rail(self, link: Any, on: bool) -> None:
        """Cut (``on=False``: the e-stop switch pressed, a lead pulled) or restore the servo
        supply of the simulated arm behind ``link``, as the firmware senses it on A0: cut, every
        servo goes limp and the arm goes ``OFF`` (``@RAIL 0``); restored, ``@RAIL 1`` and
        nothing moves until an ENABLE.

        >>> import jerimun
        >>> with jerimun.connect("sim://?baud=0&time_scale=20") as link:
        ...     _ = link.enable()
        ...     link.port.hardware.servo_rail(link, False)
        ...     before = link.state().state
        ...     link.port.hardware.servo_rail(link, True)
        ...     before, link.state().state
        ('OFF', 'OFF')
        """
        import time

        port = getattr(link, "port", link)
        endpoint = getattr(port, "endpoint", None)
        if endpoint is None:
            raise InvalidInput(f"expected a link or port to a simulated arm (sim://); got "
                               f"{type(link).__name__}: a real arm's rail is its e-stop switch")
        with port._lock:
            endpoint.set_rail(on, time.monotonic())

    # ---- the master bench's potentiometers -----------------------------------------------------
    def pot_counts(self, knob_deg: Any, calibration: Any = None) -> np.ndarray:
        """What the master's five potentiometers read (ADC counts 0..1023) with the knobs at
        ``knob_deg`` ((5,) or (N, 5) joint angles): each pot spans its joint's range, as the
        master firmware maps them, plus up to ``pot_noise`` counts of noise.

        With the default limits (joints -80..80°, the elbow -80..60°), 0° is mid-travel of each
        pot but the elbow's, which sits 80/140 of the way along: 1023 * 80 / 140 = 584.6.

        >>> Hardware().pot_counts([0, 0, 0, 0, 0]).tolist()
        [512, 512, 585, 512, 512]
        """
        cal = _cal.load(calibration)
        lo, hi = cal.joint_min_deg, cal.joint_max_deg
        knobs = np.asarray(knob_deg, dtype=float)
        ideal = (knobs - lo) / (hi - lo) * ADC_MAX
        noise = self._np_rng.integers(-self.pot_noise, self.pot_noise + 1, size=knobs.shape)
        return np.clip(np.rint(ideal) + noise, 0, ADC_MAX).astype(int)


def hand_motion(n: int = 150, joint: int = 1, to_deg: float = 30.0) -> np.ndarray:
    """Knob angles (N, 5) of a hand on the master bench: still, then one knob turned smoothly
    from 0 to ``to_deg`` over the middle third, then still again.

    >>> m = hand_motion(9, joint=2, to_deg=30)
    >>> m[:, 2].round(1).tolist()
    [0.0, 0.0, 0.0, 0.0, 7.8, 22.2, 30.0, 30.0, 30.0]
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 3:
        raise InvalidInput(f"n must be a whole number of readings >= 3; got {n!r}")
    u = np.clip((np.arange(n) - n / 3) / (n / 3), 0.0, 1.0)
    out = np.zeros((n, 5))
    out[:, joint] = to_deg * (3 * u**2 - 2 * u**3)
    return out


def from_url_options(opts: dict[str, str]) -> Hardware:
    """The :class:`Hardware` a ``sim://`` URL asks for (``miscal=SEED``, ``pot_noise=COUNTS``);
    raises ValueError with what is allowed."""
    noise = opts.get("pot_noise")
    try:
        pot_noise = int(noise) if noise is not None else None
    except ValueError:
        raise ValueError(f"pot_noise is a whole number of counts 0..100, got {noise}") from None
    if pot_noise is not None and not 0 <= pot_noise <= 100:
        raise ValueError(f"pot_noise is a whole number of counts 0..100, got {noise}")
    if "miscal" in opts:
        try:
            seed = int(opts["miscal"])
        except ValueError:
            raise ValueError(f"miscal is a whole number (the seed of the miscalibration), got "
                             f"{opts['miscal']}") from None
        return Hardware.miscalibrated(seed, pot_noise=3 if pot_noise is None else pot_noise)
    return Hardware(pot_noise=pot_noise or 0, seed=int(opts.get("seed", 0) or 0))
