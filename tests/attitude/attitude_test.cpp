// SPDX-License-Identifier: BSD-3-Clause
// Estimation against independent references: a direction-cosine matrix built from Euler angles
// for what the sensors see at a known attitude, closed-form responses of the complementary
// filter, and the ISA standard atmosphere for altitude.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "attitude.h"

namespace {
constexpr double kG = 9.80665;
constexpr double kDeg = M_PI / 180.0;

struct V3 {
  double x, y, z;
};

// Earth (NED) -> body for ZYX Euler angles: C = Rx(phi) Ry(theta) Rz(psi), each a frame rotation.
V3 ned_to_body(double roll, double pitch, double yaw, V3 v) {
  // Rz(psi)
  V3 a = {std::cos(yaw) * v.x + std::sin(yaw) * v.y, -std::sin(yaw) * v.x + std::cos(yaw) * v.y, v.z};
  // Ry(theta)
  V3 b = {std::cos(pitch) * a.x - std::sin(pitch) * a.z, a.y, std::sin(pitch) * a.x + std::cos(pitch) * a.z};
  // Rx(phi)
  return {b.x, std::cos(roll) * b.y + std::sin(roll) * b.z, -std::sin(roll) * b.y + std::cos(roll) * b.z};
}

quad::Vec3f f3(V3 v) { return {(float)v.x, (float)v.y, (float)v.z}; }

// What a still accelerometer reads: specific force = -gravity, gravity = (0, 0, g) in NED.
quad::Vec3f still_accel(double roll, double pitch) { return f3(ned_to_body(roll, pitch, 0.0, {0, 0, -kG})); }

double angle_error(double a, double b) { return std::remainder(a - b, 2 * M_PI); }

TEST(WrapPi, IntoTheHalfOpenInterval) {
  EXPECT_NEAR(attitude::wrap_pi(3 * (float)M_PI / 2), -(float)M_PI / 2, 1e-6);
  EXPECT_NEAR(attitude::wrap_pi(-3 * (float)M_PI / 2), (float)M_PI / 2, 1e-6);
  EXPECT_NEAR(attitude::wrap_pi(7.0f), 7.0f - 2 * (float)M_PI, 1e-5);
  EXPECT_NEAR(attitude::wrap_pi(-(float)M_PI), (float)M_PI, 1e-6);
  EXPECT_EQ(attitude::wrap_pi(0.5f), 0.5f);
  EXPECT_EQ(attitude::wrap_pi(NAN), 0.0f);
}

TEST(TiltFromAccel, RecoversRollAndPitchOfAStillCraft) {
  for (double roll : {-170.0, -100.0, -45.0, 0.0, 10.0, 60.0, 95.0, 179.0}) {
    for (double pitch : {-85.0, -30.0, 0.0, 5.0, 45.0, 80.0}) {
      attitude::Tilt t = attitude::tilt_from_accel(still_accel(roll * kDeg, pitch * kDeg));
      EXPECT_NEAR(angle_error(t.roll_rad, roll * kDeg), 0.0, 2e-6) << roll << " " << pitch;
      EXPECT_NEAR(t.pitch_rad, pitch * kDeg, 2e-6) << roll << " " << pitch;
    }
  }
  // Sign conventions of quad_types.h: nose up reads +g on x, right side down reads -g on y.
  EXPECT_GT(attitude::tilt_from_accel({3.0f, 0.0f, -9.3f}).pitch_rad, 0.0f);
  EXPECT_GT(attitude::tilt_from_accel({0.0f, -3.0f, -9.3f}).roll_rad, 0.0f);
}

TEST(Heading, TiltCompensatedAtKnownAttitudesWithDeclination) {
  const double bh = 0.2, bv = 0.45;  // gauss: a mid-latitude northern field (dipping down)
  for (double decl : {0.0, 12.0, -7.5}) {
    // The field points to magnetic north, which lies `decl` east of true north.
    V3 field = {bh * std::cos(decl * kDeg), bh * std::sin(decl * kDeg), bv};
    for (double yaw : {-170.0, -90.0, -30.0, 0.0, 45.0, 135.0, 180.0}) {
      for (double roll : {-40.0, 0.0, 25.0}) {
        for (double pitch : {-30.0, 0.0, 20.0}) {
          quad::Vec3f m = f3(ned_to_body(roll * kDeg, pitch * kDeg, yaw * kDeg, field));
          attitude::HeadingConfig c;
          c.declination_rad = (float)(decl * kDeg);
          float h = attitude::heading_rad(c, m, (float)(roll * kDeg), (float)(pitch * kDeg));
          EXPECT_NEAR(angle_error(h, yaw * kDeg), 0.0, 2e-5)
              << "yaw " << yaw << " roll " << roll << " pitch " << pitch << " decl " << decl;
          EXPECT_GT(h, -(float)M_PI);
          EXPECT_LE(h, (float)M_PI);
        }
      }
    }
  }
}

TEST(Heading, HardIronOffsetIsRemoved) {
  V3 field = {0.2, 0.0, 0.45};
  quad::Vec3f m = f3(ned_to_body(10 * kDeg, -5 * kDeg, 60 * kDeg, field));
  attitude::HeadingConfig c;
  c.hard_iron_gauss = {0.15f, -0.08f, 0.3f};
  quad::Vec3f biased = {m.x + 0.15f, m.y - 0.08f, m.z + 0.3f};
  EXPECT_NEAR(attitude::heading_rad(c, biased, (float)(10 * kDeg), (float)(-5 * kDeg)), 60 * kDeg, 2e-5);
  attitude::HeadingConfig none;
  EXPECT_GT(std::fabs(attitude::heading_rad(none, biased, (float)(10 * kDeg), (float)(-5 * kDeg)) - 60 * kDeg), 0.1);
}

TEST(PressureAltitude, FollowsTheStandardAtmosphere) {
  // ICAO standard atmosphere, troposphere: p = p0 (1 - L h / T0)^(g M / (R L)).
  const double p0 = 101325.0, lapse = 0.0065, t0 = 288.15, expo = 9.80665 * 0.0289644 / (8.3144598 * 0.0065);
  for (double h : {-300.0, 0.0, 500.0, 1000.0, 2000.0, 3000.0}) {
    double p = p0 * std::pow(1 - lapse * h / t0, expo);
    EXPECT_NEAR(attitude::pressure_altitude_m((float)p, (float)p0), h, 1.0 + 0.002 * std::fabs(h)) << h;
  }
  EXPECT_NEAR(p0 * std::pow(1 - lapse * 1000 / t0, expo), 89874.6, 1.0);  // the ICAO table
  // Relative to a start point: 12 Pa is about one metre near sea level.
  EXPECT_NEAR(attitude::pressure_altitude_m(100000.0f - 12.0f, 100000.0f), 1.0, 0.05);
  EXPECT_EQ(attitude::pressure_altitude_m(0.0f, 101325.0f), 0.0f);
}

// Within 5 % of the reference pressure (about +-420 m) the altitude is a series: within 1 mm of
// the closed form, and no step where powf takes over.
TEST(PressureAltitude, SeriesNearTheReferenceIsWithinAMillimetre) {
  double worst = 0;
  for (double ref : {101325.0, 95000.0, 80000.0}) {
    for (int i = -50000; i <= 50000; ++i) {
      const float p = (float)(ref * (1.0 + i * 1e-6));
      const double exact = 44330.0 * (1.0 - std::pow((double)p / (double)(float)ref, 1.0 / 5.255));
      const double e = std::abs(attitude::pressure_altitude_m(p, (float)ref) - exact);
      ASSERT_LT(e, 1e-3) << p << " " << ref;
      worst = std::max(worst, e);
    }
    for (double edge : {0.95, 1.05}) {
      const float below = attitude::pressure_altitude_m((float)(ref * (edge - 1e-5)), (float)ref);
      const float above = attitude::pressure_altitude_m((float)(ref * (edge + 1e-5)), (float)ref);
      EXPECT_NEAR(below - above, 44330.0 * 2e-5 / 5.255 * std::pow(edge, 1.0 / 5.255 - 1.0), 0.02) << edge;
    }
  }
  EXPECT_GT(worst, 0.0);
}

TEST(BaroAltitude, ReferenceIsTheMeanOfTheFirstSamples) {
  attitude::BaroAltitude alt(4);
  EXPECT_FALSE(alt.add(100010.0f));
  EXPECT_FALSE(alt.add(99990.0f));
  EXPECT_FALSE(alt.add(100005.0f));
  EXPECT_TRUE(alt.add(99995.0f));
  EXPECT_FLOAT_EQ(alt.reference_pa(), 100000.0f);
  EXPECT_EQ(alt.altitude_m(), 0.0f);
  EXPECT_TRUE(alt.add(100000.0f - 120.0f));
  EXPECT_NEAR(alt.altitude_m(), attitude::pressure_altitude_m(99880.0f, 100000.0f), 1e-4);
  EXPECT_NEAR(alt.altitude_m(), 10.0, 0.3);
}

// ---- complementary filter ------------------------------------------------------------------

attitude::ComplementaryFilter make_filter(float tau, attitude::Kinematics k = attitude::Kinematics::kEulerRates) {
  attitude::ComplementaryFilter f;
  attitude::ComplementaryConfig c;
  c.tau_s = tau;
  c.kinematics = k;
  f.configure(c);
  return f;
}

TEST(Complementary, BlendWeightIsTauOverTauPlusDt) {
  auto f = make_filter(0.5f);
  f.reset(still_accel(0, 0));
  f.update({0, 0, 0}, still_accel(0, 0), 0.01f);
  EXPECT_NEAR(f.blend_weight(), 0.5 / 0.51, 1e-7);
  f.update({0, 0, 0}, still_accel(0, 0), 0.02f);
  EXPECT_NEAR(f.blend_weight(), 0.5 / 0.52, 1e-7);
}

TEST(Complementary, ConvergesToTheAccelerometerGeometrically) {
  // No rotation, a fixed tilt: each step leaves a fraction a of the error, e_n = a^n e_0.
  const float tau = 1.0f, dt = 0.01f;
  auto f = make_filter(tau);
  f.reset(still_accel(0, 0));
  quad::Vec3f acc = still_accel(0.2, -0.1);
  double a = tau / (tau + dt);
  for (int n = 1; n <= 300; ++n) {
    f.update({0, 0, 0}, acc, dt);
    if (n == 1 || n == 100 || n == 300) {
      EXPECT_NEAR(f.roll_rad(), 0.2 * (1 - std::pow(a, n)), 2e-5) << n;
      EXPECT_NEAR(f.pitch_rad(), -0.1 * (1 - std::pow(a, n)), 2e-5) << n;
    }
  }
  for (int n = 0; n < 2000; ++n) f.update({0, 0, 0}, acc, dt);
  EXPECT_NEAR(f.roll_rad(), 0.2, 1e-5);  // steady state: the accelerometer's angle
  EXPECT_NEAR(f.pitch_rad(), -0.1, 1e-5);
}

TEST(Complementary, GyroBiasDriftIsBoundedAtBiasTimesTau) {
  // e = a (e + b dt) at steady state gives e = b tau: bounded, where pure integration drifts.
  const float tau = 0.8f, dt = 0.01f, bias = 0.02f;
  for (auto k : {attitude::Kinematics::kEulerRates, attitude::Kinematics::kPaperSmallAngle}) {
    auto f = make_filter(tau, k);
    f.reset(still_accel(0, 0));
    for (int n = 0; n < 6000; ++n) f.update({bias, -bias, 0}, still_accel(0, 0), dt);  // 60 s
    EXPECT_NEAR(f.roll_rad(), bias * tau, 2e-4);
    EXPECT_NEAR(f.pitch_rad(), -bias * tau, 2e-4);
    // Integrating the same bias for 60 s would be 1.2 rad.
  }
}

TEST(Complementary, TracksRotationWithTheGyroBetweenAccelUpdates) {
  // A 20 deg/s roll for 2 s: the gyro carries the angle; the accelerometer agrees all along.
  const float dt = 0.01f;
  auto f = make_filter(1.0f);
  f.reset(still_accel(0, 0));
  double roll = 0;
  for (int n = 0; n < 200; ++n) {
    roll += 20 * kDeg * dt;
    f.update({(float)(20 * kDeg), 0, 0}, still_accel(roll, 0), dt);
  }
  EXPECT_NEAR(f.roll_rad(), 40 * kDeg, 1e-3);
}

TEST(Complementary, AccelerometerIgnoredWhenFarFromOneG) {
  auto f = make_filter(0.1f);
  f.reset(still_accel(0, 0));
  quad::Vec3f pulled = still_accel(0.5, 0);
  quad::Vec3f hard = {pulled.x * 1.3f, pulled.y * 1.3f, pulled.z * 1.3f};  // 1.3 g: manoeuvring
  for (int n = 0; n < 100; ++n) f.update({0, 0, 0}, hard, 0.01f);
  EXPECT_FALSE(f.accel_used());
  EXPECT_NEAR(f.roll_rad(), 0.0, 1e-6);
  quad::Vec3f slight = {pulled.x * 1.1f, pulled.y * 1.1f, pulled.z * 1.1f};  // within 15 %
  f.update({0, 0, 0}, slight, 0.01f);
  EXPECT_TRUE(f.accel_used());
  EXPECT_GT(f.roll_rad(), 0.0f);
  f.update({0, 0, 0}, {0, 0, 0}, 0.01f);  // free fall / dead sensor
  EXPECT_FALSE(f.accel_used());
}

TEST(Complementary, EulerRatesKeepPitchWhileYawingBanked) {
  // Banked 30 deg, yawing at 45 deg/s with the nose level: body rates q = psi' sin(phi),
  // r = psi' cos(phi). The paper's small-angle integration turns q into false pitch.
  const double phi = 30 * kDeg, psi_dot = 45 * kDeg, dt = 0.01;
  quad::Vec3f w = {0.0f, (float)(psi_dot * std::sin(phi)), (float)(psi_dot * std::cos(phi))};
  quad::Vec3f gated = {0, 0, -2 * (float)kG};  // 2 g: the accelerometer sits this one out
  auto euler = make_filter(1.0f);
  auto paper = make_filter(1.0f, attitude::Kinematics::kPaperSmallAngle);
  euler.reset(still_accel(phi, 0));
  paper.reset(still_accel(phi, 0));
  for (int n = 0; n < 100; ++n) {  // 1 s
    euler.update(w, gated, (float)dt);
    paper.update(w, gated, (float)dt);
  }
  EXPECT_NEAR(euler.roll_rad(), phi, 1e-4);
  EXPECT_NEAR(euler.pitch_rad(), 0.0, 1e-4);
  EXPECT_NEAR(euler.yaw_rad(), psi_dot * 1.0, 1e-4);
  EXPECT_NEAR(paper.pitch_rad(), psi_dot * std::sin(phi), 1e-3);  // 22.5 deg of false pitch
  EXPECT_NEAR(paper.yaw_rad(), psi_dot * std::cos(phi), 1e-3);
}

TEST(Complementary, HeadingCorrectionIsAFirstOrderPullAcrossTheWrap) {
  auto f = make_filter(1.0f);
  f.reset(still_accel(0, 0), (float)(170 * kDeg));
  // The compass says -170 deg: 20 deg away across +-180, not 340.
  for (int n = 0; n < 2000; ++n) f.correct_heading((float)(-170 * kDeg), 0.02f);
  // Each pull leaves (1 - w) of the error, w = dt / (tau_h + dt): 20 deg x (1 - w)^2000.
  double w = 0.02 / 5.02;
  EXPECT_NEAR(angle_error(f.yaw_rad(), -170 * kDeg), -20 * kDeg * std::pow(1 - w, 2000), 2e-5);
  auto g = make_filter(1.0f);
  g.reset(still_accel(0, 0), 0.0f);
  g.correct_heading(1.0f, 0.05f);  // weight dt / (tau_h + dt) with tau_h = 5 s
  EXPECT_NEAR(g.yaw_rad(), 0.05 / 5.05, 1e-6);
}

TEST(Complementary, GarbageInputsLeaveTheStateAlone) {
  auto f = make_filter(1.0f);
  f.reset(still_accel(0.1, 0.1));
  float r = f.roll_rad();
  f.update({NAN, 0, 0}, still_accel(0, 0), 0.01f);
  f.update({0, 0, 0}, still_accel(0, 0), -0.01f);
  f.update({0, 0, 0}, still_accel(0, 0), NAN);
  EXPECT_EQ(f.roll_rad(), r);
  f.update({0, 0, 0}, {NAN, 0, -9.8f}, 0.01f);
  EXPECT_FALSE(f.accel_used());
  EXPECT_TRUE(std::isfinite(f.roll_rad()));
}

// ---- gyro bias calibration -------------------------------------------------------------------

TEST(GyroBias, StillCraftGivesTheMeanRate) {
  attitude::GyroBiasCalibrator cal;
  cal.start();
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.003f);
  quad::Vec3f bias = {0.02f, -0.05f, 0.011f};
  int n = 0;
  while (!cal.done() && n < 1000) {
    cal.add({bias.x + noise(rng), bias.y + noise(rng), bias.z + noise(rng)},
            {noise(rng), noise(rng), -(float)kG + noise(rng)});
    ++n;
  }
  EXPECT_EQ(n, 200);
  EXPECT_EQ(cal.rejections(), 0);
  // Mean of 200 samples of 3 mrad/s noise: within 4 sigma of 0.2 mrad/s.
  EXPECT_NEAR(cal.bias_rad_s().x, bias.x, 1e-3);
  EXPECT_NEAR(cal.bias_rad_s().y, bias.y, 1e-3);
  EXPECT_NEAR(cal.bias_rad_s().z, bias.z, 1e-3);
}

