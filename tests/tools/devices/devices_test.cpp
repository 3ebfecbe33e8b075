// SPDX-License-Identifier: BSD-3-Clause
// The chip models seen from the bus, with plain hal::i2c transfers (no driver): register maps,
// auto-increment rules, data formats, timing. Expectations from the datasheets.
#include <gtest/gtest.h>

#include <cmath>

#include "fake_hal.h"
#include "gy80_board.h"
#include "hal/clock.h"
#include "hal/i2c.h"

namespace {
using hal::i2c::Status;
constexpr double kG = 9.80665;
constexpr double kRadPerDeg = M_PI / 180.0;

class ModelTest : public ::testing::Test {
 protected:
  void SetUp() override {
    hal::fake::reset();
    hal::clock::init();
    hal::i2c::init(400000);
    for (uint8_t a : devices::Gy80Board::kAddresses) hal::fake::i2c_attach(a, board.device(a));
  }
  void time_us(uint64_t t) { board.set_time_us(t); }
  uint8_t read1(uint8_t addr, uint8_t reg) {
    uint8_t v = 0xEE;
    EXPECT_EQ(hal::i2c::read_registers(addr, reg, &v, 1), Status::kOk);
    return v;
  }
  void write1(uint8_t addr, uint8_t reg, uint8_t v) { EXPECT_EQ(hal::i2c::write_register(addr, reg, v), Status::kOk); }
  devices::Gy80Board board;
};

// ---- ADXL345 -------------------------------------------------------------------------------

TEST_F(ModelTest, Adxl345PowerOnRegisters) {
  EXPECT_EQ(read1(0x53, 0x00), 0xE5);
  EXPECT_EQ(read1(0x53, 0x2C), 0x0A);
  EXPECT_EQ(read1(0x53, 0x2D), 0x00);
  EXPECT_EQ(read1(0x53, 0x30), 0x02);
  EXPECT_EQ(read1(0x53, 0x05), 0x00);  // reserved
  write1(0x53, 0x00, 0x12);            // read-only: ignored
  EXPECT_EQ(read1(0x53, 0x00), 0xE5);
}

TEST_F(ModelTest, Adxl345SamplesOnlyInMeasureModeAtTheDataRate) {
  board.accel.set_specific_force_m_s2(0, 0, kG);
  time_us(100000);
  EXPECT_EQ(board.accel.samples(), 0u);  // standby
  write1(0x53, 0x2C, 0x0B);              // 200 Hz
  write1(0x53, 0x2D, 0x08);
  time_us(100000 + 4999);
  EXPECT_EQ(board.accel.samples(), 0u);
  time_us(100000 + 5000);
  EXPECT_EQ(board.accel.samples(), 1u);
  for (uint64_t t = 105000; t <= 200000; t += 1000) time_us(t);
  EXPECT_EQ(board.accel.samples(), 20u);
  EXPECT_EQ(read1(0x53, 0x30) & 0x80, 0x80);  // DATA_READY
  uint8_t d[6];
  ASSERT_EQ(hal::i2c::read_registers(0x53, 0x32, d, 6), Status::kOk);  // auto-increment burst
  EXPECT_EQ(d[4], 0x00);  // default DATA_FORMAT: 10-bit +-2 g, 256 LSB/g: z = 0x0100
  EXPECT_EQ(d[5], 0x01);
  EXPECT_EQ(read1(0x53, 0x30) & 0x80, 0x00);  // cleared by reading the data
}

TEST_F(ModelTest, Adxl345FormatsFullResolutionJustifyAndOffset) {
  write1(0x53, 0x31, 0x0B);  // full resolution +-16 g
  write1(0x53, 0x2D, 0x08);
  board.accel.set_specific_force_m_s2(-2.0 * kG, 10.0 * kG, 20.0 * kG);
  time_us(10000);
  EXPECT_EQ(board.accel.output(0), -512);
  EXPECT_EQ(board.accel.output(1), 2560);
  EXPECT_EQ(board.accel.output(2), 4095);  // 13 bits saturate at +4095 (20 g > 16 g)
  write1(0x53, 0x31, 0x0F);                // left-justified: 13-bit value << 3
  time_us(20000);
  EXPECT_EQ(board.accel.output(0), -512 * 8);
  write1(0x53, 0x31, 0x0B);
  write1(0x53, 0x1E, 0x04);  // OFSX: 4 x 15.6 mg = 62.4 mg = 16 counts at 3.9 mg
  time_us(30000);
  EXPECT_EQ(board.accel.output(0), -512 + 16);
}

// ---- L3G4200D ------------------------------------------------------------------------------

TEST_F(ModelTest, L3g4200dNeedsTheSubaddressMsbForBursts) {
  write1(0x69, 0x20, 0x0F);  // 100 Hz, normal mode, all axes
  board.gyro.set_rate_rad_s(1.0 * kRadPerDeg, 0, 0);
  time_us(10000);
  ASSERT_EQ(board.gyro.samples(), 1u);
  uint8_t plain[6], inc[6];
  ASSERT_EQ(hal::i2c::read_registers(0x69, 0x28, plain, 6), Status::kOk);
  for (int i = 1; i < 6; ++i) EXPECT_EQ(plain[i], plain[0]);  // OUT_X_L six times
  ASSERT_EQ(hal::i2c::read_registers(0x69, 0xA8, inc, 6), Status::kOk);
  // 1 dps / 8.75 mdps = 114.3 -> 114 = 0x0072, low byte first.
  EXPECT_EQ(inc[0], 0x72);
  EXPECT_EQ(inc[1], 0x00);
  EXPECT_EQ(inc[2], 0x00);
  EXPECT_EQ(read1(0x69, 0x0F), 0xD3);
}

TEST_F(ModelTest, L3g4200dStatusFlagsFullScaleAndByteOrder) {
  write1(0x69, 0x23, 0x60);  // BLE (MSB first), 2000 dps
  write1(0x69, 0x20, 0x8F);  // 400 Hz
  board.gyro.set_rate_rad_s(0, -700 * kRadPerDeg, 0);
  time_us(2500);
  EXPECT_EQ(read1(0x69, 0x27) & 0x0F, 0x0F);  // XDA YDA ZDA ZYXDA
  time_us(5000);                              // a second sample over unread data
  EXPECT_EQ(read1(0x69, 0x27) & 0x80, 0x80);  // ZYXOR
  uint8_t y[2];
  ASSERT_EQ(hal::i2c::read_registers(0x69, 0xAA, y, 2), Status::kOk);
  int16_t v = (int16_t)((y[0] << 8) | y[1]);  // -700 / 0.070 = -10000
  EXPECT_EQ(v, -10000);
  EXPECT_EQ(read1(0x69, 0x27) & 0x0A, 0x00);  // YDA and ZYXDA cleared by OUT_Y_H
  EXPECT_EQ(read1(0x69, 0x27) & 0x05, 0x05);  // X and Z still unread
}

TEST_F(ModelTest, L3g4200dBlockDataUpdateHoldsAHalfReadAxis) {
  write1(0x69, 0x23, 0x80);  // BDU, 250 dps
  write1(0x69, 0x20, 0x0F);
  board.gyro.set_rate_rad_s(8.75e-3 * 256 * kRadPerDeg, 0, 0);  // 256 counts = 0x0100
  time_us(10000);
  EXPECT_EQ(read1(0x69, 0x28), 0x00);  // low byte read; the axis is now held
  board.gyro.set_rate_rad_s(8.75e-3 * 0x0201 * kRadPerDeg, 0, 0);
  time_us(20000);                           // a new sample arrives
  EXPECT_EQ(read1(0x69, 0x29), 0x01);       // the high byte of the *old* sample
  EXPECT_EQ(board.gyro.output(0), 0x0201);  // and now the new one is in place
}

TEST_F(ModelTest, L3g4200dPowerDownMakesNoSamples) {
  time_us(1000000);
  EXPECT_EQ(board.gyro.samples(), 0u);
  EXPECT_EQ(read1(0x69, 0x20), 0x07);
}

// ---- HMC5883L ------------------------------------------------------------------------------

TEST_F(ModelTest, Hmc5883lIdentificationAndDefaults) {
  uint8_t id[3];
  ASSERT_EQ(hal::i2c::read_registers(0x1E, 10, id, 3), Status::kOk);
  EXPECT_EQ(id[0], 'H');
  EXPECT_EQ(id[1], '4');
  EXPECT_EQ(id[2], '3');
  EXPECT_EQ(read1(0x1E, 0), 0x10);
  EXPECT_EQ(read1(0x1E, 1), 0x20);
  EXPECT_EQ(read1(0x1E, 2), 0x01);
  EXPECT_EQ(read1(0x1E, 13), 0x00);  // invalid location
}

TEST_F(ModelTest, Hmc5883lDataOrderOverflowAndPointerWrap) {
  board.mag.set_field_gauss(0.5, -0.3, 3.0);  // z = 3270 counts: beyond 2047
  write1(0x1E, 2, 0x00);                      // continuous at 15 Hz
  time_us(2 * 66667 + 10);                    // first set after 2 / f_DO
  EXPECT_EQ(board.mag.measurements(), 1u);
  uint8_t d[12];
  ASSERT_EQ(hal::i2c::read_registers(0x1E, 3, d, 12), Status::kOk);
  EXPECT_EQ((int16_t)((d[0] << 8) | d[1]), 545);               // X = 0.5 x 1090
  EXPECT_EQ((int16_t)((d[2] << 8) | d[3]), -4096);             // Z overflowed
  EXPECT_EQ((int16_t)((d[4] << 8) | d[5]), -327);              // Y = -0.3 x 1090
  for (int i = 0; i < 6; ++i) EXPECT_EQ(d[6 + i], d[i]) << i;  // after 8 the pointer is 3 again
}

TEST_F(ModelTest, Hmc5883lLockHoldsDataUntilAllSixAreRead) {
  board.mag.set_field_gauss(0.1, 0, 0);
  write1(0x1E, 0, 0x18);  // 75 Hz
  write1(0x1E, 2, 0x00);
  time_us(27000);
  ASSERT_EQ(board.mag.output(0), 109);
  uint8_t d[2];
  ASSERT_EQ(hal::i2c::read_registers(0x1E, 3, d, 2), Status::kOk);  // X only
  EXPECT_TRUE(board.mag.locked());
  EXPECT_EQ(read1(0x1E, 9) & 0x02, 0x02);  // LOCK
  board.mag.set_field_gauss(0.2, 0, 0);
  time_us(60000);  // two more measurements, not placed
  EXPECT_EQ(board.mag.output(0), 109);
  uint8_t rest[4];
  ASSERT_EQ(hal::i2c::read_registers(0x1E, 5, rest, 4), Status::kOk);
  EXPECT_FALSE(board.mag.locked());
  time_us(75000);
  EXPECT_EQ(board.mag.output(0), 218);
}

TEST_F(ModelTest, Hmc5883lSingleModeMeasuresOnceThenIdles) {
  board.mag.set_field_gauss(0, 0, 0);
  write1(0x1E, 0, 0x11);  // positive bias self test
  write1(0x1E, 2, 0x01);
  time_us(5999);
  uint32_t before = board.mag.measurements();
  time_us(6000);
  EXPECT_EQ(board.mag.measurements(), before + 1);
  EXPECT_EQ(board.mag.output(0), 1264);    // 1.16 Ga x 1090
  EXPECT_EQ(board.mag.output(2), 1177);    // 1.08 Ga x 1090
  EXPECT_EQ(read1(0x1E, 2) & 0x03, 0x03);  // idle again
  time_us(500000);
  EXPECT_EQ(board.mag.measurements(), before + 1);
}

// ---- BMP085 --------------------------------------------------------------------------------

TEST_F(ModelTest, Bmp085CalibrationAndId) {
  EXPECT_EQ(read1(0x77, 0xD0), 0x55);
  uint8_t c[22];
  ASSERT_EQ(hal::i2c::read_registers(0x77, 0xAA, c, 22), Status::kOk);
  EXPECT_EQ((int16_t)((c[0] << 8) | c[1]), 408);      // AC1
  EXPECT_EQ((uint16_t)((c[6] << 8) | c[7]), 32741);   // AC4
  EXPECT_EQ((int16_t)((c[18] << 8) | c[19]), -8711);  // MC
  EXPECT_EQ((int16_t)((c[20] << 8) | c[21]), 2868);   // MD
}

TEST_F(ModelTest, Bmp085ResultsAppearAfterTheConversionTime) {
  board.baro.set_temperature_c(15.0);
  time_us(1000);
  write1(0x77, 0xF4, 0x2E);
  uint8_t r[3];
  time_us(1000 + 4499);
  ASSERT_EQ(hal::i2c::read_registers(0x77, 0xF6, r, 2), Status::kOk);
  EXPECT_EQ(board.baro.early_result_reads(), 2u);
  EXPECT_EQ(r[0], 0);  // still the power-on value
  time_us(1000 + 4500);
  ASSERT_EQ(hal::i2c::read_registers(0x77, 0xF6, r, 2), Status::kOk);
  int32_t ut = (r[0] << 8) | r[1];
  EXPECT_EQ(ut, board.baro.ut_for(15.0));
  EXPECT_NEAR(board.baro.temperature_c_for(ut), 15.0, 0.01);
  // The datasheet example's UT = 27898 gives T = 150 (15.0 degC) because (B5 + 8) >> 4 floors:
  // any UT within one 0.1 degC step (16 counts) of it does.
  EXPECT_NEAR(ut, 27898, 16);

  board.baro.set_pressure_pa(69964.0);
  write1(0x77, 0xF4, 0x34 | (3 << 6));
  time_us(5500 + 25499);
  EXPECT_TRUE(board.baro.converting());
  time_us(5500 + 25500);
  EXPECT_FALSE(board.baro.converting());
  ASSERT_EQ(hal::i2c::read_registers(0x77, 0xF6, r, 3), Status::kOk);
  int32_t up = (int32_t)(((uint32_t)r[0] << 16 | (uint32_t)r[1] << 8 | r[2]) >> 5);
  EXPECT_NEAR(board.baro.pressure_pa_for(ut, up, 3), 69964.0, 0.5);
  EXPECT_EQ(board.baro.pressure_conversions(), 1u);
}

TEST_F(ModelTest, Bmp085InverseMatchesTheDatasheetExample) {
  // The continuous formula at the example's raw values is within its integer truncations of
  // the published 15.0 degC and 69964 Pa.
  EXPECT_NEAR(board.baro.temperature_c_for(27898), 15.0, 0.1);
  EXPECT_NEAR(board.baro.pressure_pa_for(27898, 23843, 0), 69964.0, 5.0);
}

// ---- common ----------------------------------------------------------------------------------

TEST_F(ModelTest, AbsentAndNackingDevices) {
  board.gyro.set_absent(true);
  uint8_t v;
  EXPECT_EQ(hal::i2c::read_registers(0x69, 0x0F, &v, 1), Status::kAddressNack);
  board.gyro.set_absent(false);
  EXPECT_EQ(hal::i2c::read_registers(0x69, 0x0F, &v, 1), Status::kOk);
  board.accel.set_nack_writes(true);
  EXPECT_EQ(hal::i2c::write_register(0x53, 0x2D, 0x08), Status::kDataNack);
}

TEST_F(ModelTest, BoardMapsBodyFrameInputsThroughTheOrientation) {
  board.set_specific_force_m_s2({0.0f, 0.0f, -9.80665f});  // level, still, body z down
  write1(0x53, 0x31, 0x0B);
  write1(0x53, 0x2D, 0x08);
  time_us(10000);
  EXPECT_EQ(board.accel.output(2), 256);      // chip z is up: +1 g
  board.set_rates_rad_s({0.0f, 1.0f, 0.0f});  // pitch up: about body y = chip -y
  write1(0x69, 0x20, 0x0F);
  time_us(20000);
  EXPECT_LT(board.gyro.output(1), 0);
}

TEST_F(ModelTest, TimeNeverGoesBackwards) {
  write1(0x53, 0x2D, 0x08);
  time_us(50000);
  uint32_t n = board.accel.samples();
  time_us(10000);
  EXPECT_EQ(board.accel.time_us(), 50000u);
  EXPECT_EQ(board.accel.samples(), n);
}

}  // namespace
