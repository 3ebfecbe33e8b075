// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "airframe.h"
#include "mixer.h"

namespace {

// Independent of the mixer's sign table: the body-frame torque of four thrusts computed from
// where the motors are and which way they spin (quad_types.h: x forward, y right, z down).
struct Torque {
  double x, y, z;
};
Torque torque_from_pulses(const quad::MotorPulses& p) {
  const double pos_x[4] = {+1, -1, -1, +1};  // motor 1 front right, 2 rear right, 3 rear left, 4 front left
  const double pos_y[4] = {+1, +1, -1, -1};
  const bool cw_from_above[4] = {true, false, true, false};
  Torque t = {0, 0, 0};
  for (int i = 0; i < 4; ++i) {
    double m = (p.pulse_us[i] - 1000.0) / 1000.0;
    double thrust = airframe::kMaxThrustPerMotor_N * m * m;
    double l = airframe::kArm_m;
    // r x F with F = (0, 0, -thrust): (y (-T) - 0, 0 - x (-T), 0)
    t.x += -pos_y[i] * l * thrust;
    t.y += pos_x[i] * l * thrust;
    // A CW rotor (seen from above) drags the body CCW seen from above: about +z (down) that
    // is a negative (nose-left) yaw torque.
    t.z += (cw_from_above[i] ? -1.0 : 1.0) * airframe::kDragPerThrust_m * thrust;
  }
  return t;
}

quad::VirtualCommands cmd(float c, float r, float p, float y) { return quad::VirtualCommands{c, r, p, y}; }

TEST(Mixer, EachPureCommandMovesTheRightMotorsTheRightWay) {
  mixer::Mixer m;
  // U1 0.5 = 1500 us. A unit of U2..U4 is +-500 us, so 0.2 is +-100 us.
  quad::MotorPulses p = m.mix(cmd(0.5f, 0, 0, 0), true);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(p.pulse_us[i], 1500);
  p = m.mix(cmd(0.5f, 0.2f, 0, 0), true);  // roll right: left motors 3, 4 up
  EXPECT_EQ(p.pulse_us[0], 1400);
  EXPECT_EQ(p.pulse_us[1], 1400);
  EXPECT_EQ(p.pulse_us[2], 1600);
  EXPECT_EQ(p.pulse_us[3], 1600);
  p = m.mix(cmd(0.5f, 0, 0.2f, 0), true);  // nose up: front motors 1, 4 up
  EXPECT_EQ(p.pulse_us[0], 1600);
  EXPECT_EQ(p.pulse_us[1], 1400);
  EXPECT_EQ(p.pulse_us[2], 1400);
  EXPECT_EQ(p.pulse_us[3], 1600);
  p = m.mix(cmd(0.5f, 0, 0, 0.2f), true);  // nose right: CCW motors 2, 4 up
  EXPECT_EQ(p.pulse_us[0], 1400);
  EXPECT_EQ(p.pulse_us[1], 1600);
  EXPECT_EQ(p.pulse_us[2], 1400);
  EXPECT_EQ(p.pulse_us[3], 1600);
  EXPECT_EQ(m.saturation(), 0);
}

TEST(Mixer, SignTableAgreesWithTheBodyFrameGeometry) {
  mixer::Mixer m;
  const float c = airframe::kHoverCommand;
  for (float s : {-0.3f, 0.3f}) {
    Torque t = torque_from_pulses(m.mix(cmd(c, s, 0, 0), true));
    EXPECT_GT(t.x * s, 0) << "roll";
    EXPECT_NEAR(t.y, 0, 1e-9);
    EXPECT_NEAR(t.z, 0, 1e-9);
    t = torque_from_pulses(m.mix(cmd(c, 0, s, 0), true));
    EXPECT_GT(t.y * s, 0) << "pitch";
    EXPECT_NEAR(t.x, 0, 1e-9);
    EXPECT_NEAR(t.z, 0, 1e-9);
    t = torque_from_pulses(m.mix(cmd(c, 0, 0, s), true));
    EXPECT_GT(t.z * s, 0) << "yaw";
    EXPECT_NEAR(t.x, 0, 1e-9);
    EXPECT_NEAR(t.y, 0, 1e-9);
  }
}

TEST(Mixer, TorquePerUnitNearHoverMatchesTheAirframeHeader) {
  // Small commands about hover, so the slope of T = Tmax m^2 is what the header linearized.
  mixer::Mixer m;
  const float c = airframe::kHoverCommand;
  const float du = 0.02f;
  // Pulses are whole microseconds: compare the torque difference of +-du (10 us steps).
  Torque plus = torque_from_pulses(m.mix(cmd(c, du, 0, 0), true));
  Torque minus = torque_from_pulses(m.mix(cmd(c, -du, 0, 0), true));
  EXPECT_NEAR((plus.x - minus.x) / (2 * du), airframe::kRollTorquePerU_Nm, 0.02 * airframe::kRollTorquePerU_Nm);
  plus = torque_from_pulses(m.mix(cmd(c, 0, 0, du), true));
  minus = torque_from_pulses(m.mix(cmd(c, 0, 0, -du), true));
  EXPECT_NEAR((plus.z - minus.z) / (2 * du), airframe::kYawTorquePerU_Nm, 0.02 * airframe::kYawTorquePerU_Nm);
  // Hand check of the header: 2 * 0.20955 m * (2 * 12.7486 N * 0.588348) = 6.287 N m; with
  // d/b = 5.85e-7 / 2.95e-5 = 0.019831 m instead of l: 0.595 N m.
  EXPECT_NEAR(airframe::kRollTorquePerU_Nm, 6.287, 0.001);
  EXPECT_NEAR(airframe::kYawTorquePerU_Nm, 0.595, 0.001);
}

TEST(Mixer, SaturationAtTheTopLowersTheCollectiveAndKeepsTheDifferential) {
  mixer::Mixer m;
  // U1 0.95, U2 0.4: left +0.2 -> 1.15 would clip; shift down by 0.15: left 1.0, right 0.6.
  quad::MotorPulses p = m.mix(cmd(0.95f, 0.4f, 0, 0), true);
  EXPECT_EQ(p.pulse_us[0], 1600);
  EXPECT_EQ(p.pulse_us[1], 1600);
  EXPECT_EQ(p.pulse_us[2], 2000);
  EXPECT_EQ(p.pulse_us[3], 2000);
  EXPECT_EQ(m.saturation(), mixer::kSatCollectiveLowered);
  EXPECT_FLOAT_EQ(m.applied().collective, 0.8f);
  EXPECT_FLOAT_EQ(m.applied().roll, 0.4f);
}

TEST(Mixer, SaturationAtIdleRaisesTheCollective) {
  mixer::Mixer m;
  // Idle 1100 us = command 0.1. U1 0.05 with U2 0.2: right would be -0.05; raise to 0.2.
  quad::MotorPulses p = m.mix(cmd(0.05f, 0.2f, 0, 0), true);
  EXPECT_EQ(p.pulse_us[0], 1100);
  EXPECT_EQ(p.pulse_us[1], 1100);
  EXPECT_EQ(p.pulse_us[2], 1300);
  EXPECT_EQ(p.pulse_us[3], 1300);
  EXPECT_EQ(m.saturation(), mixer::kSatCollectiveRaised);
  // Throttle down and no torque is the idle floor, not a saturation.
  p = m.mix(cmd(0.0f, 0, 0, 0), true);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(p.pulse_us[i], 1100);
  EXPECT_EQ(m.saturation(), 0);
}

TEST(Mixer, BelowGroundIdleTheTorquesAreDroppedAndTheMotorsIdleEvenly) {
  mixer::Mixer m;
  // Throttle stick at the bottom (U1 below 0.05): a law's torques would lift two motors off idle.
  quad::MotorPulses p = m.mix(cmd(0.04f, 0.3f, -0.2f, 0.5f), true);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(p.pulse_us[i], 1100) << i;
  EXPECT_EQ(m.saturation(), mixer::kSatGroundIdle);
  EXPECT_EQ(m.applied().roll, 0.0f);
  EXPECT_EQ(m.applied().yaw, 0.0f);
  // At the threshold the torques are flown again.
  p = m.mix(cmd(0.05f, 0.3f, 0, 0), true);
  EXPECT_GT(p.pulse_us[2], p.pulse_us[0]);
  EXPECT_EQ(m.saturation() & mixer::kSatGroundIdle, 0);
  // Switched off (0), a collective of zero still realizes torque (by raising the collective).
  mixer::Config c;
  c.ground_idle_collective = 0.0f;
  ASSERT_TRUE(m.configure(c));
  p = m.mix(cmd(0.0f, 0.2f, 0, 0), true);
  EXPECT_GT(p.pulse_us[2], p.pulse_us[0]);
  c.ground_idle_collective = 1.5f;
  EXPECT_FALSE(m.configure(c));
}

TEST(Mixer, RollAndPitchBeyondTheRangeAreScaledTogetherAndYawGivesWay) {
  mixer::Mixer m;
  // U2 = U3 = 1: roll, pitch 0.5 each, spread 2 > 0.9: scale 0.45 -> 0.225 each. Motor 4
  // (front left) gets +0.45, motor 2 (rear right) -0.45, motors 1 and 3 zero; yaw dropped.
  quad::MotorPulses p = m.mix(cmd(0.5f, 1.0f, 1.0f, 0.5f), true);
  EXPECT_EQ(p.pulse_us[0], 1550);
  EXPECT_EQ(p.pulse_us[1], 1100);
  EXPECT_EQ(p.pulse_us[2], 1550);
  EXPECT_EQ(p.pulse_us[3], 2000);
  EXPECT_TRUE(m.saturation() & mixer::kSatRollPitchScaled);
  EXPECT_TRUE(m.saturation() & mixer::kSatYawReduced);
  EXPECT_FLOAT_EQ(m.applied().roll, 0.45f);
  EXPECT_FLOAT_EQ(m.applied().pitch, 0.45f);
  EXPECT_FLOAT_EQ(m.applied().yaw, 0.0f);
}

TEST(Mixer, YawGetsWhatRollAndPitchLeave) {
  mixer::Mixer m;
  // U2 0.6 (roll 0.3), U4 0.8 (yaw 0.4). Raised (CCW) motors 2, 4 have rp -0.3, +0.3; lowered
  // 1, 3 have -0.3, +0.3: spread 0.6 + 2 |yaw| <= 0.9 -> |yaw| 0.15 (U4 0.3).
  // d = -0.45, -0.15, 0.15, 0.45; collective 0.5 -> raised to 0.55: 0.1, 0.4, 0.7, 1.0.
  quad::MotorPulses p = m.mix(cmd(0.5f, 0.6f, 0, 0.8f), true);
  EXPECT_EQ(p.pulse_us[0], 1100);
  EXPECT_EQ(p.pulse_us[1], 1400);
  EXPECT_EQ(p.pulse_us[2], 1700);
  EXPECT_EQ(p.pulse_us[3], 2000);
  EXPECT_TRUE(m.saturation() & mixer::kSatYawReduced);
  EXPECT_FALSE(m.saturation() & mixer::kSatRollPitchScaled);
  EXPECT_NEAR(m.applied().yaw, 0.3f, 1e-6);
  EXPECT_FLOAT_EQ(m.applied().roll, 0.6f);
}

TEST(Mixer, DisarmedIsMinimumPulseWhateverTheCommand) {
  mixer::Mixer m;
  quad::MotorPulses p = m.mix(cmd(0.8f, 0.5f, -0.5f, 0.5f), false);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(p.pulse_us[i], 1000);
  EXPECT_FLOAT_EQ(m.applied().collective, 0.0f);
}

TEST(Mixer, NonFiniteOrOutOfRangeInputsAreMadeSafe) {
  mixer::Mixer m;
  quad::MotorPulses p = m.mix(cmd(NAN, NAN, INFINITY, -INFINITY), true);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(p.pulse_us[i], 1100);
  EXPECT_TRUE(m.saturation() & mixer::kSatInputClamped);
  p = m.mix(cmd(3.0f, 0, 0, 0), true);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(p.pulse_us[i], 2000);
  p = m.mix(cmd(-1.0f, 0, 0, 0), true);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(p.pulse_us[i], 1100);
}

TEST(Mixer, ConfigurationIsValidated) {
  mixer::Mixer m;
  mixer::Config c;
  c.idle_pulse_us = 900;  // below min
  EXPECT_FALSE(m.configure(c));
  c.idle_pulse_us = 2000;  // not below max
  EXPECT_FALSE(m.configure(c));
  c.idle_pulse_us = 1000;  // no idle spin is allowed
  EXPECT_TRUE(m.configure(c));
  quad::MotorPulses p = m.mix(cmd(0, 0, 0, 0), true);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(p.pulse_us[i], 1000);
}

TEST(Mixer, RandomCommandsStayInRangeKeepSignsAndAreSymmetric) {
  mixer::Mixer m;
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> uc(-0.2f, 1.2f), ut(-1.2f, 1.2f);
  for (int n = 0; n < 20000; ++n) {
    quad::VirtualCommands u = cmd(uc(rng), ut(rng), ut(rng), ut(rng));
    quad::MotorPulses p = m.mix(u, true);
    quad::VirtualCommands a = m.applied();
    for (int i = 0; i < 4; ++i) {
      ASSERT_GE(p.pulse_us[i], 1100);
      ASSERT_LE(p.pulse_us[i], 2000);
    }
    // Never more torque than asked, never the other way.
    auto clampf = [](float v) { return std::fmin(1.0f, std::fmax(-1.0f, v)); };
    ASSERT_LE(std::fabs(a.roll), std::fabs(clampf(u.roll)) + 1e-6f);
    ASSERT_GE(a.roll * clampf(u.roll), 0.0f);
    ASSERT_GE(a.pitch * clampf(u.pitch), 0.0f);
    ASSERT_GE(a.yaw * clampf(u.yaw), 0.0f);
    // The realized commands are what the pulses say (inverse of the mixer, within 1 us).
    double ms[4];
    for (int i = 0; i < 4; ++i) ms[i] = (p.pulse_us[i] - 1000.0) / 1000.0;
    EXPECT_NEAR((ms[2] + ms[3] - ms[0] - ms[1]) / 2.0, a.roll, 2.5e-3);
    EXPECT_NEAR((ms[0] + ms[3] - ms[1] - ms[2]) / 2.0, a.pitch, 2.5e-3);
    EXPECT_NEAR((ms[1] + ms[3] - ms[0] - ms[2]) / 2.0, a.yaw, 2.5e-3);
    // Mirror symmetry. Reflecting the craft left-right swaps motors 1<->4 and 2<->3 and turns
    // every CW rotor into a CCW one, so the mirrored command is (-roll, pitch, -yaw); reflecting
    // it front-back swaps 1<->2 and 3<->4 with (roll, -pitch, -yaw).
    quad::MotorPulses r = m.mix(cmd(u.collective, -u.roll, u.pitch, -u.yaw), true);
    ASSERT_EQ(r.pulse_us[0], p.pulse_us[3]);
    ASSERT_EQ(r.pulse_us[1], p.pulse_us[2]);
    ASSERT_EQ(r.pulse_us[2], p.pulse_us[1]);
    ASSERT_EQ(r.pulse_us[3], p.pulse_us[0]);
    quad::MotorPulses f = m.mix(cmd(u.collective, u.roll, -u.pitch, -u.yaw), true);
    ASSERT_EQ(f.pulse_us[0], p.pulse_us[1]);
    ASSERT_EQ(f.pulse_us[1], p.pulse_us[0]);
    ASSERT_EQ(f.pulse_us[2], p.pulse_us[3]);
    ASSERT_EQ(f.pulse_us[3], p.pulse_us[2]);
  }
}

}  // namespace

