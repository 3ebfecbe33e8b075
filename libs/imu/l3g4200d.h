// SPDX-License-Identifier: BSD-3-Clause
// l3g4200d.h - ST L3G4200D gyroscope on I2C (datasheet Doc ID 17116 Rev 3).
//
// init: WHO_AM_I must read 0xD3; CTRL_REG1 (output data rate, bandwidth, normal mode, all axes)
// and CTRL_REG4 (block data update, full scale) are written and read back. fetch: one 7-byte
// burst STATUS_REG (0x27) .. OUT_Z_H (0x2D). Multi-byte access on this chip needs the MSB of the
// sub-address set (0xA7), otherwise it reads STATUS_REG seven times. STATUS_REG's ZYXDA tells
// whether the sample is new; a run of samples without it means the chip stopped converting
// (power-down after a reset), reported as kStale. get: counts to rad/s in the chip's own axes.
#pragma once

#include <stdint.h>

#include "quad_types.h"
#include "sensor_bus.h"

namespace imu {

class L3g4200d : public TriaxialSensor {
 public:
  static constexpr uint8_t kAddress = 0x69;  // SDO high, as wired on the GY-80
  static constexpr uint8_t kWhoAmI = 0xD3;
  static constexpr uint8_t kRegWhoAmI = 0x0F;
  static constexpr uint8_t kRegCtrl1 = 0x20;
  static constexpr uint8_t kRegCtrl4 = 0x23;
  static constexpr uint8_t kRegStatus = 0x27;
  static constexpr uint8_t kAutoIncrement = 0x80;  // sub-address MSB
  static constexpr uint8_t kStatusZyxda = 1u << 3;
  static constexpr uint8_t kCtrl1PowerOn = 1u << 3;  // PD: 1 = normal mode
  static constexpr uint8_t kCtrl1AllAxes = 0x07;
  static constexpr uint8_t kCtrl4Bdu = 1u << 7;

  enum class FullScale : uint8_t { k250dps = 0, k500dps = 1, k2000dps = 2 };
  // CTRL_REG1 DR[1:0] BW[1:0] (datasheet Table 22): output data rate and low-pass cut-off.
  enum class RateBandwidth : uint8_t {
    k100Hz_12Hz5 = 0x0,
    k100Hz_25Hz = 0x1,
    k200Hz_12Hz5 = 0x4,
    k200Hz_25Hz = 0x5,
    k200Hz_50Hz = 0x6,
    k200Hz_70Hz = 0x7,
    k400Hz_20Hz = 0x8,
    k400Hz_25Hz = 0x9,
    k400Hz_50Hz = 0xA,
    k400Hz_110Hz = 0xB,
    k800Hz_30Hz = 0xC,
    k800Hz_35Hz = 0xD,
    k800Hz_50Hz = 0xE,
    k800Hz_110Hz = 0xF,
  };
  struct Config {
    FullScale full_scale = FullScale::k500dps;  // 8.7 rad/s: above any attitude-mode manoeuvre
    // Twice the loop rate, so every 100 Hz read finds a new sample; 25 Hz cut-off keeps motor
    // vibration from aliasing into the 100 Hz samples.
    RateBandwidth rate = RateBandwidth::k200Hz_25Hz;
    uint8_t stale_limit = 10;  // fetches without new data before kStale
  };

  L3g4200d() : TriaxialSensor(kAddress) {}

  Error init(const Config& config);
  Error init();  // with the default Config
  Error fetch();
  // fetch() in two halves, for a read queued on the bus (imu::Imu): the burst it reads, and what
  // it does with the bytes once the transfer ended with `status` (counted on the link already).
  static constexpr uint8_t kFetchRegister = kRegStatus | kAutoIncrement;
  static constexpr uint8_t kFetchBytes = 7;
  Error accept(hal::i2c::Status status, const uint8_t* buf);
  // The last fetched sample in rad/s, chip axes. No bus I/O.
  quad::Vec3f get_rad_s() const;

  // Whether the last fetch carried a sample the previous one did not.
  bool new_data() const { return new_data_; }
  float lsb_rad_s() const { return lsb_rad_s_; }

 private:
  float lsb_rad_s_ = 0.0f;
  uint8_t stale_limit_ = 10;
  uint8_t stale_count_ = 0;
  bool new_data_ = false;
};

}  // namespace imu