TEST(GyroBias, MovedCraftIsRejectedAndTheWindowRestarts) {
  attitude::GyroBiasCalibrator cal;
  cal.start();
  quad::Vec3f acc = {0, 0, -(float)kG};
  for (int i = 0; i < 150; ++i) cal.add({0.01f, 0, 0}, acc);
  EXPECT_EQ(cal.add({0.3f, 0, 0}, acc), attitude::GyroBiasCalibrator::Status::kCollecting);  // a bump
  EXPECT_EQ(cal.rejections(), 1);
  EXPECT_EQ(cal.last_rejection(), attitude::GyroBiasCalibrator::Rejection::kGyroMoved);
  EXPECT_EQ(cal.collected(), 0);
  for (int i = 0; i < 100; ++i) cal.add({0.01f, 0, 0}, acc);
  cal.add({0.01f, 0, 0}, {2.0f, 0, -(float)kG});  // someone lifts it: the accelerometer moves
  EXPECT_EQ(cal.last_rejection(), attitude::GyroBiasCalibrator::Rejection::kAccelMoved);
  int n = 0;
  while (cal.add({0.01f, 0, 0}, acc) != attitude::GyroBiasCalibrator::Status::kDone) ++n;
  EXPECT_EQ(n, 199);
  EXPECT_NEAR(cal.bias_rad_s().x, 0.01f, 1e-6);
}

