// SPDX-License-Identifier: BSD-3-Clause
// The paper's cascade: expected numbers are hand-computed from the paper's table and airframe.h
// (one unit of U2 = 2 l dT/dm, of U4 = 2 (d/b) dT/dm, with l = 8.25 in, d/b = 0.04 m and
// dT/dm = 2 * 1.3 kgf * sqrt(0.45 / 1.3) at hover), not read back from the law.
#include <gtest/gtest.h>

#include <cstring>
#include <type_traits>

#include <cmath>

#include "airframe.h"
#include "cascade_pid.h"
#include "control.h"

namespace {

constexpr float kDt = 0.01f;
const quad::AttitudeState kLevel = {0, 0, 0, 0, 0, 0, 0, 0};
const double kSlopeN = 2.0 * 1.3 * 9.80665 * std::sqrt(0.45 / 1.3);
const double kRollNmPerU = 2.0 * 8.25 * 0.0254 * kSlopeN;       // 6.2870
const double kYawNmPerU = 2.0 * (5.85e-7 / 2.95e-5) * kSlopeN;  // 0.5950: d/b of the model's params

TEST(CascadePid, GainsAreThePapersTable) {
  control::CascadePid law;
  EXPECT_FLOAT_EQ(law.roll_angle_pid().kp(), 3.604f);
  EXPECT_FLOAT_EQ(law.pitch_angle_pid().kp(), 3.604f);
  EXPECT_FLOAT_EQ(law.roll_rate_pid().kp(), 0.2209f);
  EXPECT_FLOAT_EQ(law.roll_rate_pid().td_s(), 0.014f);
  EXPECT_FLOAT_EQ(law.pitch_rate_pid().td_s(), 0.014f);
  EXPECT_FLOAT_EQ(law.yaw_rate_pid().kp(), 0.1141f);
  EXPECT_FLOAT_EQ(law.yaw_rate_pid().ki_per_s(), 0.6340f);
  EXPECT_FLOAT_EQ(law.roll_rate_pid().ki_per_s(), 0.0f);
  EXPECT_NEAR(airframe::kRollTorquePerU_Nm, kRollNmPerU, 1e-4);
  EXPECT_NEAR(airframe::kYawTorquePerU_Nm, kYawNmPerU, 1e-4);
}

TEST(CascadePid, AngleErrorThroughBothLoops) {
  control::CascadePid law;
  law.set_armed(true);
  quad::AttitudeState s = kLevel;
  s.roll_rad = 0.1f;
  quad::Setpoints sp = {0, 0, 0, 0.5f};
  // rate_sp = 3.604 (0 - 0.1) = -0.3604 rad/s; tau = 0.2209 (-0.3604 - 0) = -0.079612 N m.
  quad::VirtualCommands u = law.update(s, sp, kDt);
  EXPECT_NEAR(law.roll_rate_setpoint_rad_s(), -0.3604, 1e-6);
  EXPECT_NEAR(u.roll, -0.079612 / kRollNmPerU, 1e-6);
  EXPECT_EQ(u.pitch, 0.0f);
  EXPECT_FLOAT_EQ(u.collective, 0.5f);
  // Pitch setpoint +0.2 rad at level: rate_sp 0.7208, tau 0.159225 N m.
  law.reset();
  sp.pitch_rad = 0.2f;
  u = law.update(kLevel, sp, kDt);
  EXPECT_NEAR(u.pitch, 0.2209 * 0.7208 / kRollNmPerU, 1e-6);
}

TEST(CascadePid, RateDerivativeIsFilteredOnTheMeasurement) {
  control::CascadePid law;
  law.set_armed(true);
  quad::Setpoints sp = {0, 0, 0, 0.5f};
  law.update(kLevel, sp, kDt);
  // p steps 0 -> 1 rad/s: P = 0.2209 (0 - 1); D = -(Td / Ts) alpha (1 - 0), with
  // alpha = 1 - exp(-2 pi 5 Hz 0.01 s) = 0.269597 and Td / Ts = 1.4: -0.377436 N m.
  quad::AttitudeState s = kLevel;
  s.roll_rate_rad_s = 1.0f;
  double alpha = 1.0 - std::exp(-2.0 * M_PI * 5.0 * 0.01);
  quad::VirtualCommands u = law.update(s, sp, kDt);
  EXPECT_NEAR(u.roll, (-0.2209 - 1.4 * alpha) / kRollNmPerU, 1e-6);
  // Next sample, p unchanged: the filtered derivative decays by (1 - alpha).
  u = law.update(s, sp, kDt);
  EXPECT_NEAR(u.roll, (-0.2209 - 1.4 * alpha * (1 - alpha)) / kRollNmPerU, 1e-6);
}

TEST(CascadePid, YawRatePiAndTheTakeOffIntegralReset) {
  control::CascadePid law;
  law.set_armed(true);
  quad::Setpoints sp = {0, 0, 0.5f, 0.5f};
  // Error 0.5 rad/s: P 0.05705 N m; integral += 0.634 * 0.01 * 0.5 = 0.00317 N m per sample.
  EXPECT_NEAR(law.update(kLevel, sp, kDt).yaw, (0.05705 + 0.00317) / kYawNmPerU, 1e-6);
  EXPECT_NEAR(law.update(kLevel, sp, kDt).yaw, (0.05705 + 0.00634) / kYawNmPerU, 1e-6);
  // Collective below take-off (0.3): the integral is zero and held there.
  sp.collective = 0.2f;
  EXPECT_NEAR(law.update(kLevel, sp, kDt).yaw, 0.05705 / kYawNmPerU, 1e-6);
  EXPECT_NEAR(law.update(kLevel, sp, kDt).yaw, 0.05705 / kYawNmPerU, 1e-6);
  EXPECT_TRUE(law.integrators_held());
  // Disarmed: held as well.
  sp.collective = 0.5f;
  law.set_armed(false);
  EXPECT_NEAR(law.update(kLevel, sp, kDt).yaw, 0.05705 / kYawNmPerU, 1e-6);
  // Armed and above take-off: integrating again from zero.
  law.set_armed(true);
  EXPECT_NEAR(law.update(kLevel, sp, kDt).yaw, (0.05705 + 0.00317) / kYawNmPerU, 1e-6);
  EXPECT_FALSE(law.integrators_held());
}

TEST(CascadePid, ADifferentLoopPeriodRescalesTheIntegralStep) {
  control::CascadePid law;
  law.set_armed(true);
  quad::Setpoints sp = {0, 0, 0.5f, 0.5f};
  // At 20 ms the integral step is 0.634 * 0.02 * 0.5 = 0.00634 N m.
  EXPECT_NEAR(law.update(kLevel, sp, 0.02f).yaw, (0.05705 + 0.00634) / kYawNmPerU, 1e-6);
  EXPECT_FLOAT_EQ(law.yaw_rate_pid().sample_time_s(), 0.02f);
  // 0.5 % jitter is not a new period.
  law.update(kLevel, sp, 0.0201f);
  EXPECT_FLOAT_EQ(law.yaw_rate_pid().sample_time_s(), 0.02f);
}

TEST(CascadePid, TorqueIsLimitedToTheMixersAuthority) {
  control::CascadePid law;
  law.set_armed(true);
  quad::AttitudeState s = kLevel;
  s.roll_rate_rad_s = -100.0f;
  s.yaw_rate_rad_s = 100.0f;
  quad::VirtualCommands u = law.update(s, quad::Setpoints{0, 0, 0, 0.5f}, kDt);
  EXPECT_FLOAT_EQ(u.roll, 1.0f);
  EXPECT_FLOAT_EQ(u.yaw, -1.0f);
  // The outer loop asks for at most 3.5 rad/s whatever the angle error.
  s = kLevel;
  s.roll_rad = 1.5f;
  law.update(s, quad::Setpoints{0, 0, 0, 0.5f}, kDt);
  EXPECT_FLOAT_EQ(law.roll_rate_setpoint_rad_s(), -3.5f);
}

TEST(CascadePid, PapersDerivativeSignIsReachableAsAnOption) {
  control::CascadePid::Config c = control::CascadePid::default_config();
  c.derivative_sign = pid::DerivativeSign::kPaperFlipped;
  c.rate_derivative_cutoff_hz = 0;
  control::CascadePid law;
  ASSERT_TRUE(law.configure(c));
  law.set_armed(true);
  quad::Setpoints sp = {0, 0, 0, 0.5f};
  law.update(kLevel, sp, kDt);
  quad::AttitudeState s = kLevel;
  s.roll_rate_rad_s = 1.0f;
  // P -0.2209, D flipped: +1.4 * 1.
  EXPECT_NEAR(law.update(s, sp, kDt).roll, (-0.2209 + 1.4) / kRollNmPerU, 1e-6);
  c.roll_rate.kp = -1.0f;
  EXPECT_FALSE(law.configure(c));
}

TEST(CascadePid, IsTheDefaultActiveLaw) {
  // The one configuration line (QUAD_CONTROL_LAW_DEFAULT) ships with the paper's cascade, and
  // unless a -DQUAD_CONTROL_LAW overrides it, that is the class the firmware flies.
  EXPECT_STREQ(QUAD_CONTROL_LAW_DEFAULT_NAME, control::CascadePid::name_P());
  if (std::strcmp(QUAD_CONTROL_LAW_NAME, QUAD_CONTROL_LAW_DEFAULT_NAME) == 0) {
    EXPECT_TRUE((std::is_same<control::ActiveLaw, control::CascadePid>::value));
  }
}

TEST(CascadePid, RateModeSkipsTheAngleLoopAndComesBackBumpless) {
  const quad::Setpoints angle = {0, 0, 0, 0.5f};
  quad::Setpoints rate = angle;
  rate.roll_mode = quad::AxisMode::kRate;
  const quad::AttitudeState s = {0.2f, 0, 0, 0, 0, 0, 0, 0};  // rolled right, still
  control::CascadePid law;
  law.set_armed(true);
  rate.roll_rate_rad_s = 1.0f;
  // The rate loop alone: P on (1 - 0) rad/s, no derivative on the first sample.
  EXPECT_NEAR(law.update(s, rate, kDt).roll, 0.2209 * 1.0 / kRollNmPerU, 1e-5);
  // Back in angle mode the output is a fresh law's (no stale angle-loop state).
  control::CascadePid fresh;
  fresh.set_armed(true);
  law.update(s, rate, kDt);
  law.roll_rate_pid().reset();
  fresh.roll_rate_pid().reset();
  EXPECT_EQ(law.update(s, angle, kDt).roll, fresh.update(s, angle, kDt).roll);
}

}  // namespace
