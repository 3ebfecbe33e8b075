// SPDX-License-Identifier: BSD-3-Clause
// u = -K (x - x_ref), hand-computed with a K chosen for the test (not the shipped one).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "state_feedback.h"
#include "state_feedback_gains.h"

namespace {

constexpr float kDt = 0.01f;

control::StateFeedback::Config test_config() {
  control::StateFeedback::Config c = control::StateFeedback::default_config();
  const float k[3][6] = {{0.5f, 0.1f, 0.0f, 0.05f, 0.0f, 0.01f},
                         {0.0f, 0.4f, 0.0f, 0.0f, 0.04f, 0.0f},
                         {0.02f, 0.0f, 0.3f, 0.0f, 0.0f, 0.08f}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 6; ++j) c.k[i][j] = k[i][j];
  return c;
}

TEST(StateFeedback, HeaderFormatIsVersionOneThreeBySix) {
  EXPECT_EQ(control::sf_gains::kFormatVersion, 1);
  EXPECT_EQ(control::sf_gains::kStates, 6);
  EXPECT_EQ(control::sf_gains::kInputs, 3);
  control::StateFeedback law;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 6; ++j) EXPECT_EQ(law.gain(i, j), control::sf_gains::kK[i][j]);
  EXPECT_GT(std::strlen(control::StateFeedback::gains_source_P()), 0u);
}

TEST(StateFeedback, ComputesMinusKTimesTheStateError) {
  control::StateFeedback law;
  ASSERT_TRUE(law.configure(test_config()));
  law.set_armed(true);
  quad::AttitudeState s = {0.2f, -0.1f, 1.0f, 0.3f, 0.4f, 0.5f, 0, 0};
  quad::Setpoints sp = {0.1f, 0.1f, 0.2f, 0.6f};
  // First sample: heading reference = measured yaw, so yaw_error = 0.
  // dx = [0.1, -0.2, 0, 0.3, 0.4, 0.3]
  // U2 = -(0.5*0.1 + 0.1*-0.2 + 0.05*0.3 + 0.01*0.3) = -(0.05 - 0.02 + 0.015 + 0.003) = -0.048
  // U3 = -(0.4*-0.2 + 0.04*0.4) = -(-0.08 + 0.016) = 0.064
  // U4 = -(0.02*0.1 + 0.08*0.3) = -(0.002 + 0.024) = -0.026
  quad::VirtualCommands u = law.update(s, sp, kDt);
  EXPECT_NEAR(u.roll, -0.048, 1e-6);
  EXPECT_NEAR(u.pitch, 0.064, 1e-6);
  EXPECT_NEAR(u.yaw, -0.026, 1e-6);
  EXPECT_FLOAT_EQ(u.collective, 0.6f);
}

TEST(StateFeedback, HeadingReferenceIntegratesTheYawRateSetpoint) {
  control::StateFeedback law;
  ASSERT_TRUE(law.configure(test_config()));
  law.set_armed(true);
  quad::AttitudeState s = {0, 0, 0, 0, 0, 0, 0, 0};
  quad::Setpoints sp = {0, 0, 0.2f, 0.6f};
  law.update(s, sp, kDt);  // reference captured: 0
  for (int i = 0; i < 10; ++i) law.update(s, sp, kDt);
  // Ten steps of 0.2 rad/s * 0.01 s: reference 0.02 rad, yaw error -0.02.
  EXPECT_NEAR(law.heading_reference_rad(), 0.02, 1e-6);
  // U4 = -(0.3 * -0.02 + 0.08 * (0 - 0.2)) = 0.006 + 0.016 = 0.022
  EXPECT_NEAR(law.update(s, sp, kDt).yaw, -(0.3 * -0.022 + 0.08 * -0.2), 1e-5);
}

TEST(StateFeedback, HeadingWrapsAcrossPi) {
  control::StateFeedback law;
  ASSERT_TRUE(law.configure(test_config()));
  law.set_armed(true);
  quad::AttitudeState s = {0, 0, 3.1f, 0, 0, 0, 0, 0};
  quad::Setpoints sp = {0, 0, 0, 0.6f};
  law.update(s, sp, kDt);
  // The craft turns 0.1 rad right, through +pi to -3.083: an error of +0.1, not -6.18.
  s.yaw_rad = 3.2f - 2.0f * (float)M_PI;
  float u = law.update(s, sp, kDt).yaw;
  EXPECT_NEAR(u, -0.3 * 0.1, 1e-5);
}

TEST(StateFeedback, YawErrorIsLimitedAndTheReferenceDragged) {
  control::StateFeedback law;
  ASSERT_TRUE(law.configure(test_config()));
  law.set_armed(true);
  quad::AttitudeState s = {0, 0, 0, 0, 0, 0, 0, 0};
  quad::Setpoints sp = {0, 0, 0, 0.6f};
  law.update(s, sp, kDt);
  s.yaw_rad = 1.0f;  // pushed 1 rad off the held heading: error limited to 0.5
  EXPECT_NEAR(law.update(s, sp, kDt).yaw, -0.3 * 0.5, 1e-6);
  EXPECT_NEAR(law.heading_reference_rad(), 0.5, 1e-6);
}

TEST(StateFeedback, HeldIntegratorsMeanTheHeadingFollowsTheCraft) {
  control::StateFeedback law;
  ASSERT_TRUE(law.configure(test_config()));
  law.set_armed(false);
  quad::AttitudeState s = {0, 0, 0.3f, 0, 0, 0, 0, 0};
  quad::Setpoints sp = {0, 0, 0.5f, 0.6f};
  for (int i = 0; i < 100; ++i) law.update(s, sp, kDt);
  EXPECT_FLOAT_EQ(law.heading_reference_rad(), 0.3f);
  EXPECT_NEAR(law.update(s, sp, kDt).yaw, -0.08 * -0.5, 1e-6);  // only the rate term
}

TEST(StateFeedback, RejectsNonFiniteGains) {
  control::StateFeedback law;
  control::StateFeedback::Config c = test_config();
  c.k[1][4] = NAN;
  EXPECT_FALSE(law.configure(c));
  EXPECT_EQ(law.gain(1, 4), control::sf_gains::kK[1][4]);
  c = test_config();
  c.max_yaw_error_rad = 0;
  EXPECT_FALSE(law.configure(c));
}

TEST(StateFeedback, SelfTestCatchesAGainWithTheWrongSign) {
  control::StateFeedback law;
  EXPECT_TRUE(law.self_test());
  control::StateFeedback::Config c = control::StateFeedback::default_config();
  c.k[0][0] = -c.k[0][0];
  ASSERT_TRUE(law.configure(c));
  EXPECT_FALSE(law.self_test());
}

}  // namespace
