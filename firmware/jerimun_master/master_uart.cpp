// master_uart.cpp: see master_uart.h.
#include "master_uart.h"

#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

namespace {
const uint8_t kTxSize = 128, kRxSize = 64;
volatile uint8_t tx_buf[kTxSize];
volatile uint8_t tx_head = 0, tx_tail = 0;
volatile uint8_t rx_buf[kRxSize];
volatile uint8_t rx_head = 0, rx_tail = 0;
volatile bool estop_next = false;  // '!' goes before anything else
volatile bool held = false;
volatile uint32_t last_send = 0;
}  // namespace

extern volatile uint32_t g_clock_ms;  // jerimun_master.ino's Timer2 clock

uint32_t master_clock_ms() {
  uint32_t t;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { t = g_clock_ms; }
  return t;
}

ISR(USART_RX_vect) {
  uint8_t status = UCSR0A;
  uint8_t b = UDR0;
  if (status & _BV(FE0)) return;
  uint8_t next = (rx_head + 1) & (kRxSize - 1);
  if (next == rx_tail) return;  // full: lost (the PC's lines are short and slow)
  rx_buf[rx_head] = b;
  rx_head = next;
}

ISR(USART_UDRE_vect) {
  if (estop_next) {
    estop_next = false;
    UDR0 = '!';
    return;
  }
  if (tx_head == tx_tail) {
    UCSR0B &= ~_BV(UDRIE0);
    return;
  }
  UDR0 = tx_buf[tx_tail];
  tx_tail = (tx_tail + 1) & (kTxSize - 1);
}

void uart_begin(uint32_t baud) {
  uint16_t ubrr = (uint16_t)((F_CPU / 4 / baud - 1) / 2);  // U2X, rounded as the core does
  UCSR0A = _BV(U2X0);
  UBRR0H = ubrr >> 8;
  UBRR0L = ubrr & 0xFF;
  UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);  // 8N1
  UCSR0B = _BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0);
}

bool uart_send(const char *s, size_t n) {
  bool ok = false;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    uint8_t room = (uint8_t)((tx_tail - tx_head - 1) & (kTxSize - 1));
    if (!held && n <= room) {
      for (size_t i = 0; i < n; i++) {
        tx_buf[tx_head] = (uint8_t)s[i];
        tx_head = (tx_head + 1) & (kTxSize - 1);
      }
      UCSR0B |= _BV(UDRIE0);
      last_send = g_clock_ms;
      ok = true;
    }
  }
  return ok;
}

void uart_estop() {
  // called with interrupts off (an ISR): whatever waits is dropped (a frame cut short is
  // discarded by the arm at the '!'), and '!' is next on the wire
  tx_tail = tx_head;
  if (UCSR0A & _BV(UDRE0)) {
    UDR0 = '!';
  } else {
    estop_next = true;
    UCSR0B |= _BV(UDRIE0);
  }
  last_send = g_clock_ms;
}

void uart_hold(bool h) { held = h; }

int uart_read() {
  int b = -1;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    if (rx_head != rx_tail) {
      b = rx_buf[rx_tail];
      rx_tail = (rx_tail + 1) & (kRxSize - 1);
    }
  }
  return b;
}

uint32_t uart_last_send_ms() {
  uint32_t t;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { t = last_send; }
  return t;
}
