// SPDX-License-Identifier: BSD-3-Clause
// hal_avr_internal.h - what the AVR implementation files share with each other.
#pragma once

#include <avr/interrupt.h>
#include <avr/io.h>
#include <stdint.h>

namespace hal {
namespace detail {
// Interrupts off for a scope, the previous state back after it (the locks of edge_ring.h and
// twi_async.h).
struct IrqGuard {
  uint8_t sreg;
  IrqGuard() : sreg(SREG) { cli(); }
  ~IrqGuard() { SREG = sreg; }
};
// The time base read from inside an ISR (interrupts already off).
uint32_t now_ticks_irqs_off();
// Timer5 overflows counted by TIMER5_OVF_vect (clock_avr.cpp); the receiver ISR stores its low half.
extern volatile uint32_t g_timer5_overflows;
// Timer5 compare B, lead_ticks before each loop tick (after clock::start_tick): false when off.
bool clock_set_pre_tick(uint16_t lead_ticks);
// From that compare ISR: the queued TWI reads go on the bus (i2c_avr.cpp).
void i2c_start_queued_irqs_off();
}  // namespace detail
}  // namespace hal
