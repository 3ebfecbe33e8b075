// SPDX-License-Identifier: BSD-3-Clause
// host_internal.h - what the host HAL files share: each module's power-on reset.
#pragma once

namespace hal {
namespace fake {
namespace detail {
void reset_clock();
void reset_uart();
void reset_i2c();
void reset_spi();
void reset_esc();
void reset_pulse_capture();
void reset_gpio();
void reset_system();
void reset_eeprom();
void reset_peripherals();  // all of the above but the EEPROM (it keeps its cells over a reset)
}  // namespace detail
}  // namespace fake
}  // namespace hal