TEST(GyroBias, SteadyTurnAndMissingGravityAreNotStill) {
  attitude::GyroBiasCalibrator cal;
  attitude::GyroBiasCalibrator::Config c;
  c.samples = 50;
  cal.start(c);
  for (int i = 0; i < 50; ++i) cal.add({0, 0, 1.0f}, {0, 0, -(float)kG});  // on a turntable
  EXPECT_FALSE(cal.done());
  EXPECT_EQ(cal.last_rejection(), attitude::GyroBiasCalibrator::Rejection::kBiasTooLarge);
  for (int i = 0; i < 50; ++i) cal.add({0, 0, 0}, {0, 0, 0});  // accelerometer reads nothing
  EXPECT_FALSE(cal.done());
  EXPECT_EQ(cal.last_rejection(), attitude::GyroBiasCalibrator::Rejection::kNotOneG);
  for (int i = 0; i < 50; ++i) cal.add({0, 0, 0.001f}, {0, 0, -(float)kG});
  EXPECT_TRUE(cal.done());
}

// ---- the estimator ----------------------------------------------------------------------------

TEST(Estimator, CalibratedBiasTiltAndHeadingComeTogether) {
  const double roll = 12 * kDeg, pitch = -8 * kDeg, yaw = 100 * kDeg;
  quad::ImuSample s = {};
  s.accel_m_s2 = still_accel(roll, pitch);
  s.gyro_rad_s = {0.03f, -0.02f, 0.01f};  // pure bias: the craft is still
  s.mag_gauss = f3(ned_to_body(roll, pitch, yaw, {0.2, 0.0, 0.45}));
  s.healthy = quad::kSensorAccel | quad::kSensorGyro | quad::kSensorMag;

  attitude::GyroBiasCalibrator cal;
  cal.start();
  while (!cal.done()) cal.add(s.gyro_rad_s, s.accel_m_s2);
  attitude::Estimator est;
  est.configure(attitude::Estimator::Config());
  est.set_gyro_bias(cal.bias_rad_s());
  est.reset(s);
  EXPECT_NEAR(est.state().yaw_rad, yaw, 1e-4);
  for (int n = 0; n < 3000; ++n) est.update(s, (n % 2) ? quad::kSensorMag : 0, 0.01f);
  EXPECT_NEAR(est.state().roll_rad, roll, 1e-4);
  EXPECT_NEAR(est.state().pitch_rad, pitch, 1e-4);
  EXPECT_NEAR(est.state().yaw_rad, yaw, 1e-3);
  EXPECT_NEAR(est.state().roll_rate_rad_s, 0.0, 1e-6);

  quad::BaroSample b = {100000.0f, 20.0f, 0};
  for (int i = 0; i < 20; ++i) est.update_baro(b);
  b.pressure_pa = 100000.0f - 60.0f;
  est.update_baro(b);
  EXPECT_NEAR(est.state().altitude_m, 5.0, 0.2);
}

