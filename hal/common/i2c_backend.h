// SPDX-License-Identifier: BSD-3-Clause
// i2c_backend.h - the one entry point each HAL implementation provides for hal::i2c; the public
// calls (write, read, read_registers, ...) are built on it once, in hal_common.cpp.
#pragma once

#include <stdint.h>

#include "hal/i2c.h"

namespace hal {
namespace detail {
// Runs one transaction through twi::Master and counts its outcome in i2c_stats().
i2c::Status i2c_transfer(uint8_t address, const uint8_t* wdata, uint8_t wlen, uint8_t* rdata, uint8_t rlen,
                         uint16_t timeout_us);
i2c::Stats& i2c_stats();
}  // namespace detail
}  // namespace hal
