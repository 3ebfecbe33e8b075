// SPDX-License-Identifier: BSD-3-Clause
// register_device.h - the I2C slave side every register-level sensor model shares: the
// sub-address byte, the register pointer and its auto-increment, fault injection, and time.
//
// Models never read a clock. Whoever drives them (a unit test, the simulator) moves their time
// with set_time_us()/advance_us(); conversions and output data rates run on that time only.
#pragma once

#include <stdint.h>

#include <array>
#include <random>

#include "i2c_device.h"

namespace devices {

// The errors a real sensor adds to what it measures, along its own axes: reading = matrix *
// truth + offset. For an accelerometer the matrix is its scale factors and the misalignment of
// its axes and the offset its zero-g bias; for a compass, the soft iron near it (and its own
// gain errors) and the hard iron (offset). Identity and zero: a perfect sensor.
struct LinearErrors {
  std::array<std::array<double, 3>, 3> matrix{{{{1, 0, 0}}, {{0, 1, 0}}, {{0, 0, 1}}}};
  std::array<double, 3> offset{{0, 0, 0}};
  std::array<double, 3> apply(const std::array<double, 3>& truth) const {
    std::array<double, 3> r;
    for (int i = 0; i < 3; ++i) {
      r[i] = offset[i];
      for (int j = 0; j < 3; ++j) r[i] += matrix[i][j] * truth[j];
    }
    return r;
  }
};

class RegisterDevice : public hal::fake::I2cDevice {
 public:
  // ---- hal::fake::I2cDevice: what the bus sees ----
  bool on_start(bool read) override;
  bool on_write(uint8_t byte) override;
  uint8_t on_read(bool master_acks) override;
  void on_stop() override;

  // ---- time ----
  // Moves the model to absolute time t_us (a time before the current one is ignored): samples
  // due in between are taken, conversions due are finished.
  void set_time_us(uint64_t t_us);
  void advance_us(uint64_t dt_us) { set_time_us(time_us_ + dt_us); }
  uint64_t time_us() const { return time_us_; }

  // ---- faults ----
  // Back to the power-on register values, as after a brown-out or a reconnected board.
  virtual void power_cycle() = 0;
  // Does not acknowledge its address: the board's connector was pulled.
  void set_absent(bool absent) { absent_ = absent; }
  bool absent() const { return absent_; }
  // Acknowledges its address but refuses every data byte written to it.
  void set_nack_writes(bool nack) { nack_writes_ = nack; }

  // ---- what the bus did, for tests ----
  uint32_t transactions() const { return transactions_; }         // STARTs it acknowledged
  uint32_t reads_of(uint8_t reg) const { return reads_[reg]; }    // bytes read at each register
  uint32_t writes_of(uint8_t reg) const { return writes_[reg]; }  // bytes written to each register
  uint8_t pointer() const { return pointer_; }

 protected:
  RegisterDevice() = default;

  virtual uint8_t read_register(uint8_t reg) = 0;
  virtual void write_register(uint8_t reg, uint8_t value) = 0;
  // Time moved from the previous value to time_us(); take samples, finish conversions.
  virtual void on_time() = 0;
  // The first byte after SLA+W. Default: it is the register, and access auto-increments.
  virtual void set_subaddress(uint8_t byte);
  // Where the pointer goes after an access at `reg`. Default: reg + 1 (when auto-increment is on).
  virtual uint8_t next_pointer(uint8_t reg) const { return (uint8_t)(reg + 1); }
  virtual void on_transaction_end() {}

  // Gaussian noise with a fixed seed, so simulated runs repeat exactly.
  void seed_noise(uint32_t seed) { rng_.seed(seed); }
  double gaussian(double rms);

  uint8_t pointer_ = 0;
  bool auto_increment_ = true;

 private:
  void step_pointer();

  uint64_t time_us_ = 0;
  // NOLINTNEXTLINE(cert-msc51-cpp): a device model repeats exactly (seed_noise() sets another seed)
  std::mt19937 rng_{1};
  std::array<uint32_t, 256> reads_{};
  std::array<uint32_t, 256> writes_{};
  uint32_t transactions_ = 0;
  bool expect_subaddress_ = false;
  bool absent_ = false;
  bool nack_writes_ = false;
};

// Rounds to the nearest count and clamps to [lo, hi].
int32_t quantize(double value, int32_t lo, int32_t hi);

}  // namespace devices