// Level, still, facing north: all three sensors healthy.
quad::ImuSample level_still_sample() {
  quad::ImuSample level = {};
  level.accel_m_s2 = still_accel(0, 0);
  level.mag_gauss = f3(ned_to_body(0, 0, 0, {0.2, 0.0, 0.45}));
  level.healthy = quad::kSensorAccel | quad::kSensorGyro | quad::kSensorMag;
  return level;
}

// The tilt correction left to the step after a compass step keeps the time constant: each
// correction weighs the time since the last one, a = tau / (tau + span), so the error after a
// skipped pair shrinks by 1 / (1 + 2 dt / tau) instead of 1 / (1 + dt / tau)^2. Against the
// filter that corrects every step, the skipping one lags by at most the one correction still
// pending after a compass step (dt / tau = 1 % of the error) plus that second-order term.
TEST(Estimator, TiltCorrectionAfterCompassStepsKeepsTheTimeConstant) {
  const double roll = 10 * kDeg;
  const quad::ImuSample level = level_still_sample();
  quad::ImuSample tilted = level;
  tilted.accel_m_s2 = still_accel(roll, 0);
  double err[2] = {};
  for (int skipping = 0; skipping < 2; ++skipping) {
    attitude::Estimator::Config c;
    c.tilt_skips_compass_steps = skipping == 1;
    attitude::Estimator est;
    est.configure(c);
    est.reset(level);
    // From level to a still 10 deg roll, 1 s at 100 Hz, the compass on the odd steps.
    for (int n = 0; n < 100; ++n) est.update(tilted, (n % 2) ? quad::kSensorMag : 0, 0.01f);
    err[skipping] = roll - est.state().roll_rad;
  }
  // Closed forms: every step 1 / 1.01^100; skipping: step 0 corrects over 10 ms, steps 2..98
  // over 20 ms each, step 99 (compass) is pending.
  EXPECT_NEAR(err[0], roll * std::pow(1.0 / 1.01, 100), 1e-5 * roll);
  EXPECT_NEAR(err[1], roll / 1.01 * std::pow(1.0 / 1.02, 49), 1e-5 * roll);
  EXPECT_GT(err[1], err[0]);
  EXPECT_LT(err[1] / err[0], 1.0 + 0.01 + 0.006);
}

