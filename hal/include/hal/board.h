// SPDX-License-Identifier: BSD-3-Clause
// board.h - the board's clock and memory sizes, as the build defines them (cmake/QuadBoard.cmake,
// one place for both builds): everything that depends on them derives from these.
#pragma once

#include <stdint.h>

#if !defined(F_CPU) || !defined(QUAD_SRAM_BYTES) || !defined(QUAD_FLASH_BYTES) || !defined(QUAD_EEPROM_BYTES)
#error "F_CPU and the QUAD_*_BYTES sizes come from the build (cmake/QuadBoard.cmake)"
#endif

namespace hal {
namespace board {

constexpr uint32_t kCpuHz = F_CPU;
constexpr uint32_t kFlashBytes = QUAD_FLASH_BYTES;
constexpr uint16_t kSramBytes = QUAD_SRAM_BYTES;
constexpr uint16_t kEepromBytes = QUAD_EEPROM_BYTES;

}  // namespace board
}  // namespace hal
