// SPDX-License-Identifier: BSD-3-Clause
// nav::GpsKalman: against a textbook matrix Kalman filter (Eigen, double), and on a simulated
// flight with the EM-406a's 5 m noise.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>

#include "nav.h"

namespace {

using Result = nav::GpsKalman::Result;

// The general form, written from the equations: x = F x + B u, P = F P F' + Q,
// K = P H' (H P H' + R)^-1, x += K (z - H x), P = (I - K H) P. One axis.
struct ReferenceKf {
  Eigen::Vector2d x = Eigen::Vector2d::Zero();
  Eigen::Matrix2d P = Eigen::Matrix2d::Zero();
  double q, r_pos, r_vel;
  void predict(double dt, double u) {
    Eigen::Matrix2d F;
    F << 1, dt, 0, 1;
    Eigen::Vector2d B(0.5 * dt * dt, dt);
    Eigen::Matrix2d Q;
    Q << dt * dt * dt / 3, dt * dt / 2, dt * dt / 2, dt;
    x = F * x + B * u;
    P = F * P * F.transpose() + q * Q;
  }
  void update(const Eigen::RowVector2d& H, double z, double r) {
    double s = (H * P * H.transpose())(0, 0) + r;
    Eigen::Vector2d K = P * H.transpose() / s;
    x += K * (z - (H * x)(0, 0));
    P = (Eigen::Matrix2d::Identity() - K * H) * P;
  }
};

TEST(GpsKalman, MatchesTheMatrixFormStepByStep) {
  nav::KalmanConfig cfg;
  cfg.position_sigma_m = 5.0f;
  cfg.velocity_sigma_m_s = 0.4f;
  cfg.accel_sigma_m_s2 = 0.8f;
  cfg.initial_velocity_sigma_m_s = 3.0f;
  cfg.gate_sigmas = 0.0f;  // no gating: compare the plain filter
  nav::GpsKalman kf(cfg);
  ReferenceKf rn, re;
  for (ReferenceKf* r : {&rn, &re}) {
    r->q = 0.8 * 0.8;
    r->r_pos = 25.0;
    r->r_vel = 0.16;
  }
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 5.0);
  EXPECT_EQ(kf.update_position(10.0f, -20.0f), Result::kInitialized);
  rn.x << 10.0, 0.0;
  re.x << -20.0, 0.0;
  rn.P << 25.0, 0.0, 0.0, 9.0;
  re.P = rn.P;
  for (int step = 1; step <= 300; ++step) {
    const double t = step * 0.1;
    const double un = 0.3 * std::sin(0.2 * t), ue = -0.2;
    kf.predict(0.1f, (float)un, (float)ue);
    rn.predict(0.1, un);
    re.predict(0.1, ue);
    if (step % 10 == 0) {
      const double zn = 10.0 + 2.0 * t + noise(rng), ze = -20.0 - 0.1 * t * t + noise(rng);
      EXPECT_EQ(kf.update_position((float)zn, (float)ze), Result::kAccepted);
      rn.update(Eigen::RowVector2d(1, 0), zn, rn.r_pos);
      re.update(Eigen::RowVector2d(1, 0), ze, re.r_pos);
    }
    if (step % 20 == 5) {
      kf.update_velocity(2.0f, (float)(-0.2 * t));
      rn.update(Eigen::RowVector2d(0, 1), 2.0, rn.r_vel);
      re.update(Eigen::RowVector2d(0, 1), -0.2 * t, re.r_vel);
    }
    ASSERT_NEAR(kf.north_m(), rn.x(0), 1e-3 + 1e-5 * std::abs(rn.x(0))) << step;
    ASSERT_NEAR(kf.north_m_s(), rn.x(1), 1e-4) << step;
    ASSERT_NEAR(kf.east_m(), re.x(0), 1e-3 + 1e-5 * std::abs(re.x(0))) << step;
    ASSERT_NEAR(kf.east_m_s(), re.x(1), 1e-4) << step;
    ASSERT_NEAR(kf.position_variance_m2(), rn.P(0, 0), 1e-4 * rn.P(0, 0)) << step;
    ASSERT_NEAR(kf.covariance_m2_s(), rn.P(0, 1), 1e-4 * std::abs(rn.P(0, 0))) << step;
    ASSERT_NEAR(kf.velocity_variance_m2_s2(), rn.P(1, 1), 1e-4 * rn.P(1, 1)) << step;
  }
}

