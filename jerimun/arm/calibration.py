"""Per-arm calibration: which servo drives each joint, and how its angle maps to a pulse.

Every physical arm is assembled a little differently: a servo horn sits a few degrees off,
a servo is mounted the other way round, a servo answers to a slightly different pulse range.
A calibration file (JSON, read with the standard library) holds, per joint, the servo
channel, the zero offset, the direction, the servo's allowed angles, its top speed and its
pulse range.  The conversions live here and nowhere else::

    servo_deg = zero_deg + direction * joint_deg
    pulse_us  = pulse_min_us + (pulse_max_us - pulse_min_us) * servo_deg / 180

The kit's default (``jerimun/data/calibration.json``) puts the paper's rest pose (every joint
angle 0) at servo 90°, with pulses 500–2500 µs over the servo's 180°; until an arm is calibrated
its limits stay 10° inside that travel (611–2389 µs: an uncalibrated MG995 may meet its end stop
before 500 or 2500 µs).  The joint limits the
validator uses are the servo limits mapped back through offset and direction.

>>> cal = load(None)
>>> cal.joint_to_servo([0, 0, 0, 0, 0]).tolist()
[90.0, 90.0, 90.0, 90.0, 90.0]
>>> cal.joint_to_pulse([0, 30, -45, 0, 0]).tolist()
[1500.0, 1833.3333333333333, 1000.0, 1500.0, 1500.0]
>>> cal.joint_min_deg.tolist(), cal.joint_max_deg.tolist()   # conservative until calibrated
([-80.0, -80.0, -80.0, -80.0, -80.0], [80.0, 80.0, 60.0, 80.0, 80.0])
>>> cal["elbow"].servo_to_joint(150.0)
60.0
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from importlib import resources
from typing import Any

import numpy as np

from jerimun.errors import CalibrationError, InvalidInput

__all__ = [
    "JOINTS",
    "OPTIONAL_JOINTS",
    "SERVO_TRAVEL_DEG",
    "JointCalibration",
    "Calibration",
    "load",
    "default_path",
]

#: The five joints of q, in order; every calibration has them.
JOINTS = ("base", "shoulder", "elbow", "wrist", "gripper")
#: Channels an arm may add (a separate wrist roll, as the paper's notes allow).
OPTIONAL_JOINTS = ("wrist_roll",)
#: A hobby servo (MG995) turns 180° over its pulse range.
SERVO_TRAVEL_DEG = 180.0

# allowed ranges of each key (inclusive); the messages quote them
_CHANNELS = (0, 15)
_PULSE_US = (400.0, 2700.0)
_SPEED_DPS = (0.0, 1000.0)  # exclusive at 0
_KEYS = (
    "channel",
    "zero_deg",
    "direction",
    "servo_min_deg",
    "servo_max_deg",
    "max_speed_dps",
    "pulse_min_us",
    "pulse_max_us",
)


def default_path() -> str:
    """Where the kit's default calibration file lives (inside the installed package)."""
    return str(resources.files("jerimun").joinpath("data/calibration.json"))


@dataclass(frozen=True)
class JointCalibration:
    """One servo channel: how a joint angle (deg) becomes a servo angle and a pulse (µs).

    >>> j = JointCalibration("elbow", 2, 95.0, -1, 10.0, 170.0, 120.0, 500.0, 2500.0)
    >>> j.joint_to_servo(10.0), j.servo_to_joint(85.0)
    (85.0, 10.0)
    >>> j.joint_min_deg, j.joint_max_deg
    (-75.0, 85.0)
    """

    name: str
    channel: int
    zero_deg: float
    direction: int
    servo_min_deg: float
    servo_max_deg: float
    max_speed_dps: float
    pulse_min_us: float
    pulse_max_us: float

    @property
    def joint_min_deg(self) -> float:
        """The smallest joint angle whose servo angle is within the servo limits."""
        return min(self.servo_to_joint(self.servo_min_deg), self.servo_to_joint(self.servo_max_deg))

    @property
    def joint_max_deg(self) -> float:
        """The largest joint angle whose servo angle is within the servo limits."""
        return max(self.servo_to_joint(self.servo_min_deg), self.servo_to_joint(self.servo_max_deg))

    def joint_to_servo(self, joint_deg: Any) -> Any:
        """Servo angle (deg) for a joint angle (deg): ``zero_deg + direction * joint_deg``."""
        return self.zero_deg + self.direction * joint_deg

    def servo_to_joint(self, servo_deg: Any) -> Any:
        """Joint angle (deg) for a servo angle (deg): the inverse of :meth:`joint_to_servo`."""
        return (servo_deg - self.zero_deg) * self.direction

    def servo_to_pulse(self, servo_deg: Any) -> Any:
        """Pulse width (µs) for a servo angle; refuses angles outside the servo limits.

        >>> load(None)["base"].servo_to_pulse(45.0)
        1000.0
        """
        servo_deg = _within(self, servo_deg)
        span = self.pulse_max_us - self.pulse_min_us
        return self.pulse_min_us + span * servo_deg / SERVO_TRAVEL_DEG

    def pulse_to_servo(self, pulse_us: Any) -> Any:
        """Servo angle (deg) a pulse width (µs) commands: the inverse of :meth:`servo_to_pulse`."""
        span = self.pulse_max_us - self.pulse_min_us
        return (pulse_us - self.pulse_min_us) * SERVO_TRAVEL_DEG / span

    def joint_to_pulse(self, joint_deg: Any) -> Any:
        """Pulse width (µs) for a joint angle; refuses angles past the servo limits."""
        return self.servo_to_pulse(self.joint_to_servo(joint_deg))

    def pulse_to_joint(self, pulse_us: Any) -> Any:
        """Joint angle (deg) a pulse width (µs) commands."""
        return self.servo_to_joint(self.pulse_to_servo(pulse_us))


