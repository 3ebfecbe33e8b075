// SPDX-License-Identifier: BSD-3-Clause
// regbit.h - one bit of an I/O register as simavr describes it (avr_regbit_t), for the units
// that register their own interrupt vectors.
#pragma once

#include <sim_avr.h>
#include <sim_regbit.h>

namespace avrsim {

inline avr_regbit_t regbit(uint16_t data_address, uint8_t bit) {
  avr_regbit_t r;
  r.reg = data_address;
  r.bit = bit;
  r.mask = 1;
  return r;
}

}  // namespace avrsim