// A flight of 10 minutes: legs, turns and a hover, 1 Hz fixes with 5 m (1 sigma) noise per axis.
struct Track {
  double n, e, vn, ve, an, ae;
};
Track truth_at(double t) {
  // A 60 m circle at 2 m/s, then a straight run east at 3 m/s, then a hover.
  Track s = {};
  if (t < 300.0) {
    const double w = 2.0 / 60.0, a = w * t;
    s = {60.0 * std::sin(a), 60.0 * (1.0 - std::cos(a)), 2.0 * std::cos(a),
         2.0 * std::sin(a),  -2.0 * w * std::sin(a),     2.0 * w * std::cos(a)};
  } else if (t < 450.0) {
    const Track c = truth_at(299.999);
    s = {c.n, c.e + 3.0 * (t - 300.0), 0, 3.0, 0, 0};
  } else {
    const Track c = truth_at(449.999);
    s = {c.n, c.e, 0, 0, 0, 0};
  }
  return s;
}

struct Rms {
  double raw, filtered, velocity;
};
Rms fly(bool use_accelerometer, unsigned seed) {
  nav::KalmanConfig cfg;  // 5 m measurement noise: the default
  if (use_accelerometer) cfg.accel_sigma_m_s2 = 0.3f;
  nav::GpsKalman kf(cfg);
  std::mt19937 rng(seed);
  std::normal_distribution<double> gps_noise(0.0, 5.0), accel_noise(0.0, 0.3);
  double sum_raw = 0, sum_filtered = 0, sum_velocity = 0;
  int n = 0;
  const double dt = 0.01;
  // 100 Hz loop, but the track's transitions (circle to straight) are a step in velocity: the
  // accelerometer case sees that as a brief large acceleration, which is modelled by finite
  // differences of the truth's velocity.
  Track prev = truth_at(0);
  for (int k = 0; k <= 60000; ++k) {
    const double t = k * dt;
    const Track s = truth_at(t);
    if (k > 0) {
      double an = 0, ae = 0;
      if (use_accelerometer) {
        an = (s.vn - prev.vn) / dt + accel_noise(rng);
        ae = (s.ve - prev.ve) / dt + accel_noise(rng);
      }
      kf.predict((float)dt, (float)an, (float)ae);
    }
    prev = s;
    if (k % 100 == 0) {
      const double zn = s.n + gps_noise(rng), ze = s.e + gps_noise(rng);
      kf.update_position((float)zn, (float)ze);
      if (t >= 30.0) {  // after the filter settles
        sum_raw += (zn - s.n) * (zn - s.n) + (ze - s.e) * (ze - s.e);
        sum_filtered += (kf.north_m() - s.n) * (kf.north_m() - s.n) + (kf.east_m() - s.e) * (kf.east_m() - s.e);
        sum_velocity +=
            (kf.north_m_s() - s.vn) * (kf.north_m_s() - s.vn) + (kf.east_m_s() - s.ve) * (kf.east_m_s() - s.ve);
        ++n;
      }
    }
  }
  return {std::sqrt(sum_raw / n), std::sqrt(sum_filtered / n), std::sqrt(sum_velocity / n)};
}

TEST(GpsKalman, ReducesRmsPositionErrorOnASimulatedFlight) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const Rms cv = fly(false, seed);
    const Rms ins = fly(true, seed);
    printf(
        "seed %u: horizontal RMS error raw GPS %.2f m, constant-velocity KF %.2f m (velocity %.2f m/s), "
        "with accelerometer input %.2f m (velocity %.2f m/s)\n",
        seed, cv.raw, cv.filtered, cv.velocity, ins.filtered, ins.velocity);
    EXPECT_NEAR(cv.raw, 5.0 * std::sqrt(2.0), 0.6);  // the simulation's own noise level
    EXPECT_LT(cv.filtered, 0.75 * cv.raw);
    EXPECT_LT(ins.filtered, cv.filtered);
  }
}

