"""Link speed against the serial line's own capacity (the baseline), at 9600 and 115200 baud.

    .venv/bin/python bench/bench_link.py [--quick]

1. Round trip: PING -> reply, median over many, against the time its bytes take on the wire
   ((frame + reply) * 10 bits / baud).
2. Streaming: a producer calls ``link.stream(q)`` with a new target every millisecond (far more
   often than the line can carry); frames per second arriving at the simulated arm against the
   line's capacity for those frames (baud / 10 / frame length), and against min(that, 20/s):
   since protocol 2 the driver sends at most 20 S frames a second (what the arm's path check
   can take in), so at 9600 the goal is >= 90 % of 20/s, and at 115200 the cap itself.
3. Latency under a burst of slider events: from ``stream(q_i)`` to the arrival at the arm of
   the frame carrying q_i or a newer target; median, 95th percentile and max against one frame
   time, and the first against the second half of the burst (a backlog would make it grow).

The simulated arm paces bytes at the baud rate, so the line is emulated exactly: in-process
(``sim://?baud=N``) and on a pty (round trip); for streaming it runs in a process of its own on a
pty, so the arm's work does not share the driver's CPU, as with a real arm.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import statistics
import threading
import time
from dataclasses import dataclass

import jerimun
from jerimun import protocol as P
from jerimun.sim import Endpoint, SimArm, open_pty, serve_pty


@dataclass
class Arrival:
    t: float
    seq: int
    target: tuple[int, ...]


def q_for(i: int) -> list[float]:
    """A distinct, valid slider pose for event i: the base sweeps, the wrist steps every 1000;
    every joint off zero, so frames are as long as a real pose's (about 32 bytes)."""
    return [((i % 1000) - 500) / 10, 20.5, -30.5, 10 + (i // 1000) / 10, -45.5]


def wire_index(target: tuple[int, ...]) -> int:
    return (target[0] + 500) + 1000 * (target[3] - 100)


def round_trip(link, n: int) -> float:
    times = []
    for _ in range(n):
        t = time.perf_counter()
        link.ping()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def bench_round_trip(baud: int, n: int) -> None:
    frame = len(P.encode_command(10, "PING"))
    reply = len(P.encode_reply(10, True, "IDLE", 9, 0, 0, 0, 0, 0))
    wire = (frame + reply) * 10 / baud
    with jerimun.connect(f"sim://?baud={baud}", baud=baud) as link:
        link.enable()
        rtt = round_trip(link, n)
    print(
        f"  round trip sim://   {baud:6d} baud: median {rtt * 1e3:7.2f} ms; bytes on the wire "
        f"{wire * 1e3:6.2f} ms; ratio {rtt / wire:5.2f}"
    )
    sim = SimArm()
    ep = Endpoint(sim, baud=baud)
    master, slave, path = open_pty()
    stop = []
    th = threading.Thread(target=serve_pty, args=(ep, master), kwargs={"stop": lambda: bool(stop)})
    th.daemon = True
    th.start()
    try:
        with jerimun.connect(path, baud=baud) as link:
            link.enable()
            rtt = round_trip(link, n)
        print(
            f"  round trip pty      {baud:6d} baud: median {rtt * 1e3:7.2f} ms; bytes on the wire "
            f"{wire * 1e3:6.2f} ms; ratio {rtt / wire:5.2f}"
        )
    finally:
        stop.append(1)
        th.join(2)


def _arm_process(baud: int, conn) -> None:  # noqa: ANN001 - a multiprocessing pipe end
    """The simulated arm in its own process (its own CPU, as a real arm has), on a pty, paced
    at ``baud``; sends the pty's path, serves until told to stop, sends back what arrived."""
    sim = SimArm(time_scale=5)
    ep = Endpoint(sim, baud=baud)
    master, slave, path = open_pty()
    conn.send(path)
    serve_pty(ep, master, stop=conn.poll)
    conn.recv()
    conn.send([(e.t, e.verb, e.seq, e.target) for e in sim.executed])


def bench_stream(baud: int, seconds: float) -> tuple[float, float, float]:
    pause = 0.001 if baud <= 9600 else 0.0003  # always more targets than the line carries
    ctx = multiprocessing.get_context("fork")
    here, there = ctx.Pipe()
    proc = ctx.Process(target=_arm_process, args=(baud, there), daemon=True)
    proc.start()
    path = here.recv()
    with jerimun.connect(path, baud=baud) as link:
        link.enable()
        calls: list[tuple[float, int]] = []
        t_end = time.monotonic() + seconds
        i = 0
        while time.monotonic() < t_end:
            calls.append((time.monotonic(), i))
            link.stream(q_for(i))
            i += 1
            time.sleep(pause)
        time.sleep(0.3)
    here.send("stop")
    got = [Arrival(t, seq, target) for t, verb, seq, target in here.recv() if verb == "S"]
    proc.join(5)
    # throughput in the steady part (skip the first and last 10 %)
    k0, k1 = len(got) // 10, len(got) - len(got) // 10
    span = got[k1 - 1].t - got[k0].t
    fps = (k1 - 1 - k0) / span
    lens = [len(P.encode_command(e.seq, "S", *e.target)) for e in got[k0:k1]]
    capacity = baud / 10 / statistics.mean(lens)
    print(
        f"  stream              {baud:6d} baud: {fps:6.1f} frames/s of {statistics.mean(lens):.1f}"
        f" bytes; line capacity {capacity:6.1f}/s; ratio {fps / capacity:5.3f} (goal >= 0.90); "
        f"offered {len(calls) / seconds:.0f} targets/s"
    )
    # latency: call i -> first arrival whose target index >= i
    arrivals = [(e.t, wire_index(e.target)) for e in got]
    lat = []
    j = 0
    for t_call, idx in calls:
        while j < len(arrivals) and (arrivals[j][1] < idx or arrivals[j][0] < t_call):
            j += 1
        if j == len(arrivals):
            break
        lat.append(arrivals[j][0] - t_call)
    frame_time = statistics.mean(lens) * 10 / baud
    lat_sorted = sorted(lat)
    p95 = lat_sorted[int(0.95 * (len(lat) - 1))]
    half = len(lat) // 2
    first, second = statistics.median(lat[:half]), statistics.median(lat[half:])
    print(
        f"  latency             {baud:6d} baud: median {statistics.median(lat) * 1e3:6.1f} ms, "
        f"p95 {p95 * 1e3:6.1f}, max {max(lat) * 1e3:6.1f} ms; one frame {frame_time * 1e3:5.1f} ms;"
        f" max/frame {max(lat) / frame_time:4.2f}; 2nd half/1st half median {second / first:4.2f}"
    )
    return fps / capacity, statistics.median(lat), max(lat) / frame_time


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    args = ap.parse_args()
    n, seconds = (20, 1.0) if args.quick else (60, 3.0)
    print("Link (protocol 2) against the serial line's capacity, simulated arm")
    print(f"  (load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)")
    for baud in (9600, 115200):
        bench_round_trip(baud, n)
    for baud in (9600, 115200):
        runs = [bench_stream(baud, seconds) for _ in range(3)]
        ratio = statistics.median(r[0] for r in runs)
        worst = max(r[2] for r in runs)
        print(
            f"  => {baud} baud: streaming at {ratio:.3f} of the line's capacity (median of 3 runs;"
            f" goal >= 0.90), worst latency {worst:.2f} frame times"
        )


if __name__ == "__main__":
    main()
