"""Issue 26's minor list, on the real AVR build in simavr (and the motion code on the host).

* The repeat memory used to last for ever: an old sequence number resent later was answered
  from memory (``OK IDLE`` while the arm was in ESTOP). Now the next valid frame forgets it.
* simavr wrote the EEPROM at once, hiding that NAME blocks ~80 ms; the harness now holds EEPE
  for 3.3 ms a byte, as the chip does, and the bound is stated as measured (docs/protocol.md
  3.1: up to 83 ms, the one frame past 60 ms, never while anything moves).
* An eased move had no cap on its time step: a stalled loop became a jump of the servos.
* 19 of 20 fresh simulated boards named themselves alike: the seed had no noise to take (the
  timers count the same after every reset). The harness feeds the ADC noise now, the firmware
  takes the low bits of 336 conversions, and 50 simulated boots give 50 names.
* No hardware watchdog: a stuck main loop kept the last pulses going for ever. Now a loop stuck
  for 250 ms resets the board: no pulse after it, the arm back OFF (@BOOT).
"""

from __future__ import annotations

import re
import subprocess
from concurrent.futures import ThreadPoolExecutor

import pytest
import test_firmware as tf
from firmware_kit import BUILD, make_firmware
from test_firmware import F_CPU, Raw, lines_in_time, words

from jerimun.protocol import encode_command

board, firmware = tf.board, tf.firmware  # the fixtures of test_firmware.py
NAME_AT = 0x3C0


def test_the_repeat_memory_is_forgotten_at_the_next_valid_frame(board):
    b = board()
    raw = Raw(b.pty)
    try:
        raw.enable(timeout=20)
        ping = encode_command(20, "PING")
        assert words(raw.reply(ping))[1] == "IDLE"
        raw.send(b"!")
        raw.wait_event(b"ESTOP", ping_every=None)
        # a valid frame with another number (refused: not remembered either) ...
        assert words(raw.reply(encode_command(21, "M", 0, 0, 0, 0, 0, 500)))[1] == "DISABLED"
        # ... so the old PING resent is run again, not answered "OK IDLE" from memory
        assert words(raw.reply(ping))[1] == "ESTOP"
    finally:
        raw.close()


def busy_ms(b, t0: float) -> list[float]:
    """The D13 busy pulses (ms) that started after ``t0``: a line's handling each."""
    out = []
    for line in b.log.read_text().splitlines():
        w = line.split()
        if len(w) == 3 and w[0] == "6" and int(w[1]) / F_CPU >= t0:
            out.append(int(w[2]) / F_CPU * 1000)
    return out


def test_name_blocks_for_its_eeprom_write_as_on_the_chip_and_within_its_bound(board, tmp_path):
    b = board("name", tmp_path / "ee.bin")
    raw = Raw(b.pty)
    try:
        raw.hello()
        t0 = b.sim_time()
        new = "abcdefghij0123456789"  # 20 characters: the longest record, 25 bytes
        assert words(raw.cmd("NAME", new)) == ("OK", new)
        widths = busy_ms(b, t0)
        assert words(raw.cmd("HELLO"))[-1] == new
    finally:
        raw.close()
    longest = max(widths)
    # 22 changed bytes (the length, the 20 characters, the CRC; 'NM' is as it was) x 3.3 ms
    assert 60 <= longest <= 83, widths


def test_a_stalled_loop_never_makes_an_eased_move_jump(firmware):
    make_firmware("host")
    out = subprocess.run([str(BUILD / "host/motion_steps"), "400"], capture_output=True,
                         text=True, check=True, timeout=60).stdout.split()
    normal, stall, end = float(out[1]), float(out[3]), float(out[5])
    # 60 deg in 1 s peaks at 90 deg/s: 50 ms of it is at most 45 tenths; a 400 ms stall used
    # to move the setpoint ~340 tenths at once
    assert stall <= 45.5 and normal <= 18.5 and end == 600.0, out


def boot_name(tmp, k: int) -> str:
    """Power up a new board (erased EEPROM, noise seed k) and read the name it made."""
    ee = tmp / f"ee{k}.bin"
    subprocess.run([str(BUILD / "jerimun_sim"), "-t", "0.2", "-n", str(k), "-e", str(ee), "-p",
                    str(tmp / f"p{k}.log"), str(BUILD / "jerimun_slave.elf")],
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=120, check=True)
    img = ee.read_bytes()
    n = img[NAME_AT + 2]
    assert img[NAME_AT : NAME_AT + 2] == b"NM" and n == 12, img[NAME_AT : NAME_AT + 20]
    return img[NAME_AT + 3 : NAME_AT + 3 + n].decode()


def test_fifty_new_boards_name_themselves_fifty_ways(firmware, tmp_path):
    with ThreadPoolExecutor(max_workers=5) as pool:  # 50 boots, 5 at a time
        names = list(pool.map(lambda k: boot_name(tmp_path, k), range(1, 51)))
    assert all(re.fullmatch(r"jerimun-[0-9a-f]{4}", n) for n in names), names
    assert len(set(names)) == 50, sorted(names)


@pytest.fixture(scope="module")
def hang_firmware(firmware):
    """A test build whose NAME 'hang' sticks the main loop (JM_TEST_HANG), in its own folder."""
    make_firmware("slave", "BUILD=build/hang", "EXTRA_DEFS=-DJM_TEST_HANG")
    return "hang/jerimun_slave.elf"


def test_a_stuck_loop_resets_the_board_and_every_servo_goes_limp(board, hang_firmware):
    b = board(elf=hang_firmware)
    raw = Raw(b.pty)
    try:
        raw.enable(timeout=20)
        raw.send(encode_command(30, "NAME", "hang"))
        raw.wait_event(b"BOOT", timeout=20, ping_every=None)
        t = b.sim_time()
        b.wait_sim(t + 0.5)
        assert words(raw.cmd("PING"))[1] == "OFF"
        _, uart = b.records()
    finally:
        raw.close()
    (t_hang,) = [t for t, line in lines_in_time(uart, "R") if line.startswith(b"#30 NAME")]
    pulses = b.records()[0]
    assert [p for p in pulses if p.t < t_hang], "the servos were driven before"
    after = [p.t - t_hang for p in pulses if p.t > t_hang]
    # 250 ms (256 in simavr, from the frame's last byte: the watchdog was fed as it was read),
    # then no pulse ever again; a pulse starting up to then is the last
    assert not after or max(after) < 0.30, max(after)
    boot = [t for t, line in lines_in_time(uart, "T") if line.startswith(b"@BOOT") and t > t_hang]
    assert boot and 0.2 < boot[0] - t_hang < 0.5, boot