// A late fix against the matrix form: the position of an epoch age s ago measures
// H = [1, -age] x, and that epoch's velocity (a later sentence) measures the velocity now less
// the acceleration input since (the last input held over the age, then every input).
TEST(GpsKalman, MatchesTheMatrixFormForALateFixAndItsVelocity) {
  nav::KalmanConfig cfg;
  cfg.gate_sigmas = 0.0f;
  nav::GpsKalman kf(cfg);
  ReferenceKf rn, re;
  for (ReferenceKf* r : {&rn, &re}) {
    r->q = 1.0;
    r->r_pos = 25.0;
    r->r_vel = 0.25;
  }
  EXPECT_EQ(kf.update_position(3.0f, 4.0f, 0.16f), Result::kInitialized);
  rn.x << 3.0, 0.0;
  re.x << 4.0, 0.0;
  rn.P << 25.0, 0.0, 0.0, 25.0;
  re.P = rn.P;
  const double age = 0.16;
  double since_n = 0, since_e = 0, un = 0, ue = 0;
  for (int step = 1; step <= 200; ++step) {
    const double t = step * 0.1;
    un = 1.5 * std::sin(0.7 * t);
    ue = 0.8 * std::cos(0.3 * t);
    kf.predict(0.1f, (float)un, (float)ue);
    rn.predict(0.1, un);
    re.predict(0.1, ue);
    since_n += un * 0.1;
    since_e += ue * 0.1;
    if (step % 10 == 0) {  // the position of 0.16 s ago
      const double zn = 0.7 * t * t, ze = -2.0 * t;
      EXPECT_EQ(kf.update_position((float)zn, (float)ze, (float)age), Result::kAccepted);
      rn.update(Eigen::RowVector2d(1, -age), zn, rn.r_pos);
      re.update(Eigen::RowVector2d(1, -age), ze, re.r_pos);
      since_n = un * age;
      since_e = ue * age;
    }
    if (step % 10 == 5) {  // that epoch's velocity, 0.5 s later
      const double vn = 1.4 * t, ve = -2.0;
      EXPECT_EQ(kf.update_fix_velocity((float)vn, (float)ve), Result::kAccepted);
      rn.update(Eigen::RowVector2d(0, 1), vn + since_n, rn.r_vel);
      re.update(Eigen::RowVector2d(0, 1), ve + since_e, re.r_vel);
    }
    ASSERT_NEAR(kf.north_m(), rn.x(0), 1e-3 + 1e-5 * std::abs(rn.x(0))) << step;
    ASSERT_NEAR(kf.north_m_s(), rn.x(1), 1e-4 + 1e-5 * std::abs(rn.x(1))) << step;
    ASSERT_NEAR(kf.east_m(), re.x(0), 1e-3 + 1e-5 * std::abs(re.x(0))) << step;
    ASSERT_NEAR(kf.east_m_s(), re.x(1), 1e-4 + 1e-5 * std::abs(re.x(1))) << step;
    ASSERT_NEAR(kf.position_variance_m2(), rn.P(0, 0), 1e-4 * rn.P(0, 0)) << step;
    ASSERT_NEAR(kf.covariance_m2_s(), rn.P(0, 1), 1e-4 * std::abs(rn.P(0, 0))) << step;
    ASSERT_NEAR(kf.velocity_variance_m2_s2(), rn.P(1, 1), 1e-4 * rn.P(1, 1)) << step;
  }
  // An age outside 0-2 s is a caller's slip: taken as a fix of now.
  nav::GpsKalman a(cfg), b(cfg);
  for (nav::GpsKalman* k : {&a, &b}) {
    k->update_position(0.0f, 0.0f);
    k->predict(1.0f, 1.0f, 0.0f);
  }
  a.update_position(2.0f, 0.0f, NAN);
  b.update_position(2.0f, 0.0f, 0.0f);
  EXPECT_FLOAT_EQ(a.north_m(), b.north_m());
  EXPECT_FLOAT_EQ(a.north_m_s(), b.north_m_s());
}

