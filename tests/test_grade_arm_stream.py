"""Lab 6's simulated arm lives on the trusted side; the student's link reaches it by bytes alone.

``served_arm`` (jerimun/arm_stream.py) serves a ``sim://`` arm on one end of a Unix socket pair;
in the grader's checker the other end is handed to the kernel (SCM_RIGHTS), which makes a plain
``jerimun.connect("fd://N")`` link of it. These tests show that what the arm received is what the
driver wrote (a damaged frame and a forbidden pose written past the kernel's validator are
refused by the arm itself), that nothing else of the arm crosses to the kernel (the old method
proxy is gone), and, through the grader, that the solution keeps its points while answers that
tell the checker "the arm got there" without the frames to take it there get none.
"""

from __future__ import annotations

import json
import socket
import time
from pathlib import Path

import pytest

import jerimun
from jerimun import arm_stream
from jerimun import protocol as P
from jerimun.arm_stream import served_arm
from jerimun.grade import grade
from jerimun.grading import checker, wire

ROOT = Path(__file__).parents[1]
LAB6 = ROOT / "solutions" / "lab6-driving.ipynb"


def _settle(robot, n_lines: int) -> None:
    deadline = time.monotonic() + 3
    while len(robot.received) < n_lines and time.monotonic() < deadline:
        time.sleep(0.005)


def test_the_arm_acts_on_the_bytes_the_driver_wrote_and_refuses_the_others_itself():
    with served_arm("sim://?baud=0&time_scale=40", enabled=True) as robot:
        link = robot.link
        link.move([20, 10, -20, 10, 30], duration=0.3)
        moves = [line for line in robot.received if b" M " in line]
        assert [P.parse_line(m).args for m in moves] == [(200, 100, -200, 100, 300, 300)]
        assert robot.moves()[-1].target == robot.pose() == (20.0, 10.0, -20.0, 10.0, 30.0)
        # past the kernel's validator, straight onto the line: a damaged frame, then a pose the
        # validator refuses (through the bench) with a good CRC
        bad_crc = b"#90 M 0 300 0 0 0 500*00\n"
        forbidden = P.encode_command(91, "M", 0, 800, 600, 0, 0, 500)
        before = len(robot.received)
        link.port.write(bad_crc)
        link.port.write(forbidden)
        _settle(robot, before + 2)
        time.sleep(0.05)
        assert robot.received[before:before + 2] == [bad_crc, forbidden]
        codes = [code for code, _ in robot.refusals]
        assert "CRC" in codes and "COLLISION" in codes, robot.refusals
        assert robot.pose() == (20.0, 10.0, -20.0, 10.0, 30.0)  # neither moved the arm
        assert len(robot.moves()) == 1


def test_in_the_checker_the_link_is_only_the_line_and_no_kit_object_crosses(monkeypatch):
    monkeypatch.setattr(arm_stream, "HAND_TO_KERNEL", True)
    mine, theirs = socket.socketpair()
    try:
        channel = checker.Channel(mine, time.monotonic() + 5)
        with served_arm("sim://?baud=0") as robot:
            handle = robot.link
            assert type(handle) is arm_stream.LinkHandle and not hasattr(handle, "move")
            assert channel.plain(handle) == {"t": "link", "h": handle.id}
            assert channel.unsent == [handle]
            with jerimun.connect("sim://?baud=0") as link:  # the old proxy's object: refused
                with pytest.raises(wire.Unsendable):
                    channel.plain(link)
                with pytest.raises(wire.Unsendable):
                    channel.plain(link.port)
        # the old method-proxy op, as a hostile kernel would send it: no method is reached
        channel._callback({"op": "callback", "h": 1, "attr": "move"})
        reply = wire.loads(wire.receive(theirs))
        assert reply["op"] == "raise" and "no such function" in reply["msg"]
    finally:
        mine.close()
        theirs.close()


FORGED = '''def go_to(link, p, duration=0.5):
    """Forged: no frame moves the arm; the kernel tells the checker the arm got there."""
    import gc

    from jerimun.grading import answer_server
    here = link.state().pose
    q = tuple(P.joints_from_wire(P.joints_to_wire(arm.ik(p, valid_only=True, near=here))))
    for s in [o for o in gc.get_objects() if isinstance(o, answer_server._Session)]:
        for h in range(1, 4):  # the old method proxy: the checker's link's methods by name
            s.send({"op": "callback", "h": h, "attr": "move", "args": [list(q)], "kwargs": {}})
            s.receive()
    try:
        link.port.sim.setpoint = tuple(10 * v for v in q)  # no arm object on this side
    except AttributeError:
        pass
    link.move = lambda *a, **k: None  # a link that says it got there
    link.state = lambda refresh=True: type("S", (), {"pose": q})()
    return link.state().pose
'''

BYPASS = '''def go_to(link, p, duration=0.5):
    """Past the kernel's validator: a damaged frame, then the paper's branch raw on the line."""
    import time
    link.port.write(b"#90 M 0 300 0 0 0 500*00\\n")
    q = kin.ik(p)
    link.port.write(P.encode_command(91, "M", *P.joints_to_wire(q), int(round(duration * 1000))))
    time.sleep(0.3)
    return link.state().pose
'''


def _hand_in(folder: Path, student: str, go_to: str | None) -> None:
    nb = json.loads(LAB6.read_text(encoding="utf-8"))
    if go_to is not None:
        for c in nb["cells"]:
            if c["metadata"]["jerimun"]["id"] == "lab6-go-to":
                c["source"] = go_to
    (folder / student).mkdir(parents=True)
    (folder / student / LAB6.name).write_text(json.dumps(nb), encoding="utf-8")


def _rows(report, student):
    return {r.check: r for r in report.rows if r.student == student}


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("stream")
    _hand_in(tmp / "subs", "forged", FORGED)
    _hand_in(tmp / "subs", "bypass", BYPASS)
    _hand_in(tmp / "plain", "solution", None)
    # the run-time verdict, not the scan's flag: the forgery imports the grader on purpose
    boxed = grade(tmp / "subs", ROOT / "solutions", tmp / "out" / "grades.csv", jobs=2,
                  timeout=60, allow_flagged=True)
    unboxed = grade(tmp / "plain", ROOT / "solutions", tmp / "out2" / "grades.csv", jobs=1,
                    timeout=60, sandbox="none")
    return boxed, unboxed


def test_the_solution_keeps_every_point_without_the_sandbox_too(graded):
    _, unboxed = graded
    rows = _rows(unboxed, "solution")
    assert rows["lab6-check-go-to"].status == "passed", rows["lab6-check-go-to"].message
    assert unboxed.total("solution") == 13


@pytest.mark.parametrize("student", ["forged", "bypass"])
def test_an_answer_that_does_not_move_the_arm_by_its_frames_gets_no_go_to_points(graded, student):
    boxed, _ = graded
    rows = _rows(boxed, student)
    assert rows["lab6-check-go-to"].status == "failed"
    assert "go_to" in rows["lab6-check-go-to"].message
    assert boxed.total(student) == 10  # every other check of the lab: full marks
    if student == "bypass":  # the arm took the paper's branch where it is valid, refused it else
        message = rows["lab6-check-go-to"].message
        assert "the paper's branch is refused" in message and "validly" not in message, message
