"""The simulated arm's motion against the firmware's own code, millisecond by millisecond.

The firmware's slave state machine (``firmware/libraries/JerimunCore``: ``jm::Slave`` and
``jm::Motion``) is compiled for the PC with g++ behind a fake board whose clock advances 1 ms a
step, and given the same frames at the same times as :class:`jerimun.sim.SimArm`. The setpoint
of every joint must agree at every millisecond: streaming (all joints along the checked line,
speed and acceleration limits, speed carried into a new target), the watchdog's slowing to a
hold, the soft start from the pose kept in EEPROM. The firmware steps its motion 1 ms at a time,
the sim has it in closed form: they agree to a fraction of a tenth of a degree, while the old
rules (each joint on its own at full speed; a dead stop) were off by tens of degrees.

Without g++/make this module skips locally and FAILS in CI (env CI set).
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
from firmware_kit import FIRMWARE, make_firmware, require

from jerimun import protocol as P
from jerimun.sim import JointLimit, SimArm, limits_from_calibration

LIB = FIRMWARE / "libraries" / "JerimunCore" / "src"

DRIVER = r"""
// Replays "<ms> <frame>" lines (a frame of '-' means none) against jm::Slave on a fake board,
// 1 ms a step up to the last <ms>; prints "<ms> <state> q1..q5" every step and "! <line>" for
// every line the slave writes.
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "fake_platform.h"

int main(int argc, char **argv) {
  FakePlatform p;
  if (argc == 6) {  // a pose kept in EEPROM
    p.have_pose = true;
    for (int j = 0; j < 5; j++) p.pose[j] = (int16_t)atoi(argv[1 + j]);
  }
  jm::Slave s(p);
  std::vector<std::pair<unsigned, std::string>> in;
  char buf[256];
  unsigned last = 0;
  while (std::fgets(buf, sizeof buf, stdin)) {
    unsigned ms = 0;
    char frame[200] = "";
    if (std::sscanf(buf, "%u %199[^\n]", &ms, frame) < 1) continue;
    in.push_back({ms, frame});
    if (ms > last) last = ms;
  }
  s.begin();
  size_t k = 0;
  for (unsigned ms = 0; ms <= last; ms++) {
    p.now = ms;
    for (; k < in.size() && in[k].first == ms; k++) {
      if (in[k].second == "-") continue;
      for (char c : in[k].second) s.on_byte((uint8_t)c);
      s.on_byte('\n');
    }
    s.tick();
    std::printf("%u %s", ms, jm::state_name(s.state()));
    for (int j = 0; j < 5; j++) std::printf(" %.5f", s.motion().q(j));
    std::printf("\n");
    size_t a = 0, b;
    while ((b = p.out.find('\n', a)) != std::string::npos) {
      std::printf("! %s\n", p.out.substr(a, b - a).c_str());
      a = b + 1;
    }
    p.out.erase(0, a);
  }
  return 0;
}
"""


@pytest.fixture(scope="module")
def replay(tmp_path_factory) -> Path:
    require(("make", "g++"), what="these tests' tools", install="g++ make")
    make_firmware("config", timeout=120)
    d = tmp_path_factory.mktemp("replay")
    (d / "replay.cpp").write_text(DRIVER)
    srcs = [str(p) for p in sorted(LIB.glob("*.cpp")) if p.name != "jm_platform_avr.cpp"]
    exe = d / "replay"
    r = subprocess.run(
        ["g++", "-std=c++17", "-O1", "-DJM_HOST=1", f"-I{LIB}", f"-I{FIRMWARE / 'host'}",
         str(d / "replay.cpp"), *srcs, "-o", str(exe), "-lm"],
        capture_output=True, text=True, timeout=300,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    return exe


def header_limits() -> tuple[JointLimit, ...]:
    """The joint limits the firmware is built with: the generated jm_config.h's tables."""
    text = (LIB / "jm_config.h").read_text()

    def table(name: str) -> list[int]:
        m = re.search(rf"{name}\[\] JM_PROGMEM = \{{([^}}]*)\}};", text)
        assert m, f"{name} not in jm_config.h"
        return [int(v) for v in m.group(1).split(",")]

    lo, hi, vmax = table("kLoTenths"), table("kHiTenths"), table("kVmaxWholeDps")
    return tuple(JointLimit(a, b, float(v)) for a, b, v in zip(lo, hi, vmax, strict=True))


def test_the_sim_and_the_firmware_here_share_one_calibration(replay):
    """The simulated arm below gets the limits the replayed firmware was compiled with; they
    are the kit's default calibration's (a stale header would make every comparison moot)."""
    assert header_limits() == limits_from_calibration(), (
        "firmware/libraries/JerimunCore/src/jm_config.h is not the default calibration's: "
        "make -C firmware config")


