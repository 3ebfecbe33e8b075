// SPDX-License-Identifier: BSD-3-Clause
// adxl345_model.h - register-level ADXL345 (datasheet Rev. E), as its I2C master sees it.
//
// Modelled: DEVID 0xE5; power-on defaults (standby, BW_RATE 0x0A, INT_SOURCE 0x02); reserved
// registers 0x01-0x1C read 0 and ignore writes; read-only registers ignore writes; multi-byte
// reads and writes auto-increment; OFSX/OFSY/OFSZ at 15.6 mg/LSB; BW_RATE output data rate
// (3200 Hz / 2^(15 - code)); POWER_CTL Measure (samples only while set, the first one period
// after it is set); DATA_FORMAT range, FULL_RES (3.9 mg/LSB, 10 + range bits) or 10-bit
// (256 LSB/g at +-2 g, halving per range step), JUSTIFY (left-justified), saturation at the
// range; INT_SOURCE DATA_READY set by a sample and cleared by reading the data, Overrun when a
// sample replaces unread data. Not modelled: FIFO, tap/activity/free-fall, interrupts, self-test.
#pragma once

#include "register_device.h"

namespace devices {

class Adxl345Model : public RegisterDevice {
 public:
  static constexpr uint8_t kAddress = 0x53;

  Adxl345Model() { power_cycle(); }

  // What the proof mass feels, along the chip's own axes (lying flat and still, chip z up:
  // (0, 0, +9.80665)).
  void set_specific_force_m_s2(double x, double y, double z) { force_ = {x, y, z}; }
  void set_noise_m_s2(double rms, uint32_t seed = 1) {
    noise_ = rms;
    seed_noise(seed);
  }
  // Scale, misalignment and zero-g offset (m/s^2), along the chip's axes.
  void set_errors(const LinearErrors& e) { errors_ = e; }
  const LinearErrors& errors() const { return errors_; }
  // Another chip answering at this address (for wrong-ID tests).
  void set_device_id(uint8_t id) {
    device_id_ = id;
    regs_[0] = id;
  }

  void power_cycle() override;

  uint8_t reg(uint8_t r) const { return regs_[r & 0x3F]; }
  bool measuring() const { return (regs_[0x2D] & 0x08) != 0; }
  double output_data_rate_hz() const;
  uint32_t samples() const { return samples_; }
  int16_t output(int axis) const;  // the value in DATAX/Y/Z as the chip holds it now

 protected:
  uint8_t read_register(uint8_t reg) override;
  void write_register(uint8_t reg, uint8_t value) override;
  void on_time() override;

 private:
  void sample();
  uint64_t period_us() const;

  std::array<uint8_t, 64> regs_{};
  std::array<double, 3> force_{{0.0, 0.0, 0.0}};
  double noise_ = 0;
  LinearErrors errors_;
  uint64_t next_sample_us_ = 0;
  uint32_t samples_ = 0;
  uint8_t device_id_ = 0xE5;
};

}  // namespace devices
