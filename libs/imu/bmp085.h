// SPDX-License-Identifier: BSD-3-Clause
// bmp085.h - Bosch BMP085 barometer on I2C (datasheet BST-BMP085-DS000-05).
//
// init: chip ID register 0xD0 must read 0x55; the 11 calibration words (0xAA..0xBF, big-endian)
// are read and checked (none may be 0x0000 or 0xFFFF). Conversions take 4.5 ms (temperature)
// and 4.5/7.5/13.5/25.5 ms (pressure, oss 0..3), so measuring is a state machine advanced by
// step(now_us) once per loop: each step either does nothing (conversion still running) or reads
// the finished result and starts the next conversion; it never waits. A temperature is taken
// every `pressures_per_temperature` pressures (temperature drifts slowly; each costs a cycle).
// Compensation is the datasheet's integer algorithm, with its divisions by powers of two done as
// arithmetic shifts as in Bosch's reference code: that is what makes the datasheet's own example
// come out at p = 69964 Pa (C's truncating division would give 69965).
#pragma once

#include <stdint.h>

#include "quad_types.h"
#include "sensor_bus.h"

namespace imu {

class Bmp085 {
 public:
  static constexpr uint8_t kAddress = 0x77;
  static constexpr uint8_t kChipId = 0x55;
  static constexpr uint8_t kRegChipId = 0xD0;
  static constexpr uint8_t kRegCalibration = 0xAA;
  static constexpr uint8_t kRegControl = 0xF4;
  static constexpr uint8_t kRegResult = 0xF6;
  static constexpr uint8_t kCmdTemperature = 0x2E;
  static constexpr uint8_t kCmdPressure = 0x34;  // | oss << 6

  struct Calibration {
    int16_t ac1, ac2, ac3;
    uint16_t ac4, ac5, ac6;
    int16_t b1, b2, mb, mc, md;
  };
  struct Config {
    uint8_t oss = 3;                         // ultra high resolution: 0.03 hPa RMS noise, 25.5 ms
    uint8_t pressures_per_temperature = 25;  // about one temperature a second
    uint16_t margin_us = 1000;               // added to each maximum conversion time
  };
  enum class Phase : uint8_t { kIdle, kTemperature, kPressure };

  Bmp085() : link_(kAddress) {}

  // Bus I/O: ID and calibration. Starts no conversion (the first step() does).
  Error init(const Config& config);
  Error init();  // with the default Config
  // Advances the conversion cycle. At most one read and one write; none while converting.
  Error step(uint32_t now_us);
  // Whether step(now_us) would touch the bus (a result is ready, or nothing is running).
  bool due(uint32_t now_us) const;

  // A pressure computed since the last get(). get() clears it. No bus I/O.
  bool fresh() const { return fresh_; }
  void get(quad::BaroSample& out);

  uint8_t samples() const { return samples_; }  // pressures computed so far, wrapping
  int32_t pressure_pa() const { return pressure_pa_; }
  int16_t temperature_01c() const { return temperature_01c_; }
  int32_t ut() const { return ut_; }
  int32_t up() const { return up_; }
  Phase phase() const { return phase_; }
  const Calibration& calibration() const { return cal_; }
  bool initialized() const { return initialized_; }
  Link& link() { return link_; }
  const Link& link() const { return link_; }

  // Maximum conversion time of a pressure measurement at this oversampling (datasheet Table 3).
  static uint16_t pressure_conversion_us(uint8_t oss);
  static constexpr uint16_t kTemperatureConversionUs = 4500;

  // The datasheet's compensation (section 3.5). t_01c in 0.1 degC, p_pa in Pa. False (and both
  // zero) when an intermediate leaves the range a working chip produces: -50..100 degC, or a
  // zero divisor, which is also what keeps every int32 product from overflowing.
  static bool compensate(const Calibration& cal, uint8_t oss, int32_t ut, int32_t up, int32_t& t_01c, int32_t& p_pa);

 private:
  Error start(uint8_t command, uint32_t now_us);
  Error fail(Error error);

  Link link_;
  Calibration cal_ = {};
  int32_t ut_ = 0;
  int32_t up_ = 0;
  int32_t pressure_pa_ = 0;
  int16_t temperature_01c_ = 0;
  uint32_t started_us_ = 0;
  uint32_t read_us_ = 0;
  uint16_t wait_us_ = 0;
  uint16_t margin_us_ = 1000;
  uint8_t oss_ = 3;
  uint8_t pressures_per_temperature_ = 25;
  uint8_t pressures_since_temperature_ = 0;
  uint8_t samples_ = 0;
  Phase phase_ = Phase::kIdle;
  bool have_temperature_ = false;
  bool fresh_ = false;
  bool initialized_ = false;
};

}  // namespace imu
