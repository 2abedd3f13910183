// Jeri-Mun master bench: the hand-held board of the paper, one potentiometer per joint.
//
//   A0..A4   potentiometers for joints 1..5 (wiper; ends on 5 V and GND)
//   D2       emergency-stop push button to GND: sends '!' at once
//   D4       ENABLE push button to GND: sends ENABLE (the arm's soft start)
//   D13      the on-board LED blinks when a target is refused here (out of reach, invalid)
//   D0/D1    the hardware UART: the USB cable to the PC AND the HC-05 (TX -> HC-05 RX through
//            the 1k/2k divider; HC-05 TX not connected). See docs/hardware.md.
//
// What it sends (docs/protocol.md, its own sequence numbers):
//   * a pot moved past its dead band: "S q1..q5" (joint angles from the pots, tenths of a degree),
//     at most one frame per 42 ms (a 40-byte frame's time at 9600 baud), a keepalive K every
//     200 ms for 2 s after the last change so the arm's 500 ms watchdog never stops a stream;
//   * a line "x y z" (mm) on the USB serial: inverse kinematics here (the paper's elbow-up
//     solution, a4 parallel to the bench; jm_ik), checked by the same validator as the arm's,
//     then "M q1..q5 0" (as fast as the arm's speed limits allow), and a keepalive K every
//     200 ms until that move's duration (worked out here as the arm does, jm::Motion) and
//     500 ms more are over: the master cannot hear @DONE, so it keeps the link alive for as
//     long as the move can take;
//   * a line starting with '#' on the USB serial: relayed to the arm unchanged (the PC built it
//     with jerimun.protocol, CRC and all); a '!' anywhere: relayed at once.
// Why IK here and not passed through: protocol 1 carries joint angles only (a frame for x y z
// would need a new verb), and the paper's master does the IK. The arm checks again anyway.
// The shared TX line means the PC sees every frame the master sends, and the arm's replies do
// not come back through the master (one way, as in the paper): for acknowledged moves, connect
// the PC straight to the arm's Bluetooth port (jerimun.connect).
#include <Arduino.h>
#include <stdlib.h>

#include "jm_config.h"
#include "jm_ik.h"
#include "jm_motion.h"
#include "jm_protocol.h"
#include "jm_validate.h"

#ifndef JM_BAUD
#define JM_BAUD 9600UL  // the HC-05's factory data baud (UBRR 207 with U2X: +0.16 %)
#endif

static const uint8_t kPots[jm::kJoints] = {A0, A1, A2, A3, A4};
static const uint8_t kEstopPin = 2, kEnablePin = 4, kLedPin = 13;
static const int kDeadBand = 4;            // ADC counts: about 0.7 deg on a 180 deg joint
static const uint16_t kMinGapMs = 42;
static const uint16_t kKeepAliveMs = 200;
static const uint16_t kKeepAliveForMs = 2000;

static int16_t g_raw_sent[jm::kJoints];
static bool g_have_sent = false;
static uint8_t g_seq = 0;
static uint32_t g_last_send = 0, g_last_change = 0, g_led_until = 0;
static uint32_t g_alive_until = 0;  // keep the link alive until then (a move under way)
static bool g_changed = false;  // a pot has moved since power-up (keep-alive from then on)
static char g_line[48];
static uint8_t g_line_n = 0;
static bool g_line_over = false;
static bool g_estop_was = false, g_enable_was = false;
static float g_last_q[jm::kJoints] = {0, 0, 0, 0, 0};  // tenths: the last target sent

static void send_frame(const char *verb, const int32_t *args, uint8_t n) {
  char buf[jm::kMaxFrame + 8];
  g_seq = (uint8_t)((g_seq + 1) % 100);
  size_t at = jm::put_str(buf, 0, sizeof buf, "#");
  at = jm::put_int(buf, at, sizeof buf, g_seq);
  at = jm::put_str(buf, at, sizeof buf, " ");
  at = jm::put_str(buf, at, sizeof buf, verb);
  for (uint8_t i = 0; i < n; i++) {
    at = jm::put_str(buf, at, sizeof buf, " ");
    at = jm::put_int(buf, at, sizeof buf, args[i]);
  }
  size_t len = jm::seal(buf, at, sizeof buf);
  Serial.write((const uint8_t *)buf, len);
  g_last_send = millis();
}

static void refused() { g_led_until = millis() + 300; }

static int16_t pot_tenths(uint8_t j, int raw) {
  int32_t lo = JM_CFG(jm::cfg::kLoTenths, j), hi = JM_CFG(jm::cfg::kHiTenths, j);
  return (int16_t)(lo + (hi - lo) * (int32_t)raw / 1023);
}