# a joint limit mapped back through offset and direction may land 1e-14° outside the servo
# limit it came from; angles within this of a limit count as on it (the validator agrees)
LIMIT_TOL_DEG = 1e-10


def _within(j: JointCalibration, servo_deg: Any) -> Any:
    s = np.asarray(servo_deg, dtype=float)
    bad = ~((s >= j.servo_min_deg - LIMIT_TOL_DEG) & (s <= j.servo_max_deg + LIMIT_TOL_DEG))
    if bad.any():
        value = float(s[bad].flat[0])
        raise InvalidInput(
            f"{j.name} servo angle {value:g}° is outside its limits "
            f"[{j.servo_min_deg:g}°, {j.servo_max_deg:g}°]: no pulse is made for it"
        )
    out = np.clip(s, j.servo_min_deg, j.servo_max_deg)
    return float(out) if out.ndim == 0 else out


@dataclass(frozen=True)
class Calibration:
    """A whole arm's calibration: the five joints of q (and any extra channel), from one file.

    Conversions take the five joint angles at once, shape (5,) or (N, 5), or one joint by
    name through ``cal["elbow"]``.  ``source`` is the file it came from (for messages).
    """

    joints: tuple[JointCalibration, ...]
    name: str = "default"
    source: str = "<default>"

    def __post_init__(self) -> None:
        object.__setattr__(self, "_by_name", {j.name: j for j in self.joints})
        five = [self._by_name[n] for n in JOINTS]
        for attr in ("zero_deg", "direction", "servo_min_deg", "servo_max_deg", "max_speed_dps"):
            arr = np.array([getattr(j, attr) for j in five], dtype=float)
            arr.flags.writeable = False
            object.__setattr__(self, "_" + attr, arr)
        lo = np.array([j.joint_min_deg for j in five])
        hi = np.array([j.joint_max_deg for j in five])
        lo.flags.writeable = hi.flags.writeable = False
        object.__setattr__(self, "_lo", lo)
        object.__setattr__(self, "_hi", hi)

    @property
    def joint_min_deg(self) -> np.ndarray:
        """(5,) the lowest allowed angle (deg) of each joint of q: servo limits mapped back."""
        return self._lo  # type: ignore[attr-defined]

    @property
    def joint_max_deg(self) -> np.ndarray:
        """(5,) the highest allowed angle (deg) of each joint of q."""
        return self._hi  # type: ignore[attr-defined]

    def __getitem__(self, name: str) -> JointCalibration:
        try:
            return self._by_name[name]  # type: ignore[attr-defined]
        except KeyError:
            allowed = ", ".join(j.name for j in self.joints)
            raise KeyError(f"no joint {name!r} in this calibration; it has {allowed}") from None

    @property
    def names(self) -> tuple[str, ...]:
        """Every channel's joint name, the five of q first."""
        return tuple(j.name for j in self.joints)

    def _five(self, q: Any, name: str) -> np.ndarray:
        from jerimun.arm.kinematics import MAX_ANGLE_DEG, _as_array

        # the kinematics' checks: shape, finite, no True/False, no int too large for a float
        return _as_array(q, name, 5, "angles in degrees", MAX_ANGLE_DEG)

    def joint_to_servo(self, q: Any) -> np.ndarray:
        """Servo angles (deg) for the five joint angles q (deg): (5,) or (N, 5)."""
        q = self._five(q, "q")
        return self._zero_deg + self._direction * q  # type: ignore[attr-defined]

    def servo_to_joint(self, servo: Any) -> np.ndarray:
        """Joint angles (deg) for five servo angles (deg)."""
        s = self._five(servo, "servo")
        return (s - self._zero_deg) * self._direction  # type: ignore[attr-defined]

    def joint_to_pulse(self, q: Any) -> np.ndarray:
        """Pulse widths (µs) for the five joint angles; refuses any past its servo limits."""
        s = self.joint_to_servo(q)
        return np.stack(
            [self[n].servo_to_pulse(s[..., i]) for i, n in enumerate(JOINTS)], axis=-1
        ).astype(float)

    def pulse_to_joint(self, pulse: Any) -> np.ndarray:
        """Joint angles (deg) that five pulse widths (µs) command."""
        p = self._five(pulse, "pulse")
        return np.stack([self[n].pulse_to_joint(p[..., i]) for i, n in enumerate(JOINTS)], -1)

    def min_duration(self, q0: Any, q1: Any) -> float:
        """Shortest time (s) for a move from q0 to q1 with no joint above its max speed.

        >>> load(None).min_duration([0, 0, 0, 0, 0], [90, 60, 0, 0, 0])
        0.5
        """
        d = np.abs(self._five(q1, "q1") - self._five(q0, "q0"))
        return float(np.max(d / self._max_speed_dps))  # type: ignore[attr-defined]

    def to_dict(self) -> dict[str, Any]:
        """The calibration as the file's JSON object (for :meth:`save` and the firmware header)."""
        joints = {}
        for j in self.joints:
            d = asdict(j)
            del d["name"]
            joints[j.name] = d
        return {"name": self.name, "joints": joints}

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the calibration as a JSON file that :func:`load` reads back unchanged."""
        with open(path, "w", encoding="utf-8") as fh:
            json.dump(self.to_dict(), fh, indent=2)
            fh.write("\n")


# ---- reading a file --------------------------------------------------------------------------
def _fail(source: str, key: str, message: str) -> CalibrationError:
    return CalibrationError(f"{source}: {key} {message}")


def _number(source: str, key: str, value: Any, lo: float, hi: float, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return _raise(_fail(source, key, f"must be a number ({what}); got {value!r}"))
    if not math.isfinite(value) or not lo <= value <= hi:
        return _raise(_fail(source, key, f"must be {what}; got {value!r}"))
    return float(value)


def _raise(exc: Exception) -> Any:
    raise exc


def _joint(source: str, name: str, entry: Any) -> JointCalibration:
    key = f"joints.{name}"
    if not isinstance(entry, Mapping):
        raise _fail(source, key, f"must be an object with the keys {', '.join(_KEYS)}")
    unknown = [k for k in entry if k not in _KEYS and not str(k).startswith("_")]
    if unknown:
        raise _fail(
            source, f"{key}.{unknown[0]}", f"is not a calibration key; allowed: {', '.join(_KEYS)}"
        )
    missing = [k for k in _KEYS if k not in entry]
    if missing:
        raise _fail(
            source, f"{key}.{missing[0]}", "is missing; every joint needs " + ", ".join(_KEYS)
        )
    channel = entry["channel"]
    lo_c, hi_c = _CHANNELS
    if isinstance(channel, bool) or not isinstance(channel, int) or not lo_c <= channel <= hi_c:
        raise _fail(
            source, f"{key}.channel", f"must be a whole number {lo_c}..{hi_c}; got {channel!r}"
        )
    direction = entry["direction"]
    if isinstance(direction, bool) or direction not in (1, -1):
        raise _fail(source, f"{key}.direction", f"must be 1 or -1; got {direction!r}")
    travel = f"an angle in degrees from 0 to {SERVO_TRAVEL_DEG:g}"
    smin = _number(
        source, f"{key}.servo_min_deg", entry["servo_min_deg"], 0, SERVO_TRAVEL_DEG, travel
    )
    smax = _number(
        source, f"{key}.servo_max_deg", entry["servo_max_deg"], 0, SERVO_TRAVEL_DEG, travel
    )
    if not smin < smax:
        raise _fail(
            source,
            f"{key}.servo_max_deg",
            f"must be greater than servo_min_deg ({smin:g}); got {smax:g}",
        )
    zero = _number(source, f"{key}.zero_deg", entry["zero_deg"], 0, SERVO_TRAVEL_DEG, travel)
    speed = _number(
        source,
        f"{key}.max_speed_dps",
        entry["max_speed_dps"],
        *_SPEED_DPS,
        f"a speed in deg/s above 0 and at most {_SPEED_DPS[1]:g}",
    )
    if speed == 0:
        raise _fail(source, f"{key}.max_speed_dps", "must be above 0 deg/s; got 0")
    pulse = f"a pulse width in µs from {_PULSE_US[0]:g} to {_PULSE_US[1]:g}"
    pmin = _number(source, f"{key}.pulse_min_us", entry["pulse_min_us"], *_PULSE_US, pulse)
    pmax = _number(source, f"{key}.pulse_max_us", entry["pulse_max_us"], *_PULSE_US, pulse)
    if not pmin < pmax:
        raise _fail(
            source,
            f"{key}.pulse_max_us",
            f"must be greater than pulse_min_us ({pmin:g}); got {pmax:g}",
        )
    return JointCalibration(name, channel, zero, int(direction), smin, smax, speed, pmin, pmax)


def from_dict(data: Any, source: str = "<dict>") -> Calibration:
    """Build and validate a :class:`Calibration` from the file's JSON object.

    >>> from_dict({"joints": {}})
    Traceback (most recent call last):
    ...
    jerimun.errors.CalibrationError: <dict>: joints.base is missing; a calibration needs the \
