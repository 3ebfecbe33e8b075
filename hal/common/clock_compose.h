// SPDX-License-Identifier: BSD-3-Clause
// clock_compose.h - the 32-bit time stamps built from Timer5 (16 bits) and the overflow count.
//
// The reader holds interrupts off, reads TCNT first and TOV second. An overflow that happened
// before the TCNT read but whose ISR has not run yet shows as TOV set with a small TCNT; one that
// happened between the two reads shows TOV set with TCNT near 0xFFFF, and must not be counted.
#pragma once

#include <stdint.h>

namespace hal {
namespace detail {

inline uint32_t overflows_seen(uint32_t overflows, uint16_t tcnt, bool tov_pending) {
  return (tov_pending && tcnt < 0x8000u) ? overflows + 1 : overflows;
}

// 0.5 us ticks, wrapping at 2^32.
inline uint32_t compose_ticks(uint32_t overflows, uint16_t tcnt, bool tov_pending) {
  return (overflows_seen(overflows, tcnt, tov_pending) << 16) | tcnt;
}

// Microseconds, wrapping at 2^32: the overflow count carries the 33rd tick bit, so the result is
// a full 32-bit microsecond counter and wrap-safe differences stay valid across its wrap.
inline uint32_t compose_us(uint32_t overflows, uint16_t tcnt, bool tov_pending) {
  return (overflows_seen(overflows, tcnt, tov_pending) << 15) | (uint32_t)(tcnt >> 1);
}

}  // namespace detail
}  // namespace hal
