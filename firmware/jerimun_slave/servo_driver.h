// servo_driver: five hobby-servo pulse trains from Timer1, written for this kit.
//
// Channels 0..4 = joints 1..5 on D3, D5, D6, D9, D10. One 20 ms frame (50 Hz) holds five
// consecutive slots, one pulse per slot, so at most one pin is high at a time and the
// longest frame (5 x 2.5 ms) still fits. Timer1 runs free at F_CPU/8 (0.5 us a tick);
// the compare-A interrupt ends one pulse and starts the next, and every compare time is
// computed from the previous compare time, never from "now", so interrupt latency
// delays both edges of a pulse alike instead of accumulating.
//
//   servo_begin();                 // pins low, timer running, every channel detached
//   servo_write_us(0, 1500);       // width for joint 1 (clamped to SERVO_MIN_US..SERVO_MAX_US)
//   servo_attach(0);               // its pulses start with the next frame
//
// Timer1 is taken: analogWrite() on D9/D10 is not available with this driver.
#pragma once
#include <stdint.h>

#define SERVO_CHANNELS 5
#define SERVO_FRAME_US 20000u
#define SERVO_MIN_US 400u    // hard bounds of the driver; calibration narrows them per joint
#define SERVO_MAX_US 2600u

void servo_begin();
// Returns false (and changes nothing) while frozen by the emergency stop.
bool servo_write_us(uint8_t ch, uint16_t us);
// Frozen: every width stays as it is (pulses go on, so the arm holds); safe to call from an ISR.
void servo_freeze(bool on);
bool servo_frozen();
uint16_t servo_read_us(uint8_t ch);
void servo_attach(uint8_t ch);
void servo_detach(uint8_t ch);
bool servo_attached(uint8_t ch);
// Counts finished frames; the main loop steps motion once per frame.
uint16_t servo_frames();
