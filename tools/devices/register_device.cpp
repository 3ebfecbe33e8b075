// SPDX-License-Identifier: BSD-3-Clause
#include "register_device.h"

#include <cmath>

namespace devices {

bool RegisterDevice::on_start(bool read) {
  if (absent_) return false;
  ++transactions_;
  expect_subaddress_ = !read;
  return true;
}

bool RegisterDevice::on_write(uint8_t byte) {
  if (nack_writes_) return false;
  if (expect_subaddress_) {
    expect_subaddress_ = false;
    set_subaddress(byte);
    return true;
  }
  ++writes_[pointer_];
  write_register(pointer_, byte);
  step_pointer();
  return true;
}

uint8_t RegisterDevice::on_read(bool /*master_acks*/) {
  ++reads_[pointer_];
  uint8_t v = read_register(pointer_);
  step_pointer();
  return v;
}

void RegisterDevice::on_stop() {
  expect_subaddress_ = false;
  on_transaction_end();
}

void RegisterDevice::set_time_us(uint64_t t_us) {
  if (t_us <= time_us_) return;
  time_us_ = t_us;
  on_time();
}

void RegisterDevice::set_subaddress(uint8_t byte) {
  pointer_ = byte;
  auto_increment_ = true;
}

void RegisterDevice::step_pointer() {
  if (auto_increment_) pointer_ = next_pointer(pointer_);
}

double RegisterDevice::gaussian(double rms) {
  if (rms <= 0) return 0;
  std::normal_distribution<double> d(0.0, rms);
  return d(rng_);
}

int32_t quantize(double value, int32_t lo, int32_t hi) {
  if (std::isnan(value)) return 0;
  double r = std::nearbyint(value);
  if (r < lo) return lo;
  if (r > hi) return hi;
  return (int32_t)r;
}

}  // namespace devices
