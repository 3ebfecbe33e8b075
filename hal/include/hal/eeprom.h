// SPDX-License-Identifier: BSD-3-Clause
// eeprom.h - the ATmega2560's 4 KiB EEPROM (calibration and parameters).
#pragma once

#include <stdint.h>

#include "hal/board.h"

namespace hal {
namespace eeprom {

constexpr uint16_t kSizeBytes = board::kEepromBytes;

// Both return false (and touch nothing) when [address, address + length) is outside the EEPROM.
bool read(uint16_t address, void* data, uint16_t length);
// Writes only the bytes that differ (the cells wear out after ~100k writes). Blocks ~3.4 ms a byte
// written (ATmega2560 datasheet, table 8-2: 3.3 ms erase and write), so the loop writes one
// byte per iteration when ready() says the previous write is over (libs/storage's Writer).
bool update(uint16_t address, const void* data, uint16_t length);
// No write in progress (EEPE clear): the next update() of one byte starts at once.
bool ready();
constexpr uint32_t kWriteTime_us = 3400;

}  // namespace eeprom
}  // namespace hal
