// SPDX-License-Identifier: BSD-3-Clause
// clock.h - time base and the main-loop tick, from Timer5 at clk/8 (0.5 us per tick).
//
// Timestamps are 32-bit and wrap (ticks every 2147 s, microseconds every 71.6 min); compare
// them only with the helpers below, never with < on raw values.
#pragma once

#include <stdint.h>

#include "hal/board.h"

namespace hal {
namespace clock {

constexpr uint32_t kCpuCyclesPerTick = 8;  // Timer5's clk/8 prescaler (clock_avr.cpp)
constexpr uint32_t kTickHz = board::kCpuHz / kCpuCyclesPerTick;
constexpr uint32_t kTicksPerUs = kTickHz / 1000000UL;
// The 0.5 us tick is built into the time base (clock_compose.h halves ticks to microseconds) and
// the pulse widths: another F_CPU needs those changed too, so it stops the build here.
static_assert(kTickHz == 2000000UL, "the time base assumes 0.5 us ticks: F_CPU / 8 must be 2 MHz");

// Starts the free-running time base. Interrupts must be enabled for it to keep counting.
void init();

// 0.5 us ticks since init, wrapping at 2^32.
uint32_t now_ticks();
// Microseconds since init, wrapping at 2^32 (a true 32-bit wrap, not ticks/2).
uint32_t now_us();

// Busy-waits at least `us` microseconds (start-up and bus recovery only; never in the loop).
void delay_us(uint32_t us);

// Periodic loop tick from the Timer5 compare unit. period_ticks in 0.5 us ticks, at most 65535
// (so loop rates from 31 Hz up). Returns false and starts nothing if out of range.
bool start_tick(uint16_t period_ticks);
// Sleeps (CPU idle) until at least one tick is pending, then returns how many ticks fired since
// the previous call: 1 normally, more when the loop overran its period.
uint16_t wait_tick();
// Ticks fired since the previous wait_tick()/take_ticks() without sleeping (0 if none).
uint16_t take_ticks();

}  // namespace clock

// Wrap-safe time arithmetic, valid while the two stamps are less than half the wrap apart.
inline int32_t time_diff(uint32_t later, uint32_t earlier) { return (int32_t)(later - earlier); }
inline bool time_reached(uint32_t now, uint32_t deadline) { return time_diff(now, deadline) >= 0; }

}  // namespace hal
