// SPDX-License-Identifier: BSD-3-Clause
// Simulated Timer5: a 16-bit counter at 2 MHz, its overflow flag and ISR, and the compare tick,
// combined by the same code as on the AVR (hal/common/clock_compose.h).
#include "clock_compose.h"
#include "fake_hal.h"
#include "hal/clock.h"
#include "host_internal.h"

namespace hal {
namespace {
uint64_t g_total = 0;           // ticks since init, the simulator's truth
uint32_t g_overflows = 0;       // what TIMER5_OVF_vect has counted
uint32_t g_held_overflows = 0;  // overflows whose ISR is being held back
bool g_hold_isr = false;
uint16_t g_tick_period = 0;
uint64_t g_next_tick = 0;
uint16_t g_ticks_pending = 0;

void advance(uint64_t ticks) {
  uint64_t before = g_total;
  g_total += ticks;
  uint32_t crossed = (uint32_t)((g_total >> 16) - (before >> 16));
  if (g_hold_isr) {
    g_held_overflows += crossed;
  } else {
    g_overflows += crossed;
  }
  while (g_tick_period && g_next_tick <= g_total) {
    if (g_ticks_pending != 0xFFFF) ++g_ticks_pending;
    g_next_tick += g_tick_period;
  }
}
}  // namespace

namespace fake {
void clock_advance_ticks(uint64_t ticks) { advance(ticks); }
void clock_advance_us(uint64_t us) { advance(us * clock::kTicksPerUs); }
void clock_set_ticks(uint64_t ticks) {
  if (ticks >= g_total) {
    advance(ticks - g_total);
  } else {
    detail::reset_clock();
    advance(ticks);
  }
}
uint64_t clock_total_ticks() { return g_total; }
void clock_hold_overflow_isr(bool hold) {
  g_hold_isr = hold;
  if (!hold) {
    g_overflows += g_held_overflows;
    g_held_overflows = 0;
  }
}
namespace detail {
void reset_clock() {
  g_total = 0;
  g_overflows = 0;
  g_held_overflows = 0;
  g_hold_isr = false;
  g_tick_period = 0;
  g_next_tick = 0;
  g_ticks_pending = 0;
}
}  // namespace detail
}  // namespace fake

namespace clock {

void init() { fake::detail::reset_clock(); }

uint32_t now_ticks() {
  // A held ISR can only ever be one overflow behind on real hardware (it runs within
  // microseconds); the TOV flag models exactly that one.
  return detail::compose_ticks(g_overflows, (uint16_t)g_total, g_held_overflows != 0);
}

uint32_t now_us() { return detail::compose_us(g_overflows, (uint16_t)g_total, g_held_overflows != 0); }

void delay_us(uint32_t us) { advance((uint64_t)us * kTicksPerUs); }

bool start_tick(uint16_t period_ticks) {
  if (period_ticks < 100) return false;
  g_tick_period = period_ticks;
  g_next_tick = g_total + period_ticks;
  g_ticks_pending = 0;
  return true;
}

uint16_t take_ticks() {
  uint16_t n = g_ticks_pending;
  g_ticks_pending = 0;
  return n;
}

uint16_t wait_tick() {
  if (!g_ticks_pending && g_tick_period) advance(g_next_tick - g_total);  // sleep to the tick
  return take_ticks();
}

}  // namespace clock
}  // namespace hal
