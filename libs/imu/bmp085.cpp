// SPDX-License-Identifier: BSD-3-Clause
#include "bmp085.h"

#include "hal/clock.h"

namespace imu {

namespace {
uint16_t be16(const uint8_t* p) { return (uint16_t)(((uint16_t)p[0] << 8) | (uint16_t)p[1]); }

// Plausibility bounds that also keep every int32 product of the compensation from overflowing
// (any calibration, any UT/UP): B5 = 16 T, so this is -50..+100 degC; the pressure before the
// final correction must be on the way to 300..1100 hPa.
constexpr int32_t kB5Min = -8000;
constexpr int32_t kB5Max = 16000;
constexpr int32_t kRawPressureMax = 200000;
constexpr int32_t kPressureMinPa = 30000;
constexpr int32_t kPressureMaxPa = 110000;
}  // namespace

uint16_t Bmp085::pressure_conversion_us(uint8_t oss) {
  switch (oss) {
    case 0: return 4500;
    case 1: return 7500;
    case 2: return 13500;
    default: return 25500;
  }
}

static bool compensate_checked(const Bmp085::Calibration& c, uint8_t oss, int32_t ut, int32_t up, int32_t& t_01c,
                               int32_t& p_pa) {
  t_01c = 0;
  p_pa = 0;
  int32_t d = ut - (int32_t)c.ac6;
  if (d > 32767 || d < -32767) return false;
  int32_t x1 = (d * (int32_t)c.ac5) >> 15;
  int32_t denominator = x1 + (int32_t)c.md;
  if (denominator == 0) return false;
  int32_t x2 = ((int32_t)c.mc * 2048) / denominator;  // a true division in the datasheet too
  int32_t b5 = x1 + x2;
  if (b5 < kB5Min || b5 > kB5Max) return false;
  t_01c = (b5 + 8) >> 4;

  int32_t b6 = b5 - 4000;
  int32_t b6sq = (b6 * b6) >> 12;
  x1 = ((int32_t)c.b2 * b6sq) >> 11;
  x2 = ((int32_t)c.ac2 * b6) >> 11;
  int32_t x3 = x1 + x2;
  int32_t b3 = ((((int32_t)c.ac1 * 4 + x3) * ((int32_t)1 << oss)) + 2) >> 2;
  x1 = ((int32_t)c.ac3 * b6) >> 13;
  x2 = ((int32_t)c.b1 * b6sq) >> 16;
  x3 = ((x1 + x2) + 2) >> 2;
  uint32_t b4 = ((uint32_t)c.ac4 * (uint32_t)(x3 + 32768)) >> 15;
  if (b4 == 0) return false;
  uint32_t b7 = ((uint32_t)up - (uint32_t)b3) * (uint32_t)(50000UL >> oss);
  uint32_t p = (b7 < 0x80000000UL) ? (b7 * 2u) / b4 : (b7 / b4) * 2u;
  if (p > (uint32_t)kRawPressureMax) return false;
  int32_t pr = (int32_t)p;
  x1 = (pr >> 8) * (pr >> 8);
  x1 = (x1 * 3038) >> 16;
  x2 = (pr * -7357) >> 16;
  p_pa = pr + ((x1 + x2 + 3791) >> 4);
  return true;
}

bool Bmp085::compensate(const Calibration& cal, uint8_t oss, int32_t ut, int32_t up, int32_t& t_01c, int32_t& p_pa) {
  return compensate_checked(cal, oss > 3 ? 3 : oss, ut, up, t_01c, p_pa);
}

Error Bmp085::init() { return init(Config()); }

Error Bmp085::init(const Config& config) {
  initialized_ = false;
  phase_ = Phase::kIdle;
  fresh_ = false;
  have_temperature_ = false;
  if (config.oss > 3) return Error::kBadConfig;

  const Error id = link_.check_id(kRegChipId, kChipId);
  if (id != Error::kNone) return id;
  uint8_t buf[22];
  if (link_.read(kRegCalibration, buf, sizeof buf) != hal::i2c::Status::kOk) return Error::kBus;
  uint16_t w[11];
  for (uint8_t i = 0; i < 11; ++i) {
    w[i] = be16(buf + 2 * i);
    if (w[i] == 0x0000 || w[i] == 0xFFFF) {
      link_.count_failure(Error::kBadCalibration);
      return Error::kBadCalibration;
    }
  }
  cal_.ac1 = (int16_t)w[0];
  cal_.ac2 = (int16_t)w[1];
  cal_.ac3 = (int16_t)w[2];
  cal_.ac4 = w[3];
  cal_.ac5 = w[4];
  cal_.ac6 = w[5];
  cal_.b1 = (int16_t)w[6];
  cal_.b2 = (int16_t)w[7];
  cal_.mb = (int16_t)w[8];
  cal_.mc = (int16_t)w[9];
  cal_.md = (int16_t)w[10];

  oss_ = config.oss;
  pressures_per_temperature_ = config.pressures_per_temperature ? config.pressures_per_temperature : 1;
  margin_us_ = config.margin_us;
  pressures_since_temperature_ = 0;
  initialized_ = true;
  return Error::kNone;
}

bool Bmp085::due(uint32_t now_us) const {
  if (!initialized_) return false;
  if (phase_ == Phase::kIdle) return true;
  return hal::time_diff(now_us, started_us_) >= (int32_t)wait_us_;
}

Error Bmp085::fail(Error error) {
  phase_ = Phase::kIdle;  // the next step starts over with a temperature
  return error;
}

Error Bmp085::start(uint8_t command, uint32_t now_us) {
  if (link_.write(kRegControl, command) != hal::i2c::Status::kOk) return fail(Error::kBus);
  started_us_ = now_us;
  if (command == kCmdTemperature) {
    phase_ = Phase::kTemperature;
    wait_us_ = (uint16_t)(kTemperatureConversionUs + margin_us_);
  } else {
    phase_ = Phase::kPressure;
    wait_us_ = (uint16_t)(pressure_conversion_us(oss_) + margin_us_);
  }
  return Error::kNone;
}

Error Bmp085::step(uint32_t now_us) {
  if (!initialized_) return Error::kNotInitialized;
  if (!due(now_us)) return Error::kNone;
  uint8_t buf[3];
  switch (phase_) {
    case Phase::kIdle: return start(kCmdTemperature, now_us);
    case Phase::kTemperature:
      if (link_.read(kRegResult, buf, 2) != hal::i2c::Status::kOk) return fail(Error::kBus);
      ut_ = (int32_t)be16(buf);
      have_temperature_ = true;
      pressures_since_temperature_ = 0;
      return start((uint8_t)(kCmdPressure | (oss_ << 6)), now_us);
    case Phase::kPressure: {
      if (link_.read(kRegResult, buf, 3) != hal::i2c::Status::kOk) return fail(Error::kBus);
      up_ = (int32_t)((((uint32_t)buf[0] << 16) | ((uint32_t)buf[1] << 8) | buf[2]) >> (8 - oss_));
      int32_t t, p;
      if (!have_temperature_ || !compensate_checked(cal_, oss_, ut_, up_, t, p) || p < kPressureMinPa ||
          p > kPressureMaxPa) {
        link_.count_failure(Error::kBadData);
        return fail(Error::kBadData);
      }
      temperature_01c_ = (int16_t)t;
      pressure_pa_ = p;
      read_us_ = now_us;
      fresh_ = true;
      ++samples_;
      if (++pressures_since_temperature_ >= pressures_per_temperature_) {
        return start(kCmdTemperature, now_us);
      }
      return start((uint8_t)(kCmdPressure | (oss_ << 6)), now_us);
    }
  }
  return Error::kNone;
}

void Bmp085::get(quad::BaroSample& out) {
  out.pressure_pa = (float)pressure_pa_;
  out.temperature_c = (float)temperature_01c_ * 0.1f;
  out.t_us = read_us_;
  fresh_ = false;
}

}  // namespace imu