namespace {

TEST(Mixer, UnroundedCommandsAreTheDocumentedLinearMapWithinTheRange) {
  // m_i = U1 + 0.5 (R_i U2 + P_i U3 + Y_i U4), the formula of mixer.h / airframe.h.
  mixer::Mixer m;
  float cmd_out[4];
  const float u1 = 0.55f, u2 = 0.1f, u3 = -0.06f, u4 = 0.04f;
  m.mix_commands(quad::VirtualCommands{u1, u2, u3, u4}, true, cmd_out);
  const float r[4] = {-1, -1, 1, 1}, p[4] = {1, -1, -1, 1}, y[4] = {-1, 1, -1, 1};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(cmd_out[i], u1 + 0.5f * (r[i] * u2 + p[i] * u3 + y[i] * u4), 1e-6) << i;
  // A derivative through it: d m / d U2 = +-0.5 exactly (what a B matrix needs), where the
  // rounded pulses would move in whole microseconds.
  float plus[4], minus[4];
  m.mix_commands(quad::VirtualCommands{u1, u2 + 1e-3f, u3, u4}, true, plus);
  m.mix_commands(quad::VirtualCommands{u1, u2 - 1e-3f, u3, u4}, true, minus);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR((plus[i] - minus[i]) / 2e-3f, 0.5f * r[i], 1e-3) << i;
  m.mix_commands(quad::VirtualCommands{u1, u2, u3, u4}, false, cmd_out);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(cmd_out[i], 0.0f);
}

}  // namespace