TEST(Estimator, TiltCorrectionIsNeverSkippedTwiceInARow) {
  // A compass reading every step: the tilt correction alternates, and still converges.
  quad::ImuSample s = {};
  s.accel_m_s2 = still_accel(-15 * kDeg, 5 * kDeg);
  s.mag_gauss = f3(ned_to_body(-15 * kDeg, 5 * kDeg, 0, {0.2, 0.0, 0.45}));
  s.healthy = quad::kSensorAccel | quad::kSensorGyro | quad::kSensorMag;
  quad::ImuSample level = s;
  level.accel_m_s2 = still_accel(0, 0);
  attitude::Estimator est;
  est.configure(attitude::Estimator::Config());
  est.reset(level);
  int corrections = 0;
  for (int n = 0; n < 1000; ++n) {
    est.update(s, quad::kSensorMag, 0.01f);
    corrections += est.filter().accel_used();
  }
  EXPECT_EQ(corrections, 500);
  EXPECT_NEAR(est.state().roll_rad, -15 * kDeg, 1e-3);
  EXPECT_NEAR(est.state().pitch_rad, 5 * kDeg, 1e-3);
}

// The firmware's lower correction rates (config.h: 25 Hz each at any loop rate): at 100 Hz a
// tilt correction every 4th step and a heading correction on every 2nd compass reading, never
// both in one step, and the time constants kept: against the estimator that corrects on every
// step it can, the 25 Hz one lags by at most the 3 steps' worth still pending (3 dt / tau = 3 %
// of the error) plus second-order terms.
TEST(Estimator, LowerCorrectionRatesKeepTheTimeConstantsAndNeverShareAStep) {
  const double roll = 10 * kDeg, yaw = 40 * kDeg;
  const quad::ImuSample level = level_still_sample();
  quad::ImuSample tilted = level;
  tilted.accel_m_s2 = still_accel(roll, 0);
  tilted.mag_gauss = f3(ned_to_body(roll, 0, yaw, {0.2, 0.0, 0.45}));
  double roll_err[2] = {}, yaw_err[2] = {};
  int tilt_steps = 0, shared = 0;
  for (int slow = 0; slow < 2; ++slow) {
    attitude::Estimator::Config c;
    if (slow) c.tilt_interval_s = c.heading_interval_s = 0.04f;
    attitude::Estimator est;
    est.configure(c);
    est.reset(level);
    for (int n = 0; n < 100; ++n) {  // 1 s at 100 Hz, the compass (50 Hz) on the odd steps
      const float yaw_before = est.state().yaw_rad;
      est.update(tilted, (n % 2) ? quad::kSensorMag : 0, 0.01f);
      const bool heading_step = est.state().yaw_rad != yaw_before;  // no gyro: only the compass moves yaw
      if (slow) {
        tilt_steps += est.filter().accel_used();
        shared += est.filter().accel_used() && heading_step;
      }
    }
    roll_err[slow] = roll - est.state().roll_rad;
    yaw_err[slow] = yaw - est.state().yaw_rad;
  }
  EXPECT_EQ(tilt_steps, 24);  // steps 4, 8, .. 96: step 3 is a heading step, so it waits one
  EXPECT_EQ(shared, 0);
  EXPECT_GT(roll_err[1], roll_err[0]);
  EXPECT_LT(roll_err[1] / roll_err[0], 1.0 + 0.03 + 0.01);
  EXPECT_NEAR(yaw_err[1] / yaw_err[0], 1.0, 0.01);
  // Level, only the heading off: tau 5 s, 25 corrections of 40 ms each in 1 s.
  attitude::Estimator::Config c;
  c.tilt_interval_s = c.heading_interval_s = 0.04f;
  attitude::Estimator est;
  est.configure(c);
  est.reset(level);
  quad::ImuSample turned = level;
  turned.mag_gauss = f3(ned_to_body(0, 0, yaw, {0.2, 0.0, 0.45}));
  for (int n = 0; n < 100; ++n) est.update(turned, (n % 2) ? quad::kSensorMag : 0, 0.01f);
  EXPECT_NEAR((yaw - est.state().yaw_rad) / yaw, std::pow(1.0 / (1.0 + 0.04 / 5.0), 25), 1e-4);
}

TEST(Estimator, UnhealthySensorsAreLeftOut) {
  quad::ImuSample s = {};
  s.accel_m_s2 = still_accel(0.3, 0);
  s.gyro_rad_s = {1.0f, 0, 0};
  s.healthy = quad::kSensorAccel;  // gyro gone: rates count as zero
  attitude::Estimator est;
  est.configure(attitude::Estimator::Config());
  est.reset(s);
  for (int n = 0; n < 100; ++n) est.update(s, 0, 0.01f);
  EXPECT_NEAR(est.state().roll_rad, 0.3, 1e-4);
  EXPECT_EQ(est.state().roll_rate_rad_s, 0.0f);
  s.healthy = quad::kSensorGyro;  // accelerometer gone: gyro only
  s.accel_m_s2 = still_accel(-0.5, 0);
  for (int n = 0; n < 10; ++n) est.update(s, 0, 0.01f);
  EXPECT_NEAR(est.state().roll_rad, 0.3 + 0.1, 2e-3);
}

