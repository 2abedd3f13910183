// fuzz_frames: feed frames to the slave's protocol code and print what it answers.
//
//   fuzz_frames replay < frames    one frame per input line (the '\n' ends it); prints, per
//                                  frame, every line the slave wrote joined by '|' ("" if
//                                  none). The slave is ENABLEd first; between frames the clock
//                                  runs 100 s in steps, so every motion has finished.
//   fuzz_frames random N SEED      N random lines of random bytes (including '!' and '\r'),
//                                  checking that every output line is a sealed frame of at
//                                  most 120 bytes; exits 0 when all held.
// Built with -fsanitize=address,undefined: an out-of-bounds access aborts the run.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "fake_platform.h"
#include "jm_protocol.h"
#include "jm_slave.h"

static void feed(jm::Slave &s, const std::string &bytes) {
  for (unsigned char c : bytes) s.on_byte(c);
}

static void settle(FakePlatform &p, jm::Slave &s) {
  // let every motion end (the stream follower moves at most 50 ms a tick)
  for (int k = 0; k < 40; k++) {
    p.now += 50;
    s.tick();
    if (s.state() == jm::S_IDLE || s.state() == jm::S_OFF || s.state() == jm::S_ESTOP) break;
  }
}

static void enable(FakePlatform &p, jm::Slave &s) {
  s.begin();
  feed(s, "#0 ENABLE*");
  char crc[8];
  std::snprintf(crc, sizeof crc, "%02X\n", jm::crc8("#0 ENABLE", 9));
  feed(s, crc);
  for (int k = 0; k < 30; k++) {
    p.now += 50;
    s.tick();
  }
  p.out.clear();
  feed(s, "#0 HELLO*");
  std::snprintf(crc, sizeof crc, "%02X\n", jm::crc8("#0 HELLO", 8));
  feed(s, crc);
  p.out.clear();
}

// Re-ENABLE without a reset (begin() is a power-up; the driver's state must survive a '!'):
// HELLO (forget the last seq), ENABLE, the soft start's second, HELLO.
static void reenable(FakePlatform &p, jm::Slave &s) {
  char crc[8];
  for (const char *body : {"#0 HELLO", "#0 ENABLE", "#0 HELLO"}) {
    feed(s, body);
    std::snprintf(crc, sizeof crc, "*%02X\n", jm::crc8(body, std::strlen(body)));
    feed(s, crc);
    if (std::strcmp(body, "#0 ENABLE") == 0)
      for (int k = 0; k < 30; k++) {
        p.now += 50;
        s.tick();
      }
  }
}

// What the arm reports must be what its servos do: the driver is frozen exactly in ESTOP, and
// every attached servo's width is the reported setpoint's (PING's pose), within rounding.
static bool truthful(FakePlatform &p, jm::Slave &s, const char **why) {
  bool estop = s.state() == jm::S_ESTOP;
  if (p.frozen != estop) {
    *why = p.frozen ? "the driver is frozen outside ESTOP" : "ESTOP but the driver is free";
    return false;
  }
  if (s.state() == jm::S_OFF) return true;
  for (uint8_t j = 0; j < jm::kJoints; j++) {
    if (!p.on[j]) continue;
    int want = jm::joint_pulse_us(j, s.motion().q(j));
    if (std::abs((int)p.us[j] - want) > 1) {
      *why = "a servo's width is not the reported pose";
      return false;
    }
  }
  return true;
}

static const char *hex2(uint8_t v) {
  static char b[3];
  std::snprintf(b, sizeof b, "%02X", v);
  return b;
}

static bool sealed(const std::string &line) {
  // "<body>*HH" with a correct CRC, at most 119 bytes before the '\n'
  if (line.size() < 4 || line.size() + 1 > jm::kMaxReply) return false;
  size_t star = line.size() - 3;
  if (line[star] != '*') return false;
  char want[3];
  std::snprintf(want, sizeof want, "%02X", jm::crc8(line.data(), star));
  return line.compare(star + 1, 2, want) == 0;
}

