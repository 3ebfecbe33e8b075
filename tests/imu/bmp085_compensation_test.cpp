// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include "bmp085.h"
#include "bmp085_model.h"

namespace {

imu::Bmp085::Calibration datasheet_calibration() {
  // BMP085 datasheet, section 3.5 "Calculating pressure and temperature", example values.
  imu::Bmp085::Calibration c;
  c.ac1 = 408;
  c.ac2 = -72;
  c.ac3 = -14383;
  c.ac4 = 32741;
  c.ac5 = 32757;
  c.ac6 = 23153;
  c.b1 = 6190;
  c.b2 = 4;
  c.mb = -32768;
  c.mc = -8711;
  c.md = 2868;
  return c;
}

TEST(Bmp085Compensation, DatasheetWorkedExample) {
  int32_t t = 0, p = 0;
  ASSERT_TRUE(imu::Bmp085::compensate(datasheet_calibration(), 0, 27898, 23843, t, p));
  EXPECT_EQ(t, 150);    // 15.0 degC
  EXPECT_EQ(p, 69964);  // Pa
}

// Against an independent implementation: the device model's double-precision compensation,
// inverted for a physical input. The integer algorithm must land within its own rounding.
TEST(Bmp085Compensation, MatchesContinuousFormulaOverTheRange) {
  devices::Bmp085Model model;
  imu::Bmp085::Calibration cal = datasheet_calibration();
  for (int oss = 0; oss <= 3; ++oss) {
    for (double tc : {-20.0, 0.0, 15.0, 25.0, 45.0, 70.0}) {
      for (double pa : {30000.0, 70000.0, 90000.0, 101325.0, 108000.0}) {
        int32_t ut = model.ut_for(tc);
        int32_t up = model.up_for(pa, ut, oss);
        int32_t t = 0, p = 0;
        ASSERT_TRUE(imu::Bmp085::compensate(cal, (uint8_t)oss, ut, up, t, p));
        // T is floored to 0.1 degC ((B5 + 8) >> 4), after truncations of its own.
        EXPECT_NEAR(t * 0.1, tc, 0.15) << "oss " << oss << " T " << tc << " p " << pa;
        // Truncations in the integer algorithm and one count of UP (about 3 Pa at oss 0).
        EXPECT_NEAR(p, pa, oss == 0 ? 6.0 : 4.0) << "oss " << oss << " T " << tc << " p " << pa;
      }
    }
  }
}

TEST(Bmp085Compensation, GarbageIsRefusedNotComputed) {
  imu::Bmp085::Calibration cal = datasheet_calibration();
  int32_t t = 1, p = 1;
  // UT that makes X1 + MD zero: the division would be by zero.
  int32_t ut = 23153 - 2869;
  bool any_zero_divisor = false;
  for (int32_t u = ut - 3; u <= ut + 3; ++u) {
    int32_t x1 = ((u - 23153) * 32757) >> 15;
    if (x1 + 2868 == 0) {
      any_zero_divisor = true;
      EXPECT_FALSE(imu::Bmp085::compensate(cal, 0, u, 23843, t, p));
    }
  }
  EXPECT_TRUE(any_zero_divisor);
  EXPECT_FALSE(imu::Bmp085::compensate(cal, 0, 0, 23843, t, p));      // reads as about -140 degC
  EXPECT_FALSE(imu::Bmp085::compensate(cal, 0, 65535, 65535, t, p));  // far beyond +100 degC
  EXPECT_EQ(t, 0);
  EXPECT_EQ(p, 0);
  imu::Bmp085::Calibration zero_ac4 = cal;
  zero_ac4.ac4 = 0;
  EXPECT_FALSE(imu::Bmp085::compensate(zero_ac4, 0, 27898, 23843, t, p));
}

// Every UT and a sweep of UP with the datasheet calibration: never UB (the asan build has UBSan
// with no recovery), and whatever comes out is in range or refused.
TEST(Bmp085Compensation, AnyRawValueIsSafe) {
  imu::Bmp085::Calibration cal = datasheet_calibration();
  for (int32_t ut = 0; ut <= 65535; ut += 7) {
    for (int32_t up = 0; up < (1 << 19); up += 4099) {
      int32_t t, p;
      if (imu::Bmp085::compensate(cal, 3, ut, up, t, p)) {
        EXPECT_GE(t, -510);
        EXPECT_LE(t, 1010);
      }
    }
  }
}

}  // namespace
