"""Stops in the Python twin (issue 26): ``jerimun.sim.SimArm`` and ``Hardware.servo_rail``.

The servo rail: what the firmware does when the e-stop switch cuts the servos' supply
(tests/test_firmware_rail.py runs the same on the AVR build). A motion cut by it fails with the
reason; nothing restarts until an ENABLE, which is refused while the rail is cut. And after the
watchdog, S is refused until ENABLE or HELLO (tests/test_firmware_master.py on the AVR).
"""

from __future__ import annotations

import pytest

import jerimun
from jerimun.errors import ArmFault
from jerimun.protocol import encode_command
from jerimun.sim import SimArm


def test_the_twin_goes_limp_and_waits_for_enable():
    sim = SimArm(validate=False)
    sim.receive(encode_command(1, "ENABLE"), now=0.0)
    sim.tick(now=1.0)
    sim.receive(encode_command(2, "M", 300, 0, 0, 0, 0, 2000), now=1.0)
    sim.receive(encode_command(0, "K"), now=1.4)  # (the watchdog fed)
    assert sim.set_rail(False, now=1.5) == b"@RAIL 0*2A\n"
    assert sim.state == "OFF"
    assert b"@DONE" not in sim.tick(now=5.0)  # the cut move is never done
    assert sim.receive(encode_command(3, "ENABLE"), now=5.0) == b"$3 ERR DISABLED RAIL*3F\n"
    assert sim.set_rail(True, now=6.0) == b"@RAIL 1*2D\n"
    assert sim.state == "OFF" and sim.tick(now=9.0) == b""
    assert sim.receive(encode_command(4, "ENABLE"), now=9.0).startswith(b"$4 OK 1000 ")


def test_a_move_cut_by_the_rail_fails_with_the_reason():
    with jerimun.connect("sim://?baud=0&time_scale=4") as link:
        link.enable()
        m = link.move([40, -20, 30, 0, 0], duration=2.0, wait=False)
        link.port.hardware.servo_rail(link, False)
        with pytest.raises(ArmFault, match="servo supply was cut") as e:
            m.wait(5)
        assert e.value.code == "RAIL"
        assert link.state().state == "OFF"
        with pytest.raises(ArmFault) as e:
            link.enable()
        assert (e.value.code, e.value.reason) == ("DISABLED", "RAIL")
        link.port.hardware.servo_rail(link, True)
        assert link.state().state == "OFF"
        link.enable()
        assert link.state().state == "IDLE"


def test_after_the_watchdog_the_twin_refuses_s_until_enable_or_hello():
    sim = SimArm(validate=False)
    sim.receive(encode_command(1, "ENABLE"), now=0.0)
    sim.tick(now=1.0)
    assert sim.receive(encode_command(2, "S", 800, 0, 0, 0, 0), now=1.0) == b""
    assert sim.tick(now=1.6) == b"@WDT*0D\n"  # the link dropped
    refused = sim.receive(encode_command(3, "S", 300, 0, 0, 0, 0), now=2.0)
    assert refused.startswith(b"$3 ERR DISABLED WDT*")
    assert sim.receive(encode_command(4, "ENABLE"), now=2.0).startswith(b"$4 OK 0 ")
    assert sim.receive(encode_command(5, "S", 300, 0, 0, 0, 0), now=2.0) == b""
    sim.tick(now=3.0)  # the watchdog again, then a new session
    sim.receive(encode_command(6, "HELLO"), now=3.0)
    assert sim.receive(encode_command(7, "S", 0, 0, 0, 0, 0), now=3.0) == b""