// quad-sitl's mission, in miniature: legs of 5 m/s with 2.5 m/s^2 starts and stops, the fixes of
// an epoch arriving late (the position 0.16 s, the velocity 0.4-0.85 s after it), and the
// acceleration input the attitude estimate's, short of the truth in a manoeuvre (0.7 x, as
// measured on the SITL mission's log). Returns the RMS horizontal error over the flight.
enum class Use { kPositionsAsNow, kPositionsLate, kVelocityAsNow, kVelocityOfTheEpoch };
double fly_legs(Use use, unsigned seed) {
  nav::GpsKalman kf;  // defaults: 5 m, 1 m/s^2
  std::mt19937 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  double n = 0, e = 0, vn = 0, ve = 0, gn = 0, ge = 0;  // truth and the receiver's wandering error
  double fix_n = 0, fix_e = 0, fix_vn = 0, fix_ve = 0;  // the epoch's fix, in flight on the wire
  int pos_due = -1, vel_due = -1;
  double sum = 0;
  int count = 0;
  const double dt = 0.01;
  for (int k = 0; k < 12000; ++k) {
    const double t = k * dt;
    // 8 s legs: north, east, south, west; accelerate 2 s, cruise, brake 2 s.
    const int leg = (int)(t / 8.0) % 4;
    const double tl = std::fmod(t, 8.0);
    const double a = tl < 2.0 ? 2.5 : (tl >= 6.0 ? -2.5 : 0.0);
    const double an = leg == 0 ? a : (leg == 2 ? -a : 0.0), ae = leg == 1 ? a : (leg == 3 ? -a : 0.0);
    if (k % 100 == 0) {  // the epoch: the receiver's fix, sent from now on
      gn = 0.9 * gn + 0.6 * unit(rng);
      ge = 0.9 * ge + 0.6 * unit(rng);
      fix_n = n + gn, fix_e = e + ge, fix_vn = vn + 0.1 * unit(rng), fix_ve = ve + 0.1 * unit(rng);
      pos_due = k + 16;
      vel_due = k + ((k / 100) % 5 == 0 ? 85 : 42);  // GSV every fifth second
    }
    n += vn * dt + 0.5 * an * dt * dt;
    e += ve * dt + 0.5 * ae * dt * dt;
    vn += an * dt;
    ve += ae * dt;
    if (k % 10 == 0) kf.predict(0.1f, (float)(0.7 * an), (float)(0.7 * ae));
    if (k == pos_due) kf.update_position((float)fix_n, (float)fix_e, use == Use::kPositionsAsNow ? 0.0f : 0.16f);
    if (k == vel_due && use == Use::kVelocityAsNow) kf.update_velocity((float)fix_vn, (float)fix_ve);
    if (k == vel_due && use == Use::kVelocityOfTheEpoch) kf.update_fix_velocity((float)fix_vn, (float)fix_ve);
    if (t > 20.0) {
      sum += (kf.north_m() - n) * (kf.north_m() - n) + (kf.east_m() - e) * (kf.east_m() - e);
      ++count;
    }
  }
  return std::sqrt(sum / count);
}

TEST(GpsKalman, TheEpochsVelocityKeepsALateFilterOnTheTrack) {
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u}) {
    const double as_now = fly_legs(Use::kPositionsAsNow, seed);
    const double late = fly_legs(Use::kPositionsLate, seed);
    const double vel_now = fly_legs(Use::kVelocityAsNow, seed);
    const double vel_epoch = fly_legs(Use::kVelocityOfTheEpoch, seed);
    printf(
        "seed %u: RMS horizontal error, positions as of now %.2f m, positions 0.16 s late %.2f m, + RMC velocity "
        "as of now %.2f m, + RMC velocity of its epoch %.2f m\n",
        seed, as_now, late, vel_now, vel_epoch);
    EXPECT_LT(late, as_now * 1.02);
    EXPECT_LT(vel_epoch, 0.75 * as_now);
    EXPECT_LT(vel_epoch, vel_now);
  }
}

