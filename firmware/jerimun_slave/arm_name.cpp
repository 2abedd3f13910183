// arm_name.cpp: see arm_name.h.
#include "arm_name.h"

#include <avr/eeprom.h>
#include <avr/io.h>
#include <avr/wdt.h>
#include <string.h>

#include "servo_driver.h"

namespace {
const uint8_t kMagic0 = 'N', kMagic1 = 'M';
uint8_t *addr(uint16_t at) { return (uint8_t *)(uintptr_t)(kNameAddr + at); }
}  // namespace

bool name_load(char name[jm::kNameMax + 1]) {
  uint8_t head[3];
  eeprom_read_block(head, addr(0), 3);
  if (head[0] != kMagic0 || head[1] != kMagic1 || head[2] < 1 || head[2] > jm::kNameMax)
    return false;
  uint8_t n = head[2];
  // straight into name (no copy of the record on the stack), the CRC continued over it
  eeprom_read_block(name, addr(3), n);
  name[n] = 0;
  uint16_t crc = jm::crc16(name, n, jm::crc16((const char *)head, 3));
  if ((uint8_t)crc != eeprom_read_byte(addr(3 + n)) ||
      (uint8_t)(crc >> 8) != eeprom_read_byte(addr(4 + n)) || !jm::name_ok(name, n)) {
    name[0] = 0;
    return false;
  }
  return true;
}

void name_save(const char *name) {
  uint8_t n = (uint8_t)strlen(name);
  if (n > jm::kNameMax) n = jm::kNameMax;
  char buf[3 + jm::kNameMax];
  buf[0] = (char)kMagic0;
  buf[1] = (char)kMagic1;
  buf[2] = (char)n;
  memcpy(buf + 3, name, n);
  // only changed bytes are written; the CRC goes last, so a reset mid-write leaves a record
  // that fails its check (and the board makes a default name again at the next power-up)
  // (up to 25 bytes x 3.3 ms, 83 ms: the hardware watchdog is fed at each byte)
  for (uint8_t i = 0; i < 3 + n; i++) {
    wdt_reset();
    eeprom_update_byte(addr(i), (uint8_t)buf[i]);
  }
  uint16_t crc = jm::crc16(buf, 3 + n);
  wdt_reset();
  eeprom_update_byte(addr(3 + n), (uint8_t)crc);
  wdt_reset();
  eeprom_update_byte(addr(4 + n), (uint8_t)(crc >> 8));
}

uint16_t name_seed() {
  uint8_t admux = ADMUX, adcsra = ADCSRA;
  uint16_t h = 0xACE1;
  // The noise of the ADC's low bits, over many samples: the unconnected analog pins A1..A5
  // (A0 senses the servo rail), the internal temperature sensor (1.1 V reference: a count is
  // 1.1 mV, its noise spans several) and the bandgap; 48 rounds of 7, about 35 ms, once in a
  // board's life (a new board). Timer counts add nothing: they are the same at every boot.
  static const uint8_t kMux[] = {1, 2, 3, 4, 5, 0xC8, 0x4E};
  ADCSRA = _BV(ADEN) | _BV(ADPS2) | _BV(ADPS1) | _BV(ADPS0);  // 125 kHz ADC clock
  for (uint8_t round = 0; round < 48; round++) {
    for (uint8_t k = 0; k < sizeof kMux; k++) {
      ADMUX = (kMux[k] & 0xC0 ? kMux[k] : (uint8_t)(_BV(REFS0) | kMux[k]));
      ADCSRA |= _BV(ADSC);
      while (ADCSRA & _BV(ADSC)) {
      }
      uint16_t v = ADC;
      h = (uint16_t)((h << 3) | (h >> 13)) ^ (v & 7);
      h = (uint16_t)(h * 0x6F4Du + 1u);  // spread each sample's bits over all 16
    }
    wdt_reset();
  }
  ADMUX = admux;
  ADCSRA = adcsra;
  servo_rail_resume();
  return h;
}
