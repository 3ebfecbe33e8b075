// SPDX-License-Identifier: BSD-3-Clause
#include "bmp085_model.h"

#include <cmath>

namespace devices {

namespace {
constexpr uint8_t kCalibration = 0xAA, kChipIdReg = 0xD0, kControl = 0xF4, kResult = 0xF6;

// Monotonic bisection of f(x) = target over [lo, hi] (increasing or decreasing f).
template <class F>
double solve(F f, double target, double lo, double hi) {
  bool increasing = f(hi) >= f(lo);
  for (int i = 0; i < 80; ++i) {
    double mid = 0.5 * (lo + hi);
    if ((f(mid) < target) == increasing) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}
}  // namespace

Bmp085Model::Bmp085Model(const Bmp085Calibration& cal) : cal_(cal) {
  set_calibration(cal);
  power_cycle();
}

void Bmp085Model::set_calibration(const Bmp085Calibration& cal) {
  cal_ = cal;
  uint16_t w[11] = {(uint16_t)cal.ac1, (uint16_t)cal.ac2, (uint16_t)cal.ac3, cal.ac4,          cal.ac5,         cal.ac6,
                    (uint16_t)cal.b1,  (uint16_t)cal.b2,  (uint16_t)cal.mb,  (uint16_t)cal.mc, (uint16_t)cal.md};
  for (int i = 0; i < 11; ++i) {
    eeprom_[2 * i] = (uint8_t)(w[i] >> 8);
    eeprom_[2 * i + 1] = (uint8_t)(w[i] & 0xFF);
  }
}

void Bmp085Model::set_calibration_word(int index, uint16_t word) {
  if (index < 0 || index > 10) return;
  eeprom_[2 * index] = (uint8_t)(word >> 8);
  eeprom_[2 * index + 1] = (uint8_t)(word & 0xFF);
}

void Bmp085Model::power_cycle() {
  control_ = 0;
  result_[0] = result_[1] = result_[2] = 0;
  converting_ = false;
}

uint64_t Bmp085Model::conversion_us(bool pressure, int oss) {
  if (!pressure) return 4500;
  static const uint64_t kUs[4] = {4500, 7500, 13500, 25500};
  return kUs[oss & 3];
}

double Bmp085Model::temperature_c_for(double ut) const {
  double x1 = (ut - cal_.ac6) * cal_.ac5 / 32768.0;
  double x2 = cal_.mc * 2048.0 / (x1 + cal_.md);
  double b5 = x1 + x2;
  return (b5 + 8.0) / 16.0 / 10.0;
}

double Bmp085Model::pressure_pa_for(double ut, double up, int oss) const {
  double x1 = (ut - cal_.ac6) * cal_.ac5 / 32768.0;
  double x2 = cal_.mc * 2048.0 / (x1 + cal_.md);
  double b5 = x1 + x2;
  double b6 = b5 - 4000.0;
  x1 = cal_.b2 * (b6 * b6 / 4096.0) / 2048.0;
  x2 = cal_.ac2 * b6 / 2048.0;
  double x3 = x1 + x2;
  double b3 = ((cal_.ac1 * 4.0 + x3) * std::pow(2.0, oss) + 2.0) / 4.0;
  x1 = cal_.ac3 * b6 / 8192.0;
  x2 = cal_.b1 * (b6 * b6 / 4096.0) / 65536.0;
  x3 = (x1 + x2 + 2.0) / 4.0;
  double b4 = cal_.ac4 * (x3 + 32768.0) / 32768.0;
  double b7 = (up - b3) * (50000.0 / std::pow(2.0, oss));
  double p = b7 * 2.0 / b4;
  x1 = (p / 256.0) * (p / 256.0);
  x1 = x1 * 3038.0 / 65536.0;
  x2 = -7357.0 * p / 65536.0;
  return p + (x1 + x2 + 3791.0) / 16.0;
}

int32_t Bmp085Model::ut_for(double temperature_c) const {
  double ut = solve([this](double u) { return temperature_c_for(u); }, temperature_c, 0.0, 65535.0);
  return quantize(ut, 0, 65535);
}

int32_t Bmp085Model::up_for(double pressure_pa, int32_t ut, int oss) const {
  double hi = std::pow(2.0, 16 + oss) - 1.0;
  double up = solve([this, ut, oss](double u) { return pressure_pa_for(ut, u, oss); }, pressure_pa, 0.0, hi);
  return quantize(up, 0, (int32_t)hi);
}

uint8_t Bmp085Model::read_register(uint8_t reg) {
  if (reg >= kCalibration && reg < kCalibration + 22) return eeprom_[reg - kCalibration];
  if (reg == kChipIdReg) return chip_id_;
  if (reg == kControl) return control_;
  if (reg >= kResult && reg <= kResult + 2) {
    if (converting_) ++early_reads_;
    return result_[reg - kResult];
  }
  return 0;
}

void Bmp085Model::write_register(uint8_t reg, uint8_t value) {
  if (reg != kControl) return;
  control_ = value;
  bool pressure = (value & 0x3F) == 0x34;
  if (value == 0x2E || pressure) {
    converting_ = true;
    done_us_ = time_us() + conversion_us(pressure, value >> 6);
  }
}

void Bmp085Model::on_time() {
  if (converting_ && done_us_ <= time_us()) finish();
}

void Bmp085Model::finish() {
  converting_ = false;
  int32_t ut = ut_for(temperature_c_);
  if (control_ == 0x2E) {
    ++temperature_conversions_;
    result_[0] = (uint8_t)(ut >> 8);
    result_[1] = (uint8_t)(ut & 0xFF);
    result_[2] = 0;
    return;
  }
  int oss = control_ >> 6;
  ++pressure_conversions_;
  int32_t up = up_for(pressure_pa_ + gaussian(noise_pa_), ut, oss);
  uint32_t word = (uint32_t)up << (8 - oss);
  result_[0] = (uint8_t)(word >> 16);
  result_[1] = (uint8_t)(word >> 8);
  result_[2] = (uint8_t)(word & 0xFF);
}

}  // namespace devices
