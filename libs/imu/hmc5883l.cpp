// SPDX-License-Identifier: BSD-3-Clause
#include "hmc5883l.h"

namespace imu {

namespace {
int16_t be16(const uint8_t* p) { return (int16_t)(((uint16_t)p[0] << 8) | (uint16_t)p[1]); }
}  // namespace

uint16_t Hmc5883l::lsb_per_gauss(Gain gain) {
  switch (gain) {
    case Gain::k0Ga88: return 1370;
    case Gain::k1Ga3: return 1090;
    case Gain::k1Ga9: return 820;
    case Gain::k2Ga5: return 660;
    case Gain::k4Ga0: return 440;
    case Gain::k4Ga7: return 390;
    case Gain::k5Ga6: return 330;
    case Gain::k8Ga1: return 230;
  }
  return 0;
}

Error Hmc5883l::init() { return init(Config()); }

Error Hmc5883l::init(const Config& config) {
  initialized_ = false;
  uint8_t gain = (uint8_t)config.gain;
  uint8_t rate = (uint8_t)config.rate;
  uint8_t avg = (uint8_t)config.averaging;
  if (gain > 7 || rate > 6 || avg > 3) return Error::kBadConfig;

  uint8_t id[3] = {0, 0, 0};
  if (link_.read(kRegIdA, id, 3) != hal::i2c::Status::kOk) return Error::kBus;
  if (id[0] != 'H' || id[1] != '4' || id[2] != '3') return link_.fail(Error::kWrongChipId);
  // CRA7 must be 0; MS[1:0] = 00 is the normal (unbiased) measurement.
  uint8_t cra = (uint8_t)((avg << 5) | (rate << 2));
  uint8_t crb = (uint8_t)(gain << 5);
  if (link_.write(kRegConfigA, cra) != hal::i2c::Status::kOk) return Error::kBus;
  if (link_.write(kRegConfigB, crb) != hal::i2c::Status::kOk) return Error::kBus;
  if (link_.write(kRegMode, kModeContinuous) != hal::i2c::Status::kOk) return Error::kBus;

  // Read back through the data registers: reading the mode register locks the data output
  // until all six data registers have been read (datasheet, status register LOCK).
  uint8_t back[9];
  if (link_.read(kRegConfigA, back, sizeof back) != hal::i2c::Status::kOk) return Error::kBus;
  if (back[0] != cra || back[1] != crb || back[2] != kModeContinuous) return link_.fail(Error::kConfigLost);
  lsb_gauss_ = 1.0f / (float)lsb_per_gauss(config.gain);
  overflow_ = false;
  new_data_ = false;
  initialized_ = true;
  return Error::kNone;
}

Error Hmc5883l::fetch() {
  if (!initialized_) return Error::kNotInitialized;
  uint8_t buf[kFetchBytes];
  return accept(link_.read(kFetchRegister, buf, sizeof buf), buf);
}

Error Hmc5883l::accept(hal::i2c::Status status, const uint8_t* buf) {
  if (!initialized_) return Error::kNotInitialized;
  new_data_ = false;
  if (status != hal::i2c::Status::kOk) return Error::kBus;
  if ((buf[0] & 0x03) != kModeContinuous) return link_.fail(Error::kConfigLost);
  int16_t x = be16(buf + 1);
  int16_t z = be16(buf + 3);
  int16_t y = be16(buf + 5);
  overflow_ = x == kOverflow || y == kOverflow || z == kOverflow;
  if (overflow_) return Error::kNone;  // a strong field nearby, not a bus fault: keep the last
  // All zero: the power-on contents before the first measurement (2 / f_DO after init), not a
  // field; the earth's field is never zero on all three axes.
  new_data_ = x != 0 || y != 0 || z != 0;
  if (!new_data_) return Error::kNone;
  raw_[0] = x;
  raw_[1] = y;
  raw_[2] = z;
  return Error::kNone;
}

quad::Vec3f Hmc5883l::get_gauss() const { return scaled(lsb_gauss_); }

}  // namespace imu
