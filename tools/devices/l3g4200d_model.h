// SPDX-License-Identifier: BSD-3-Clause
// l3g4200d_model.h - register-level L3G4200D (datasheet Doc ID 17116 Rev 3), as its I2C master
// sees it.
//
// Modelled: WHO_AM_I 0xD3; power-on CTRL_REG1 = 0x07 (power-down); the sub-address MSB selects
// auto-increment (without it every byte of a burst is the same register); CTRL_REG1 output data
// rate (100/200/400/800 Hz), PD (normal mode) and per-axis enables; CTRL_REG4 full scale
// (8.75/17.5/70 mdps/digit, 2000 dps for FS = 11 too), BLE (byte order) and BDU (an axis's
// output is not replaced between reading its low and its high byte); saturation at +-32767;
// STATUS_REG per-axis and ZYXDA new-data flags, cleared by reading the axis's high byte, and
// overrun flags when a sample replaces unread data; OUT_TEMP at -1 LSB/degC. Not modelled:
// the bandwidth filters (the physical input is taken as already band-limited), HPF, FIFO,
// interrupts, self-test, the power-up settling time.
#pragma once

#include "register_device.h"

namespace devices {

class L3g4200dModel : public RegisterDevice {
 public:
  static constexpr uint8_t kAddress = 0x69;

  L3g4200dModel() { power_cycle(); }

  // Angular rate about the chip's own axes, rad/s (right-handed).
  void set_rate_rad_s(double x, double y, double z) { rate_ = {x, y, z}; }
  // Zero-rate level (the bias the chip adds), rad/s; the datasheet allows +-15 dps at 500 dps.
  void set_zero_rate_level_rad_s(double x, double y, double z) { zero_rate_ = {x, y, z}; }
  void set_noise_rad_s(double rms, uint32_t seed = 2) {
    noise_ = rms;
    seed_noise(seed);
  }
  void set_temperature_c(double t) { temperature_c_ = t; }
  void set_device_id(uint8_t id) {
    device_id_ = id;
    regs_[0x0F] = id;
  }

  void power_cycle() override;

  uint8_t reg(uint8_t r) const { return regs_[r & 0x7F]; }
  bool powered() const { return (regs_[0x20] & 0x08) != 0; }
  double output_data_rate_hz() const;
  double dps_per_digit() const;
  uint32_t samples() const { return samples_; }
  int16_t output(int axis) const;

 protected:
  uint8_t read_register(uint8_t reg) override;
  void write_register(uint8_t reg, uint8_t value) override;
  void on_time() override;
  void set_subaddress(uint8_t byte) override;
  uint8_t next_pointer(uint8_t reg) const override { return (uint8_t)((reg + 1) & 0x7F); }
  void on_transaction_end() override;

 private:
  void sample();
  void place(int axis, int16_t value);
  uint64_t period_us() const;

  std::array<uint8_t, 128> regs_{};
  std::array<double, 3> rate_{{0.0, 0.0, 0.0}};
  std::array<double, 3> zero_rate_{{0.0, 0.0, 0.0}};
  std::array<int16_t, 3> pending_{{0, 0, 0}};
  double noise_ = 0;
  double temperature_c_ = 25.0;
  uint64_t next_sample_us_ = 0;
  uint32_t samples_ = 0;
  uint8_t held_ = 0;  // BDU: axes whose low byte was read and high byte not yet
  uint8_t pending_mask_ = 0;
  uint8_t device_id_ = 0xD3;
};

}  // namespace devices