// Elementary rotations composed in double: an independent route to the body-to-NED matrix.
struct M3 {
  double m[3][3];
};
M3 mul(const M3& a, const M3& b) {
  M3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r.m[i][j] += a.m[i][k] * b.m[k][j];
  return r;
}
M3 rot_x(double t) { return M3{{{1, 0, 0}, {0, std::cos(t), -std::sin(t)}, {0, std::sin(t), std::cos(t)}}}; }
M3 rot_y(double t) { return M3{{{std::cos(t), 0, std::sin(t)}, {0, 1, 0}, {-std::sin(t), 0, std::cos(t)}}}; }
M3 rot_z(double t) { return M3{{{std::cos(t), -std::sin(t), 0}, {std::sin(t), std::cos(t), 0}, {0, 0, 1}}}; }

TEST(EarthAcceleration, StillIsZeroAtAnyAttitudeAndMotionComesBackOut) {
  const double g = 9.80665;
  const double angles[][3] = {{0, 0, 0}, {0.5, -0.3, 2.0}, {-1.0, 0.7, -2.9}, {0.1, 1.2, 0.4}};
  const double accel[][3] = {{0, 0, 0}, {1.5, -0.5, 0.2}, {-3, 2, -1}};
  for (const auto& e : angles) {
    M3 r = mul(rot_z(e[2]), mul(rot_y(e[1]), rot_x(e[0])));  // body to NED
    for (const auto& a : accel) {
      // What the accelerometer feels: f = R^T (a - g_ned), g_ned = (0, 0, g).
      double w[3] = {a[0], a[1], a[2] - g};
      quad::Vec3f f = {0, 0, 0};
      float* fb[3] = {&f.x, &f.y, &f.z};
      for (int i = 0; i < 3; ++i) *fb[i] = (float)(r.m[0][i] * w[0] + r.m[1][i] * w[1] + r.m[2][i] * w[2]);
      quad::AttitudeState s = {};
      s.roll_rad = (float)e[0];
      s.pitch_rad = (float)e[1];
      s.yaw_rad = (float)e[2];
      quad::Vec3f out = attitude::earth_acceleration_m_s2(s, f);
      EXPECT_NEAR(out.x, a[0], 2e-5 * g) << e[0] << " " << e[1] << " " << e[2];
      EXPECT_NEAR(out.y, a[1], 2e-5 * g);
      EXPECT_NEAR(out.z, a[2], 2e-5 * g);
    }
  }
}

// The polynomial's stated bound over its whole domain, [-3 pi/2, 3 pi/2], in 1.2 million steps.
TEST(SinPoly, WithinTheStatedBoundOfSin) {
  double worst = 0;
  for (int i = -1200000; i <= 1200000; ++i) {
    const float a = (float)(i * 1.5 * 3.14159265358979 / 1200000.0);
    const double e = std::abs(attitude::sin_poly(a) - std::sin((double)a));
    ASSERT_LE(e, 8e-7) << a;
    worst = std::max(worst, e);
  }
  EXPECT_GT(worst, 4e-7);  // the polynomial's own ripple (5.9e-7), not float rounding alone
}

// sin_poly and sqrtf with the quadrant's sign: the cosine is off by sin's error times tan plus
// float rounding magnified by 1 / |cos| (1 - s^2 cancels), and by at most the header's 1.2e-3
// right at +-90 deg, over the whole circle.
TEST(SinCos, MatchesTheTrueCosineOverTheCircle) {
  double worst = 0;
  int checked = 0;
  for (int i = -400000; i <= 400000; ++i) {
    const float a = (float)(i * 3.14159265358979 / 400000.0);
    float s, c;
    attitude::sin_cos(a, s, c);
    ASSERT_EQ(s, attitude::sin_poly(a));
    const double exact = std::cos((double)a);
    const double e = std::abs(c - exact);
    ASSERT_LE(e, std::min(1.2e-3, 2e-7 + 7.5e-7 / std::abs(exact))) << a;
    worst = std::max(worst, e);
    ++checked;
  }
  EXPECT_LT(worst, 1.2e-3);
  EXPECT_EQ(checked, 800001);
}

// The estimator's own, from the filter's kept trig: the free function's result at its angles.
TEST(EarthAcceleration, FromTheFiltersTrigIsTheSame) {
  quad::ImuSample s = {};
  s.accel_m_s2 = still_accel(0.4, -0.3);
  s.mag_gauss = f3(ned_to_body(0.4, -0.3, 2.5, {0.2, 0.0, 0.45}));
  s.healthy = quad::kSensorAccel | quad::kSensorGyro | quad::kSensorMag;
  attitude::Estimator est;
  est.configure(attitude::Estimator::Config());
  est.reset(s);
  for (int n = 0; n < 10; ++n) est.update(s, quad::kSensorMag, 0.01f);
  const quad::Vec3f f = {1.0f, -2.0f, -9.0f};
  const quad::Vec3f a = est.earth_acceleration_m_s2(f);
  const quad::Vec3f b = attitude::earth_acceleration_m_s2(est.state(), f);
  EXPECT_NEAR(a.x, b.x, 1e-5);
  EXPECT_NEAR(a.y, b.y, 1e-5);
  EXPECT_NEAR(a.z, b.z, 1e-5);
  EXPECT_GT(std::abs(a.x) + std::abs(a.y), 0.5);  // not a trivially level case
}

TEST(SampleDt, IsTheTimeTheSamplesSpanBoundedBothWays) {
  EXPECT_FLOAT_EQ(attitude::sample_dt_s(20000, 10000), 0.01f);
  EXPECT_FLOAT_EQ(attitude::sample_dt_s(40000, 10000), 0.03f);                         // two missed ticks: longer
  EXPECT_FLOAT_EQ(attitude::sample_dt_s(9990, 0xFFFFFFFFu - 9), 0.01f);                // across the wrap
  EXPECT_FLOAT_EQ(attitude::sample_dt_s(2000000, 1000000), attitude::kMaxSampleDt_s);  // a 1 s stall
  EXPECT_FLOAT_EQ(attitude::sample_dt_s(5000, 5000), attitude::kMinSampleDt_s);        // same sample
  EXPECT_FLOAT_EQ(attitude::sample_dt_s(5000, 5100), attitude::kMaxSampleDt_s);        // out of order: a wrap-size gap
}

}  // namespace

