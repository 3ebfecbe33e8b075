// SPDX-License-Identifier: BSD-3-Clause
// spi.h - SPI master on MISO 50 (PB3), MOSI 51 (PB2), SCK 52 (PB1), SS 53 (PB0).
//
// SS (PB0) is driven as an output: in master mode an input SS pulled low would silently drop
// the unit into slave mode. The caller selects its device with a gpio pin of its own.
#pragma once

#include <stdint.h>

namespace hal {
namespace spi {

// clock_hz is rounded down to F_CPU / {2,4,8,16,32,64,128}; mode 0 (CPOL 0, CPHA 0).
void init(uint32_t clock_hz);
// The SCK frequency actually set by the last init().
uint32_t clock_hz();
uint8_t transfer(uint8_t out);
// Full duplex over a buffer; `in` may be null (write only) and `out` may be null (sends 0xFF).
void transfer(const uint8_t* out, uint8_t* in, uint16_t length);

}  // namespace spi
}  // namespace hal
