// Jeri-Mun slave: the Arduino Uno on the arm. Speaks docs/protocol.md over the HC-05 on the
// hardware UART (D0/D1), checks every target with its own FK check (jm_validate, numbers
// generated from jerimun/data/*.json), and drives the five servos from Timer1:
//   joint 1 base D3, 2 shoulder D5, 3 elbow D6, 4 wrist D9, 5 gripper D10.
// Build: make -C firmware (or the Arduino IDE with its sketchbook set to firmware/, after
// `make -C firmware config`). Wiring, pairing, calibration: docs/hardware.md.
#include <Arduino.h>
#include <avr/wdt.h>

#include "arm_name.h"
#include "jm_config.h"
#include "jm_motion.h"
#include "jm_slave.h"
#include "servo_driver.h"
#include "slave_link.h"

#ifndef JM_BAUD
// The HC-05's factory data baud: nothing to set on the arm's module. From 16 MHz with U2X the
// divisor is UBRR = 16e6 / (8 * 9600) - 1 = 207 (207.3 rounded): 9615 baud, +0.16 %. (115200
// is 2.1 % off from 16 MHz, 57600 0.8 %; 38400 is +0.16 % too: make BAUD=38400 and
// AT+UART=38400,0,0 on the module, docs/hardware.md.)
#define JM_BAUD 9600UL
#endif

class UnoPlatform : public jm::Platform {
 public:
  uint32_t millis() override { return ::millis(); }
  void write(const char *s, size_t n) override { link_write(s, n); }
  bool servo_set(uint8_t joint, uint16_t us) override {
    return servo_write_us(JM_CFG(jm::cfg::kChannel, joint), us);
  }
  void servo_power(uint8_t joint, bool on) override {
    if (on) servo_attach(JM_CFG(jm::cfg::kChannel, joint));
    else servo_detach(JM_CFG(jm::cfg::kChannel, joint));
  }
  void servo_freeze(bool on) override { ::servo_freeze(on); }
  bool servo_frozen() override { return ::servo_frozen(); }
  bool newer_stream_waiting() override { return link_newer_stream_waiting(); }
  void busy(bool on) override {
    if (on) PORTB |= _BV(PB5);
    else PORTB &= ~_BV(PB5);
  }
  bool load_pose(int16_t q[jm::kJoints]) override { return pose_load(q); }
  void save_pose(const int16_t q[jm::kJoints]) override { pose_save(q); }
  bool load_name(char name[jm::kNameMax + 1]) override { return name_load(name); }
  void save_name(const char *name) override { name_save(name); }
  uint16_t name_seed() override { return ::name_seed(); }
  uint8_t rail() override { return servo_rail(); }
};

static UnoPlatform platform;
static jm::Slave arm(platform);

// The hardware watchdog: a main loop stuck for 250 ms resets the board, and a reset leaves every
// servo pin an input (the 10 kOhm pull-downs hold the lines low: no pulse) until setup() has
// them low and detached; the arm comes back OFF (@BOOT) and waits for ENABLE. After a watchdog
// reset the watchdog stays on at its shortest timeout, so it is turned off first thing, before
// the C runtime's init (.init3), or the board would reset over and over.
uint8_t g_reset_cause __attribute__((section(".noinit")));
void wdt_off_at_reset() __attribute__((naked, used, section(".init3")));
void wdt_off_at_reset() {
  g_reset_cause = MCUSR;
  MCUSR = 0;
  wdt_disable();
}

void setup() {
  servo_begin();  // pins low, every channel detached: no pulse until ENABLE
  DDRB |= _BV(PB5);  // D13: the busy light
  link_begin(JM_BAUD);
  arm.begin();    // @BOOT 2, state OFF; the arm's name from EEPROM (a new board makes one)
  wdt_enable(WDTO_250MS);  // the longest a pass of loop() takes: a NAME's EEPROM write, 83 ms
}

void loop() {
  wdt_reset();
  int b;
  while ((b = link_read()) >= 0) {
    wdt_reset();  // a burst of frames is many lines in one pass: each is bounded, not all
    // D13 (the on-board LED) is high while a complete line is handled: a busy light on the
    // board, and in the simulator a measure of how long each command takes
    if (b == '\n') PORTB |= _BV(PB5);
    arm.on_byte((uint8_t)b);
    PORTB &= ~_BV(PB5);
  }
  if (link_take_lost_estop()) arm.estop();
  arm.tick();
  pose_poll();
  // No sleep between interrupts here: idling in SLEEP_MODE_IDLE is fine on the chip (a received
  // byte wakes it at once), but simavr then drops received bytes, and the firmware must behave
  // the same in the simulator as on the arm. The loop spins; the 5 V regulator does not mind.
}
