// fake_platform.h: a jm::Platform for the host tests: a clock the test sets, captured output,
// servo widths, and an EEPROM image in memory. Every pulse width the slave ever sets is
// checked against the calibrated range of its joint: nothing invalid may reach a servo.
#pragma once
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "jm_config.h"
#include "jm_motion.h"
#include "jm_slave.h"

struct FakePlatform : jm::Platform {
  uint32_t now = 0;
  std::string out;
  uint16_t us[jm::kJoints] = {0, 0, 0, 0, 0};
  bool on[jm::kJoints] = {false, false, false, false, false};
  bool frozen = false;
  bool have_pose = false;
  int16_t pose[jm::kJoints] = {0, 0, 0, 0, 0};
  long sets = 0;

  uint32_t millis() override { return now; }
  void write(const char *s, size_t n) override { out.append(s, n); }
  bool servo_set(uint8_t j, uint16_t w) override {
    if (j >= jm::kJoints) abort();
    // the widest pulse the calibration allows for this joint, +-1 us of rounding
    uint16_t a = jm::joint_pulse_us(j, JM_CFG(jm::cfg::kLoTenths, j));
    uint16_t b = jm::joint_pulse_us(j, JM_CFG(jm::cfg::kHiTenths, j));
    uint16_t lo = a < b ? a : b, hi = a < b ? b : a;
    if (w + 1 < lo || w > hi + 1) {
      std::fprintf(stderr, "servo %d got %u us outside %u..%u\n", j, w, lo, hi);
      abort();
    }
    if (frozen) return false;
    us[j] = w;
    sets++;
    return true;
  }
  void servo_power(uint8_t j, bool o) override {
    if (j >= jm::kJoints) abort();
    on[j] = o;
  }
  void servo_freeze(bool f) override { frozen = f; }
  bool servo_frozen() override { return frozen; }
  bool load_pose(int16_t q[jm::kJoints]) override {
    if (have_pose) std::memcpy(q, pose, sizeof pose);
    return have_pose;
  }
  void save_pose(const int16_t q[jm::kJoints]) override {
    std::memcpy(pose, q, sizeof pose);
    have_pose = true;
  }
  std::string name;  // the arm's name "in EEPROM" (empty: a new board)
  bool load_name(char out[jm::kNameMax + 1]) override {
    if (name.empty() || name.size() > jm::kNameMax) return false;
    std::memcpy(out, name.c_str(), name.size() + 1);
    return true;
  }
  void save_name(const char *n) override {
    if (std::strlen(n) > jm::kNameMax) abort();  // the slave never saves a bad name
    if (!jm::name_ok(n, std::strlen(n))) abort();
    name = n;
  }
  uint16_t name_seed() override { return 0xbeef; }
};
