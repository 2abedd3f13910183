"""The pose kept in EEPROM, on the real AVR build in simavr (see test_firmware.py).

Every save used to rewrite the same 13 bytes (its CRC cell most of all), wearing them out in
months of classroom use, and a save cut short by a reset left no pose at all (home next time,
which the arm is not in). Now the pose goes round robin into 60 records of 16 bytes below
0x3C0 (0x3C0-0x3FF hold the arm's name), each with a sequence number; the newest valid one is
the pose, so a torn save falls back to the one before it.
"""

from __future__ import annotations

import numpy as np
import pytest
import test_firmware as tf
from firmware_kit import crc16
from test_firmware import TOL_US, driver, expected_us
from test_firmware_names import name_record

board, firmware = tf.board, tf.firmware  # the fixtures of test_firmware.py

STRIDE, RECORDS, NAME_AT = 16, 60, 0x3C0


def records(image: bytes) -> dict[int, tuple[int, list[float]]]:
    """record index -> (sequence number, pose in degrees) of every record with a right CRC
    (CRC-16/CCITT-FALSE of its first 13 bytes, low byte first)."""
    out = {}
    for r in range(RECORDS):
        b = image[r * STRIDE : r * STRIDE + 15]
        if b[:1] == b"P" and crc16(b[:13]) == b[13] | b[14] << 8:
            seq = b[1] | b[2] << 8
            q = [int.from_bytes(b[3 + 2 * j : 5 + 2 * j], "little", signed=True) / 10
                 for j in range(5)]  # fmt: skip
            out[r] = (seq, q)
    return out


POSES = ([20, -10, 30, -20, 15], [-30, 5, 20, 10, -40], [10, -25, 45, -5, 30])


def test_saves_go_round_the_records_and_a_torn_save_falls_back(board, tmp_path):
    eeprom = tmp_path / "eeprom.bin"
    b = board("first", eeprom)  # a new board: it writes its name record at 0x3C0 as it boots
    with driver(b.pty) as link:
        name = link.arm_name
        for q in POSES:
            tf.done(link.enable(wait=False))
            tf.done(link.move(q, duration=0.3, wait=False))
            link.relax()  # saves the pose
            t = b.sim_time()
            b.wait_sim(t + 0.1)  # 14 bytes at 3.4 ms
    b.close()
    image = eeprom.read_bytes()
    assert len(image) == 1024
    recs = records(image)
    # one record per save, each in its own place, numbered in order: no cell written twice
    assert len(recs) == len(POSES), recs
    order = sorted(recs, key=lambda r: recs[r][0])
    assert [recs[r][1] for r in order] == [pytest.approx(q) for q in POSES]
    assert len(set(order)) == len(POSES)
    assert [recs[r][0] for r in order] == list(range(recs[order[0]][0], recs[order[0]][0] + 3))
    # CRC-16 records: a torn one passes once in 65 536, not once in 256 (as with the old CRC-8)
    assert all(image[r * STRIDE + 15] == 0xFF for r in order)
    # the saves never write into the name's 64 bytes: they hold exactly the record the board
    # wrote at its first boot (the name it reported), the rest still erased
    made = name_record(name)
    assert image[NAME_AT:] == made + b"\xff" * (1024 - NAME_AT - len(made)), image[NAME_AT:]
    assert set(image[len(POSES) * STRIDE : NAME_AT]) == {0xFF}

    # a reset in the middle of the last save: its CRC never written
    torn = bytearray(image)
    torn[order[-1] * STRIDE + 13] ^= 0xFF
    eeprom.write_bytes(bytes(torn))
    b2 = board("second", eeprom)
    with driver(b2.pty) as link:
        assert link.state().pose == pytest.approx(POSES[-2])  # the save before it
        m = tf.done(link.enable(wait=False))
        assert m.target == pytest.approx(POSES[-2])
    first = {}
    for p in b2.records()[0]:
        first.setdefault(p.ch, p)
    assert np.array([first[c].us for c in range(5)]) == pytest.approx(
        expected_us(POSES[-2]), abs=TOL_US)


def test_the_records_wrap_round_and_the_newest_still_wins(board, tmp_path):
    """An image whose newest record is the first one after a wrap (sequence numbers 65534,
    65535 at the end, 0 at the start): the arm resumes from sequence 0's pose, and saves next
    into the record after it."""
    def rec(seq, q):
        body = b"P" + seq.to_bytes(2, "little") + b"".join(
            round(v * 10).to_bytes(2, "little", signed=True) for v in q)
        return body + crc16(body).to_bytes(2, "little") + b"\xff"

    image = bytearray(b"\xff" * 1024)
    image[58 * STRIDE : 59 * STRIDE] = rec(65534, POSES[0])
    image[59 * STRIDE : 60 * STRIDE] = rec(65535, POSES[1])
    image[0:STRIDE] = rec(0, POSES[2])
    eeprom = tmp_path / "eeprom.bin"
    eeprom.write_bytes(bytes(image))
    b = board("wrap", eeprom)
    with driver(b.pty) as link:
        assert link.state().pose == pytest.approx(POSES[2])
        tf.done(link.enable(wait=False))
        tf.done(link.move([0, 0, 0, 0, 0], duration=0.3, wait=False))
        link.relax()
        t = b.sim_time()
        b.wait_sim(t + 0.1)
    b.close()
    recs = records(eeprom.read_bytes())
    assert recs[1] == (1, pytest.approx([0, 0, 0, 0, 0]))
    assert recs[0][0] == 0 and recs[59][0] == 65535  # the others untouched