// ---- the craft's own acceleration (GpsAcceleration, remove_acceleration) ------------------------

TEST(RemoveAcceleration, LeavesWhatGravityAloneWouldRead) {
  for (double roll : {-30.0, 0.0, 12.0, 40.0}) {
    for (double pitch : {-25.0, 0.0, 7.0, 35.0}) {
      for (double yaw : {-120.0, 0.0, 50.0}) {
        const double r = roll * kDeg, p = pitch * kDeg, y = yaw * kDeg;
        const V3 a = {2.5, -1.5, 0.0};  // earth-frame acceleration, NED
        // f = C (a - g), C the earth-to-body rotation, g = (0, 0, g).
        const V3 f = ned_to_body(r, p, y, {a.x, a.y, a.z - kG});
        const V3 want = ned_to_body(r, p, y, {0, 0, -kG});
        const float fwd = (float)(a.x * std::cos(y) + a.y * std::sin(y));
        const float right = (float)(-a.x * std::sin(y) + a.y * std::cos(y));
        quad::Vec3f got = attitude::remove_acceleration(f3(f), fwd, right, (float)std::sin(r), (float)std::cos(r),
                                                        (float)std::sin(p), (float)std::cos(p));
        EXPECT_NEAR(got.x, want.x, 1e-4) << roll << " " << pitch << " " << yaw;
        EXPECT_NEAR(got.y, want.y, 1e-4) << roll << " " << pitch << " " << yaw;
        EXPECT_NEAR(got.z, want.z, 1e-4) << roll << " " << pitch << " " << yaw;
      }
    }
  }
}

TEST(GpsAcceleration, DifferencesSuccessiveFixesWrapSafe) {
  attitude::GpsAcceleration g;
  g.configure({});
  const uint32_t t0 = 0xFFFFFC00u;  // the millisecond clock wraps between the fixes
  EXPECT_FALSE(g.valid(t0));
  g.add_velocity(1.0f, -2.0f, t0);
  EXPECT_FALSE(g.valid(t0));  // one fix is no acceleration
  EXPECT_EQ(g.north_m_s2(t0), 0.0f);
  g.add_velocity(3.0f, -1.0f, t0 + 1000u);
  EXPECT_TRUE(g.valid(t0 + 1000u));
  EXPECT_NEAR(g.north_m_s2(t0 + 1000u), 2.0f, 1e-5);
  EXPECT_NEAR(g.east_m_s2(t0 + 1000u), 1.0f, 1e-5);
  g.add_velocity(3.0f, -1.0f, t0 + 1000u);  // the same fix again changes nothing
  EXPECT_NEAR(g.north_m_s2(t0 + 1200u), 2.0f, 1e-5);
  g.add_velocity(2.0f, -1.0f, t0 + 1500u);  // half a second: twice the rate
  EXPECT_NEAR(g.north_m_s2(t0 + 1500u), -2.0f, 1e-5);
  EXPECT_NEAR(g.east_m_s2(t0 + 1500u), 0.0f, 1e-5);
}

TEST(GpsAcceleration, StaleGappedGlitchedOrGarbageGivesNone) {
  attitude::GpsAcceleration g;
  g.configure({});
  g.add_velocity(0.0f, 0.0f, 1000u);
  g.add_velocity(2.0f, 0.0f, 2000u);
  EXPECT_TRUE(g.valid(4500u));
  EXPECT_FALSE(g.valid(4501u));  // no fix for longer than max_age_s: the fix is lost
  EXPECT_EQ(g.north_m_s2(5000u), 0.0f);
  g.add_velocity(4.0f, 0.0f, 6000u);  // 4 s after the last: no difference over such a gap
  EXPECT_FALSE(g.valid(6000u));
  g.add_velocity(5.0f, 0.0f, 7000u);  // but the next one pairs with it
  EXPECT_NEAR(g.north_m_s2(7000u), 1.0f, 1e-5);
  g.add_velocity(NAN, 0.0f, 8000u);  // garbage is not a fix
  EXPECT_NEAR(g.north_m_s2(8000u), 1.0f, 1e-5);
  g.add_velocity(25.0f, 0.0f, 8000u);  // 20 m/s^2 in a second: a glitch
  EXPECT_FALSE(g.valid(8000u));
  g.add_velocity(25.0f, 1.0f, 9000u);
  EXPECT_NEAR(g.east_m_s2(9000u), 1.0f, 1e-5);
  g.clear();
  EXPECT_FALSE(g.valid(9000u));
}