// A target the arm would refuse is not sent: out of the pose check, or the straight path from
// the last target sent (the arm checks from where it is, which is on the way to that target).
static bool send_target(const char *verb, const int16_t t[jm::kJoints], bool with_ms) {
  float q[jm::kJoints];
  for (uint8_t j = 0; j < jm::kJoints; j++) q[j] = t[j];
  char why[24];
  if (!jm::pose_ok(q, why, sizeof why) || !jm::path_ok(g_last_q, q, why, sizeof why)) {
    refused();
    return false;
  }
  int32_t args[jm::kJoints + 1];
  for (uint8_t j = 0; j < jm::kJoints; j++) args[j] = t[j];
  args[jm::kJoints] = 0;  // M: as fast as the speed limits allow
  send_frame(verb, args, with_ms ? jm::kJoints + 1 : jm::kJoints);
  if (with_ms) {  // how long the arm will take (its own rule), then keep it fed that long
    int16_t from[jm::kJoints];
    for (uint8_t j = 0; j < jm::kJoints; j++) from[j] = jm::round_tenths(g_last_q[j]);
    jm::Motion m;
    m.reset(from);
    g_alive_until = millis() + m.ease_duration(t, 0, 1.0f) + 500;
  }
  for (uint8_t j = 0; j < jm::kJoints; j++) g_last_q[j] = q[j];
  return true;
}

static void handle_xyz(const char *s) {
  char *end;
  float v[3];
  for (uint8_t i = 0; i < 3; i++) {
    v[i] = (float)strtod(s, &end);
    if (end == s) {
      refused();  // not three numbers
      return;
    }
    s = end;
  }
  float q[jm::kJoints];
  float gripper = g_last_q[4] * 0.1f;
  if (!jm::ik_elbow_up(v[0], v[1], v[2], gripper, q)) {
    refused();  // out of reach
    return;
  }
  int16_t t[jm::kJoints];
  for (uint8_t j = 0; j < jm::kJoints; j++) t[j] = jm::round_tenths(q[j] * 10.0f);
  send_target("M", t, true);
}

static void handle_usb_byte(uint8_t b) {
  if (b == '!') {  // the emergency stop passes through at once, whatever else is going on
    Serial.write('!');
    g_line_n = 0;
    g_line_over = false;
    return;
  }
  if (b == '\n') {
    if (!g_line_over && g_line_n > 0) {
      if (g_line[g_line_n - 1] == '\r') g_line_n--;
      g_line[g_line_n] = 0;
      if (g_line[0] == '#') {
        Serial.write((const uint8_t *)g_line, g_line_n);  // the PC's own frame, unchanged
        Serial.write('\n');
        g_last_send = millis();
      } else if (g_line_n > 0) {
        handle_xyz(g_line);
      }
    }
    g_line_n = 0;
    g_line_over = false;
    return;
  }
  if (g_line_n < sizeof g_line - 1) g_line[g_line_n++] = (char)b;
  else g_line_over = true;
}

static void read_pots(uint32_t now) {
  int raw[jm::kJoints];
  bool moved = !g_have_sent;
  for (uint8_t j = 0; j < jm::kJoints; j++) {
    long sum = 0;
    for (uint8_t k = 0; k < 4; k++) sum += analogRead(kPots[j]);
    raw[j] = (int)(sum / 4);
    if (g_have_sent && abs(raw[j] - g_raw_sent[j]) > kDeadBand) moved = true;
  }
  if (!moved || now - g_last_send < kMinGapMs) return;
  int16_t t[jm::kJoints];
  for (uint8_t j = 0; j < jm::kJoints; j++) t[j] = pot_tenths(j, raw[j]);
  if (!g_have_sent) {  // at power-up: take the pots as they are, send nothing until one moves
    for (uint8_t j = 0; j < jm::kJoints; j++) g_raw_sent[j] = raw[j];
    g_have_sent = true;
    return;
  }
  if (send_target("S", t, false)) {
    for (uint8_t j = 0; j < jm::kJoints; j++) g_raw_sent[j] = raw[j];
    g_last_change = now;
    g_changed = true;
  }
}

void setup() {
  pinMode(kEstopPin, INPUT_PULLUP);
  pinMode(kEnablePin, INPUT_PULLUP);
  pinMode(kLedPin, OUTPUT);
  Serial.begin(JM_BAUD);
  send_frame("HELLO", nullptr, 0);  // a new session: the arm forgets old sequence numbers
}

void loop() {
  uint32_t now = millis();
  bool estop = digitalRead(kEstopPin) == LOW;
  if (estop && !g_estop_was) Serial.write('!');
  g_estop_was = estop;
  bool enable = digitalRead(kEnablePin) == LOW;
  if (enable && !g_enable_was && !estop) send_frame("ENABLE", nullptr, 0);
  g_enable_was = enable;
  while (Serial.available() > 0) handle_usb_byte((uint8_t)Serial.read());
  static uint32_t last_read = 0;
  if (now - last_read >= 20) {
    last_read = now;
    read_pots(now);
  }
  // K: never answered, never remembered (protocol 2), so the PC's own frames relayed through
  // here keep their sequence memory on the arm
  bool streaming = g_changed && now - g_last_change < kKeepAliveForMs;
  bool moving = (int32_t)(g_alive_until - now) > 0;
  if ((streaming || moving) && now - g_last_send >= kKeepAliveMs) send_frame("K", nullptr, 0);
  digitalWrite(kLedPin, (int32_t)(g_led_until - now) > 0 ? HIGH : LOW);
  delay(1);  // buttons: 1 ms of debounce is plenty with edge detection and the 20 ms pot tick
}
