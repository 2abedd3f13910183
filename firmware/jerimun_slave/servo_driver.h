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

// The servo rail, sensed on A0 through a 1:2 divider (10 kOhm from the rail after the e-stop
// switch, 10 kOhm to GND, 100 nF at A0; docs/hardware.md): one conversion at the end of every
// 20 ms frame, from the Timer1 interrupt, so no main-loop work can delay it. Out of range
// (below 4.0 V: the e-stop pressed, a cut lead; above 7.6 V: a buck converter failed short)
// in 2 frames running: lost, and the interrupt detaches every channel at once (the 5 V pulses
// would back-feed the unpowered servos through their signal pins); servo_attach() refuses
// while it is lost. Back in range (4.4 .. 7.4 V) for 5 frames: ok again, and nothing is
// attached by that (the slave goes to OFF and waits for ENABLE: jm_slave).
enum RailState : uint8_t { RAIL_LOST = 0, RAIL_OK = 1, RAIL_UNKNOWN = 2 };
RailState servo_rail();
// The ADC was borrowed (arm_name's seed): the next sample starts afresh, its result unread.
void servo_rail_resume();
#define SERVO_RAIL_CHANNEL 0      // A0
#define SERVO_RAIL_LOST_BELOW 409 // ADC counts of 5 V: rail / 2 -> 4.0 V
#define SERVO_RAIL_LOST_ABOVE 777 //                               7.6 V
#define SERVO_RAIL_BACK_FROM 450  //                               4.4 V
#define SERVO_RAIL_BACK_TO 757    //                               7.4 V