int main(int argc, char **argv) {
  if (argc >= 2 && std::strcmp(argv[1], "replay") == 0) {
    FakePlatform p;
    jm::Slave s(p);
    enable(p, s);
    std::string frame;
    int c;
    while ((c = std::getchar()) != EOF) {
      frame.push_back((char)c);
      if (c != '\n') continue;
      p.out.clear();
      feed(s, frame);
      std::string shown = p.out;  // what the frame itself was answered with
      p.out.clear();
      settle(p, s);               // (the watchdog may stop a long motion meanwhile)
      p.out.clear();
      for (char &ch : shown)
        if (ch == '\n') ch = '|';
      std::puts(shown.c_str());
      frame.clear();
    }
    return 0;
  }
  if (argc >= 4 && std::strcmp(argv[1], "random") == 0) {
    long n = std::atol(argv[2]);
    uint32_t x = (uint32_t)std::strtoul(argv[3], nullptr, 10) | 1u;
    auto rnd = [&x]() {  // xorshift32
      x ^= x << 13;
      x ^= x >> 17;
      x ^= x << 5;
      return x;
    };
    FakePlatform p;
    jm::Slave s(p);
    enable(p, s);
    static const char alphabet[] = "#$@*! -0123456789ABCDEFMSPINGHOELRXYZabcdef\r:<>=,/._";
    long lines = 0, estops = 0, recoveries = 0;
    for (long i = 0; i < n; i++) {
      std::string f;
      int len = (int)(rnd() % 56);
      int mode = (int)(rnd() % 4);
      for (int k = 0; k < len; k++) {
        char ch = mode == 0 ? (char)(rnd() & 0xFF) : alphabet[rnd() % (sizeof alphabet - 1)];
        if (ch == '!' && rnd() % 64) ch = '#';  // keep e-stops rare, so frames get through
        if (ch == '\n') ch = ' ';
        f.push_back(ch);
      }
      if (rnd() % 8 == 0) {  // a well-formed motion with arbitrary angles, in or out of range
        char body[48];
        int seq = (int)(rnd() % 100);
        int a[5];
        for (int &v : a) v = (int)(rnd() % 1500) - 750;
        int nb = rnd() % 2 ? std::snprintf(body, sizeof body, "#%d S %d %d %d %d %d", seq, a[0],
                                           a[1], a[2], a[3], a[4])
                           : std::snprintf(body, sizeof body, "#%d M %d %d %d %d %d %d", seq,
                                           a[0], a[1], a[2], a[3], a[4], (int)(rnd() % 3000));
        f.assign(body, (size_t)nb);
        len = 0;
        mode = 3;
      }
      if (mode == 3 && f.size() > 3) {  // give it a right CRC so the deeper checks are reached
        if (len) f.resize((size_t)len - 3);
        char crc[4];
        std::snprintf(crc, sizeof crc, "%02X", jm::crc8(f.data(), f.size()));
        f += '*';
        f += crc;
      }
      f.push_back('\n');
      feed(s, f);
      for (int k = (int)(rnd() % 8); k > 0; k--) {
        p.now += rnd() % 120;
        s.tick();
      }
      const char *why = nullptr;
      if (!truthful(p, s, &why)) {
        std::fprintf(stderr, "frame %ld (%s): %s\n", i, jm::state_name(s.state()), why);
        return 1;
      }
      if (rnd() % 16 == 0) {  // an e-stop in whatever state this is (OFF, IDLE, mid-move, ...)
        feed(s, "!");
        estops++;
        if (!truthful(p, s, &why)) {
          std::fprintf(stderr, "after '!' (%s): %s\n", jm::state_name(s.state()), why);
          return 1;
        }
      }
      if (rnd() % 64 == 0) feed(s, "#1 RELAX*" + std::string(hex2(jm::crc8("#1 RELAX", 8))) +
                                    "\n");  // to OFF, where a '!' may come next
      if (s.state() == jm::S_ESTOP || s.state() == jm::S_OFF) {
        if (s.state() == jm::S_OFF && rnd() % 2) {
          feed(s, "!");  // '!' in OFF, then ENABLE: the servos must follow again
          estops++;
        }
        reenable(p, s);
        if (s.state() != jm::S_IDLE || !truthful(p, s, &why)) {
          std::fprintf(stderr, "ENABLE did not recover (%s): %s\n", jm::state_name(s.state()),
                       why ? why : "not IDLE");
          return 1;
        }
        for (uint8_t j = 0; j < jm::kJoints; j++)
          if (!p.on[j]) {
            std::fprintf(stderr, "ENABLE left joint %d limp\n", j + 1);
            return 1;
          }
        recoveries++;
      }
      size_t at = 0;
      while (at < p.out.size()) {
        size_t nl = p.out.find('\n', at);
        if (nl == std::string::npos) {
          std::fprintf(stderr, "unterminated output: %s\n", p.out.c_str() + at);
          return 1;
        }
        std::string line = p.out.substr(at, nl - at);
        if (!sealed(line) || (line[0] != '$' && line[0] != '@')) {
          std::fprintf(stderr, "bad output line: %s\n", line.c_str());
          return 1;
        }
        lines++;
        if (getenv("FUZZ_SHOW")) std::printf("%s\n", line.c_str());
        at = nl + 1;
      }
      p.out.clear();
    }
    std::printf("random: %ld frames, %ld output lines, %ld servo writes, all sealed, "
                "%ld e-stops, %ld recoveries, every pose true\n", n, lines, p.sets, estops,
                recoveries);
    return 0;
  }
  std::fprintf(stderr, "usage: fuzz_frames replay < frames | fuzz_frames random N SEED\n");
  return 2;
}
