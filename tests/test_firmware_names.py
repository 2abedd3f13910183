# ruff: noqa: F811  (board, firmware: test_firmware's fixtures, used by name)
"""The arm's name in the real firmware, run in simavr (docs/protocol.md 3.1): HELLO ends with
it, NAME keeps it in EEPROM 0x3C0..0x3FF across a reset, a new board makes its own, the driver
refuses an arm with another name before anything moves, and the protocol 1 build has no name.

The harness, the board fixture and the raw frame helper are test_firmware.py's.
"""

from __future__ import annotations

import re
import warnings

import pytest
from firmware_kit import crc16, make_firmware
from test_firmware import Raw, board, driver, firmware, lines_in_time, words  # noqa: F401

import jerimun.protocol as P
from jerimun.errors import WrongArm
from jerimun.link import NoNameWarning

NAME_AT = 0x3C0


def name_record(name: str, *, damage: bool = False) -> bytes:
    """The EEPROM bytes the firmware keeps a name in: 'NM', length, name, CRC-16 of them."""
    body = b"NM" + bytes([len(name)]) + name.encode()
    return body + (crc16(body) ^ (0x5A if damage else 0)).to_bytes(2, "little")


def image_with(record: bytes) -> bytes:
    img = bytearray(b"\xff" * 1024)  # an erased EEPROM
    img[NAME_AT : NAME_AT + len(record)] = record
    return bytes(img)


def hello_name(b) -> str:
    raw = Raw(b.pty)
    try:
        return words(raw.hello())[-1]
    finally:
        raw.close()


def received_verbs(b) -> list[str]:
    """The verbs of the command frames the AVR received, from the harness's UART log."""
    _, uart = b.records()
    out = []
    for _, line in lines_in_time(uart, "R"):
        if line.startswith(b"#"):
            out.append(P.parse_line(line).verb)
    return out


def test_a_new_board_names_itself_once_and_keeps_that_name(board, tmp_path):
    eeprom = tmp_path / "eeprom.bin"
    b = board("new", eeprom)
    name = hello_name(b)
    assert re.fullmatch(r"jerimun-[0-9a-f]{4}", name), name
    b.close()
    img = eeprom.read_bytes()
    made = name_record(name)
    assert img[NAME_AT : NAME_AT + len(made)] == made  # the layout the docs give
    b2 = board("again", eeprom)
    assert hello_name(b2) == name  # made once, then kept


def test_a_name_written_in_eeprom_is_reported_and_a_damaged_one_replaced(board, tmp_path):
    good = tmp_path / "good.bin"
    good.write_bytes(image_with(name_record("arm-7")))
    assert hello_name(board("good", good)) == "arm-7"
    bad = tmp_path / "bad.bin"
    bad.write_bytes(image_with(name_record("arm-7", damage=True)))
    b = board("bad", bad)
    assert re.fullmatch(r"jerimun-[0-9a-f]{4}", hello_name(b))


def test_renaming_survives_a_reset_and_the_driver_refuses_another_arm(board, tmp_path):
    eeprom = tmp_path / "eeprom.bin"
    b = board("first", eeprom)
    with driver(b.pty) as link:
        assert link.info.protocol == 2 and link.arm_name.startswith("jerimun-")
        assert link.set_name("arm-3") == "arm-3"
        assert link.hello().name == "arm-3"
    b.close()
    assert eeprom.read_bytes()[NAME_AT : NAME_AT + 10] == name_record("arm-3")

    b2 = board("after-reset", eeprom)  # the same EEPROM: a power cycle
    with pytest.raises(WrongArm, match="'arm-3' answered") as e:
        driver(b2.pty, name="arm-5")
    assert e.value.answered == "arm-3"
    assert set(received_verbs(b2)) == {"HELLO"}  # nothing else reached the arm ...
    t = b2.sim_time()
    b2.wait_sim(t + 0.3)
    assert b2.records()[0] == [], "a servo was driven"  # ... and nothing moved
    with driver(b2.pty, name="arm-3") as link:  # the right name: it moves
        assert link.arm_name == "arm-3"
        link.enable(wait=False).wait(60)
        link.move([10, 0, 0, 0, 0], 0.3, wait=False).wait(60)
    assert b2.records()[0] != []


def test_name_is_refused_while_moving_and_kept_as_it_was(board, tmp_path):
    eeprom = tmp_path / "eeprom.bin"
    eeprom.write_bytes(image_with(name_record("arm-2")))
    b = board("moving", eeprom)
    raw = Raw(b.pty)
    try:
        raw.enable(timeout=30)
        assert words(raw.cmd("M", 300, 0, 0, 0, 0, 3000))[0] == "OK"
        r = raw.reply(P.encode_command(50, "NAME", "arm-9"))
        assert words(r) == ("ERR", "BUSY", "MOVING")
        raw.cmd("STOP")
        assert words(raw.reply(P.encode_command(51, "NAME", "arm-9"))) == ("OK", "arm-9")
        assert words(raw.cmd("HELLO"))[-1] == "arm-9"
    finally:
        raw.close()


@pytest.fixture(scope="module")
def old_firmware(firmware):
    """The slave built as protocol 1 (no name, no NAME), in its own build folder."""
    make_firmware("slave", "BUILD=build/proto1", "EXTRA_DEFS=-DJM_PROTOCOL=1")
    return "proto1/jerimun_slave.elf"


def test_the_protocol_1_build_has_no_name_and_the_driver_says_so(board, old_firmware, tmp_path):
    b = board("old", tmp_path / "old.bin", elf=old_firmware)
    raw = Raw(b.pty)
    try:
        w = words(raw.hello())
        assert w[:3] == ("OK", "JERIMUN", "1") and len(w) == 5 + 5  # no name after the limits
        assert words(raw.cmd("NAME", "arm-3")) == ("ERR", "VERB", "NAME")
    finally:
        raw.close()
    with pytest.warns(NoNameWarning, match="has no name"):
        link = driver(b.pty)
    with link:
        assert link.info.protocol == 1 and link.arm_name is None
    with pytest.raises(WrongArm, match="has no name"):
        driver(b.pty, name="arm-3")
    b.close()
    assert (tmp_path / "old.bin").read_bytes()[NAME_AT : NAME_AT + 2] != b"NM"  # never wrote one
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # and the protocol 2 build gives no warning
        b2 = board("new", tmp_path / "new.bin")
        driver(b2.pty).close()
