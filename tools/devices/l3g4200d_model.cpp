// SPDX-License-Identifier: BSD-3-Clause
#include "l3g4200d_model.h"

#include <cmath>

namespace devices {

namespace {
constexpr double kDegPerRad = 57.29577951308232;
constexpr uint8_t kCtrl1 = 0x20, kCtrl4 = 0x23, kOutTemp = 0x26, kStatus = 0x27, kOutX = 0x28;
constexpr uint8_t kZyxda = 0x08, kZyxor = 0x80;

bool writable(uint8_t reg) {
  return (reg >= 0x20 && reg <= 0x25) || reg == 0x2E || reg == 0x30 || (reg >= 0x32 && reg <= 0x38);
}
}  // namespace

void L3g4200dModel::power_cycle() {
  regs_.fill(0);
  regs_[0x0F] = device_id_;
  regs_[kCtrl1] = 0x07;  // power-down, all axes enabled
  held_ = 0;
  pending_mask_ = 0;
  next_sample_us_ = 0;
}

double L3g4200dModel::output_data_rate_hz() const {
  static const double kRate[4] = {100, 200, 400, 800};
  return kRate[regs_[kCtrl1] >> 6];
}

double L3g4200dModel::dps_per_digit() const {
  switch ((regs_[kCtrl4] >> 4) & 0x03) {
    case 0: return 0.00875;
    case 1: return 0.0175;
    default: return 0.070;
  }
}

uint64_t L3g4200dModel::period_us() const { return (uint64_t)std::llround(1e6 / output_data_rate_hz()); }

int16_t L3g4200dModel::output(int axis) const {
  uint8_t lo = regs_[kOutX + 2 * axis], hi = regs_[kOutX + 2 * axis + 1];
  if (regs_[kCtrl4] & 0x40) std::swap(lo, hi);  // BLE: MSB at the lower address
  return (int16_t)(lo | (hi << 8));
}

void L3g4200dModel::set_subaddress(uint8_t byte) {
  pointer_ = byte & 0x7F;
  auto_increment_ = (byte & 0x80) != 0;
}

uint8_t L3g4200dModel::read_register(uint8_t reg) {
  uint8_t v = regs_[reg];
  if (reg >= kOutX && reg <= kOutX + 5) {
    int axis = (reg - kOutX) / 2;
    bool ble = (regs_[kCtrl4] & 0x40) != 0;
    bool high_byte = ((reg - kOutX) % 2 == 1) != ble;  // which address holds the MSB
    uint8_t bit = (uint8_t)(1u << axis);
    if (!high_byte) {
      held_ |= bit;
    } else {
      held_ &= (uint8_t)~bit;
      regs_[kStatus] &= (uint8_t) ~(bit | kZyxda | (bit << 4) | kZyxor);
      if (pending_mask_ & bit) {  // a sample arrived while this axis was held
        pending_mask_ &= (uint8_t)~bit;
        place(axis, pending_[axis]);
      }
    }
  }
  return v;
}

void L3g4200dModel::write_register(uint8_t reg, uint8_t value) {
  if (!writable(reg)) return;
  bool was_on = powered();
  uint8_t old_rate = regs_[kCtrl1] >> 6;
  regs_[reg] = value;
  if (reg == kCtrl1 && powered() && (!was_on || old_rate != (value >> 6))) {
    next_sample_us_ = time_us() + period_us();
  }
}

void L3g4200dModel::on_transaction_end() {
  // A burst that stopped between an axis's two bytes leaves it held (BDU) until the high byte
  // is read, as on the chip; nothing to do here.
}

void L3g4200dModel::on_time() {
  if (!powered()) return;
  uint64_t period = period_us();
  if (time_us() > next_sample_us_ + 4 * period) {
    next_sample_us_ += (time_us() - next_sample_us_) / period * period;
  }
  while (next_sample_us_ <= time_us()) {
    sample();
    next_sample_us_ += period;
  }
}

void L3g4200dModel::place(int axis, int16_t value) {
  uint8_t lo = (uint8_t)(value & 0xFF), hi = (uint8_t)((uint16_t)value >> 8);
  if (regs_[kCtrl4] & 0x40) std::swap(lo, hi);
  regs_[kOutX + 2 * axis] = lo;
  regs_[kOutX + 2 * axis + 1] = hi;
}

void L3g4200dModel::sample() {
  bool bdu = (regs_[kCtrl4] & 0x80) != 0;
  uint8_t status = regs_[kStatus];
  double lsb = dps_per_digit();
  bool any = false;
  for (int a = 0; a < 3; ++a) {
    uint8_t bit = (uint8_t)(1u << a);
    if (!(regs_[kCtrl1] & bit)) continue;  // Xen, Yen, Zen are bits 0, 1, 2
    any = true;
    double dps = (rate_[a] + zero_rate_[a] + gaussian(noise_)) * kDegPerRad;
    int16_t counts = (int16_t)quantize(dps / lsb, -32768, 32767);
    if (bdu && (held_ & bit)) {
      pending_[a] = counts;
      pending_mask_ |= bit;
    } else {
      place(a, counts);
    }
    if (status & bit) status |= (uint8_t)(bit << 4);  // XOR/YOR/ZOR: overwritten unread data
    status |= bit;
  }
  if (!any) return;
  if (status & kZyxda) status |= kZyxor;
  status |= kZyxda;
  regs_[kStatus] = status;
  regs_[kOutTemp] = (uint8_t)(int8_t)quantize(-(temperature_c_ - 25.0), -128, 127);
  ++samples_;
}

}  // namespace devices
