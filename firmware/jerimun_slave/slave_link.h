// slave_link: the slave's hardware UART (USART0, D0/D1, to the HC-05) and its EEPROM pose.
//
// The UART is driven here rather than by the core's Serial, because the emergency stop must
// be handled in the receive interrupt as the byte arrives: a '!' freezes the servo driver
// right there, before any line is assembled, and is then queued like any byte so the
// protocol code sees it in order. Never SoftwareSerial: it blocks interrupts for whole bytes
// and makes the servo pulses jitter.
#pragma once
#include <stddef.h>
#include <stdint.h>

void link_begin(uint32_t baud);
int link_read();                       // -1 when nothing is waiting
void link_write(const char *s, size_t n);
bool link_take_lost_estop();           // a '!' arrived while the receive queue was full
// The next line waiting in the receive queue is a complete S frame (by its head "#<seq> S ";
// the slave still checks its CRC when it gets to it): the S frame just read is superseded.
bool link_newer_stream_waiting();

// The last pose (tenths of a degree) in EEPROM: the newest valid of 60 records written round
// robin below 0x3C0 (see slave_link.cpp). Saving is non-blocking: one byte per pose_poll()
// once the EEPROM is ready (3.4 ms a byte).
bool pose_load(int16_t q[5]);
void pose_save(const int16_t q[5]);
void pose_poll();
