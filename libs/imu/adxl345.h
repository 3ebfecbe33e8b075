// SPDX-License-Identifier: BSD-3-Clause
// adxl345.h - Analog Devices ADXL345 accelerometer on I2C (datasheet Rev. E register map).
//
// init: DEVID must read 0xE5; then BW_RATE, DATA_FORMAT (full resolution, range) and POWER_CTL
// (measure) are written and read back. fetch: one 7-byte burst from DATA_FORMAT (0x31) through
// DATAZ1 (0x37): the extra byte re-checks the format register every sample, so a chip that
// browned out and came back in its power-on state (standby, 10-bit +-2 g) is noticed at once
// instead of being read as zeros. get: counts to m/s^2 in the chip's own axes.
#pragma once

#include <stdint.h>

#include "quad_types.h"
#include "sensor_bus.h"

namespace imu {

class Adxl345 : public TriaxialSensor {
 public:
  static constexpr uint8_t kAddress = 0x53;  // ALT ADDRESS (SDO) low, as wired on the GY-80
  static constexpr uint8_t kDeviceId = 0xE5;
  // Registers (datasheet Table 19).
  static constexpr uint8_t kRegDevId = 0x00;
  static constexpr uint8_t kRegBwRate = 0x2C;
  static constexpr uint8_t kRegPowerCtl = 0x2D;
  static constexpr uint8_t kRegDataFormat = 0x31;
  static constexpr uint8_t kRegDataX0 = 0x32;
  static constexpr uint8_t kPowerCtlMeasure = 1u << 3;
  static constexpr uint8_t kFormatFullRes = 1u << 3;

  enum class Range : uint8_t { k2g = 0, k4g = 1, k8g = 2, k16g = 3 };
  // BW_RATE rate codes: output data rate = 3200 Hz / 2^(15 - code); bandwidth is half of it.
  enum class Rate : uint8_t { k25Hz = 0x08, k50Hz = 0x09, k100Hz = 0x0A, k200Hz = 0x0B, k400Hz = 0x0C, k800Hz = 0x0D };
  struct Config {
    Range range = Range::k16g;  // full resolution keeps 3.9 mg/LSB at any range: take headroom
    Rate rate = Rate::k100Hz;   // one new sample per 100 Hz loop, 50 Hz bandwidth
    bool full_resolution = true;
  };

  Adxl345() : TriaxialSensor(kAddress) {}

  Error init(const Config& config);
  Error init();  // with the default Config
  Error fetch();
  // fetch() in two halves, for a read queued on the bus (imu::Imu): the burst it reads, and what
  // it does with the bytes once the transfer ended with `status` (counted on the link already).
  static constexpr uint8_t kFetchRegister = kRegDataFormat;
  static constexpr uint8_t kFetchBytes = 7;
  Error accept(hal::i2c::Status status, const uint8_t* buf);
  // The last fetched sample in m/s^2, chip axes. No bus I/O.
  quad::Vec3f get_m_s2() const;

  float lsb_m_s2() const { return lsb_m_s2_; }

 private:
  float lsb_m_s2_ = 0.0f;
  uint8_t data_format_ = 0;  // what init wrote, for the read-back check
};

constexpr float kStandardGravity_m_s2 = 9.80665f;

}  // namespace imu
