// jm_motion: the setpoint of the five joints and how it moves, in tenths of a degree.
//
// Every motion runs along a straight line in joint space, from the setpoint where it starts to
// its target: the line the validator checked (jm_validate path_ok). Progress along it is one
// number s in [0, 1], so all joints start and arrive together, whatever the motion:
//   EASE    a move ("M", "HOME"): s = 3u^2 - 2u^3, u = t/T (docs/protocol.md); T is stretched
//           so that no joint's peak speed (1.5 x its average) exceeds its vmax.
//   FOLLOW  streaming ("S"): s runs toward 1 at no more than full speed (the slowest joint at
//           its vmax) with an acceleration limit (full speed reached in kAccelTimeS), braking in
//           time to stop on the target. A new target starts a new line from the current
//           setpoint at the current speed, so a slider jump never becomes a servo position
//           jump (the velocity does turn in one step where the direction changes: see
//           docs/protocol.md, "Known limit").
//   BRAKE   the watchdog's hold: the speed along the current line falls to 0 at the same
//           acceleration limit; the setpoint never leaves the checked line, never passes the
//           target.
//   HOLD    standing still.
//
//   jm::Motion m; m.reset(q);                   // setpoint q, HOLD
//   uint32_t T = m.ease_duration(target, 1500, 1.0f);
//   m.start_ease(target, T, now_ms);
//   while (!m.update(now_ms)) ...               // true once, when the target is reached
#pragma once
#include <stdint.h>

#include "jm_protocol.h"

namespace jm {

class Motion {
 public:
  enum Mode : uint8_t { HOLD, EASE, FOLLOW, BRAKE };
  static constexpr float kAccelTimeS = 0.25f;  // from rest to full speed, streaming and braking
  static const uint32_t kMaxStepMs = 50;       // the longest time step of one update

  void reset(const int16_t q[kJoints]);
  // T in ms: max(ms, ceil(1000 * 1.5 * |target - q| / (10 * vmax * speed_scale))) over joints.
  uint32_t ease_duration(const int16_t target[kJoints], uint32_t ms, float speed_scale) const;
  void start_ease(const int16_t target[kJoints], uint32_t T_ms, uint32_t now_ms);
  void follow(const int16_t target[kJoints], uint32_t now_ms);
  void brake(uint32_t now_ms);
  void hold();
  // Advance to now_ms. Returns true on the call where an EASE or FOLLOW reaches its target
  // (the mode is then HOLD), or a BRAKE comes to rest.
  bool update(uint32_t now_ms);

  // The progress s the setpoint may reach on this line: the stretch the path check has proven
  // so far (jm_validate PathCheck). An EASE waits at the edge (its clock paused) and a FOLLOW
  // or BRAKE stops there until the check proves more; a new line or reset() lifts it to 1.
  void set_limit(float s) { limit_ = s; }
  float limit() const { return limit_; }
  float s() const { return s_; }

  Mode mode() const { return mode_; }
  float q(uint8_t j) const { return q_[j]; }
  const float *qs() const { return q_; }
  void set_q(uint8_t j, float v) { q_[j] = v; }
  // Joint j's speed along the line now, tenths of a degree per second.
  float v(uint8_t j) const { return ((float)q1_[j] - q0_[j]) * sdot_; }
  // The setpoint rounded to whole tenths, half away from zero (what PING reports).
  void tenths(int16_t out[kJoints]) const;

 private:
  void new_line(const int16_t target[kJoints]);
  void place();

  float q_[kJoints] = {0, 0, 0, 0, 0};
  float q0_[kJoints] = {0, 0, 0, 0, 0};  // the line: from q0_ ...
  int16_t q1_[kJoints] = {0, 0, 0, 0, 0};  // ... to q1_
  float s_ = 1.0f;     // progress along the line
  float sdot_ = 0.0f;  // its rate, 1/s
  float full_ = 0.0f;  // the largest sdot_ with every joint within its vmax
  float limit_ = 1.0f;  // see set_limit
  uint32_t t0_ = 0, T_ = 0, last_ = 0;
  Mode mode_ = HOLD;
};

// Helpers shared with the validator and the sketches.
int16_t round_tenths(float t);
// Pulse width (us) for joint j at `tenths`, through the calibration (jm_config.h).
uint16_t joint_pulse_us(uint8_t j, float tenths);

}  // namespace jm
