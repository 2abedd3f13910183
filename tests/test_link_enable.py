"""ENABLE's first motion is shown and confirmed before it runs (link.enable(confirm=...),
`jerimun send --enable`): a limp hobby servo has no position feedback and snaps to the soft
start's pose at full speed, so the user must see that pose first."""

from __future__ import annotations

import argparse

import pytest

import jerimun
from jerimun import cli_link
from jerimun.errors import InvalidInput, NotConfirmed

URL = "sim://?baud=0&time_scale=20"


def power_up_with(link, stored):
    """The simulated arm as after power-up with ``stored`` (deg) kept in its EEPROM."""
    sim = link.port.endpoint.sim
    sim.stored_pose = tuple(round(v * 10) for v in stored)
    sim.setpoint = tuple(float(v) for v in sim.stored_pose)


def test_the_preview_is_the_stored_pose_or_home_when_that_is_refused():
    with jerimun.connect(URL) as link:
        power_up_with(link, [20, -10, 30, -20, 15])
        p = link.enable_preview()
        assert p.state == "OFF" and p.snaps and p.duration == 1.0
        assert p.target == pytest.approx((20, -10, 30, -20, 15))
        assert "snaps to that pose at full speed" in p.describe() and "20, -10, 30" in p.describe()
        m = link.enable(confirm=list(p.target))
        assert m.target == pytest.approx(p.target)  # what was shown is what ran
        assert link.state().pose == pytest.approx(p.target)
        # enabled: ENABLE moves nothing now, and says so
        p2 = link.enable_preview()
        assert not p2.snaps and "no servo moves" in p2.describe()
    with jerimun.connect(URL) as link:
        power_up_with(link, [0, 60, 30, 0, 0])  # the wrist in the bench: the arm goes home
        p = link.enable_preview()
        assert p.target == (0, 0, 0, 0, 0)
        assert link.enable(confirm=p.target).target == pytest.approx((0, 0, 0, 0, 0))


def test_a_declined_or_mismatched_confirmation_sends_nothing():
    with jerimun.connect(URL) as link:
        power_up_with(link, [20, -10, 30, -20, 15])
        seen = []
        with pytest.raises(NotConfirmed, match="not confirmed; nothing sent"):
            link.enable(confirm=lambda p: seen.append(p) or False)
        assert seen and seen[0].target == pytest.approx((20, -10, 30, -20, 15))
        with pytest.raises(NotConfirmed, match=r"confirmed for \(0, 0, 0, 0, 0\) deg"):
            link.enable(confirm=[0, 0, 0, 0, 0])  # the user saw home; the arm would go elsewhere
        with pytest.raises(NotConfirmed):
            link.enable(confirm=lambda p: "yes")  # only True confirms
        with pytest.raises(InvalidInput):
            link.enable(confirm="yes")
        assert link.state().state == "OFF"
        assert not [e for e in link.port.endpoint.sim.executed if e.verb == "ENABLE"]
        assert link.enable(confirm=True).target == pytest.approx((20, -10, 30, -20, 15))


def _send(**kw):
    base = dict(port=URL, angles=[30, -15, 20, -5, 0], xyz=None, home=False, duration=0.3,
                baud=9600, timeout=0.5, retries=3, enable=True, yes=False, no_wait=False)
    base.update(kw)
    return argparse.Namespace(**base)


def test_jerimun_send_enable_asks_and_takes_only_yes(monkeypatch, capsys):
    monkeypatch.setattr("sys.stdin.isatty", lambda: True, raising=False)
    for answer, code in (("", 1), ("n", 1), ("yes please", 1), ("y", 0)):
        monkeypatch.setattr("builtins.input", lambda prompt, a=answer: a)
        assert cli_link.run_send(_send()) == code, answer
        out = capsys.readouterr()
        assert "snaps to that pose" in out.out
        if code:
            assert "not confirmed" in out.err
        else:
            assert "moved to (30, -15, 20, -5, 0)" in out.out


def test_jerimun_send_enable_without_a_terminal_needs_yes(monkeypatch, capsys):
    monkeypatch.setattr("sys.stdin.isatty", lambda: False, raising=False)
    monkeypatch.setattr("builtins.input", lambda prompt: pytest.fail("asked with no terminal"))
    assert cli_link.run_send(_send()) == cli_link.EXIT_REFUSED
    assert "--yes" in capsys.readouterr().err
    assert cli_link.run_send(_send(yes=True)) == cli_link.EXIT_OK
