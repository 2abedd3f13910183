// arm_name: the arm's name in the last 64 bytes of the ATmega328P's EEPROM (docs/protocol.md
// section 3.1), apart from the pose (which lives below 0x3C0).
//
//   0x3C0 'N' 'M'   magic
//   0x3C2 <len>     1..20
//   0x3C3 <name>    len bytes, a-z 0-9 '-'
//   then  <crc>     CRC-16/CCITT-FALSE of magic, len and name, low byte first (2 bytes)
#pragma once
#include <stdint.h>

#include "jm_protocol.h"

const uint16_t kNameAddr = 0x3C0;  // .. 0x3FF

bool name_load(char name[jm::kNameMax + 1]);  // false: none kept, or the record is damaged
void name_save(const char *name);             // blocking: 3.3 ms a changed byte, <= 83 ms
// 16 bits of noise for a new board's name: the low bits of 336 ADC readings (the unconnected
// analog pins, the internal temperature sensor, the bandgap). The 328P has no serial number
// plain code can read, so this is "unique enough", not unique.
uint16_t name_seed();
