// SPDX-License-Identifier: BSD-3-Clause
// spi_divider.h - the SPI clock divider choice shared by both implementations.
#pragma once

#include <stdint.h>

namespace hal {
namespace detail {

// The fastest of F_CPU / {2, 4, 8, 16, 32, 64, 128} not above clock_hz (the slowest if none is):
// returns its index 0..6 (divider 2 << index) and the frequency it gives in *actual_hz.
inline uint8_t spi_divider_index(uint32_t f_cpu, uint32_t clock_hz, uint32_t* actual_hz) {
  uint8_t i = 0;
  uint32_t f = f_cpu / 2;
  while (i < 6 && f > clock_hz) {
    ++i;
    f /= 2;
  }
  *actual_hz = f;
  return i;
}

}  // namespace detail
}  // namespace hal
