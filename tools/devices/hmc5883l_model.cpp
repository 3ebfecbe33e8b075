// SPDX-License-Identifier: BSD-3-Clause
#include "hmc5883l_model.h"

#include <cmath>

namespace devices {

namespace {
constexpr uint8_t kCra = 0, kCrb = 1, kMode = 2, kData = 3, kStatus = 9, kIdA = 10;
constexpr uint8_t kRdy = 0x01, kLock = 0x02;
constexpr int16_t kOverflow = -4096;
constexpr uint64_t kSingleMeasurementUs = 6000;
}  // namespace

void Hmc5883lModel::power_cycle() {
  regs_.fill(0);
  regs_[kCra] = 0x10;
  regs_[kCrb] = 0x20;
  regs_[kMode] = 0x01;
  locked_ = false;
  data_read_mask_ = 0;
  // Power-on in single mode: the datasheet's first measurement is ready after about 6 ms.
  measurement_pending_ = true;
  next_measurement_us_ = time_us() + kSingleMeasurementUs;
}

double Hmc5883lModel::output_data_rate_hz() const {
  static const double kRate[8] = {0.75, 1.5, 3, 7.5, 15, 30, 75, 75};
  return kRate[(regs_[kCra] >> 2) & 0x07];
}

uint16_t Hmc5883lModel::lsb_per_gauss() const {
  static const uint16_t kGain[8] = {1370, 1090, 820, 660, 440, 390, 330, 230};
  return kGain[regs_[kCrb] >> 5];
}

int16_t Hmc5883lModel::output(int axis) const {
  static const int kMsb[3] = {3, 7, 5};  // X, Y, Z
  return (int16_t)((regs_[kMsb[axis]] << 8) | regs_[kMsb[axis] + 1]);
}

uint8_t Hmc5883lModel::next_pointer(uint8_t reg) const {
  if (reg == 8) return 3;
  if (reg >= 12) return 0;
  return (uint8_t)(reg + 1);
}

uint8_t Hmc5883lModel::read_register(uint8_t reg) {
  if (reg > 12) return 0;
  if (reg >= kIdA) return id_[reg - kIdA];
  if (reg == kStatus) return (uint8_t)((regs_[kStatus] & kRdy) | (locked_ ? kLock : 0));
  uint8_t v = regs_[reg];
  if (reg == kMode) locked_ = true;
  if (reg >= kData && reg <= 8) {
    regs_[kStatus] &= (uint8_t)~kRdy;
    data_read_mask_ |= (uint8_t)(1u << (reg - kData));
    locked_ = data_read_mask_ != 0x3F;
    if (!locked_) data_read_mask_ = 0;
  }
  return v;
}

void Hmc5883lModel::write_register(uint8_t reg, uint8_t value) {
  if (reg > kMode) return;  // data, status and ID are read-only
  regs_[reg] = value;
  if (reg == kCra) regs_[reg] &= 0x7F;  // CRA7 reserved
  if (reg == kCrb) regs_[reg] &= 0xE0;
  if (reg == kMode) regs_[reg] &= 0x83;
  if (reg == kCra || reg == kMode) {
    locked_ = false;
    data_read_mask_ = 0;
    schedule_after_write();
  }
}

void Hmc5883lModel::schedule_after_write() {
  uint8_t md = regs_[kMode] & 0x03;
  if (md == 0) {
    measurement_pending_ = true;
    next_measurement_us_ = time_us() + (uint64_t)std::llround(2e6 / output_data_rate_hz());
  } else if (md == 1) {
    measurement_pending_ = true;
    next_measurement_us_ = time_us() + kSingleMeasurementUs;
  } else {
    measurement_pending_ = false;
  }
}

void Hmc5883lModel::on_time() {
  while (measurement_pending_ && next_measurement_us_ <= time_us()) {
    measure();
    uint8_t md = regs_[kMode] & 0x03;
    if (md == 0) {
      uint64_t period = (uint64_t)std::llround(1e6 / output_data_rate_hz());
      next_measurement_us_ += period;
      if (time_us() > next_measurement_us_ + 4 * period) {
        next_measurement_us_ += (time_us() - next_measurement_us_) / period * period;
      }
    } else {
      measurement_pending_ = false;
      if (md == 1) regs_[kMode] = (uint8_t)((regs_[kMode] & 0x80) | 0x03);  // back to idle
    }
  }
}

void Hmc5883lModel::measure() {
  ++measurements_;
  if (locked_) return;  // the datasheet: new data is not placed while the registers are locked
  int ms = regs_[kCra] & 0x03;
  int averaged = 1 << ((regs_[kCra] >> 5) & 0x03);
  static const double kBias[3] = {1.16, 1.16, 1.08};
  double gain = lsb_per_gauss();
  static const int kMsb[3] = {3, 7, 5};
  const std::array<double, 3> sensed = errors_.apply(field_);
  for (int a = 0; a < 3; ++a) {
    double b = sensed[a] + gaussian(noise_) / std::sqrt((double)averaged);
    if (ms == 1) b += kBias[a];
    if (ms == 2) b -= kBias[a];
    double counts = std::nearbyint(b * gain);
    int16_t v = (counts < -2048 || counts > 2047) ? kOverflow : (int16_t)counts;
    regs_[kMsb[a]] = (uint8_t)((uint16_t)v >> 8);
    regs_[kMsb[a] + 1] = (uint8_t)(v & 0xFF);
  }
  regs_[kStatus] |= kRdy;
}

}  // namespace devices
