// jm_pgm: constant tables in flash on the AVR, plain memory on the PC.
//
//   static const float kTable[] JM_PROGMEM = {1.0f, 2.0f};
//   float x = JM_CFG(kTable, 1);
// On the ATmega328P every const array would otherwise be copied into its 2 KB of RAM at boot.
#pragma once
#include <string.h>

#if defined(__AVR__)
#include <avr/pgmspace.h>
#define JM_PROGMEM PROGMEM
namespace jm {
template <typename T>
inline T cfg_read(const T *p) {
  T v;
  memcpy_P(&v, p, sizeof v);
  return v;
}
}  // namespace jm
#else
#define JM_PROGMEM
namespace jm {
template <typename T>
inline T cfg_read(const T *p) {
  return *p;
}
}  // namespace jm
#endif
#define JM_CFG(table, i) (::jm::cfg_read(&(table)[i]))
