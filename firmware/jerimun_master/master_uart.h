// master_uart: the master bench's hardware UART (USART0: the USB bridge and the HC-05 on D1),
// driven here rather than by the core's Serial so that the emergency stop can jump the queue
// from an interrupt:
//
//   uart_begin(9600);
//   uart_send(frame, n);     // all or nothing (false: no room, or the stop button is held)
//   uart_estop();            // from any interrupt: the queued bytes are dropped and '!' goes next
//
// '!' goes into the data register at once when it is free, else from the data-register-empty
// interrupt the moment the byte on the wire has left (at 9600 baud a byte takes 1.04 ms).
#pragma once
#include <stddef.h>
#include <stdint.h>

void uart_begin(uint32_t baud);
bool uart_send(const char *s, size_t n);
void uart_estop();                 // safe from an ISR (interrupts off)
void uart_hold(bool held);         // while held, uart_send refuses everything
int uart_read();                   // -1: nothing received
uint32_t uart_last_send_ms();      // master_clock_ms() when a frame was last queued
// The master's own millisecond clock (Timer2, 1 kHz): the keepalive and the stop's repeat run
// from its interrupt, which no work in loop() can hold up.
uint32_t master_clock_ms();
