// SPDX-License-Identifier: BSD-3-Clause
// i2c_device.h - a register-level I2C slave model, seen from the bus (host only).
//
// The host HAL's emulated TWI unit drives these, and so can a simulator bridging simavr's TWI:
// one model of an ADXL345 or BMP085 serves unit tests and simulated flights alike.
#pragma once

#include <stdint.h>

namespace hal {
namespace fake {

class I2cDevice {
 public:
  virtual ~I2cDevice() = default;
  // A START or repeated START addressed to this device; false NACKs the address.
  virtual bool on_start(bool read) = 0;
  // A byte written by the master; false NACKs it.
  virtual bool on_write(uint8_t byte) = 0;
  // A byte the master clocks out of the device; master_acks is false on the last byte.
  virtual uint8_t on_read(bool master_acks) = 0;
  virtual void on_stop() {}
};

}  // namespace fake
}  // namespace hal
