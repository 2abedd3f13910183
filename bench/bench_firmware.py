"""Firmware in the loop: command round trip and stream rate of the real AVR build in simavr.

    .venv/bin/python bench/bench_firmware.py            # about a minute

Builds the slave for 115200 and for 9600 baud (``make -C firmware BAUD=...``), runs each in the
simavr harness paced to the wall clock (``-r``), and measures over its pty:

* the round trip of PING (11 bytes out, 26 back) and STOP (11 out, 9 back), wall clock, median;
* the same exchange in SIMULATED time from the harness's UART log: last byte in -> first byte out
  (the firmware's own latency) and last byte in -> last byte out;
* S frames streamed at paced rates up to the link's capacity (baud / 10 / frame bytes): how
  many the firmware takes in whole (a frame hit by a lost byte is answered ``$- ERR CRC``).

Named baselines, timed in the same run: the bytes' time on the wire at that baud (what no
implementation can beat) and the Python simulated arm over ``sim://?baud=N`` (jerimun.sim, the
twin the driver is tested against).

Honesty about the pty: the Linux pty between pyserial and simavr has no baud rate, but simavr's
UART model clocks every byte in and out at the rate the firmware programmed (UBRR), so the wire
time is paid inside the simulation; the pty itself adds its own scheduling latency (uart_pty
polls every 0.5 ms), which the simulated-time figures leave out. The HC-05's own latency (about
100 ms in reports) is not modelled at all.
"""

from __future__ import annotations

import os
import select
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FIRMWARE = ROOT / "firmware"
sys.path.insert(0, str(ROOT))

from jerimun import protocol as P  # noqa: E402

F_CPU = 16_000_000
N_RT = 40


def build(baud: int) -> Path:
    out = FIRMWARE / "build" / f"bench{baud}"
    r = subprocess.run(
        ["make", "-C", str(FIRMWARE), f"BUILD=build/bench{baud}", f"BAUD={baud}",
         f"PYTHON={sys.executable}", "slave", "sim"],
        capture_output=True, text=True,
    )
    if r.returncode:
        sys.exit(f"build failed:\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}")
    return out


class Board:
    def __init__(self, build_dir: Path, log: Path) -> None:
        self.log = log
        self.proc = subprocess.Popen(
            [str(build_dir / "jerimun_sim"), "-r", "-p", str(log), "-t", "300",
             str(build_dir / "jerimun_slave.elf")],
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
        )
        select.select([self.proc.stdout], [], [], 10)
        self.pty = self.proc.stdout.readline().decode().split()[1]

    def uart(self) -> list[tuple[str, float, int]]:
        out = []
        for line in self.log.read_text().splitlines():
            w = line.split()
            if len(w) == 3 and w[0] in ("R", "T"):
                out.append((w[0], int(w[1]) / F_CPU, int(w[2], 16)))
        return out

    def close(self) -> None:
        self.proc.send_signal(signal.SIGTERM)
        self.proc.wait(10)


def exchange(port, frame: bytes) -> float:
    t = time.perf_counter()
    port.write(frame)
    buf = b""
    while not buf.endswith(b"\n"):
        buf += port.read(1)
        if time.perf_counter() - t > 5:
            raise RuntimeError(f"no reply to {frame!r}")
    return time.perf_counter() - t


def sim_latency(uart, request_verb: bytes) -> tuple[list[float], list[float]]:
    """From the UART log: per request line with this verb, (last byte in -> first byte out,
    last byte in -> last byte out of the reply), simulated seconds."""
    first, full = [], []
    rx_end = None
    cur = b""
    out_start = None
    for kind, t, byte in uart:
        if kind == "R":
            cur += bytes([byte])
            if byte == 0x0A:
                rx_end = t if b" " + request_verb + b"*" in cur else None
                cur = b""
        elif rx_end is not None:
            if out_start is None:
                out_start = t
            if byte == 0x0A:
                first.append(out_start - rx_end)
                full.append(t - rx_end)
                rx_end = out_start = None
    return first, full