TEST(GpsKalman, GatesAJumpAndRestartsAfterARunOfThem) {
  nav::KalmanConfig cfg;
  cfg.max_rejections = 3;
  nav::GpsKalman kf(cfg);
  EXPECT_EQ(kf.update_position(0.0f, 0.0f), Result::kInitialized);
  for (int i = 0; i < 20; ++i) {
    kf.predict(1.0f);
    EXPECT_EQ(kf.update_position(0.0f, 0.0f), Result::kAccepted);
  }
  // A corrupted sentence that kept its checksum and syntax (1.8 km off, see nmea_test).
  kf.predict(1.0f);
  EXPECT_EQ(kf.update_position(1850.0f, 0.0f), Result::kRejected);
  EXPECT_NEAR(kf.north_m(), 0.0, 1e-3);
  EXPECT_EQ(kf.consecutive_rejections(), 1);
  kf.predict(1.0f);
  EXPECT_EQ(kf.update_position(0.5f, 0.0f), Result::kAccepted);
  EXPECT_EQ(kf.consecutive_rejections(), 0);
  // A real displacement the estimate missed (say the filter ran blind): after three, restart.
  for (int i = 0; i < 2; ++i) {
    kf.predict(1.0f);
    EXPECT_EQ(kf.update_position(300.0f, 40.0f), Result::kRejected);
  }
  kf.predict(1.0f);
  EXPECT_EQ(kf.update_position(300.0f, 40.0f), Result::kRestarted);
  EXPECT_FLOAT_EQ(kf.north_m(), 300.0f);
  EXPECT_FLOAT_EQ(kf.east_m(), 40.0f);
  EXPECT_EQ(kf.total_rejections(), 4);  // the 1.8 km jump and the three of the displacement
}

TEST(GpsKalman, GarbageInputLeavesTheStateAlone) {
  nav::GpsKalman kf;
  EXPECT_EQ(kf.update_position(NAN, 0.0f), Result::kRejected);
  EXPECT_FALSE(kf.initialized());
  EXPECT_EQ(kf.update_velocity(1.0f, 1.0f), Result::kRejected);  // not initialized
  kf.update_position(1.0f, 2.0f);
  kf.predict(NAN);
  kf.predict(-1.0f);
  kf.predict(100.0f);
  EXPECT_FLOAT_EQ(kf.position_variance_m2(), 25.0f);  // none of those predicted
  kf.predict(0.1f, INFINITY, 0.0f);                   // a bad acceleration counts as none
  EXPECT_TRUE(std::isfinite(kf.north_m()));
  EXPECT_EQ(kf.update_position(INFINITY, 0.0f), Result::kRejected);
  EXPECT_EQ(kf.update_velocity(NAN, 0.0f), Result::kRejected);
  EXPECT_TRUE(std::isfinite(kf.north_m()) && std::isfinite(kf.north_m_s()));
  EXPECT_NEAR(kf.north_m(), 1.0, 1e-3);
  kf.reset();
  EXPECT_FALSE(kf.initialized());
}

TEST(GpsKalman, VariancesGrowWithoutFixesSoTheGateOpens) {
  nav::GpsKalman kf;
  kf.update_position(0.0f, 0.0f);
  for (int i = 0; i < 30; ++i) {
    kf.predict(1.0f);
    kf.update_position(0.0f, 0.0f);
  }
  const float settled = kf.position_variance_m2();
  EXPECT_LT(settled, 25.0f);
  for (int i = 0; i < 3000; ++i) kf.predict(0.01f);  // 30 s without a fix
  EXPECT_GT(kf.position_variance_m2(), 50.0f * settled);
  // 100 m after 30 s blind is inside the gate now: accepted, no restart needed.
  EXPECT_EQ(kf.update_position(100.0f, 0.0f), Result::kAccepted);
}

}  // namespace
