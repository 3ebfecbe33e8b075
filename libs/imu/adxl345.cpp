// SPDX-License-Identifier: BSD-3-Clause
#include "adxl345.h"

namespace imu {

Error Adxl345::init() { return init(Config()); }

Error Adxl345::init(const Config& config) {
  initialized_ = false;
  uint8_t range = (uint8_t)config.range;
  uint8_t rate = (uint8_t)config.rate;
  if (range > 3 || rate < 0x08 || rate > 0x0D) return Error::kBadConfig;

  const Error id = link_.check_id(kRegDevId, kDeviceId);
  if (id != Error::kNone) return id;
  data_format_ = (uint8_t)((config.full_resolution ? kFormatFullRes : 0) | range);
  // Standby while configuring, measure last (datasheet: configure before entering measurement).
  if (link_.write(kRegPowerCtl, 0) != hal::i2c::Status::kOk) return Error::kBus;
  if (link_.write(kRegBwRate, rate) != hal::i2c::Status::kOk) return Error::kBus;
  if (link_.write(kRegDataFormat, data_format_) != hal::i2c::Status::kOk) return Error::kBus;
  if (link_.write(kRegPowerCtl, kPowerCtlMeasure) != hal::i2c::Status::kOk) return Error::kBus;

  uint8_t back[2] = {0, 0};
  if (link_.read(kRegBwRate, back, 2) != hal::i2c::Status::kOk) return Error::kBus;
  if (back[0] != rate || back[1] != kPowerCtlMeasure) return link_.fail(Error::kConfigLost);
  // Full resolution: 256 LSB/g at every range (3.9 mg/LSB). 10-bit: 256 LSB/g at +-2 g, halving
  // with each range step.
  float lsb_g = config.full_resolution ? (1.0f / 256.0f) : (float)(1u << range) / 256.0f;
  lsb_m_s2_ = lsb_g * kStandardGravity_m_s2;
  initialized_ = true;
  return Error::kNone;
}

Error Adxl345::fetch() {
  if (!initialized_) return Error::kNotInitialized;
  uint8_t buf[kFetchBytes];
  return accept(link_.read(kFetchRegister, buf, sizeof buf), buf);
}

Error Adxl345::accept(hal::i2c::Status status, const uint8_t* buf) {
  if (!initialized_) return Error::kNotInitialized;
  if (status != hal::i2c::Status::kOk) return Error::kBus;
  if (buf[0] != data_format_) return link_.fail(Error::kConfigLost);
  store_le(buf + 1);
  return Error::kNone;
}

quad::Vec3f Adxl345::get_m_s2() const { return scaled(lsb_m_s2_); }

}  // namespace imu
