// SPDX-License-Identifier: BSD-3-Clause
#include "adxl345_model.h"

#include <cmath>

namespace devices {

namespace {
constexpr double kG = 9.80665;
constexpr uint8_t kBwRate = 0x2C, kPowerCtl = 0x2D, kIntSource = 0x30, kDataFormat = 0x31, kDataX0 = 0x32,
                  kFifoStatus = 0x39;
constexpr uint8_t kMeasure = 0x08, kDataReady = 0x80, kOverrun = 0x01;

bool writable(uint8_t reg) {
  return (reg >= 0x1D && reg <= 0x2A) || (reg >= 0x2C && reg <= 0x2F) || reg == kDataFormat || reg == 0x38;
}
}  // namespace

void Adxl345Model::power_cycle() {
  regs_.fill(0);
  regs_[0x00] = device_id_;
  regs_[kBwRate] = 0x0A;
  regs_[kIntSource] = 0x02;  // watermark: set in bypass mode with an empty FIFO
  next_sample_us_ = 0;
}

double Adxl345Model::output_data_rate_hz() const {
  uint8_t code = regs_[kBwRate] & 0x0F;
  return 3200.0 / std::pow(2.0, 15 - code);
}

uint64_t Adxl345Model::period_us() const { return (uint64_t)std::llround(1e6 / output_data_rate_hz()); }

int16_t Adxl345Model::output(int axis) const {
  return (int16_t)(regs_[kDataX0 + 2 * axis] | (regs_[kDataX0 + 2 * axis + 1] << 8));
}

uint8_t Adxl345Model::read_register(uint8_t reg) {
  if (reg > kFifoStatus) return 0;
  if (reg >= kDataX0 && reg <= kDataX0 + 5) regs_[kIntSource] &= (uint8_t) ~(kDataReady | kOverrun);
  return regs_[reg];
}

void Adxl345Model::write_register(uint8_t reg, uint8_t value) {
  if (!writable(reg)) return;
  bool was_measuring = measuring();
  regs_[reg] = value;
  if (reg == kDataFormat) regs_[reg] = value & 0xEF;  // D4 reads as 0
  if (!was_measuring && measuring()) next_sample_us_ = time_us() + period_us();
  if (reg == kBwRate && measuring()) next_sample_us_ = time_us() + period_us();
}

void Adxl345Model::on_time() {
  if (!measuring()) return;
  uint64_t period = period_us();
  // A long jump takes the newest sample only; the chip keeps no history outside its FIFO.
  if (time_us() > next_sample_us_ + 4 * period) {
    next_sample_us_ += (time_us() - next_sample_us_) / period * period;
  }
  while (next_sample_us_ <= time_us()) {
    sample();
    next_sample_us_ += period;
  }
}

void Adxl345Model::sample() {
  uint8_t format = regs_[kDataFormat];
  int range = format & 0x03;
  bool full_res = (format & 0x08) != 0;
  bool left = (format & 0x04) != 0;
  int bits = full_res ? 10 + range : 10;
  double lsb_per_g = full_res ? 256.0 : 256.0 / (1 << range);
  int32_t hi = (1 << (bits - 1)) - 1;
  int32_t lo = -(1 << (bits - 1));
  const std::array<double, 3> sensed = errors_.apply(force_);
  for (int a = 0; a < 3; ++a) {
    double g = sensed[a] / kG + (int8_t)regs_[0x1E + a] * 0.0156 + gaussian(noise_) / kG;
    int32_t counts = quantize(g * lsb_per_g, lo, hi);
    uint16_t word = left ? (uint16_t)((uint32_t)counts << (16 - bits)) : (uint16_t)counts;
    regs_[kDataX0 + 2 * a] = (uint8_t)(word & 0xFF);
    regs_[kDataX0 + 2 * a + 1] = (uint8_t)(word >> 8);
  }
  if (regs_[kIntSource] & kDataReady) regs_[kIntSource] |= kOverrun;
  regs_[kIntSource] |= kDataReady;
  ++samples_;
}

}  // namespace devices
