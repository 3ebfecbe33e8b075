// SPDX-License-Identifier: BSD-3-Clause
// uart_baud.h - the USART divider in double-speed (U2X) mode.
#pragma once

#include <stdint.h>

namespace hal {
namespace detail {

// UBRR = round(F_CPU / (8 baud)) - 1. Returns false if the divider does not fit 12 bits or the
// resulting rate is more than 3% off (the receiver's tolerance for 8N1 is about +-4.5% total).
inline bool ubrr_u2x(uint32_t f_cpu, uint32_t baud, uint16_t& ubrr) {
  if (baud == 0 || baud > f_cpu / 8) return false;
  uint32_t div = (f_cpu + 4 * baud) / (8 * baud);
  if (div == 0 || div > 4096) return false;
  uint32_t actual = f_cpu / (8 * div);
  uint32_t err = actual > baud ? actual - baud : baud - actual;
  if (err * 100 > baud * 3) return false;
  ubrr = (uint16_t)(div - 1);
  return true;
}

}  // namespace detail
}  // namespace hal
