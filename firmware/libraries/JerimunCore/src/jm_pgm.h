// jm_pgm: constant tables in flash on the AVR, plain memory on the PC.
//
//   static const float kTable[] JM_PROGMEM = {1.0f, 2.0f};
//   float x = JM_CFG(kTable, 1);
// On the ATmega328P every const array would otherwise be copied into its 2 KB of RAM at boot.
#pragma once
#include <stdint.h>
#include <string.h>

#if defined(__AVR__)
#include <avr/pgmspace.h>
#define JM_PROGMEM PROGMEM
// A string constant kept in flash (read with put_str_P): on the AVR a plain one is copied into
// the 2 KB of SRAM at boot.
#define JM_PSTR(s) PSTR(s)
namespace jm {
template <typename T>
inline T cfg_read(const T *p) {
  T v;
  memcpy_P(&v, p, sizeof v);
  return v;
}
// the common sizes inline (an lpm per byte), not through a memcpy_P call
template <>
inline float cfg_read<float>(const float *p) {
  return pgm_read_float(p);
}
template <>
inline uint8_t cfg_read<uint8_t>(const uint8_t *p) {
  return pgm_read_byte(p);
}
template <>
inline int8_t cfg_read<int8_t>(const int8_t *p) {
  return (int8_t)pgm_read_byte(p);
}
template <>
inline int16_t cfg_read<int16_t>(const int16_t *p) {
  return (int16_t)pgm_read_word(p);
}
}  // namespace jm
#else
#define JM_PROGMEM
#define JM_PSTR(s) (s)
namespace jm {
template <typename T>
inline T cfg_read(const T *p) {
  return *p;
}
}  // namespace jm
#endif
#define JM_CFG(table, i) (::jm::cfg_read(&(table)[i]))
