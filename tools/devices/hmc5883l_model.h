// SPDX-License-Identifier: BSD-3-Clause
// hmc5883l_model.h - register-level HMC5883L (datasheet Form #900405 Rev E), as its I2C master
// sees it.
//
// Modelled: identification "H43" (registers 10-12); power-on CRA 0x10, CRB 0x20, mode 0x01
// (single measurement); the pointer advances after each byte, from 8 back to 3 (so repeated
// 6-byte reads need no re-pointing, as the datasheet's operational example relies on) and from
// 12 and above to 0; invalid locations read 0 and ignore writes. Continuous mode measures at the
// CRA output rate, the first set 2/f_DO after the mode or configuration write; single mode
// measures once 6 ms after the write, then goes idle (mode 0x03). Data in X, Z, Y order, big-
// endian, at the CRB gain (1370 ... 230 LSB/Ga); a channel outside -2048..2047 reads -4096.
// Averaging (MA) divides the noise by sqrt(n). Positive/negative bias (MS = 01/10) adds the
// self-test field (+-1.16 Ga on X and Y, +-1.08 Ga on Z). LOCK: after the mode register or some
// but not all data registers were read, no new data is placed until all six are read (or mode
// or CRA is written). RDY is set by new data and cleared by reading a data register.
#pragma once

#include "register_device.h"

namespace devices {

class Hmc5883lModel : public RegisterDevice {
 public:
  static constexpr uint8_t kAddress = 0x1E;

  Hmc5883lModel() { power_cycle(); }

  // Field along the chip's own axes, gauss.
  void set_field_gauss(double x, double y, double z) { field_ = {x, y, z}; }
  void set_noise_gauss(double rms, uint32_t seed = 3) {
    noise_ = rms;
    seed_noise(seed);
  }
  // Soft iron (matrix) and hard iron (offset, gauss) of the craft around the chip, along its axes.
  void set_errors(const LinearErrors& e) { errors_ = e; }
  const LinearErrors& errors() const { return errors_; }
  void set_id(uint8_t a, uint8_t b, uint8_t c) { id_ = {a, b, c}; }

  void power_cycle() override;

  uint8_t reg(uint8_t r) const { return r < 13 ? regs_[r] : 0; }
  double output_data_rate_hz() const;
  uint16_t lsb_per_gauss() const;
  bool locked() const { return locked_; }
  uint32_t measurements() const { return measurements_; }
  int16_t output(int axis) const;  // axis 0 = X, 1 = Y, 2 = Z (registers 3-4, 7-8, 5-6)

 protected:
  uint8_t read_register(uint8_t reg) override;
  void write_register(uint8_t reg, uint8_t value) override;
  void on_time() override;
  uint8_t next_pointer(uint8_t reg) const override;

 private:
  void measure();
  void schedule_after_write();

  std::array<uint8_t, 13> regs_{};
  std::array<double, 3> field_{{0.0, 0.0, 0.0}};
  std::array<uint8_t, 3> id_{{'H', '4', '3'}};
  double noise_ = 0;
  LinearErrors errors_;
  uint64_t next_measurement_us_ = 0;
  bool measurement_pending_ = false;
  uint32_t measurements_ = 0;
  uint8_t data_read_mask_ = 0;  // data registers 3..8 read since the last placement
  bool locked_ = false;
};

}  // namespace devices
