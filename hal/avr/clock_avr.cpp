// SPDX-License-Identifier: BSD-3-Clause
// Timer5: free-running at clk/8 for the time base, compare unit A for the loop tick.
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <util/atomic.h>

#include "clock_compose.h"
#include "hal/clock.h"
#include "hal_avr_internal.h"

namespace hal {
namespace detail {
volatile uint32_t g_timer5_overflows = 0;
}  // namespace detail
}  // namespace hal

namespace {
using hal::detail::g_timer5_overflows;
volatile uint16_t g_tick_period = 0;
volatile uint16_t g_ticks_pending = 0;
}  // namespace

ISR(TIMER5_OVF_vect) { g_timer5_overflows = g_timer5_overflows + 1; }

// Compare B runs a fixed lead before every tick (hal::i2c::start_before_tick): it puts the queued
// sensor reads on the bus, so they are in when the iteration starts.
ISR(TIMER5_COMPB_vect) {
  OCR5B = (uint16_t)(OCR5B + g_tick_period);
  hal::detail::i2c_start_queued_irqs_off();
}

ISR(TIMER5_COMPA_vect) {
  OCR5A = (uint16_t)(OCR5A + g_tick_period);
  uint16_t p = g_ticks_pending;
  if (p != 0xFFFF) g_ticks_pending = (uint16_t)(p + 1);
}

namespace hal {
namespace detail {
uint32_t now_ticks_irqs_off() {
  uint16_t tcnt = TCNT5;
  bool pending = TIFR5 & (1 << TOV5);
  return compose_ticks(g_timer5_overflows, tcnt, pending);
}
}  // namespace detail

namespace clock {

void init() {
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    TCCR5A = 0;
    TCCR5B = 0;
    TCNT5 = 0;
    g_timer5_overflows = 0;
    TIFR5 = (1 << TOV5) | (1 << OCF5A);
    TIMSK5 = (1 << TOIE5);
    TCCR5B = (1 << CS51);  // clk/8: 2 MHz
  }
  set_sleep_mode(SLEEP_MODE_IDLE);
}

uint32_t now_ticks() {
  uint32_t t;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { t = detail::now_ticks_irqs_off(); }
  return t;
}

uint32_t now_us() {
  uint32_t t;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    uint16_t tcnt = TCNT5;
    bool pending = TIFR5 & (1 << TOV5);
    t = detail::compose_us(g_timer5_overflows, tcnt, pending);
  }
  return t;
}

void delay_us(uint32_t us) {
  uint32_t start = now_ticks();
  uint32_t span = us * kTicksPerUs;
  while (now_ticks() - start < span) {
  }
}

bool start_tick(uint16_t period_ticks) {
  if (period_ticks < 100) return false;  // under 50 us the ISR itself would eat the loop
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    g_tick_period = period_ticks;
    g_ticks_pending = 0;
    OCR5A = (uint16_t)(TCNT5 + period_ticks);
    TIFR5 = (1 << OCF5A);
    TIMSK5 |= (1 << OCIE5A);
  }
  return true;
}

}  // namespace clock

namespace detail {
bool clock_set_pre_tick(uint16_t lead_ticks) {
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    TIMSK5 &= (uint8_t) ~(1 << OCIE5B);
    if (lead_ticks == 0 || !(TIMSK5 & (1 << OCIE5A)) || lead_ticks >= g_tick_period) return false;
    OCR5B = (uint16_t)(OCR5A - lead_ticks);
    TIFR5 = (1 << OCF5B);
    TIMSK5 |= (1 << OCIE5B);
  }
  return true;
}
}  // namespace detail

namespace clock {

uint16_t take_ticks() {
  uint16_t n;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    n = g_ticks_pending;
    g_ticks_pending = 0;
  }
  return n;
}

uint16_t wait_tick() {
  for (;;) {
    cli();
    uint16_t n = g_ticks_pending;
    if (n) {
      g_ticks_pending = 0;
      sei();
      return n;
    }
    // sei; sleep is atomic on the AVR: an interrupt pending at sei wakes the sleep at once.
    sleep_enable();
    sei();
    sleep_cpu();
    sleep_disable();
  }
}

}  // namespace clock
}  // namespace hal
