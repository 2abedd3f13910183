"""Lab 7's recorded session on the arm: the repeatability run, the pick-and-place, and their poses.

The notebook (``solutions/lab7-real-arm.ipynb``) drives the arm with these, recording the session
(:class:`jerimun.link.recording.Recorder`); the grader (:mod:`jerimun.course.grading.recording`)
checks the recording against the same poses. Angles in degrees, lengths in mm.

>>> import jerimun
>>> from jerimun.recording import Recorder
>>> with jerimun.connect("sim://?baud=0&time_scale=20&miscal=7") as link, Recorder(link) as rec:
...     _ = link.enable()
...     pts = repeatability_run(link, rec, link.port.hardware.tool_position, starts=STARTS[:3])
...     pick_and_place(link, rec)
>>> pts.shape, [n.line for n in rec.recording.notes()][-2:]
((3, 3), ['pick', 'place'])
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

#: the pose driven to again and again for ISO 9283 repeatability, and where each run comes from
TARGET = (10.0, 15.0, -15.0, 0.0, 0.0)
STARTS = ((-30.0, 15.0, -15.0, 0.0, 0.0), (30.0, -10.0, 20.0, 10.0, 0.0),
          (0.0, 20.0, 10.0, -20.0, 0.0), (-20.0, -20.0, -10.0, 20.0, 0.0)) * 3
#: at least this many arrivals make a repeatability (ISO 9283 asks for 30 on an industrial arm)
MIN_ARRIVALS = 10
#: the pick-and-place: a small object (a 2 cm foam cube) from PICK to PLACE (tool points, mm)
PICK = (220.0, -80.0, 60.0)
PLACE = (220.0, 90.0, 60.0)
ABOVE_MM = 60.0  # approach and leave from this far above
GRIP_OPEN, GRIP_CLOSED = 40.0, 5.0  # the gripper joint (deg)


def above(p: Sequence[float], mm: float = ABOVE_MM) -> tuple[float, float, float]:
    """The point ``mm`` above ``p``.

    >>> above((220.0, -80.0, 60.0))
    (220.0, -80.0, 120.0)
    """
    return (float(p[0]), float(p[1]), float(p[2]) + mm)


def repeatability_run(link: Any, rec: Any, measure: Callable[[Any], Sequence[float]], *,
                      starts: Sequence[Sequence[float]] = STARTS,
                      target: Sequence[float] = TARGET, duration: float = 0.3) -> np.ndarray:
    """Drive from each start to ``target``; after each arrival ``measure(link)`` gives where the
    tool is (x, y, z mm), noted in the recording as an ``arrival``. Returns the arrivals (n, 3)."""
    arrivals = []
    for q0 in starts:
        link.move(list(q0), duration=duration)
        link.move(list(target), duration=duration)
        xyz = [round(float(v), 3) for v in measure(link)]
        rec.mark("arrival", xyz=xyz, target=[float(v) for v in target])
        arrivals.append(xyz)
    return np.array(arrivals, dtype=float)


def pick_and_place(link: Any, rec: Any, pick: Sequence[float] = PICK,
                   place: Sequence[float] = PLACE, *, duration: float = 0.6) -> None:
    """Take the object at ``pick`` to ``place``: down open, close (noted ``pick``), up, across,
    down, open (noted ``place``), up, and home. Each motion goes through the validator."""
    a, b = above(pick, 0.0), above(place, 0.0)
    moves = [(above(a), GRIP_OPEN, None), (a, GRIP_OPEN, None), (a, GRIP_CLOSED, "pick"),
             (above(a), GRIP_CLOSED, None), (above(b), GRIP_CLOSED, None), (b, GRIP_CLOSED, None),
             (b, GRIP_OPEN, "place"), (above(b), GRIP_OPEN, None)]
    for p, grip, note in moves:
        link.move_to(list(p), duration, gripper=grip)
        if note is not None:
            rec.mark(note, xyz=list(p), gripper=grip)
    link.home()


def record_session(path: Any, url: str = "sim://?baud=0&time_scale=20&miscal=7&name=simulated",
                   calibration: Any = None) -> Any:
    """Do the lab's whole recorded session on ``url`` (the simulated arm by default), validated
    with ``calibration`` (a file, or None: the kit's), and write its recording to ``path``: what a
    complete hand-in looks like (tests, and an instructor trying the grader). Returns it."""
    import jerimun
    from jerimun.link.recording import Recorder

    arm = jerimun.Arm(calibration=calibration) if calibration is not None else None
    with jerimun.connect(url, arm=arm) as link, Recorder(link, path) as rec:
        link.enable()
        hardware = getattr(link.port, "hardware", None)
        if hardware is None:
            raise ValueError(f"{url}: record_session measures the tool on the simulated arm only")
        repeatability_run(link, rec, hardware.tool_position)
        pick_and_place(link, rec)
    assert rec.recording is not None
    return rec.recording


def rp(points: Any) -> float:
    """ISO 9283 pose repeatability RP (mm) of attained positions (n, 3): the reference the
    lab's answer and the grader are compared with.

    >>> rp([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]])
    1.0
    """
    p = np.asarray(points, dtype=float)
    d = np.sqrt(((p - p.mean(axis=0)) ** 2).sum(axis=1))
    return float(d.mean() + 3 * np.sqrt(((d - d.mean()) ** 2).sum() / (len(d) - 1)))
