"""Protocol 1: CRC, golden frames (the table in docs/protocol.md), encode/parse and refusals."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jerimun import protocol as P
from jerimun.errors import FrameError, InvalidInput

DOC = Path(__file__).resolve().parents[1] / "docs" / "protocol.md"


def crc8_bitwise(data: bytes) -> int:
    """An independent CRC-8 (poly 0x07, init 0): bit by bit, no table."""
    crc = 0
    for byte in data:
        for i in range(7, -1, -1):
            bit = (byte >> i) & 1
            top = (crc >> 7) & 1
            crc = (crc << 1) & 0xFF
            if top ^ bit:
                crc ^= 0x07
    return crc


def test_crc8_check_value_and_agrees_with_a_bitwise_implementation():
    assert P.crc8(b"123456789") == 0xF4  # CRC-8/SMBUS catalogue check value
    assert P.crc8(b"") == 0
    for data in (b"#1 PING", b"$- ERR CRC want 30", bytes(range(256))):
        assert P.crc8(data) == crc8_bitwise(data)


def test_every_golden_frame_has_the_right_crc_and_length():
    frames = P.golden_frames()
    for name, frame in frames:
        assert frame.endswith(b"\n"), name
        body, crc = frame[:-1].rsplit(b"*", 1)
        assert int(crc, 16) == crc8_bitwise(body), name
        assert crc == crc.upper() and len(crc) == 2
        limit = P.MAX_FRAME if frame.startswith(b"#") else P.MAX_REPLY
        assert len(frame) <= limit, name


def test_golden_frames_cover_every_verb_every_error_code_and_every_event():
    frames = [f for _, f in P.golden_frames()]
    verbs = {P.parse_line(f).verb for f in frames if f.startswith(b"#")}
    assert verbs == set(P.VERBS)
    codes = {P.parse_line(f).err_code for f in frames if f.startswith(b"$")} - {""}
    assert codes == set(P.ERR_CODES)
    events = {P.parse_line(f).words[0] for f in frames if f.startswith(b"@")}
    assert events == {"DONE", "WDT", "ESTOP", "BOOT", "HALT", "RAIL"}


def test_the_doc_table_is_what_the_code_generates():
    text = DOC.read_text(encoding="utf-8")
    table = text.split("<!-- golden:begin -->")[1].split("<!-- golden:end -->")[0].strip()
    assert table == P.golden_table()
    # and every frame quoted anywhere in the doc has a correct CRC
    quoted = re.findall(r"([#$@][0-9A-Za-z\- :<>=,./_]+)\*([0-9A-F]{2})", text)
    assert len(quoted) > 30
    for body, crc in quoted:
        assert int(crc, 16) == crc8_bitwise(body.encode()), body


def test_the_doc_is_versioned_and_shows_the_frame_rate_sum():
    text = DOC.read_text(encoding="utf-8")
    assert "protocol 2" in text.splitlines()[0]
    assert "9600 / 10 = **960 bytes/s**" in text and "960 / 40 = 24 frames/s" in text
    assert P.frames_per_second(P.MAX_FRAME, 9600) >= 24


def test_the_widest_move_is_exactly_40_bytes():
    f = P.encode_command(99, "M", -999, -999, -999, -999, -999, 60000)
    assert len(f) == 40
    with pytest.raises(InvalidInput, match="allows 40"):
        P.encode_command(99, "M", -1350, -900, -900, -900, -900, 60000)


def test_worked_examples():
    f = P.parse_line(P.encode_command(7, "M", *P.joints_to_wire([10, -20.5, 30, 0, 90]), 1500))
    assert (f.kind, f.seq, f.verb, f.args) == ("#", 7, "M", (100, -205, 300, 0, 900, 1500))
    body = b"$4 ERR RANGE j2 1200>900"
    r = P.parse_line(body + b"*%02X" % crc8_bitwise(body))
    assert (r.seq, r.ok, r.err_code, r.err_text) == (4, False, "RANGE", "j2 1200>900")
    e = P.parse_line(P.encode_event("DONE", 12))
    assert (e.kind, e.seq, e.words) == ("@", None, ("DONE", "12"))
    assert P.parse_line(b"$- ERR LONG*A2\r\n").seq is None


@pytest.mark.parametrize(
    "line, code",
    [
        (b"#1 PING*00", "CRC"),
        (b"#1 PING", "SYNTAX no crc"),
        (b"#1 PING*G1", "SYNTAX"),
        (b"#" + b"1" * 45 + b"*00", "LONG"),
        (b"x1 PING", "SYNTAX"),
        (b"#100 PING", "SYNTAX"),  # seq 0..99
        (b"#1  PING", "SYNTAX"),  # two spaces
        (b"#1 JUMP", "VERB"),
        (b"#1 S 1 2 3 4", "SYNTAX"),  # four joints
        (b"#1 S 1 2 3 4 x", "SYNTAX"),
        (b"#1 S 1 2 3 4 +5", "SYNTAX"),
        (b"#1 S 1 2 3 4 5.0", "SYNTAX"),
        (b"#1 S 1 2 3 4 123456", "SYNTAX"),
        (b"#1 P\xc3\x8dNG", "SYNTAX"),
    ],
)
def test_bad_lines_get_the_right_code(line, code):
    if code in ("CRC", "LONG", "SYNTAX no crc"):
        code = code.split()[0]
    else:  # a right CRC, so the parser must find what else is wrong
        line = line + b"*%02X" % crc8_bitwise(line)
    with pytest.raises(P.ParseError) as exc:
        P.parse_line(line)
    assert exc.value.code == code
    assert isinstance(exc.value, FrameError)


def test_rounding_is_half_away_from_zero_and_refuses_nan():
    assert P.joints_to_wire([0.05, -0.05, 0.049, 12.34, -179.96]) == (1, -1, 0, 123, -1800)
    with pytest.raises(InvalidInput, match="finite"):
        P.joints_to_wire([0, 0, float("nan"), 0, 0])
    with pytest.raises(InvalidInput, match="expected 5"):
        P.joints_to_wire([0, 0, 0])


def test_encode_refuses_what_the_arm_would_refuse():
    with pytest.raises(InvalidInput, match="0..99"):
        P.encode_command(100, "PING")
    with pytest.raises(InvalidInput, match="takes 6"):
        P.encode_command(1, "M", 1, 2, 3)
    with pytest.raises(InvalidInput, match="integers"):
        P.encode_command(1, "S", 1, 2, 3, 4, 5.5)


@settings(max_examples=200, deadline=None)
@given(
    seq=st.integers(0, 99),
    joints=st.lists(st.integers(-999, 9999), min_size=5, max_size=5),
    ms=st.integers(0, 60000),
)
def test_move_frames_round_trip_and_fit(seq, joints, ms):
    frame = P.encode_command(seq, "M", *joints, ms)
    assert len(frame) <= P.MAX_FRAME
    f = P.parse_line(frame)
    assert (f.seq, f.verb, f.args) == (seq, "M", (*joints, ms))


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=60))
def test_random_bytes_never_parse_by_accident_or_crash(data):
    line = data.replace(b"\n", b"")
    try:
        f = P.parse_line(line)
    except P.ParseError as e:
        assert e.code in P.ERR_CODES
    else:  # only possible when the line is a well-formed frame with a right CRC
        assert line[-3:-2] == b"*" and int(line[-2:], 16) == crc8_bitwise(line[:-3])
        assert f.kind in "#$@"
