// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>

#include "stick_mapping.h"

namespace {

constexpr double kDeg = M_PI / 180.0;

quad::ReceiverPulses pulses(uint16_t throttle, uint16_t roll, uint16_t pitch, uint16_t yaw) {
  quad::ReceiverPulses rx = {};
  rx.pulse_us[0] = throttle;
  rx.pulse_us[1] = roll;
  rx.pulse_us[2] = pitch;
  rx.pulse_us[3] = yaw;
  rx.pulse_us[4] = 1024;
  rx.pulse_us[5] = 1024;
  return rx;
}

TEST(StickMapping, PaperEndpointsGiveThePaperLimits) {
  stick_mapping::StickMapping m;
  quad::Setpoints sp = m.map(pulses(2048, 2048, 2048, 2048));
  EXPECT_NEAR(sp.roll_rad, 45 * kDeg, 1e-6);
  EXPECT_NEAR(sp.pitch_rad, 45 * kDeg, 1e-6);
  EXPECT_NEAR(sp.yaw_rate_rad_s, 135 * kDeg, 1e-6);
  EXPECT_FLOAT_EQ(sp.collective, 1.0f);
  sp = m.map(pulses(1024, 1024, 1024, 1024));
  EXPECT_NEAR(sp.roll_rad, -45 * kDeg, 1e-6);
  EXPECT_NEAR(sp.pitch_rad, -45 * kDeg, 1e-6);
  EXPECT_NEAR(sp.yaw_rate_rad_s, -135 * kDeg, 1e-6);
  EXPECT_FLOAT_EQ(sp.collective, 0.0f);
}

TEST(StickMapping, CentreDeadBandAndLinearBeyondIt) {
  stick_mapping::StickMapping m;
  // Centre 1536, dead band 8: 1528..1544 read 0; above, (p - 1544) / 504 of full scale.
  for (uint16_t p = 1528; p <= 1544; ++p) EXPECT_EQ(m.roll_normalized(p), 0.0f) << p;
  EXPECT_NEAR(m.roll_normalized(1545), 1.0 / 504, 1e-7);
  EXPECT_NEAR(m.roll_normalized(1527), -1.0 / 504, 1e-7);
  quad::Setpoints sp = m.map(pulses(1536, 1792, 1280, 1792));
  EXPECT_NEAR(sp.roll_rad, 45 * kDeg * (1792 - 1544) / 504.0, 1e-6);
  EXPECT_NEAR(sp.pitch_rad, -45 * kDeg * (1528 - 1280) / 504.0, 1e-6);
  EXPECT_NEAR(sp.yaw_rate_rad_s, 135 * kDeg * (1792 - 1544) / 504.0, 1e-6);
  // Throttle: dead band at the bottom, (p - 1032) / 1016.
  EXPECT_NEAR(sp.collective, (1536 - 1032) / 1016.0, 1e-6);
  EXPECT_EQ(m.throttle_normalized(1032), 0.0f);
  EXPECT_NEAR(m.throttle_normalized(1033), 1.0 / 1016, 1e-7);
}

TEST(StickMapping, OutOfRangePulsesAreClamped) {
  stick_mapping::StickMapping m;
  quad::Setpoints sp = m.map(pulses(900, 2500, 0, 65535));
  EXPECT_FLOAT_EQ(sp.collective, 0.0f);
  EXPECT_NEAR(sp.roll_rad, 45 * kDeg, 1e-6);
  EXPECT_NEAR(sp.pitch_rad, -45 * kDeg, 1e-6);
  EXPECT_NEAR(sp.yaw_rate_rad_s, 135 * kDeg, 1e-6);
  sp = m.map(pulses(3000, 0, 0, 0));
  EXPECT_FLOAT_EQ(sp.collective, 1.0f);
}

TEST(StickMapping, MonotonicAndContinuousAcrossTheWholeStick) {
  stick_mapping::StickMapping m;
  float prev = m.yaw_normalized(1000);
  for (uint16_t p = 1001; p <= 2100; ++p) {
    float v = m.yaw_normalized(p);
    ASSERT_GE(v, prev) << p;
    ASSERT_LE(v - prev, 1.0f / 504 + 1e-6f) << p;  // no step anywhere, the dead band edge included
    prev = v;
  }
}

TEST(StickMapping, CalibrationEndpointsCentreAndReversal) {
  stick_mapping::Config c;
  c.roll = {1100, 1520, 1900, 10, false};  // an off-centre transmitter
  c.pitch = {1100, 1500, 1900, 10, true};  // reversed elevator
  c.throttle = {1100, 0, 1900, 20, false};
  stick_mapping::StickMapping m;
  ASSERT_TRUE(m.configure(c));
  EXPECT_FLOAT_EQ(m.roll_normalized(1900), 1.0f);
  EXPECT_FLOAT_EQ(m.roll_normalized(1100), -1.0f);
  EXPECT_NEAR(m.roll_normalized(1720), (1720 - 1530) / 370.0, 1e-6);   // above: 1900 - 1530
  EXPECT_NEAR(m.roll_normalized(1300), -(1510 - 1300) / 410.0, 1e-6);  // below: 1510 - 1100
  EXPECT_FLOAT_EQ(m.pitch_normalized(1900), -1.0f);
  EXPECT_NEAR(m.pitch_normalized(1200), (1490 - 1200) / 390.0, 1e-6);
  EXPECT_FLOAT_EQ(m.throttle_normalized(1120), 0.0f);
  EXPECT_NEAR(m.throttle_normalized(1500), (1500 - 1120) / 780.0, 1e-6);
  c.throttle.reversed = true;
  ASSERT_TRUE(m.configure(c));
  EXPECT_FLOAT_EQ(m.throttle_normalized(1100), 1.0f);
  EXPECT_FLOAT_EQ(m.throttle_normalized(1900), 0.0f);
}

TEST(StickMapping, CustomLimits) {
  stick_mapping::Config c;
  c.max_tilt_rad = 0.3f;
  c.max_yaw_rate_rad_s = 2.0f;
  stick_mapping::StickMapping m;
  ASSERT_TRUE(m.configure(c));
  quad::Setpoints sp = m.map(pulses(1024, 2048, 1024, 2048));
  EXPECT_FLOAT_EQ(sp.roll_rad, 0.3f);
  EXPECT_FLOAT_EQ(sp.pitch_rad, -0.3f);
  EXPECT_FLOAT_EQ(sp.yaw_rate_rad_s, 2.0f);
}

TEST(StickMapping, RejectsImpossibleCalibrations) {
  stick_mapping::StickMapping m;
  stick_mapping::Config c;
  c.roll = {1500, 1500, 2000, 8, false};  // centre at an endpoint
  EXPECT_FALSE(m.configure(c));
  c = stick_mapping::Config();
  c.yaw.deadband_us = 600;  // wider than a half
  EXPECT_FALSE(m.configure(c));
  c = stick_mapping::Config();
  c.throttle = {2000, 0, 1000, 0, false};
  EXPECT_FALSE(m.configure(c));
  c = stick_mapping::Config();
  c.max_tilt_rad = NAN;
  EXPECT_FALSE(m.configure(c));
  c.max_tilt_rad = -1.0f;
  EXPECT_FALSE(m.configure(c));
  // Nothing changed: still the paper's mapping.
  EXPECT_NEAR(m.map(pulses(1024, 2048, 1536, 1536)).roll_rad, 45 * kDeg, 1e-6);
}

}  // namespace
