// SPDX-License-Identifier: BSD-3-Clause
// sensor_bus.h - what the four GY-80 drivers share: their error codes, their health counters,
// and a link to one I2C address whose transfers carry deadlines sized to the bytes they move.
#pragma once

#include <stdint.h>

#include "hal/i2c.h"
#include "quad_types.h"

namespace imu {

enum class Error : uint8_t {
  kNone = 0,
  kBus,             // a transfer failed; Health::last_status says how (NACK, timeout, ...)
  kWrongChipId,     // something answered at the address, but its ID register is not this chip's
  kBadCalibration,  // BMP085 EEPROM word 0x0000 or 0xFFFF (the datasheet's communication check)
  kConfigLost,      // a configuration register no longer holds what init wrote: the chip reset
  kStale,           // the chip stopped producing new samples
  kBadData,         // a value no working chip produces (BMP085 pressure outside 300..1100 hPa)
  kBadConfig,       // the requested configuration is not one the chip has
  kNotInitialized,  // fetch before a successful init
};
const char* error_name(Error error);  // in program memory

// Counters saturate at 0xFFFF instead of wrapping, so a long flight never shows "0 failures".
struct Health {
  uint16_t transfers;
  uint16_t failures;    // failed transfers plus failed checks (ID, config read-back, stale)
  uint16_t nacks;       // address and data NACKs: the device is absent or refusing
  uint16_t timeouts;    // deadlines passed, bus errors and lost arbitration: the bus is sick
  uint16_t reinits;     // successful initialisations after the first
  uint16_t recoveries;  // bus recoveries requested because this sensor went unhealthy
  hal::i2c::Status last_status;
  Error last_error;
  uint8_t consecutive_failures;
  bool healthy;
};

// Fixed part of every transfer deadline: START, STOP and the CPU's polling between bytes.
constexpr uint16_t kTimeoutBaseUs = 100;

inline void saturating_increment(uint16_t& counter) {
  if (counter != 0xFFFF) ++counter;
}

// Transfers to one device. The deadline of each transfer is a base plus 1.5 times the time its
// bytes take on the wire at the configured SCL rate: a dead or stuck bus costs a bounded,
// small fraction of the loop, never the HAL's generic 2 ms per call.
class Link {
 public:
  explicit Link(uint8_t address) : address_(address) {}

  // SCL rate the bus runs at (hal::i2c::init); sets the per-byte deadline budget.
  void set_bus_clock_hz(uint32_t hz);

  hal::i2c::Status read(uint8_t reg, uint8_t* data, uint8_t length);
  hal::i2c::Status write(uint8_t reg, uint8_t value);
  // read() in two halves, run by the TWI interrupt in between (hal::i2c::queue_read): queue()
  // false means nothing was queued; finish() waits, counts and returns as read() would; discard()
  // settles a queued read whose bytes nobody wants, counting nothing.
  bool queue(hal::i2c::ReadJob& job, uint8_t reg, uint8_t* data, uint8_t length) const;
  hal::i2c::Status finish(hal::i2c::ReadJob& job) { return account(hal::i2c::finish(job)); }
  static void discard(hal::i2c::ReadJob& job) { (void)hal::i2c::finish(job); }

  // Deadline for a transfer moving `bytes` bytes including address bytes and the register.
  uint16_t timeout_us(uint8_t bytes) const;

  uint8_t address() const { return address_; }
  Health& health() { return health_; }
  const Health& health() const { return health_; }

  // Bookkeeping for a failed check that was not a transfer (ID, read-back, stale data).
  void count_failure(Error error);
  // The same, returning the error: `return link_.fail(Error::kConfigLost);`.
  Error fail(Error error) {
    count_failure(error);
    return error;
  }
  // Reads a one-byte ID register: kNone when it holds `expected`, kBus, or kWrongChipId (counted).
  Error check_id(uint8_t reg, uint8_t expected);

 private:
  hal::i2c::Status account(hal::i2c::Status status);

  uint8_t address_;
  uint8_t byte_us_x2_ = 45;  // one byte (9 bits) at 400 kHz is 22.5 us; stored doubled
  Health health_ = {};
};

// What the three-axis drivers (ADXL345, L3G4200D, HMC5883L) share: their link, the last raw
// sample in body-independent chip axes x, y, z, and whether init succeeded.
class TriaxialSensor {
 public:
  const int16_t* raw() const { return raw_; }
  bool initialized() const { return initialized_; }
  Link& link() { return link_; }
  const Link& link() const { return link_; }

 protected:
  explicit TriaxialSensor(uint8_t address) : link_(address) {}
  // x, y, z from six bytes, each axis low byte first (ADXL345, L3G4200D with BLE = 0).
  void store_le(const uint8_t* p);
  quad::Vec3f scaled(float lsb) const { return {raw_[0] * lsb, raw_[1] * lsb, raw_[2] * lsb}; }

  Link link_;
  int16_t raw_[3] = {0, 0, 0};
  bool initialized_ = false;
};

}  // namespace imu