def measure(baud: int) -> dict:
    import serial

    bdir = build(baud)
    res: dict = {"baud": baud}
    with tempfile.TemporaryDirectory() as tmp:
        board = Board(bdir, Path(tmp) / "log.txt")
        try:
            port = serial.Serial(board.pty, baud, timeout=0.01)
            for _ in range(20):  # pyserial flushed its input on open: probe with HELLO
                port.write(P.encode_command(0, "HELLO"))
                time.sleep(0.3)
                if b"JERIMUN" in port.read(4096):
                    break
            port.read(4096)
            for verb in ("PING", "STOP"):
                walls = [exchange(port, P.encode_command(i % 100, verb)) for i in range(N_RT)]
                res[verb] = statistics.median(walls)
            # ENABLE, then stream S frames at paced rates: which rate does it take in whole?
            port.write(P.encode_command(1, "ENABLE"))
            got = b""
            end = time.monotonic() + 30
            while b"@DONE 1*" not in got and time.monotonic() < end:  # the soft start is over
                got += port.read(4096)
                port.write(P.encode_command(0, "PING"))
                time.sleep(0.2)
            time.sleep(0.2)
            port.read(65536)
            seq = 2
            res["rates"] = []
            cap = P.frames_per_second(len(P.encode_command(10, "S", 100, 0, 0, 0, 0)), baud)
            for rate in (25, 50, 100, 200, 300, 400, 500, cap):
                if rate > cap:
                    continue
                n = int(min(rate * 1.0, 400))
                t0 = time.perf_counter()
                for k in range(n):
                    port.write(P.encode_command(seq, "S", (k % 40) * 5, 0, 0, 0, 0))
                    seq = (seq + 1) % 100
                    delay = t0 + (k + 1) / rate - time.perf_counter()
                    if delay > 0:
                        time.sleep(delay)
                time.sleep(0.5)
                answers = port.read(65536)
                lost = answers.count(b"$- ERR")  # CRC, no crc, LONG: bytes were lost
                other = answers.count(b"$") - lost  # e.g. BUSY
                res["rates"].append((rate, n, lost, other))
            port.close()
            uart = board.uart()
        finally:
            board.close()
    for verb in ("PING", "STOP"):
        f, full = sim_latency(uart, verb.encode())
        res[verb + "_sim_first"] = statistics.median(f)
        res[verb + "_sim_full"] = statistics.median(full)
    res["stream_bytes"] = len(P.encode_command(10, "S", 100, 0, 0, 0, 0))
    return res


def sim_arm_rt(baud: int) -> dict:
    import jerimun

    out = {}
    with jerimun.connect(f"sim://?baud={baud}", baud=baud) as link:
        port = link.port
        for verb in ("PING", "STOP"):
            ts = []
            for _ in range(N_RT):
                t = time.perf_counter()
                link._request(verb)
                ts.append(time.perf_counter() - t)
            out[verb] = statistics.median(ts)
        del port
    return out


def main() -> None:
    print(f"load average {os.getloadavg()[0]:.1f}; {N_RT} exchanges each, medians\n")
    rows = []
    for baud in (115200, 9600):
        fw = measure(baud)
        sim = sim_arm_rt(baud)
        for verb, nin, nout in (("PING", 11, 26), ("STOP", 11, 9)):
            wire = (nin + nout) * 10 / baud
            rows.append((baud, verb, fw[verb], fw[verb + "_sim_first"], fw[verb + "_sim_full"],
                         wire, sim[verb]))
        cap = P.frames_per_second(fw["stream_bytes"], baud)
        print(f"{baud} baud, S frames of {fw['stream_bytes']} bytes, link capacity "
              f"{cap:.0f} frames/s (baseline):")
        for rate, n, lost, other in fw["rates"]:
            print(f"  sent {rate:6.1f} frames/s ({rate / cap:4.2f} of capacity): {n} frames, "
                  f"{lost} damaged (bytes lost while the arm was busy), {other} other replies")
    print()
    print("| baud | command | round trip, wall (pty) | firmware latency, sim (in->first out) "
          "| in->last out, sim | wire time (baseline) | ratio to wire | jerimun.sim over "
          "sim:// (baseline) | ratio |")
    print("|---|---|---|---|---|---|---|---|---|")
    for baud, verb, wall, first, full, wire, sim in rows:
        print(f"| {baud} | {verb} | {wall * 1e3:.2f} ms | {first * 1e3:.3f} ms | "
              f"{full * 1e3:.2f} ms | {wire * 1e3:.2f} ms | {wall / wire:.2f} | "
              f"{sim * 1e3:.2f} ms | {wall / sim:.2f} |")


if __name__ == "__main__":
    main()