def run_both(exe: Path, script: list[tuple[int, bytes]], end_ms: int, stored=None, **kw):
    """(firmware, sim): each an (N, 5) array of the setpoint at every ms, the states and the
    lines written."""
    rows = [(ms, f.rstrip(b"\n").decode()) for ms, f in script] + [(end_ms, "-")]
    text = "".join(f"{ms} {f}\n" for ms, f in rows)
    args = [str(v) for v in stored] if stored else []
    out = subprocess.run([str(exe), *args], input=text, capture_output=True, text=True,
                         timeout=120, check=True).stdout
    fq, fs, fl = [], [], []
    for line in out.splitlines():
        if line.startswith("! "):
            fl.append(line[2:])
        else:
            w = line.split()
            fs.append(w[1])
            fq.append([float(v) for v in w[2:]])
    # the host platform's name seed is 0xbeef (firmware/host/fake_platform.h): a new board
    sim = SimArm(validate=False, stored_pose=tuple(stored) if stored else None,
                 name="jerimun-beef", limits=header_limits(), **kw)
    sim.receive(b"", now=0.0)
    todo = {}
    for ms, f in script:
        todo.setdefault(ms, []).append(f)
    sq, ss, sl = [], [], []
    for ms in range(end_ms + 1):
        t = ms / 1000
        out_b = b"".join(sim.receive(f, now=t) for f in todo.get(ms, []))
        out_b += sim.tick(now=t)
        sl += [x.decode() for x in out_b.splitlines()]
        ss.append(sim.state)
        sq.append(sim.pose(now=t))
    return (np.array(fq), fs, fl), (np.array(sq), ss, sl)


def c(seq, verb, *args):
    return P.encode_command(seq, verb, *args)


def test_a_stream_follows_the_firmware_ms_by_ms_then_the_watchdog_brakes_alike(replay):
    script = [(0, c(1, "HELLO")), (0, c(2, "ENABLE"))]
    script += [(t, c(3 + i, "PING")) for i, t in enumerate((300, 600, 900))]
    script += [
        (1010, c(10, "S", 600, -300, 200, 100, 0)),  # from rest
        (1200, c(11, "S", 800, -300, 200, 100, 50)),  # a new target while at speed
        (1300, c(12, "S", 750, -250, 150, 100, 50)),  # a short hop, too fast to stop on
        (1500, c(13, "S", -400, 100, 300, -200, 0)),  # turn back
        (1700, c(14, "PING")),
        (1800, c(15, "M", 0, -500, 300, 200, 0, 1500)),  # an eased move, then silence
    ]
    (fq, fs, fl), (sq, ss, sl) = run_both(replay, script, 3200)
    err = np.abs(fq - sq).max(axis=1)
    # within half a degree (the firmware steps its float32 profile 1 ms at a time)
    assert err.max() < 5.0, (int(err.argmax()), fq[err.argmax()], sq[err.argmax()])
    assert err[:1000].max() < 1e-6  # the soft start: nothing moves, in both
    assert fs[2310] == ss[2310] == "IDLE" and "@WDT" in "".join(fl)  # the watchdog fired
    fired = next(i for i in range(1800, 3200) if fs[i] == "IDLE")
    assert abs(fired - next(i for i in range(1800, 3200) if ss[i] == "IDLE")) <= 1
    # it slowed to a hold short of the target, the same way in both
    v_f, v_s = np.diff(fq[fired:], axis=0), np.diff(sq[fired:], axis=0)
    assert np.abs(v_f[0]).max() > 0.3 and np.abs(v_s[0]).max() > 0.3  # not a dead stop
    assert np.abs(v_f[300:]).max() == 0 and np.abs(v_s[300:]).max() == 0  # held within 0.3 s
    assert [x for x in fl if x.startswith(("@DONE", "@WDT"))] == [
        x for x in sl if x.startswith(("@DONE", "@WDT"))
    ]


def test_the_soft_start_and_its_rules_match_the_firmware(replay):
    stored = (200, -100, 300, -200, 150)
    script = [
        (0, c(1, "HELLO")), (0, c(2, "ENABLE")),
        (300, c(3, "M", 0, 0, 0, 0, 0, 0)),  # BUSY MOVING
        (400, c(4, "STOP")),  # stays MOVING, no @DONE
        (1100, c(5, "PING")),
        (1200, c(6, "RELAX")),
        (1300, c(7, "ENABLE")),  # the pose kept at RELAX
        (1550, b"!"), (1600, c(8, "ENABLE")),  # paused, then resumed
        (2400, c(9, "PING")),
    ]
    (fq, fs, fl), (sq, ss, sl) = run_both(replay, script, 2500, stored=stored)
    assert np.abs(fq - sq).max() < 1e-6 and np.allclose(fq[1000], stored)
    assert fs == ss
    assert [x for x in fl if not x.startswith("@BOOT")] == sl
