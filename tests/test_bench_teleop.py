"""bench/bench_teleop.py's instrument, smoke-tested: the master firmware in its harness turns a
pot's voltage (the harness drives the ADC) into an S frame on its UART. The benchmark itself
stays out of the suite (bench/README.md has its figures)."""

from __future__ import annotations

import select
import subprocess
import time

from firmware_kit import BUILD, ROOT, make_firmware, require
from test_firmware import FILES, TOOLS


def test_the_teleop_harness_turns_a_pot_into_an_s_frame(tmp_path):
    require(TOOLS, FILES, what="firmware toolchain", install="gcc-avr avr-libc arduino-core-avr "
            "libsimavr-dev libsimavrparts1 libelf-dev g++ make")
    make_firmware("master")
    harness = tmp_path / "teleop_master_sim"
    subprocess.run(["gcc", "-O2", "-std=gnu11", "-I/usr/include/simavr",
                    str(ROOT / "bench" / "teleop_master_sim.c"), "-o", str(harness),
                    "-lsimavrparts", "-lsimavr", "-lpthread", "-lutil", "-lm"], check=True)
    proc = subprocess.Popen([str(harness), str(BUILD / "jerimun_master.elf")],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL)
    try:
        assert select.select([proc.stdout], [], [], 20)[0], "the harness never started"
        assert proc.stdout.readline().decode().startswith("PTY /dev/")
        sent, applied = bytearray(), False
        end = time.monotonic() + 60  # generous: a loaded machine runs the simulation slowly
        def s_frame() -> bytes | None:
            return next((ln for ln in bytes(sent).split(b"\n")[:-1] if b" S " in ln), None)

        while s_frame() is None and time.monotonic() < end:
            if not applied and b"HELLO" in sent:  # the pots' power-up reference is taken
                time.sleep(0.2)
                proc.stdin.write(b"0 3500\n")  # the base pot, well past its dead band
                proc.stdin.flush()
                applied = True
            if not select.select([proc.stdout], [], [], 1)[0]:
                continue
            w = proc.stdout.readline().decode().split()
            if len(w) == 3 and w[0] == "T":
                sent.append(int(w[2], 16))
        line = s_frame()
        assert line is not None, f"no S frame after the pot moved: {bytes(sent)!r}"
        base = int(line.split()[2])  # tenths of a degree: -80 + 160 * 716 / 1023 = 32.0
        assert abs(base - 320) <= 3, line
    finally:
        proc.terminate()
        proc.wait(10)
