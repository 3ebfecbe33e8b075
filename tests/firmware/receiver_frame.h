// SPDX-License-Identifier: BSD-3-Clause
// receiver_frame.h - one receiver frame as the pins see it, for the firmware tests: every
// channel rises at once and falls after its own pulse width, as edges on PK0..PK5 (simulated
// time moves by the longest pulse).
#pragma once

#include <algorithm>
#include <cstdint>

#include "fake_hal.h"

namespace test_support {

inline void receiver_frame(const uint16_t pulse_us[6]) {
  hal::fake::pulse_capture_set_levels(0x3F);
  uint8_t order[6] = {0, 1, 2, 3, 4, 5};
  std::sort(order, order + 6, [pulse_us](uint8_t a, uint8_t b) { return pulse_us[a] < pulse_us[b]; });
  uint8_t levels = 0x3F;
  uint32_t t = 0;
  for (uint8_t ch : order) {
    hal::fake::clock_advance_us(pulse_us[ch] - t);
    t = pulse_us[ch];
    levels &= (uint8_t) ~(1u << ch);
    hal::fake::pulse_capture_set_levels(levels);
  }
}

}  // namespace test_support