joints base, shoulder, elbow, wrist, gripper (and may add wrist_roll)
    """
    if not isinstance(data, Mapping):
        raise _fail(source, "the top level", "must be a JSON object with a 'joints' object")
    allowed_top = ("name", "joints")
    unknown = [k for k in data if k not in allowed_top and not str(k).startswith("_")]
    if unknown:
        raise _fail(source, unknown[0], "is not a calibration key; allowed: name, joints")
    name = data.get("name", "default")
    if not isinstance(name, str):
        raise _fail(source, "name", f"must be a string; got {name!r}")
    joints = data.get("joints")
    if not isinstance(joints, Mapping):
        raise _fail(
            source, "joints", f"must be an object with one entry per joint; got {joints!r:.60}"
        )
    need = ", ".join(JOINTS) + " (and may add " + ", ".join(OPTIONAL_JOINTS) + ")"
    for n in JOINTS:
        if n not in joints:
            raise _fail(source, f"joints.{n}", f"is missing; a calibration needs the joints {need}")
    for n in joints:
        if n not in JOINTS and n not in OPTIONAL_JOINTS and not str(n).startswith("_"):
            raise _fail(source, f"joints.{n}", f"is not a joint name; allowed: {need}")
    order = [n for n in JOINTS + OPTIONAL_JOINTS if n in joints]
    parsed = tuple(_joint(source, n, joints[n]) for n in order)
    seen: dict[int, str] = {}
    for j in parsed:
        if j.channel in seen:
            raise _fail(
                source,
                f"joints.{j.name}.channel",
                f"must differ from every other joint's; {j.channel} is already {seen[j.channel]}'s",
            )
        seen[j.channel] = j.name
    return Calibration(parsed, name=name, source=source)


_DEFAULT: Calibration | None = None


def load(source: Any = None) -> Calibration:
    """The calibration of an arm: None -> the kit's default file; a path -> that JSON file;
    a mapping -> validated as the file's contents; a :class:`Calibration` -> itself.

    A malformed file raises :class:`~jerimun.errors.CalibrationError` naming the file, the
    key and what is allowed.

    >>> load(None).name, load(None)["shoulder"].channel
    ('default', 1)
    """
    global _DEFAULT
    if source is None:
        if _DEFAULT is None:
            _DEFAULT = _load_file(default_path())
        return _DEFAULT
    if isinstance(source, Calibration):
        return source
    if isinstance(source, Mapping):
        return from_dict(source)
    if isinstance(source, (str, os.PathLike)):
        return _load_file(os.fspath(source))
    raise CalibrationError(
        "calibration must be None (the default), a file path, a dict or a Calibration; "
        f"got {source!r:.60}"
    )


def _load_file(path: str) -> Calibration:
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except OSError as exc:
        raise CalibrationError(
            f"{path}: cannot read the calibration file ({exc.strerror})"
        ) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise CalibrationError(
            f"{path}: not valid JSON ({exc.msg} at line {exc.lineno}, column {exc.colno})"
        ) from None
    return from_dict(data, source=path)
