// servo_driver.cpp: see servo_driver.h.
#include "servo_driver.h"

#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

namespace {

struct Pin {
  volatile uint8_t *port;
  volatile uint8_t *ddr;
  uint8_t mask;
};

// D3 = PD3, D5 = PD5, D6 = PD6, D9 = PB1, D10 = PB2 on the Uno.
const Pin kPins[SERVO_CHANNELS] = {
    {&PORTD, &DDRD, _BV(3)}, {&PORTD, &DDRD, _BV(5)}, {&PORTD, &DDRD, _BV(6)},
    {&PORTB, &DDRB, _BV(1)}, {&PORTB, &DDRB, _BV(2)},
};

const uint16_t kTicksPerUs = 2;  // F_CPU / 8 at 16 MHz
volatile uint16_t g_ticks[SERVO_CHANNELS];
volatile uint8_t g_attached = 0;  // bit per channel
volatile uint8_t g_slot = SERVO_CHANNELS;  // the slot now running; SERVO_CHANNELS = frame fill
volatile uint16_t g_frame_start = 0;
volatile uint16_t g_frames = 0;
volatile bool g_frozen = false;
volatile uint8_t g_rail = RAIL_UNKNOWN;
volatile uint8_t g_rail_runs = 0;  // samples in a row that disagree with g_rail
volatile bool g_rail_started = false;

// One sample of the rail per frame (see servo_driver.h). The ADC is the rail's only while
// ADMUX selects it: a new board's name seed (arm_name.cpp) borrows it at boot and puts it back.
inline void sense_rail() {
  if ((ADMUX & 0x0F) != SERVO_RAIL_CHANNEL || (ADCSRA & _BV(ADSC))) return;
  if (g_rail_started) {
    uint16_t v = ADC;
    bool ok = g_rail == RAIL_OK;
    bool in = ok ? v >= SERVO_RAIL_LOST_BELOW && v <= SERVO_RAIL_LOST_ABOVE
                 : v >= SERVO_RAIL_BACK_FROM && v <= SERVO_RAIL_BACK_TO;
    if (g_rail != RAIL_UNKNOWN && in == ok) {
      g_rail_runs = 0;
    } else if (++g_rail_runs >= (in ? 5 : 2)) {
      g_rail = in ? RAIL_OK : RAIL_LOST;
      g_rail_runs = 0;
      if (!in) g_attached = 0;  // no pulse into an unpowered servo, from the next slot on
    }
  }
  ADCSRA |= _BV(ADSC);
  g_rail_started = true;
}

inline uint16_t clamp_us(uint16_t us) {
  return us < SERVO_MIN_US ? SERVO_MIN_US : (us > SERVO_MAX_US ? SERVO_MAX_US : us);
}

}  // namespace

ISR(TIMER1_COMPA_vect) {
  // Work out both pin changes first, then make them back to back, so the end of one pulse
  // and the start of the next are a few cycles apart and widths come out as written.
  uint8_t slot = g_slot;
  uint8_t next = slot >= SERVO_CHANNELS ? 0 : slot + 1;
  volatile uint8_t *off_port = slot < SERVO_CHANNELS ? kPins[slot].port : &GPIOR0;
  uint8_t off_mask = slot < SERVO_CHANNELS ? kPins[slot].mask : 0;
  volatile uint8_t *on_port = next < SERVO_CHANNELS ? kPins[next].port : &GPIOR0;
  uint8_t on_mask = (next < SERVO_CHANNELS && (g_attached & _BV(next))) ? kPins[next].mask : 0;
  *off_port &= ~off_mask;  // end this pulse
  *on_port |= on_mask;     // start the next (a detached channel keeps its slot, unpulsed)
  if (next == 0) g_frame_start = OCR1A;
  if (next < SERVO_CHANNELS) {
    OCR1A += g_ticks[next];
  } else {
    OCR1A = g_frame_start + (uint16_t)(SERVO_FRAME_US * kTicksPerUs);  // the frame fill
    g_frames++;
    sense_rail();
  }
  g_slot = next;
}

void servo_begin() {
  for (uint8_t i = 0; i < SERVO_CHANNELS; i++) {
    *kPins[i].port &= ~kPins[i].mask;
    *kPins[i].ddr |= kPins[i].mask;
    g_ticks[i] = 1500 * kTicksPerUs;
  }
  ADMUX = _BV(REFS0) | SERVO_RAIL_CHANNEL;  // AVcc reference (the core leaves AREF selected)
  ADCSRA = _BV(ADEN) | _BV(ADPS2) | _BV(ADPS1) | _BV(ADPS0);  // 125 kHz: 104 us a sample
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    TCCR1A = 0;              // normal mode (the core's init() set 8-bit PWM)
    TCCR1B = _BV(CS11);      // clk/8: 0.5 us a tick
    TCCR1C = 0;
    g_slot = SERVO_CHANNELS;  // start in the frame fill
    g_frame_start = TCNT1;
    OCR1A = g_frame_start + 200;
    TIFR1 = _BV(OCF1A);
    TIMSK1 = _BV(OCIE1A);
  }
}

bool servo_write_us(uint8_t ch, uint16_t us) {
  if (ch >= SERVO_CHANNELS) return false;
  uint16_t t = clamp_us(us) * kTicksPerUs;
  bool ok = false;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    if (!g_frozen) {
      g_ticks[ch] = t;
      ok = true;
    }
  }
  return ok;
}

void servo_freeze(bool on) { g_frozen = on; }
bool servo_frozen() { return g_frozen; }

uint16_t servo_read_us(uint8_t ch) {
  if (ch >= SERVO_CHANNELS) return 0;
  uint16_t t;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { t = g_ticks[ch]; }
  return t / kTicksPerUs;
}

void servo_attach(uint8_t ch) {
  if (ch >= SERVO_CHANNELS) return;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    if (g_rail == RAIL_OK) g_attached |= _BV(ch);  // never a pulse into an unpowered servo
  }
}

void servo_detach(uint8_t ch) {
  if (ch >= SERVO_CHANNELS) return;
  // The pin goes low at the end of its current pulse (the ISR only ever lowers it then).
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { g_attached &= ~_BV(ch); }
}

bool servo_attached(uint8_t ch) { return ch < SERVO_CHANNELS && (g_attached & _BV(ch)); }

RailState servo_rail() { return (RailState)g_rail; }
void servo_rail_resume() { g_rail_started = false; }

uint16_t servo_frames() {
  uint16_t f;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { f = g_frames; }
  return f;
}
