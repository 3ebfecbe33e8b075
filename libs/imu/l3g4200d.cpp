// SPDX-License-Identifier: BSD-3-Clause
#include "l3g4200d.h"

namespace imu {

namespace {
constexpr float kRadPerDeg = 0.017453292519943295f;
}  // namespace

Error L3g4200d::init() { return init(Config()); }

Error L3g4200d::init(const Config& config) {
  initialized_ = false;
  uint8_t fs = (uint8_t)config.full_scale;
  uint8_t rate = (uint8_t)config.rate;
  if (fs > 2 || rate > 0xF || rate == 0x2 || rate == 0x3) return Error::kBadConfig;

  const Error id = link_.check_id(kRegWhoAmI, kWhoAmI);
  if (id != Error::kNone) return id;
  uint8_t ctrl1 = (uint8_t)((rate << 4) | kCtrl1PowerOn | kCtrl1AllAxes);
  // Block data update: the high and low byte of one axis always come from the same sample.
  // BLE = 0: low byte at the lower address.
  uint8_t ctrl4 = (uint8_t)(kCtrl4Bdu | (fs << 4));
  if (link_.write(kRegCtrl4, ctrl4) != hal::i2c::Status::kOk) return Error::kBus;
  if (link_.write(kRegCtrl1, ctrl1) != hal::i2c::Status::kOk) return Error::kBus;

  uint8_t back[4] = {0, 0, 0, 0};
  if (link_.read((uint8_t)(kRegCtrl1 | kAutoIncrement), back, 4) != hal::i2c::Status::kOk) {
    return Error::kBus;
  }
  if (back[0] != ctrl1 || back[3] != ctrl4) return link_.fail(Error::kConfigLost);
  // Sensitivity (datasheet Table 4): 8.75, 17.5, 70 mdps/digit.
  float mdps = fs == 0 ? 8.75f : fs == 1 ? 17.5f : 70.0f;
  lsb_rad_s_ = mdps * 0.001f * kRadPerDeg;
  stale_limit_ = config.stale_limit ? config.stale_limit : 1;
  stale_count_ = 0;
  new_data_ = false;
  initialized_ = true;
  return Error::kNone;
}

Error L3g4200d::fetch() {
  if (!initialized_) return Error::kNotInitialized;
  uint8_t buf[kFetchBytes];
  return accept(link_.read(kFetchRegister, buf, sizeof buf), buf);
}

Error L3g4200d::accept(hal::i2c::Status status, const uint8_t* buf) {
  if (!initialized_) return Error::kNotInitialized;
  if (status != hal::i2c::Status::kOk) {
    new_data_ = false;
    return Error::kBus;
  }
  new_data_ = (buf[0] & kStatusZyxda) != 0;
  if (!new_data_) {
    if (++stale_count_ >= stale_limit_) {
      stale_count_ = 0;
      return link_.fail(Error::kStale);
    }
    return Error::kNone;  // the same sample again: keep the last one
  }
  stale_count_ = 0;
  store_le(buf + 1);
  return Error::kNone;
}

quad::Vec3f L3g4200d::get_rad_s() const { return scaled(lsb_rad_s_); }

}  // namespace imu
