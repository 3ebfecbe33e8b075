// SPDX-License-Identifier: BSD-3-Clause
// eeprom_range.h - bounds check shared by both EEPROM implementations.
#pragma once

#include <stdint.h>

#include "hal/eeprom.h"

namespace hal {
namespace detail {
inline bool eeprom_in_range(uint16_t address, uint16_t length) {
  return length <= eeprom::kSizeBytes && address <= eeprom::kSizeBytes - length;
}
}  // namespace detail
}  // namespace hal
