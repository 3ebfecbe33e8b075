// SPDX-License-Identifier: BSD-3-Clause
// bmp085_model.h - register-level BMP085 (datasheet BST-BMP085-DS000-05), as its I2C master
// sees it.
//
// Modelled: chip ID 0x55 at 0xD0; 11 calibration words at 0xAA-0xBF, big-endian (the
// datasheet's worked example by default); control register 0xF4: 0x2E starts a temperature
// conversion, 0x34 | oss << 6 a pressure conversion; results at 0xF6 (MSB), 0xF7 (LSB), 0xF8
// (XLSB, pressure only, UP << (8 - oss)) appear after the datasheet's maximum conversion times
// (4.5 ms; 4.5/7.5/13.5/25.5 ms) and until then the registers hold the previous result. Reads
// of the result while a conversion runs are counted (a driver that busy-waits on nothing, or
// reads early, shows up). Auto-increment on every register.
//
// The raw values are found by inverting the datasheet's compensation in double precision (no
// integer truncation), so a driver's integer compensation of them lands within a few Pa of the
// physical input without sharing any code with it.
#pragma once

#include "register_device.h"

namespace devices {

struct Bmp085Calibration {
  int16_t ac1, ac2, ac3;
  uint16_t ac4, ac5, ac6;
  int16_t b1, b2, mb, mc, md;
};

// The calibration of the datasheet's worked example (section 3.5).
constexpr Bmp085Calibration kBmp085DatasheetCalibration = {408,  -72, -14383, 32741, 32757, 23153,
                                                           6190, 4,   -32768, -8711, 2868};

class Bmp085Model : public RegisterDevice {
 public:
  static constexpr uint8_t kAddress = 0x77;

  explicit Bmp085Model(const Bmp085Calibration& cal = kBmp085DatasheetCalibration);

  void set_pressure_pa(double p) { pressure_pa_ = p; }
  void set_temperature_c(double t) { temperature_c_ = t; }
  void set_noise_pa(double rms, uint32_t seed = 4) {
    noise_pa_ = rms;
    seed_noise(seed);
  }
  void set_chip_id(uint8_t id) { chip_id_ = id; }
  void set_calibration(const Bmp085Calibration& cal);
  // Overwrite one calibration word as stored (for the 0x0000/0xFFFF communication check).
  void set_calibration_word(int index, uint16_t word);

  void power_cycle() override;

  // The datasheet's compensation in double precision: what a perfect chip reports for UT, UP.
  double temperature_c_for(double ut) const;
  double pressure_pa_for(double ut, double up, int oss) const;
  // The raw values the model produces for a physical input (inverse of the above, rounded).
  int32_t ut_for(double temperature_c) const;
  int32_t up_for(double pressure_pa, int32_t ut, int oss) const;

  bool converting() const { return converting_; }
  uint8_t control() const { return control_; }  // the last value written to 0xF4
  uint32_t temperature_conversions() const { return temperature_conversions_; }
  uint32_t pressure_conversions() const { return pressure_conversions_; }
  uint32_t early_result_reads() const { return early_reads_; }
  static uint64_t conversion_us(bool pressure, int oss);

 protected:
  uint8_t read_register(uint8_t reg) override;
  void write_register(uint8_t reg, uint8_t value) override;
  void on_time() override;

 private:
  void finish();

  std::array<uint8_t, 22> eeprom_{};
  Bmp085Calibration cal_;
  double pressure_pa_ = 101325.0;
  double temperature_c_ = 15.0;
  double noise_pa_ = 0;
  uint64_t done_us_ = 0;
  uint32_t temperature_conversions_ = 0, pressure_conversions_ = 0, early_reads_ = 0;
  uint8_t control_ = 0;
  uint8_t result_[3] = {0, 0, 0};
  uint8_t chip_id_ = 0x55;
  bool converting_ = false;
};

}  // namespace devices
