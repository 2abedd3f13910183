// jm_motion.cpp: see jm_motion.h.
#include "jm_motion.h"

#include <math.h>

#include "jm_config.h"

namespace jm {

int16_t round_tenths(float t) { return (int16_t)(t >= 0 ? floorf(t + 0.5f) : -floorf(-t + 0.5f)); }

uint16_t joint_pulse_us(uint8_t j, float tenths) {
  // servo_deg = zero_deg + direction * joint_deg;  pulse = min + (max - min) * servo_deg / 180
  float servo = JM_CFG(cfg::kZeroDeg, j) + JM_CFG(cfg::kDirection, j) * tenths * 0.1f;
  float us = JM_CFG(cfg::kPulseMinUs, j) + (JM_CFG(cfg::kPulseMaxUs, j) - JM_CFG(cfg::kPulseMinUs, j)) * servo / 180.0f;
  return (uint16_t)(us + 0.5f);
}

void Motion::reset(const int16_t q[kJoints]) {
  for (uint8_t j = 0; j < kJoints; j++) {
    q_[j] = q0_[j] = q[j];
    q1_[j] = q[j];
  }
  s_ = 1.0f;
  sdot_ = 0.0f;
  limit_ = 1.0f;
  mode_ = HOLD;
}

uint32_t Motion::ease_duration(const int16_t target[kJoints], uint32_t ms, float scale) const {
  uint32_t T = ms;
  for (uint8_t j = 0; j < kJoints; j++) {
    float d = fabsf((float)target[j] - q_[j]);
    float t = 1000.0f * 1.5f * d / (10.0f * JM_CFG(cfg::kVmaxDps, j) * scale);
    uint32_t need = (uint32_t)ceilf(t - 1e-3f);  // 1e-3 ms of slack against float noise
    if (need > T) T = need;
  }
  return T;
}

void Motion::new_line(const int16_t target[kJoints]) {
  // full speed: the joint with the longest time at its vmax sets the pace
  float longest = 0.0f;
  for (uint8_t j = 0; j < kJoints; j++) {
    q0_[j] = q_[j];
    q1_[j] = target[j];
    float t = fabsf((float)target[j] - q_[j]) / (JM_CFG(cfg::kVmaxDps, j) * 10.0f);
    if (t > longest) longest = t;
  }
  full_ = longest > 0.0f ? 1.0f / longest : 0.0f;
  s_ = longest > 0.0f ? 0.0f : 1.0f;
  limit_ = 1.0f;
}

void Motion::place() {
  for (uint8_t j = 0; j < kJoints; j++) q_[j] = q0_[j] + ((float)q1_[j] - q0_[j]) * s_;
}

void Motion::start_ease(const int16_t target[kJoints], uint32_t T_ms, uint32_t now_ms) {
  new_line(target);
  t0_ = last_ = now_ms;
  T_ = T_ms;
  mode_ = EASE;
}

void Motion::follow(const int16_t target[kJoints], uint32_t now_ms) {
  // keep the speed: the fraction of full speed the setpoint has now carries over to the new line
  float fraction = (mode_ == FOLLOW || mode_ == EASE || mode_ == BRAKE) && full_ > 0.0f
                       ? sdot_ / full_ : 0.0f;
  if (fraction > 1.0f) fraction = 1.0f;  // an eased move peaks at 1.5x its average speed
  if (mode_ != FOLLOW) last_ = now_ms;
  new_line(target);
  sdot_ = fraction * full_;
  mode_ = FOLLOW;
}

void Motion::brake(uint32_t now_ms) {
  if (mode_ == EASE || mode_ == FOLLOW) {
    last_ = now_ms;
    mode_ = BRAKE;
  } else {
    hold();
  }
}

void Motion::hold() {
  sdot_ = 0.0f;
  mode_ = HOLD;
}

void Motion::tenths(int16_t out[kJoints]) const {
  for (uint8_t j = 0; j < kJoints; j++) out[j] = round_tenths(q_[j]);
}

bool Motion::update(uint32_t now_ms) {
  if (mode_ == HOLD) return false;
  if (mode_ == EASE) {
    // a stalled loop never becomes a jump: past 50 ms since the last step the profile's clock
    // waits for the excess (as FOLLOW caps its dt), so one step moves the setpoint no more than
    // 50 ms of the profile does (issue 26)
    if (now_ms - last_ > kMaxStepMs) t0_ += now_ms - last_ - kMaxStepMs;
    uint32_t el = now_ms - t0_;
    float u = T_ == 0 || el >= T_ ? 1.0f : (float)el / (float)T_;
    if (s_ < 1.0f && u * u * (3.0f - 2.0f * u) > limit_) {
      // not proven that far yet: the profile's clock waits (the setpoint stays where it is)
      t0_ += now_ms - last_;
      last_ = now_ms;
      sdot_ = 0.0f;
      return false;
    }
    last_ = now_ms;
    if (T_ == 0 || el >= T_ || s_ >= 1.0f) {
      s_ = 1.0f;
      place();
      for (uint8_t j = 0; j < kJoints; j++) q_[j] = q1_[j];
      hold();
      return true;
    }
    s_ = u * u * (3.0f - 2.0f * u);
    sdot_ = 6.0f * u * (1.0f - u) * 1000.0f / (float)T_;
    place();
    return false;
  }
  float dt = (float)(now_ms - last_) * 0.001f;
  if (dt <= 0.0f) return false;
  if (dt > kMaxStepMs * 0.001f) dt = kMaxStepMs * 0.001f;  // a stalled loop never becomes a jump
  last_ = now_ms;
  if (full_ <= 0.0f) {  // already on the target
    s_ = 1.0f;
    place();
    hold();
    return true;
  }
  // acceleration limit along the line: every joint reaches its vmax in kAccelTimeS at most
  float accel = full_ / kAccelTimeS;
  float want;
  if (mode_ == BRAKE) {
    want = 0.0f;
  } else {
    float vstop = sqrtf(2.0f * accel * (1.0f - s_));  // fastest from which it stops on target
    want = vstop < full_ ? vstop : full_;
  }
  float dv = accel * dt;
  if (want > sdot_ + dv) sdot_ += dv;
  else if (want < sdot_ - dv) sdot_ -= dv;
  else sdot_ = want;
  if (sdot_ < 0.0f) sdot_ = 0.0f;
  s_ += sdot_ * dt;
  if (s_ > limit_) {  // at the edge of the proven stretch: stop there until more is proven
    s_ = limit_;
    sdot_ = 0.0f;
  }
  bool done = false;
  if (s_ >= 1.0f || (mode_ == FOLLOW && 1.0f - s_ <= 1e-6f)) {
    s_ = 1.0f;  // never past the target
    done = true;
  }
  // close enough and slow enough to stop now (the discrete profile lands just short)
  if (mode_ == FOLLOW && !done && sdot_ <= dv && (1.0f - s_) * (1.0f / full_) < 0.002f) {
    s_ = 1.0f;
    done = true;
  }
  place();
  if (done) {
    for (uint8_t j = 0; j < kJoints; j++) q_[j] = q1_[j];
    hold();
    return true;
  }
  if (mode_ == BRAKE && sdot_ <= 0.0f) {
    hold();
    return true;
  }
  return false;
}

}  // namespace jm
