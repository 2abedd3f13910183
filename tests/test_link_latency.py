"""The driver through an HC-05's latency (tests/hc05_relay.py), against the simulated arm.

On a pty the replies come back in a millisecond; through Bluetooth each way takes about 100 ms,
replies get lost, and the link stalls now and then. The keepalive must survive all of it: K
frames go out while a reply is awaited (they are never answered and never remembered), so a lost
reply or a 0.3 s stall never leaves the arm's 500 ms watchdog without a frame. A stall longer
than the watchdog stops the arm safely, and the driver says so. The same scenarios run against
the firmware in simavr in tests/test_firmware_latency.py.
"""

from __future__ import annotations

import sys
import time

import pytest
from hc05_relay import Relay
from pty_kit import PtyArm

import jerimun
from jerimun.errors import ArmFault

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="pseudo-terminals are POSIX")

LONG = [0, -80, 40, 60, 0]  # a long move: 142 pose evaluations on the arm's own check


@pytest.fixture
def relayed():
    made = []

    def make(latency: float = 0.1, burst: float = 0.0):
        arm = PtyArm(time_scale=1.0, baud=9600)  # real time, as `jerimun sim`
        relay = Relay(arm.path, latency=latency, burst=burst)
        made.append((arm, relay))
        return arm, relay

    yield make
    for arm, relay in made:
        relay.close()
        arm.close()


def connect(relay: Relay):
    # the ack timeout must cover the round trip (2 x 100 ms) with room for a stall
    return jerimun.connect(relay.path, timeout=0.6, hello_timeout=10)


def test_long_moves_complete_through_latency_a_lost_reply_and_a_stall(relayed):
    arm, relay = relayed(latency=0.1, burst=0.02)
    with connect(relay) as link:
        link.enable(wait=False).wait(10)
        m = link.move(LONG, 1.0, wait=False)
        m.wait(10)
        assert link.state().pose == pytest.approx(LONG)
        # a lost reply in the middle of a motion: the keepalive PING's
        m = link.move([0, 0, 0, 0, 0], 1.5, wait=False)
        time.sleep(0.4)
        relay.drop_from_arm(b"$", 1)
        time.sleep(0.5)
        relay.stall(0.3)  # and a latency spike
        m.wait(10)
        assert relay.dropped, "a reply was lost"
        assert link.state().pose == pytest.approx([0, 0, 0, 0, 0])
        assert link.stats["keepalive"] >= 1, link.stats
    assert "WDT" not in " ".join(link.events)


def test_a_stream_converges_on_the_newest_target(relayed):
    arm, relay = relayed(latency=0.1, burst=0.02)
    with connect(relay) as link:
        link.enable(wait=False).wait(10)
        targets = [[0, -2 * k, k, k, 0] for k in range(0, 41, 2)]  # a slider dragged
        for q in targets:
            link.stream(q)
            time.sleep(0.02)
        relay.stall(0.3)
        end = time.monotonic() + 15
        while time.monotonic() < end:
            st = link.state()
            if st.state == "IDLE" and st.pose == pytest.approx(targets[-1]):
                break
            time.sleep(0.1)
        assert st.pose == pytest.approx(targets[-1]), st
        assert arm.sim.state == "IDLE"
    assert "WDT" not in " ".join(link.events)


def test_a_stall_longer_than_the_watchdog_stops_the_arm_and_is_reported(relayed):
    arm, relay = relayed(latency=0.1)
    with connect(relay) as link:
        link.enable(wait=False).wait(10)
        m = link.move([0, -60, 30, 40, 0], 3.0, wait=False)
        time.sleep(0.8)
        relay.stall(1.2)
        with pytest.raises(ArmFault) as e:
            m.wait(15)
        assert e.value.code == "WDT", e.value
        st = link.state()
        assert st.state == "IDLE"
        assert st.pose != pytest.approx([0, -60, 30, 40, 0]), "it stopped short"
        assert arm.sim.state == "IDLE"
