// SPDX-License-Identifier: BSD-3-Clause
// The four drivers against the register-level models on the emulated TWI bus. Expected values
// are worked by hand from the datasheet scale factors, not taken from the drivers.
#include <gtest/gtest.h>

#include <cmath>

#include "adxl345.h"
#include "bmp085.h"
#include "gy80_bus.h"
#include "hmc5883l.h"
#include "l3g4200d.h"

namespace {
using hal::i2c::Status;
using imu::Error;
constexpr double kG = 9.80665;
constexpr double kRadPerDeg = M_PI / 180.0;

class Adxl345Test : public testbus::Gy80Bus {};

TEST_F(Adxl345Test, InitSequenceConfiguresTheChip) {
  imu::Adxl345 accel;
  ASSERT_EQ(accel.init(), Error::kNone);
  EXPECT_EQ(board.accel.reg(0x2C), 0x0A);  // BW_RATE: 100 Hz
  EXPECT_EQ(board.accel.reg(0x31), 0x0B);  // DATA_FORMAT: FULL_RES | +-16 g
  EXPECT_EQ(board.accel.reg(0x2D), 0x08);  // POWER_CTL: Measure
  EXPECT_TRUE(board.accel.measuring());
  EXPECT_DOUBLE_EQ(board.accel.output_data_rate_hz(), 100.0);
}

TEST_F(Adxl345Test, FullResolutionIs256CountsPerG) {
  imu::Adxl345 accel;
  ASSERT_EQ(accel.init(), Error::kNone);
  board.accel.set_specific_force_m_s2(-1.5 * kG, 0.25 * kG, 3.0 * kG);
  advance_us(10000);  // one output period at 100 Hz
  ASSERT_EQ(accel.fetch(), Error::kNone);
  EXPECT_EQ(accel.raw()[0], -384);
  EXPECT_EQ(accel.raw()[1], 64);
  EXPECT_EQ(accel.raw()[2], 768);
  quad::Vec3f a = accel.get_m_s2();
  EXPECT_NEAR(a.x, -384 * kG / 256, 1e-5);
  EXPECT_NEAR(a.y, 64 * kG / 256, 1e-5);
  EXPECT_NEAR(a.z, 768 * kG / 256, 1e-5);
}

TEST_F(Adxl345Test, TenBitModeScalesWithRange) {
  imu::Adxl345 accel;
  imu::Adxl345::Config c;
  c.full_resolution = false;
  c.range = imu::Adxl345::Range::k8g;  // 10 bits over +-8 g: 64 counts per g
  ASSERT_EQ(accel.init(c), Error::kNone);
  board.accel.set_specific_force_m_s2(1.0 * kG, -2.0 * kG, 0.0);
  advance_us(10000);
  ASSERT_EQ(accel.fetch(), Error::kNone);
  EXPECT_EQ(accel.raw()[0], 64);
  EXPECT_EQ(accel.raw()[1], -128);
  EXPECT_NEAR(accel.get_m_s2().x, kG, 1e-5);
  EXPECT_NEAR(accel.get_m_s2().y, -2 * kG, 1e-5);
}

TEST_F(Adxl345Test, SaturatesAtTheConfiguredRange) {
  imu::Adxl345 accel;
  imu::Adxl345::Config c;
  c.range = imu::Adxl345::Range::k2g;  // full resolution at +-2 g is 10 bits: -512..511
  ASSERT_EQ(accel.init(c), Error::kNone);
  board.accel.set_specific_force_m_s2(3.0 * kG, -3.0 * kG, 0.0);
  advance_us(10000);
  ASSERT_EQ(accel.fetch(), Error::kNone);
  EXPECT_EQ(accel.raw()[0], 511);
  EXPECT_EQ(accel.raw()[1], -512);
}

TEST_F(Adxl345Test, WrongChipIdIsAClearError) {
  board.accel.set_device_id(0xE6);
  imu::Adxl345 accel;
  EXPECT_EQ(accel.init(), Error::kWrongChipId);
  EXPECT_FALSE(accel.initialized());
  EXPECT_EQ(accel.fetch(), Error::kNotInitialized);
  EXPECT_EQ(accel.link().health().failures, 1);
  EXPECT_STREQ(imu::error_name(Error::kWrongChipId), "wrong-chip-id");
}

TEST_F(Adxl345Test, AbsentChipIsAnAddressNack) {
  detach(devices::Adxl345Model::kAddress);
  imu::Adxl345 accel;
  EXPECT_EQ(accel.init(), Error::kBus);
  EXPECT_EQ(accel.link().health().last_status, Status::kAddressNack);
  EXPECT_EQ(accel.link().health().nacks, 1);
}

TEST_F(Adxl345Test, RefusedWriteIsADataNack) {
  board.accel.set_nack_writes(true);
  imu::Adxl345 accel;
  EXPECT_EQ(accel.init(), Error::kBus);
  EXPECT_EQ(accel.link().health().last_status, Status::kDataNack);
}

TEST_F(Adxl345Test, StuckBusTimesOutWithinTheSizedDeadline) {
  imu::Adxl345 accel;
  ASSERT_EQ(accel.init(), Error::kNone);
  hal::fake::i2c_set_bus_stuck(true);
  uint64_t t0 = testbus::now_us();
  EXPECT_EQ(accel.fetch(), Error::kBus);
  uint64_t waited = testbus::now_us() - t0;
  EXPECT_EQ(accel.link().health().last_status, Status::kTimeout);
  EXPECT_EQ(accel.link().health().timeouts, 1);
  // 7 data bytes + 3 addressing bytes: 100 us + 1.5 x 10 x 22.5 us = 438 us.
  EXPECT_EQ(accel.link().timeout_us(10), 438);
  EXPECT_GE(waited, 438u);
  EXPECT_LE(waited, 450u);
}

TEST_F(Adxl345Test, ChipResetIsNoticedByTheFormatReadBack) {
  imu::Adxl345 accel;
  ASSERT_EQ(accel.init(), Error::kNone);
  advance_us(10000);
  ASSERT_EQ(accel.fetch(), Error::kNone);
  board.accel.power_cycle();  // standby, DATA_FORMAT 0
  EXPECT_EQ(accel.fetch(), Error::kConfigLost);
  ASSERT_EQ(accel.init(), Error::kNone);
  EXPECT_EQ(accel.fetch(), Error::kNone);
}

class L3g4200dTest : public testbus::Gy80Bus {};

TEST_F(L3g4200dTest, InitSequenceConfiguresTheChip) {
  imu::L3g4200d gyro;
  ASSERT_EQ(gyro.init(), Error::kNone);
  EXPECT_EQ(board.gyro.reg(0x20), 0x5F);  // 200 Hz, 25 Hz cut-off, normal mode, X Y Z on
  EXPECT_EQ(board.gyro.reg(0x23), 0x90);  // BDU, 500 dps
  EXPECT_DOUBLE_EQ(board.gyro.output_data_rate_hz(), 200.0);
  EXPECT_DOUBLE_EQ(board.gyro.dps_per_digit(), 0.0175);
}

TEST_F(L3g4200dTest, ScalesAt17Point5MilliDpsPerDigit) {
  imu::L3g4200d gyro;
  ASSERT_EQ(gyro.init(), Error::kNone);
  board.gyro.set_rate_rad_s(100 * kRadPerDeg, -35 * kRadPerDeg, 0.0175 * kRadPerDeg);
  advance_us(5000);
  ASSERT_EQ(gyro.fetch(), Error::kNone);
  EXPECT_TRUE(gyro.new_data());
  EXPECT_EQ(gyro.raw()[0], 5714);   // 100 / 0.0175 = 5714.29
  EXPECT_EQ(gyro.raw()[1], -2000);  // -35 / 0.0175
  EXPECT_EQ(gyro.raw()[2], 1);
  quad::Vec3f w = gyro.get_rad_s();
  EXPECT_NEAR(w.x, 5714 * 0.0175 * kRadPerDeg, 1e-6);
  EXPECT_NEAR(w.y, -35 * kRadPerDeg, 1e-6);
  EXPECT_NEAR(w.z, 0.0175 * kRadPerDeg, 1e-7);
}

TEST_F(L3g4200dTest, FullScale2000Is70MilliDpsPerDigit) {
  imu::L3g4200d gyro;
  imu::L3g4200d::Config c;
  c.full_scale = imu::L3g4200d::FullScale::k2000dps;
  ASSERT_EQ(gyro.init(c), Error::kNone);
  EXPECT_EQ(board.gyro.reg(0x23), 0xA0);
  board.gyro.set_rate_rad_s(500 * kRadPerDeg, 0, -1999 * kRadPerDeg);
  advance_us(5000);
  ASSERT_EQ(gyro.fetch(), Error::kNone);
  EXPECT_EQ(gyro.raw()[0], 7143);    // 500 / 0.070 = 7142.86
  EXPECT_EQ(gyro.raw()[2], -28557);  // -1999 / 0.070 = -28557.1
}

TEST_F(L3g4200dTest, SameSampleTwiceIsNotNewAndAStoppedChipGoesStale) {
  imu::L3g4200d gyro;
  imu::L3g4200d::Config c;
  c.stale_limit = 3;
  ASSERT_EQ(gyro.init(c), Error::kNone);
  advance_us(5000);
  ASSERT_EQ(gyro.fetch(), Error::kNone);
  EXPECT_TRUE(gyro.new_data());
  EXPECT_EQ(gyro.fetch(), Error::kNone);  // no time passed: nothing new, not yet an error
  EXPECT_FALSE(gyro.new_data());
  board.gyro.power_cycle();  // back in power-down: no more samples
  advance_us(100000);
  EXPECT_EQ(gyro.fetch(), Error::kNone);
  EXPECT_EQ(gyro.fetch(), Error::kStale);  // third fetch in a row without ZYXDA
  EXPECT_EQ(gyro.link().health().last_error, Error::kStale);
}

TEST_F(L3g4200dTest, WrongChipId) {
  board.gyro.set_device_id(0xD4);  // an L3GD20 answers
  imu::L3g4200d gyro;
  EXPECT_EQ(gyro.init(), Error::kWrongChipId);
}

class Hmc5883lTest : public testbus::Gy80Bus {};

TEST_F(Hmc5883lTest, InitSequenceConfiguresTheChip) {
  imu::Hmc5883l mag;
  ASSERT_EQ(mag.init(), Error::kNone);
  EXPECT_EQ(board.mag.reg(0), 0x18);  // 1 sample, 75 Hz, normal measurement
  EXPECT_EQ(board.mag.reg(1), 0x20);  // gain 1090 LSB/Ga
  EXPECT_EQ(board.mag.reg(2), 0x00);  // continuous
  EXPECT_DOUBLE_EQ(board.mag.output_data_rate_hz(), 75.0);
}

TEST_F(Hmc5883lTest, ReordersXzyAndScalesAt1090PerGauss) {
  imu::Hmc5883l mag;
  ASSERT_EQ(mag.init(), Error::kNone);
  board.mag.set_field_gauss(0.1, -0.2, 0.4);
  advance_us(30000);  // the first set arrives 2 / 75 Hz after the mode write
  ASSERT_EQ(mag.fetch(), Error::kNone);
  EXPECT_FALSE(mag.overflow());
  EXPECT_EQ(mag.raw()[0], 109);
  EXPECT_EQ(mag.raw()[1], -218);
  EXPECT_EQ(mag.raw()[2], 436);
  quad::Vec3f m = mag.get_gauss();
  EXPECT_NEAR(m.x, 0.1, 1e-6);
  EXPECT_NEAR(m.y, -0.2, 1e-6);
  EXPECT_NEAR(m.z, 0.4, 1e-6);
}

TEST_F(Hmc5883lTest, GainSettingChangesTheScale) {
  imu::Hmc5883l mag;
  imu::Hmc5883l::Config c;
  c.gain = imu::Hmc5883l::Gain::k4Ga7;  // 390 LSB/Ga
  ASSERT_EQ(mag.init(c), Error::kNone);
  EXPECT_EQ(board.mag.reg(1), 0xA0);
  board.mag.set_field_gauss(2.0, 0.0, -4.0);
  advance_us(30000);
  ASSERT_EQ(mag.fetch(), Error::kNone);
  EXPECT_EQ(mag.raw()[0], 780);
  EXPECT_EQ(mag.raw()[2], -1560);
  EXPECT_NEAR(mag.get_gauss().z, -4.0, 1e-5);
}

TEST_F(Hmc5883lTest, OverflowReadsMinus4096AndTheSampleIsDropped) {
  imu::Hmc5883l mag;
  ASSERT_EQ(mag.init(), Error::kNone);
  board.mag.set_field_gauss(0.3, 0.0, 0.0);
  advance_us(30000);
  ASSERT_EQ(mag.fetch(), Error::kNone);
  ASSERT_EQ(mag.raw()[0], 327);
  board.mag.set_field_gauss(2.0, 0.0, 0.0);  // 2180 counts: beyond 2047
  advance_us(14000);
  ASSERT_EQ(mag.fetch(), Error::kNone);
  EXPECT_TRUE(mag.overflow());
  EXPECT_EQ(board.mag.output(0), -4096);
  EXPECT_EQ(mag.raw()[0], 327);  // the previous good sample is kept
}

TEST_F(Hmc5883lTest, WrongIdAndResetChip) {
  board.mag.set_id('H', '4', '4');
  imu::Hmc5883l mag;
  EXPECT_EQ(mag.init(), Error::kWrongChipId);
  board.mag.set_id('H', '4', '3');
  ASSERT_EQ(mag.init(), Error::kNone);
  board.mag.power_cycle();  // single-measurement mode again
  EXPECT_EQ(mag.fetch(), Error::kConfigLost);
}

class Bmp085Test : public testbus::Gy80Bus {
 protected:
  // Steps the driver at the 100 Hz loop rate for `ms`; returns the longest step in us.
  uint64_t run_ms(imu::Bmp085& baro, int ms, int* fresh_count = nullptr) {
    uint64_t longest = 0;
    for (int i = 0; i < ms / 10; ++i) {
      uint64_t t0 = testbus::now_us();
      Error e = baro.step((uint32_t)t0);
      EXPECT_EQ(e, Error::kNone);
      uint64_t d = testbus::now_us() - t0;
      longest = d > longest ? d : longest;
      if (baro.fresh()) {
        quad::BaroSample s;
        baro.get(s);
        last_ = s;
        if (fresh_count) ++*fresh_count;
      }
      advance_us(10000 - d);
    }
    return longest;
  }
  quad::BaroSample last_ = {};
};

TEST_F(Bmp085Test, InitReadsTheCalibration) {
  imu::Bmp085 baro;
  ASSERT_EQ(baro.init(), Error::kNone);
  EXPECT_EQ(baro.calibration().ac1, 408);
  EXPECT_EQ(baro.calibration().ac4, 32741);
  EXPECT_EQ(baro.calibration().mb, -32768);
  EXPECT_EQ(baro.calibration().md, 2868);
  EXPECT_EQ(board.baro.temperature_conversions() + board.baro.pressure_conversions(), 0u);
}

TEST_F(Bmp085Test, StateMachineNeverReadsEarlyAndNeverWaits) {
  board.baro.set_pressure_pa(95000.0);
  board.baro.set_temperature_c(22.5);
  imu::Bmp085 baro;
  ASSERT_EQ(baro.init(), Error::kNone);
  int fresh = 0;
  uint64_t longest = run_ms(baro, 2000, &fresh);
  EXPECT_EQ(board.baro.early_result_reads(), 0u);
  EXPECT_EQ(board.baro.control() >> 6, 3);  // oss 3 requested from the chip
  EXPECT_NEAR(last_.pressure_pa, 95000.0, 4.0);
  EXPECT_NEAR(last_.temperature_c, 22.5, 0.1);
  // oss 3: 25.5 ms + 1 ms margin -> read at the third loop, 30 ms a pressure; a temperature
  // (10 ms) every 25 pressures: 2 s / (30 ms + 10 ms / 25) = 65.8.
  std::printf("BMP085 oss3: %d pressures in 2 s, longest step %llu us\n", fresh, (unsigned long long)longest);
  EXPECT_GE(fresh, 63);
  EXPECT_LE(fresh, 67);
  // A step is one read and one write: UP (3 bytes + 3 addressing) and the next start (3 bytes).
  EXPECT_LE(longest, 250u);
}

TEST_F(Bmp085Test, OversamplingZeroConvertsEveryLoop) {
  board.baro.set_pressure_pa(101325.0);
  imu::Bmp085 baro;
  imu::Bmp085::Config c;
  c.oss = 0;
  ASSERT_EQ(baro.init(c), Error::kNone);
  int fresh = 0;
  run_ms(baro, 1000, &fresh);
  EXPECT_EQ(board.baro.early_result_reads(), 0u);
  // 4.5 ms + 1 ms: ready at the next loop, minus one loop per 25 for the temperature.
  EXPECT_GE(fresh, 92);
  EXPECT_LE(fresh, 97);
  EXPECT_NEAR(last_.pressure_pa, 101325.0, 6.0);
}

TEST_F(Bmp085Test, WrongIdAndBadCalibration) {
  imu::Bmp085 baro;
  board.baro.set_chip_id(0x56);
  EXPECT_EQ(baro.init(), Error::kWrongChipId);
  board.baro.set_chip_id(0x55);
  board.baro.set_calibration_word(4, 0xFFFF);
  EXPECT_EQ(baro.init(), Error::kBadCalibration);
  board.baro.set_calibration_word(4, 0x0000);
  EXPECT_EQ(baro.init(), Error::kBadCalibration);
  EXPECT_FALSE(baro.initialized());
}

TEST_F(Bmp085Test, LostChipRestartsTheCycle) {
  imu::Bmp085 baro;
  ASSERT_EQ(baro.init(), Error::kNone);
  ASSERT_EQ(baro.step((uint32_t)testbus::now_us()), Error::kNone);  // temperature started
  EXPECT_EQ(baro.phase(), imu::Bmp085::Phase::kTemperature);
  detach(devices::Bmp085Model::kAddress);
  advance_us(10000);
  EXPECT_EQ(baro.step((uint32_t)testbus::now_us()), Error::kBus);
  EXPECT_EQ(baro.phase(), imu::Bmp085::Phase::kIdle);
  attach(devices::Bmp085Model::kAddress);
  int fresh = 0;
  run_ms(baro, 200, &fresh);
  EXPECT_GT(fresh, 0);
  EXPECT_EQ(board.baro.early_result_reads(), 0u);
}

}  // namespace