// A coordinated manoeuvre at constant height: the craft tilts (roll and pitch ramps) and holds
// it for 8 s, accelerating with thrust g / (cos roll cos pitch) along -body z. The accelerometer
// then reads level-looking specific force throughout. GPS velocity at 1 Hz arrives 0.6 s late,
// as the EM-406a's sentences do at 4800 baud. The largest roll/pitch error (deg) of the whole
// flight and of the held part's last second.
struct FlightError {
  double worst_deg, held_deg;
};
FlightError accelerating_flight_error_deg(bool use_gps) {
  const double yaw = 50.0 * kDeg, dt = 0.01;
  const V3 m_ned = {0.2, 0.0, 0.4};  // gauss, no declination
  attitude::Estimator est;
  attitude::Estimator::Config cfg;
  est.configure(cfg);
  attitude::GpsAcceleration gps;
  gps.configure({});
  auto angles = [](double t, double& roll, double& pitch, double& roll_rate, double& pitch_rate) {
    // 0 until 2 s, ramps over 1.5 s to (-12, -20) deg, held until 11 s, back over 1.5 s.
    double s = 0, ds = 0;
    if (t > 2.0 && t < 3.5) {
      s = (t - 2.0) / 1.5;
      ds = 1 / 1.5;
    } else if (t >= 3.5 && t <= 11.0) {
      s = 1;
    } else if (t > 11.0 && t < 12.5) {
      s = 1 - (t - 11.0) / 1.5;
      ds = -1 / 1.5;
    }
    roll = -12 * kDeg * s;
    pitch = -20 * kDeg * s;
    roll_rate = -12 * kDeg * ds;
    pitch_rate = -20 * kDeg * ds;
  };
  auto sample = [&](double t) {
    double r, p, rd, pd;
    angles(t, r, p, rd, pd);
    quad::ImuSample s = {};
    s.accel_m_s2 = {0.0f, 0.0f, (float)(-kG / (std::cos(r) * std::cos(p)))};
    // Body rates of Euler rates (roll', pitch', yaw' = 0).
    s.gyro_rad_s = {(float)rd, (float)(pd * std::cos(r)), (float)(-pd * std::sin(r))};
    s.mag_gauss = f3(ned_to_body(r, p, yaw, m_ned));
    s.healthy = quad::kSensorAccel | quad::kSensorGyro | quad::kSensorMag;
    return s;
  };
  est.reset(sample(0));
  double vn = 0, ve = 0, worst = 0, held = 0;
  std::vector<std::pair<double, double>> sent;  // velocity at each whole second, for 0.6 s later
  std::vector<double> sent_e;
  for (int k = 1; k <= 1600; ++k) {
    const double t = k * dt;
    quad::ImuSample s = sample(t);
    double r, p, rd, pd;
    angles(t, r, p, rd, pd);
    // Earth acceleration: C^T f + g, horizontal only at constant height.
    const double T = kG / (std::cos(r) * std::cos(p));
    const double ax_b = -(std::sin(p) * std::cos(r)) * T;  // body z thrust in the heading frame
    const double ay_b = std::sin(r) * T;
    vn += (ax_b * std::cos(yaw) - ay_b * std::sin(yaw)) * dt;
    ve += (ax_b * std::sin(yaw) + ay_b * std::cos(yaw)) * dt;
    if (k % 100 == 0) {
      sent.push_back({t, vn});
      sent_e.push_back(ve);
    }
    const uint32_t now_ms = (uint32_t)(k * 10);
    for (size_t i = 0; i < sent.size(); ++i) {
      if (std::abs(sent[i].first + 0.6 - t) < dt / 2) gps.add_velocity((float)sent[i].second, (float)sent_e[i], now_ms);
    }
    if (use_gps && k % 10 == 0)
      est.set_earth_acceleration(gps.north_m_s2(now_ms), gps.east_m_s2(now_ms), gps.valid(now_ms));
    est.update(s, quad::kSensorAccel | quad::kSensorGyro | quad::kSensorMag, (float)dt);
    const double e = std::max(std::abs(est.state().roll_rad - r), std::abs(est.state().pitch_rad - p)) / kDeg;
    worst = std::max(worst, e);
    if (t >= 10.0 && t <= 11.0) held = std::max(held, e);
  }
  return {worst, held};
}

TEST(Estimator, GpsAccelerationKeepsTheTiltOfASustainedManoeuvre) {
  const FlightError without = accelerating_flight_error_deg(false);
  const FlightError with = accelerating_flight_error_deg(true);
  std::printf(
      "sustained 20 deg / 12 deg manoeuvre, worst tilt error whole / held: accelerometer only %.1f / %.1f deg, "
      "with GPS acceleration %.1f / %.1f deg\n",
      without.worst_deg, without.held_deg, with.worst_deg, with.held_deg);
  EXPECT_GT(without.held_deg, 10.0);  // the level-looking accelerometer wins
  // The GPS acceleration comes a second late: the start and end of the manoeuvre are on the
  // gyro alone (tau 4 s), and the held part settles on the corrected reference.
  EXPECT_LT(with.worst_deg, 7.5);
  EXPECT_LT(with.held_deg, 3.0);
}

TEST(Estimator, WithoutGpsAccelerationItIsTodaysEstimator) {
  // Not aided (no fix): whatever acceleration is passed, the same angles as never calling it.
  attitude::Estimator plain, unaided, aided;
  for (attitude::Estimator* e : {&plain, &unaided, &aided}) e->configure(attitude::Estimator::Config());
  quad::ImuSample s = {};
  s.accel_m_s2 = still_accel(10 * kDeg, -5 * kDeg);
  s.gyro_rad_s = {0.0f, 0.0f, 0.0f};
  s.healthy = quad::kSensorAccel | quad::kSensorGyro;
  quad::ImuSample level = s;
  level.accel_m_s2 = still_accel(0, 0);
  for (attitude::Estimator* e : {&plain, &unaided, &aided}) e->reset(level);
  unaided.set_earth_acceleration(3.0f, -2.0f, false);
  aided.set_earth_acceleration(0.0f, 0.0f, true);  // aided, still: only the longer tau
  for (int k = 0; k < 100; ++k) {
    plain.update(s, 0, 0.01f);
    unaided.update(s, 0, 0.01f);
    aided.update(s, 0, 0.01f);
  }
  EXPECT_EQ(unaided.state().roll_rad, plain.state().roll_rad);
  EXPECT_EQ(unaided.state().pitch_rad, plain.state().pitch_rad);
  // 1 s towards a 10 deg tilt: tau 1 s gets ~63 %, tau 4 s ~22 %.
  EXPECT_NEAR(plain.state().roll_rad / kDeg, 10 * (1 - std::exp(-1.0)), 0.3);
  EXPECT_NEAR(aided.state().roll_rad / kDeg, 10 * (1 - std::exp(-0.25)), 0.3);
  // The fix lost: back to tau 1 s.
  aided.set_earth_acceleration(0.0f, 0.0f, false);
  EXPECT_NEAR(aided.filter().blend_weight(), 4.0f / 4.01f, 1e-6);  // of the last update
  aided.update(s, 0, 0.01f);
  EXPECT_NEAR(aided.filter().blend_weight(), 1.0f / 1.01f, 1e-6);
}
