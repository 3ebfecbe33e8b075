// SPDX-License-Identifier: BSD-3-Clause
// The contract of control_law.h, checked for EVERY law registered in libs/control/laws (the list
// is generated): a new law folder is covered here without editing this file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "control_all_laws.h"

namespace {

template <class Law>
class LawConformance : public ::testing::Test {};
typedef ::testing::Types<QUAD_CONTROL_LAW_TYPES> AllLaws;
TYPED_TEST_SUITE(LawConformance, AllLaws);

constexpr float kDt = 0.01f;
const quad::Setpoints kTrimSp = {0, 0, 0, 0.5f};
const quad::AttitudeState kLevel = {0, 0, 0, 0, 0, 0, 0, 0};

bool in_range(const quad::VirtualCommands& u) {
  return std::isfinite(u.collective) && std::isfinite(u.roll) && std::isfinite(u.pitch) && std::isfinite(u.yaw) &&
         u.collective >= 0 && u.collective <= 1 && std::fabs(u.roll) <= 1 && std::fabs(u.pitch) <= 1 &&
         std::fabs(u.yaw) <= 1;
}

TYPED_TEST(LawConformance, IsNamedAfterItsFolderAndPassesItsSelfTest) {
  TypeParam law;
  law.init();
  // The name the firmware prints and logs is the folder it was registered from (program memory
  // is plain memory on the host).
  EXPECT_STREQ(TypeParam::name_P(), control::RegisteredLaw<TypeParam>::folder());
  EXPECT_TRUE(law.self_test());
  // ...and the self-test leaves it reset: the next output is a fresh law's.
  TypeParam fresh;
  quad::AttitudeState s = kLevel;
  s.roll_rad = 0.1f;
  s.roll_rate_rad_s = 0.4f;
  const quad::VirtualCommands a = law.update(s, kTrimSp, kDt), b = fresh.update(s, kTrimSp, kDt);
  EXPECT_EQ(a.roll, b.roll);
  EXPECT_EQ(a.yaw, b.yaw);
}

TYPED_TEST(LawConformance, RateModeBrakesTheRateWhateverTheAngle) {
  TypeParam law;
  law.set_armed(true);
  quad::Setpoints sp = kTrimSp;
  sp.roll_mode = sp.pitch_mode = quad::AxisMode::kRate;
  sp.roll_rate_rad_s = 0.5f;
  sp.pitch_rate_rad_s = -0.5f;
  quad::AttitudeState s = kLevel;
  s.roll_rad = 0.3f;  // an angle mode law would roll back hard
  s.pitch_rad = -0.3f;
  s.roll_rate_rad_s = 0.5f;  // exactly the rates asked for: nothing to correct
  s.pitch_rate_rad_s = -0.5f;
  quad::VirtualCommands u = law.update(s, sp, kDt);
  EXPECT_NEAR(u.roll, 0.0f, 1e-6f);
  EXPECT_NEAR(u.pitch, 0.0f, 1e-6f);
  law.reset();
  s.roll_rate_rad_s = 0.0f;  // slower than asked: speed up
  s.pitch_rate_rad_s = 0.0f;
  u = law.update(s, sp, kDt);
  EXPECT_GT(u.roll, 0.0f);
  EXPECT_LT(u.pitch, 0.0f);
}

TYPED_TEST(LawConformance, AngleModeOnYawHoldsTheHeading) {
  // The yaw torque of a fresh law, still, at a heading, asked for another.
  auto yaw_torque = [](float heading_rad, float wanted_rad) {
    TypeParam law;
    law.set_armed(true);
    quad::AttitudeState s = kLevel;
    s.yaw_rad = heading_rad;
    quad::Setpoints sp = kTrimSp;
    sp.yaw_mode = quad::AxisMode::kAngle;
    sp.yaw_rad = wanted_rad;
    return law.update(s, sp, kDt).yaw;
  };
  EXPECT_GT(yaw_torque(0.0f, 0.2f), 0.0f);           // turn right toward the setpoint
  EXPECT_NEAR(yaw_torque(0.2f, 0.2f), 0.0f, 1e-6f);  // on heading and still: no torque
  EXPECT_GT(yaw_torque(3.0f, -3.0f), 0.0f);          // the short way round: +0.28 rad
  EXPECT_LT(yaw_torque(-3.0f, 3.0f), 0.0f);
}

TYPED_TEST(LawConformance, TrimGivesNoTorqueAndPassesTheCollective) {
  TypeParam law;
  law.set_armed(true);
  for (int i = 0; i < 100; ++i) {
    quad::VirtualCommands u = law.update(kLevel, kTrimSp, kDt);
    ASSERT_EQ(u.roll, 0.0f);
    ASSERT_EQ(u.pitch, 0.0f);
    ASSERT_EQ(u.yaw, 0.0f);
    ASSERT_EQ(u.collective, 0.5f);
  }
}

TYPED_TEST(LawConformance, PushesEachAxisBackTowardItsSetpoint) {
  TypeParam law;
  law.set_armed(true);
  quad::AttitudeState s = kLevel;
  s.roll_rad = 0.1f;
  EXPECT_LT(law.update(s, kTrimSp, kDt).roll, 0.0f);
  law.reset();
  s = kLevel;
  s.pitch_rad = -0.1f;
  EXPECT_GT(law.update(s, kTrimSp, kDt).pitch, 0.0f);
  law.reset();
  s = kLevel;
  s.yaw_rate_rad_s = 0.5f;
  EXPECT_LT(law.update(s, kTrimSp, kDt).yaw, 0.0f);
  law.reset();
  quad::Setpoints sp = kTrimSp;
  sp.roll_rad = 0.2f;
  sp.yaw_rate_rad_s = -0.5f;
  quad::VirtualCommands u = law.update(kLevel, sp, kDt);
  EXPECT_GT(u.roll, 0.0f);
  EXPECT_LT(u.yaw, 0.0f);
}

TYPED_TEST(LawConformance, OutputsStayFiniteAndInRangeForWildInputs) {
  TypeParam law;
  law.set_armed(true);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> ang(-3.0f, 3.0f), rate(-20.0f, 20.0f), col(-0.5f, 1.5f);
  for (int i = 0; i < 5000; ++i) {
    quad::AttitudeState s = {ang(rng), ang(rng), ang(rng), rate(rng), rate(rng), rate(rng), 0, 0};
    quad::Setpoints sp = {ang(rng), ang(rng), rate(rng), col(rng)};
    sp.roll_rate_rad_s = rate(rng);
    sp.pitch_rate_rad_s = rate(rng);
    sp.yaw_rad = ang(rng);
    sp.roll_mode = (i & 1) ? quad::AxisMode::kRate : quad::AxisMode::kAngle;
    sp.pitch_mode = (i & 2) ? quad::AxisMode::kRate : quad::AxisMode::kAngle;
    sp.yaw_mode = (i & 4) ? quad::AxisMode::kAngle : quad::AxisMode::kRate;
    sp.vertical_mode = static_cast<quad::VerticalMode>((i >> 3) % 3);
    sp.altitude_m = ang(rng);
    sp.climb_rate_m_s = ang(rng);
    ASSERT_TRUE(in_range(law.update(s, sp, kDt))) << i;
  }
}

TYPED_TEST(LawConformance, NonFiniteInputsGiveZeroTorqueAndTheCollective) {
  TypeParam law;
  law.set_armed(true);
  quad::AttitudeState s = kLevel;
  s.roll_rate_rad_s = NAN;
  quad::VirtualCommands u = law.update(s, kTrimSp, kDt);
  EXPECT_EQ(u.roll, 0.0f);
  EXPECT_EQ(u.pitch, 0.0f);
  EXPECT_EQ(u.yaw, 0.0f);
  EXPECT_EQ(u.collective, 0.5f);
  quad::Setpoints sp = kTrimSp;
  sp.collective = NAN;
  u = law.update(kLevel, sp, kDt);
  EXPECT_TRUE(in_range(u));
  EXPECT_EQ(u.collective, 0.0f);
  // ...and it recovers at the next good sample exactly like a law that never saw the NaN.
  s = kLevel;
  s.roll_rad = 0.1f;
  TypeParam fresh;
  fresh.set_armed(true);
  EXPECT_EQ(law.update(s, kTrimSp, kDt).roll, fresh.update(s, kTrimSp, kDt).roll);
}

TYPED_TEST(LawConformance, BadTimeStepsChangeNothing) {
  TypeParam law;
  law.set_armed(true);
  quad::AttitudeState s = kLevel;
  s.roll_rad = 0.1f;
  s.yaw_rate_rad_s = 0.3f;
  quad::VirtualCommands before = law.update(s, kTrimSp, kDt);
  for (float dt : {0.0f, -0.01f, NAN, INFINITY}) {
    quad::VirtualCommands u = law.update(s, kTrimSp, dt);
    EXPECT_EQ(u.roll, before.roll);
    EXPECT_EQ(u.yaw, before.yaw);
  }
}

TYPED_TEST(LawConformance, ResetIsBumplessLikeAFreshLaw) {
  // After a history of motion, reset() must make the next output equal a fresh law's: no
  // derivative kick from the old measurements, no integral left over.
  TypeParam law, fresh;
  law.set_armed(true);
  fresh.set_armed(true);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> v(-0.5f, 0.5f);
  for (int i = 0; i < 300; ++i) {
    quad::AttitudeState s = {v(rng), v(rng), v(rng), v(rng), v(rng), v(rng), 0, 0};
    law.update(s, kTrimSp, kDt);
  }
  law.reset();
  quad::AttitudeState s = {0.05f, -0.03f, 0.2f, 0.4f, -0.2f, 0.1f, 0, 0};
  quad::VirtualCommands a = law.update(s, kTrimSp, kDt);
  quad::VirtualCommands b = fresh.update(s, kTrimSp, kDt);
  EXPECT_EQ(a.roll, b.roll);
  EXPECT_EQ(a.pitch, b.pitch);
  EXPECT_EQ(a.yaw, b.yaw);
}

TYPED_TEST(LawConformance, IntegratorsHeldWhileDisarmedAndBelowTakeOff) {
  // A constant error for five seconds must not wind anything up while disarmed or at low
  // collective: the output stays what it was on the first sample.
  for (int mode = 0; mode < 2; ++mode) {
    TypeParam law;
    law.set_armed(mode == 1);
    quad::Setpoints sp = {0.1f, -0.1f, 0.5f, mode == 1 ? 0.05f : 0.5f};
    quad::VirtualCommands first = law.update(kLevel, sp, kDt), u = first;
    for (int i = 0; i < 500; ++i) u = law.update(kLevel, sp, kDt);
    EXPECT_FLOAT_EQ(u.roll, first.roll) << mode;
    EXPECT_FLOAT_EQ(u.pitch, first.pitch) << mode;
    EXPECT_FLOAT_EQ(u.yaw, first.yaw) << mode;
  }
}

// The vertical modes: a law closes its height and climb-rate loops the right way round, or
// (a law without them) flies sp.collective; never the wrong way. A bad altitude or climb rate
// gives sp.collective, and kCollective is always sp.collective.
template <class Law>
float vertical_collective(quad::VerticalMode mode, float altitude_sp_m, float climb_sp_m_s, float altitude_m,
                          float climb_m_s, int steps = 1) {
  Law law;
  law.set_armed(true);
  quad::Setpoints sp = kTrimSp;
  sp.vertical_mode = mode;
  sp.altitude_m = altitude_sp_m;
  sp.climb_rate_m_s = climb_sp_m_s;
  quad::AttitudeState s = kLevel;
  s.altitude_m = altitude_m;
  s.climb_rate_m_s = climb_m_s;
  float u = 0;
  for (int i = 0; i < steps; ++i) u = law.update(s, sp, kDt).collective;
  return u;
}

TYPED_TEST(LawConformance, VerticalModesPushTheRightWayOrFlyTheCollective) {
  using quad::VerticalMode;
  // Below the height setpoint / climbing slower than asked: more collective (or the same).
  EXPECT_GE(vertical_collective<TypeParam>(VerticalMode::kAltitude, 5.0f, 0, 4.0f, 0), 0.5f);
  EXPECT_LE(vertical_collective<TypeParam>(VerticalMode::kAltitude, 5.0f, 0, 6.0f, 0), 0.5f);
  EXPECT_GE(vertical_collective<TypeParam>(VerticalMode::kClimbRate, 0, 1.0f, 0, 0), 0.5f);
  EXPECT_LE(vertical_collective<TypeParam>(VerticalMode::kClimbRate, 0, -0.5f, 0, 0), 0.5f);
  // At the setpoint nothing changes, however long.
  EXPECT_FLOAT_EQ(vertical_collective<TypeParam>(VerticalMode::kAltitude, 3.0f, 0, 3.0f, 0, 300), 0.5f);
  EXPECT_FLOAT_EQ(vertical_collective<TypeParam>(VerticalMode::kClimbRate, 0, -0.5f, 2.0f, -0.5f, 300), 0.5f);
  // kCollective ignores height and climb rate.
  EXPECT_EQ(vertical_collective<TypeParam>(VerticalMode::kCollective, 5.0f, 1.0f, 0, -3.0f, 100), 0.5f);
  // A non-finite height or climb rate in a vertical mode: the collective setpoint.
  EXPECT_EQ(vertical_collective<TypeParam>(VerticalMode::kAltitude, 5.0f, 0, NAN, 0), 0.5f);
  EXPECT_EQ(vertical_collective<TypeParam>(VerticalMode::kClimbRate, 0, 1.0f, 0, INFINITY), 0.5f);
}

// The shipped laws have the loops of vertical_loop.h: a height error is corrected, a climb-rate
// error is integrated out, and the integral is held while disarmed.
TEST(ShippedLaws, CloseTheVerticalLoops) {
  using quad::VerticalMode;
  for (int which = 0; which < 2; ++which) {
    auto f = which == 0 ? &vertical_collective<control::CascadePid> : &vertical_collective<control::StateFeedback>;
    EXPECT_GT(f(VerticalMode::kAltitude, 5.0f, 0, 4.0f, 0, 1), 0.55f) << which;
    EXPECT_LT(f(VerticalMode::kAltitude, 5.0f, 0, 6.0f, 0, 1), 0.45f) << which;
    // A persistent climb-rate error grows the command (the integral).
    EXPECT_GT(f(VerticalMode::kClimbRate, 0, 0.5f, 0, 0, 200), f(VerticalMode::kClimbRate, 0, 0.5f, 0, 0, 1) + 0.02f)
        << which;
    // The height loop's climb-rate request is limited (2.5 m/s): 100 m off asks no more than 10 m off.
    EXPECT_EQ(f(VerticalMode::kAltitude, 100.0f, 0, 0, 0, 1), f(VerticalMode::kAltitude, 10.0f, 0, 0, 0, 1)) << which;
  }
  control::CascadePid law;
  law.set_armed(false);
  quad::Setpoints sp = kTrimSp;
  sp.vertical_mode = VerticalMode::kClimbRate;
  sp.climb_rate_m_s = 1.0f;
  const float first = law.update(kLevel, sp, kDt).collective;
  float u = first;
  for (int i = 0; i < 300; ++i) u = law.update(kLevel, sp, kDt).collective;
  EXPECT_FLOAT_EQ(u, first);
}

TEST(LawRegistry, TheGeneratedListHasBothShippedLaws) {
  const char* names[] = {QUAD_CONTROL_LAW_NAMES};
  ASSERT_GE(QUAD_CONTROL_LAW_COUNT, 2);
  bool cascade = false, sf = false;
  for (const char* n : names) {
    cascade = cascade || std::strcmp(n, "cascade_pid") == 0;
    sf = sf || std::strcmp(n, "state_feedback") == 0;
  }
  EXPECT_TRUE(cascade);
  EXPECT_TRUE(sf);
}

}  // namespace
