// SPDX-License-Identifier: BSD-3-Clause
// hmc5883l.h - Honeywell HMC5883L magnetometer on I2C (datasheet Form #900405 Rev E).
//
// init: identification registers A..C must read "H43"; configuration A (averaging, output rate),
// configuration B (gain) and the mode register (continuous) are written and read back.
// fetch: one 7-byte burst from the mode register (0x02) through data Y LSB (0x08); the mode byte
// re-checks that the chip is still in continuous mode (a reset puts it back in single mode).
// The data registers come in X, Z, Y order, big-endian; a channel that over- or underflowed
// reads -4096 and that sample is dropped (overflow() tells). get: counts to gauss, chip axes.
#pragma once

#include <stdint.h>

#include "quad_types.h"
#include "sensor_bus.h"

namespace imu {

class Hmc5883l : public TriaxialSensor {
 public:
  static constexpr uint8_t kAddress = 0x1E;
  static constexpr uint8_t kRegConfigA = 0x00;
  static constexpr uint8_t kRegConfigB = 0x01;
  static constexpr uint8_t kRegMode = 0x02;
  static constexpr uint8_t kRegDataXMsb = 0x03;
  static constexpr uint8_t kRegIdA = 0x0A;
  static constexpr uint8_t kModeContinuous = 0x00;
  static constexpr int16_t kOverflow = -4096;

  // Configuration B gain GN[2:0] (datasheet Table 9): field range and LSB per gauss.
  enum class Gain : uint8_t { k0Ga88 = 0, k1Ga3 = 1, k1Ga9 = 2, k2Ga5 = 3, k4Ga0 = 4, k4Ga7 = 5, k5Ga6 = 6, k8Ga1 = 7 };
  // Configuration A DO[2:0]: typical output rate in continuous mode.
  enum class Rate : uint8_t { k0Hz75 = 0, k1Hz5 = 1, k3Hz = 2, k7Hz5 = 3, k15Hz = 4, k30Hz = 5, k75Hz = 6 };
  // Configuration A MA[1:0]: samples averaged per output.
  enum class Averaging : uint8_t { k1 = 0, k2 = 1, k4 = 2, k8 = 3 };
  struct Config {
    Gain gain = Gain::k1Ga3;  // 1090 LSB/Ga; the earth's field is at most about 0.65 Ga
    Rate rate = Rate::k75Hz;  // the fastest continuous rate; the IMU reads it at 50 Hz
    Averaging averaging = Averaging::k1;
  };

  Hmc5883l() : TriaxialSensor(kAddress) {}

  Error init(const Config& config);
  Error init();  // with the default Config
  Error fetch();
  // fetch() in two halves, for a read queued on the bus (imu::Imu): the burst it reads, and what
  // it does with the bytes once the transfer ended with `status` (counted on the link already).
  static constexpr uint8_t kFetchRegister = kRegMode;
  static constexpr uint8_t kFetchBytes = 7;
  Error accept(hal::i2c::Status status, const uint8_t* buf);
  // The last good sample in gauss, chip axes. No bus I/O.
  quad::Vec3f get_gauss() const;

  // The last fetch read -4096 on some channel: that sample was dropped, the previous is kept.
  bool overflow() const { return overflow_; }
  // The last fetch brought a usable sample (not an overflow, not the power-on zeros).
  bool new_data() const { return new_data_; }
  // raw(): x, y, z (already out of the chip's X, Z, Y order).
  float lsb_gauss() const { return lsb_gauss_; }

  static uint16_t lsb_per_gauss(Gain gain);

 private:
  float lsb_gauss_ = 0.0f;
  bool overflow_ = false;
  bool new_data_ = false;
};

}  // namespace imu
