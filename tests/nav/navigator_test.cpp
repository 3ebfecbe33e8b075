// SPDX-License-Identifier: BSD-3-Clause
// nav::Navigator on a point-mass quadcopter: the attitude loop as a first-order lag on the roll
// and pitch setpoints, thrust balancing gravity, linear drag, yaw integrating the yaw-rate demand.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "gps.h"
#include "nav.h"

namespace {

constexpr double kG = 9.80665;
constexpr double kPiD = 3.14159265358979323846;

struct PointMass {
  double n = 0, e = 0, vn = 0, ve = 0;
  double yaw = 0, roll = 0, pitch = 0;
  double tau_s = 0.2;  // attitude loop time constant
  double drag_1_s = 0.3;
  double wind_n = 0, wind_e = 0;  // a steady push, m/s^2
  void step(const nav::NavOutput& out, double dt) {
    const double roll_sp = out.steering ? out.roll_rad : 0.0, pitch_sp = out.steering ? out.pitch_rad : 0.0;
    roll += (roll_sp - roll) * dt / tau_s;
    pitch += (pitch_sp - pitch) * dt / tau_s;
    yaw += (out.steering ? out.yaw_rate_rad_s : 0.0) * dt;
    // Thrust along -z_body holding altitude: forward = -g tan(pitch), right = g tan(roll)/cos(pitch).
    const double fwd = -kG * std::tan(pitch), right = kG * std::tan(roll) / std::cos(pitch);
    const double an = std::cos(yaw) * fwd - std::sin(yaw) * right + wind_n - drag_1_s * vn;
    const double ae = std::sin(yaw) * fwd + std::cos(yaw) * right + wind_e - drag_1_s * ve;
    vn += an * dt;
    ve += ae * dt;
    n += vn * dt;
    e += ve * dt;
  }
  nav::NavInput input() const { return {(float)n, (float)e, (float)vn, (float)ve, (float)yaw, true}; }
};

gps::Location origin() { return {415749702, -937505586}; }  // the Trimble capture's site

struct Flight {
  gps::LocalFrame frame;
  nav::Mission mission;
  Flight() { frame.set_origin(origin()); }
  void add(double n, double e, float radius_m, float alt_m = 10.0f) {
    nav::Waypoint w = {frame.from_ne_m((float)n, (float)e), alt_m, radius_m};
    ASSERT_TRUE(mission.add(w));
  }
};

TEST(Navigator, SetpointSignsFollowTheBodyFrame) {
  nav::Navigator navigator;
  navigator.hold(10.0f, 0.0f, 5.0f);         // 10 m north
  nav::NavInput in = {0, 0, 0, 0, 0, true};  // at rest, facing north
  nav::NavOutput out = navigator.update(in, 0.01f);
  EXPECT_TRUE(out.steering);
  EXPECT_LT(out.pitch_rad, -0.01f);  // nose down to go forward
  EXPECT_NEAR(out.roll_rad, 0.0f, 1e-6);
  EXPECT_NEAR(out.distance_m, 10.0f, 1e-4);
  EXPECT_NEAR(out.bearing_rad, 0.0f, 1e-6);
  EXPECT_EQ(out.yaw_rate_rad_s, 0.0f);  // holding: no turning
  EXPECT_EQ(out.target_alt_m, 5.0f);
  in.heading_rad = (float)(kPiD / 2);  // facing east, target to the left
  out = navigator.update(in, 0.01f);
  EXPECT_LT(out.roll_rad, -0.01f);  // left side down
  EXPECT_NEAR(out.pitch_rad, 0.0f, 1e-3);
  EXPECT_NEAR(out.heading_error_rad, -kPiD / 2, 1e-5);
  navigator.hold(0.0f, 10.0f, 5.0f);  // 10 m east, facing north: right side down
  in.heading_rad = 0;
  out = navigator.update(in, 0.01f);
  EXPECT_GT(out.roll_rad, 0.01f);
  navigator.hold(-10.0f, 0.0f, 5.0f);  // behind: nose up
  out = navigator.update(in, 0.01f);
  EXPECT_GT(out.pitch_rad, 0.01f);
  quad::Setpoints sp = {0.1f, 0.1f, 0.1f, 0.55f};
  sp.pitch_mode = quad::AxisMode::kRate;  // whatever the pilot flew, the navigator steers angles
  nav::apply(out, sp);
  EXPECT_EQ(sp.pitch_rad, out.pitch_rad);
  EXPECT_EQ(sp.pitch_mode, quad::AxisMode::kAngle);
  EXPECT_EQ(sp.collective, 0.55f);  // the navigator does not touch the collective
}

TEST(Navigator, SpeedDemandIsContinuousAndLimited) {
  const float gain = 0.5f, accel = 1.5f, vmax = 3.0f;
  const float linear_m = accel / (gain * gain);  // 6 m
  EXPECT_FLOAT_EQ(nav::speed_demand_m_s(2.0f, gain, accel, vmax), 1.0f);
  EXPECT_NEAR(nav::speed_demand_m_s(linear_m - 1e-3f, gain, accel, vmax),
              nav::speed_demand_m_s(linear_m + 1e-3f, gain, accel, vmax), 1e-3);
  // sqrt(2 a (d - linear/2)) at d = 7 m: sqrt(3 * 4) = 3.464 -> capped at 3
  EXPECT_NEAR(nav::speed_demand_m_s(6.5f, gain, accel, 10.0f), std::sqrt(2.0 * 1.5 * (6.5 - 3.0)), 1e-5);
  EXPECT_FLOAT_EQ(nav::speed_demand_m_s(1000.0f, gain, accel, vmax), vmax);
  EXPECT_EQ(nav::speed_demand_m_s(0.0f, gain, accel, vmax), 0.0f);
  EXPECT_EQ(nav::speed_demand_m_s(NAN, gain, accel, vmax), 0.0f);
}

TEST(Navigator, WrapPi) {
  EXPECT_NEAR(nav::wrap_pi(3.5f), 3.5 - 2 * kPiD, 1e-6);
  EXPECT_NEAR(nav::wrap_pi(-3.5f), -3.5 + 2 * kPiD, 1e-6);
  EXPECT_NEAR(nav::wrap_pi((float)kPiD), kPiD, 1e-6);
  EXPECT_NEAR(nav::wrap_pi((float)-kPiD), kPiD, 1e-6);  // (-pi, pi]
  EXPECT_NEAR(nav::wrap_pi(20.0f), 20.0 - 6 * kPiD, 1e-5);
  EXPECT_EQ(nav::wrap_pi(NAN), 0.0f);
  EXPECT_EQ(nav::wrap_pi(0.25f), 0.25f);
}

TEST(Navigator, HeadingErrorUsesTheDeclination) {
  nav::NavConfig cfg;
  cfg.declination_rad = 0.2f;  // 11.5 deg east: true = magnetic + 0.2
  nav::Navigator navigator(cfg);
  navigator.hold(0.0f, 100.0f, 0.0f);                              // due east (true bearing pi/2)
  nav::NavInput in = {0, 0, 0, 0, (float)(kPiD / 2 - 0.2), true};  // compass reads 90 - 11.5 deg
  EXPECT_NEAR(navigator.update(in, 0.01f).heading_error_rad, 0.0, 1e-5);
}

TEST(Navigator, AWaypointIsReachedInsideItsRadiusByTheMargin) {
  Flight f;
  f.add(10, 0, 3.0f);
  f.add(10, 10, 1.0f);  // a radius below the margin: reached at kMinReachFraction of it
  f.add(0, 0, 3.0f);
  nav::NavConfig cfg;  // reach_margin_m 2.4: the 3 m waypoint at 0.6 m
  nav::Navigator navigator(cfg);
  ASSERT_TRUE(navigator.start_mission(f.mission, f.frame));
  nav::NavInput in = {7.5f, 0, 0, 0, 0, true};  // 2.5 m short: inside the radius, not the margin
  EXPECT_EQ(navigator.update(in, 0.1f).waypoint, 0);
  in.north_m = 9.5f;
  EXPECT_EQ(navigator.update(in, 0.1f).waypoint, 1);  // 0.5 m
  in = {10.0f, 9.75f, 0, 0, 0, true};
  EXPECT_EQ(navigator.update(in, 0.1f).waypoint, 1);  // 0.25 m of a 1 m radius: > 0.2 m
  in.east_m = 9.85f;
  EXPECT_EQ(navigator.update(in, 0.1f).waypoint, 2);
  cfg.reach_margin_m = 0.0f;  // the radius itself
  navigator.configure(cfg);
  ASSERT_TRUE(navigator.start_mission(f.mission, f.frame));
  in = {7.5f, 0, 0, 0, 0, true};
  EXPECT_EQ(navigator.update(in, 0.1f).waypoint, 1);
}

// The square of quad-sitl's mission (20 m, 3 m radii) flown through the whole chain as in the
// firmware: 1 Hz fixes carrying the simulated EM-406a's slowly wandering error (per axis a
// first-order process, 1.4 m, about 10 s, which no filter takes out), the position 0.16 s and
// the velocity 0.42 s late, the acceleration input short of the truth (0.7 x), GpsKalman at
// 10 Hz, the navigator at 100 Hz. Returns how many of the four the true track missed.
int true_misses(float margin_m, unsigned seed) {
  Flight f;
  const double wp[4][2] = {{20, 0}, {20, 20}, {0, 20}, {0, 0}};
  for (const auto& w : wp) f.add(w[0], w[1], 3.0f);
  nav::NavConfig cfg;
  cfg.reach_margin_m = margin_m;
  nav::Navigator navigator(cfg);
  if (!navigator.start_mission(f.mission, f.frame)) return 4;
  nav::GpsKalman kf;
  PointMass q;
  std::mt19937 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  double wn = 1.4 * unit(rng), we = 1.4 * unit(rng);
  double fix[4] = {};  // the epoch's position and velocity, on the wire
  double closest[4] = {1e9, 1e9, 1e9, 1e9};
  for (int k = 0; k < 100 * 100; ++k) {
    if (k % 100 == 0) {
      wn = 0.9 * wn + 0.6 * unit(rng);
      we = 0.9 * we + 0.6 * unit(rng);
      fix[0] = q.n + wn, fix[1] = q.e + we, fix[2] = q.vn, fix[3] = q.ve;
    }
    if (k % 100 == 16) kf.update_position((float)fix[0], (float)fix[1], 0.16f);
    if (k % 100 == 42) kf.update_fix_velocity((float)fix[2], (float)fix[3]);
    const nav::NavInput in = {kf.north_m(), kf.east_m(), kf.north_m_s(), kf.east_m_s(), (float)q.yaw, kf.initialized()};
    const nav::NavOutput out = navigator.update(in, 0.01f);
    const double vn0 = q.vn, ve0 = q.ve;
    q.step(out, 0.01);
    if (k % 10 == 0) kf.predict(0.1f, (float)(0.7 * (q.vn - vn0) / 0.01), (float)(0.7 * (q.ve - ve0) / 0.01));
    for (int i = 0; i < 4; ++i) closest[i] = std::min(closest[i], std::hypot(q.n - wp[i][0], q.e - wp[i][1]));
    if (out.mission_done) break;
  }
  return (int)std::count_if(closest, closest + 4, [](double d) { return d > 3.0; });
}

// What the margin buys, and what it cannot: the wander is in every fix, so the true track is
// off the estimate by up to its size whatever the navigator does (docs/flight-test.md).
TEST(Navigator, TheMarginKeepsMoreTruePassesInsideTheRadiusOnAWanderingGps) {
  int at_radius = 0, with_margin = 0, missions_at_radius = 0, missions_with_margin = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const int a = true_misses(0.0f, seed), m = true_misses(2.4f, seed);
    at_radius += a, with_margin += m;
    missions_at_radius += a == 0, missions_with_margin += m == 0;
  }
  printf(
      "20 missions of 4 waypoints (3 m radius) on a GPS wandering 1.4 m per axis: true passes outside the radius "
      "%d of 80 when reached at the radius (%d missions of 20 all inside), %d of 80 with the 2.4 m margin (%d of 20)\n",
      at_radius, missions_at_radius, with_margin, missions_with_margin);
  EXPECT_LE(2 * with_margin, at_radius);
  EXPECT_GE(missions_with_margin, 15);
}

// Flies a square mission and records when each waypoint is sequenced.
TEST(Navigator, ReachesAndSequencesWaypointsOnAPointMass) {
  Flight f;
  f.add(60, 0, 2.0f, 10.0f);
  f.add(60, 60, 2.0f, 15.0f);
  f.add(0, 60, 2.0f, 20.0f);
  f.add(0, 0, 1.0f, 5.0f);
  nav::Navigator navigator;
  ASSERT_TRUE(navigator.start_mission(f.mission, f.frame));
  PointMass q;
  q.yaw = 1.0;  // not facing the first waypoint
  const double dt = 0.01;
  std::vector<double> reached_at;
  std::vector<double> reached_dist;
  double max_speed = 0, max_tilt = 0, max_yaw_rate = 0, worst_heading_error_mid_leg = 0;
  uint8_t last_wp = 0;
  double done_at = -1;
  for (int k = 0; k < 200 * 100; ++k) {
    const double t = k * dt;
    const nav::NavOutput out = navigator.update(q.input(), (float)dt);
    if (out.waypoint != last_wp) {
      reached_at.push_back(t);
      const nav::Waypoint& w = f.mission.at(last_wp);
      float wn, we;
      f.frame.to_ne_m(w.position, wn, we);
      reached_dist.push_back(std::hypot(q.n - wn, q.e - we));
      EXPECT_EQ(out.waypoint, last_wp + 1);  // one at a time, in order
      last_wp = out.waypoint;
      EXPECT_FLOAT_EQ(out.target_alt_m, f.mission.at(last_wp).alt_m);
    }
    if (out.mission_done && done_at < 0) done_at = t;
    max_speed = std::max(max_speed, std::hypot(q.vn, q.ve));
    max_tilt = std::max({max_tilt, (double)std::abs(out.roll_rad), (double)std::abs(out.pitch_rad)});
    max_yaw_rate = std::max(max_yaw_rate, (double)std::abs(out.yaw_rate_rad_s));
    if (out.distance_m > 20.0 && out.distance_m < 40.0 && !out.mission_done) {
      worst_heading_error_mid_leg = std::max(worst_heading_error_mid_leg, (double)std::abs(out.heading_error_rad));
    }
    q.step(out, dt);
  }
  ASSERT_EQ(reached_at.size(), 3u) << "sequenced " << reached_at.size() << " of 3 waypoint changes";
  ASSERT_GT(done_at, 0) << "mission never finished";
  printf(
      "waypoints sequenced at %.1f, %.1f, %.1f s, done at %.1f s; max speed %.2f m/s, max tilt "
      "%.1f deg, max yaw rate %.1f deg/s, worst mid-leg heading error %.1f deg\n",
      reached_at[0], reached_at[1], reached_at[2], done_at, max_speed, max_tilt * 180 / kPiD, max_yaw_rate * 180 / kPiD,
      worst_heading_error_mid_leg * 180 / kPiD);
  for (size_t i = 0; i < reached_dist.size(); ++i) EXPECT_LE(reached_dist[i], 2.0 + 1e-3) << i;
  // 240 m at no more than 3 m/s takes at least 80 s; the braking and turns add some.
  EXPECT_GT(done_at, 80.0);
  EXPECT_LT(done_at, 150.0);
  const nav::NavConfig cfg;
  EXPECT_LE(max_speed, cfg.max_speed_m_s * 1.1);
  EXPECT_LE(max_tilt, cfg.max_tilt_rad + 1e-6);
  EXPECT_LE(max_yaw_rate, cfg.max_yaw_rate_rad_s + 1e-6);
  EXPECT_LT(worst_heading_error_mid_leg, 10.0 * kPiD / 180.0);  // the nose points at the waypoint
  // After the last waypoint it holds there.
  EXPECT_EQ(navigator.mode(), nav::Mode::kHold);
  EXPECT_LT(std::hypot(q.n, q.e), 0.5);
  EXPECT_LT(std::hypot(q.vn, q.ve), 0.1);
}

// Hold against a steady wind: the velocity integral trims it out.
TEST(Navigator, HoldPositionAgainstWind) {
  for (bool with_integral : {true, false}) {
    nav::NavConfig cfg;
    if (!with_integral) cfg.velocity_integral_1_s2 = 0.0f;
    nav::Navigator navigator(cfg);
    PointMass q;
    q.wind_e = 0.6;  // about 3.5 deg of tilt to hold against
    navigator.hold(0.0f, 0.0f, 10.0f);
    double worst_late = 0;
    for (int k = 0; k < 60 * 100; ++k) {
      const nav::NavOutput out = navigator.update(q.input(), 0.01f);
      q.step(out, 0.01);
      if (k > 40 * 100) worst_late = std::max(worst_late, std::hypot(q.n, q.e));
    }
    printf("hold against 0.6 m/s^2 of wind %s the integral: worst offset over the last 20 s %.2f m\n",
           with_integral ? "with" : "without", worst_late);
    if (with_integral) {
      EXPECT_LT(worst_late, 0.2);
    } else {
      // P only: a = Kv (Kp x) balances the wind at x = 0.6 / (1.5 * 0.5) = 0.8 m downwind.
      EXPECT_NEAR(worst_late, 0.6 / (cfg.velocity_gain_1_s * cfg.position_gain_1_s), 0.1);
    }
  }
}

TEST(Navigator, LetsGoWithoutAValidPosition) {
  Flight f;
  f.add(50, 0, 2.0f);
  nav::Navigator navigator;
  ASSERT_TRUE(navigator.start_mission(f.mission, f.frame));
  nav::NavInput in = {0, 0, 0, 0, 0, true};
  EXPECT_TRUE(navigator.update(in, 0.01f).steering);
  in.position_valid = false;
  nav::NavOutput out = navigator.update(in, 0.01f);
  EXPECT_FALSE(out.steering);
  EXPECT_EQ(out.roll_rad, 0.0f);
  EXPECT_EQ(out.pitch_rad, 0.0f);
  EXPECT_EQ(out.yaw_rate_rad_s, 0.0f);
  quad::Setpoints sp = {0.1f, 0.2f, 0.3f, 0.5f};
  nav::apply(out, sp);
  EXPECT_EQ(sp.roll_rad, 0.1f);  // the pilot's setpoints stay
  in = {NAN, 0, 0, 0, 0, true};
  EXPECT_FALSE(navigator.update(in, 0.01f).steering);
  in = {0, 0, 0, 0, 0, true};
  EXPECT_FALSE(navigator.update(in, 0.0f).steering);
  EXPECT_FALSE(navigator.update(in, 5.0f).steering);
  navigator.stop();
  EXPECT_FALSE(navigator.update(in, 0.01f).steering);
  EXPECT_EQ(navigator.mode(), nav::Mode::kIdle);
}

TEST(Navigator, MissionRejectsBadWaypointsAndEmptyStarts) {
  nav::Mission m;
  gps::LocalFrame frame;
  nav::Navigator navigator;
  EXPECT_FALSE(navigator.start_mission(m, frame));  // empty
  EXPECT_FALSE(m.add({{910000000, 0}, 10.0f, 2.0f}));
  EXPECT_FALSE(m.add({{0, -1800000001}, 10.0f, 2.0f}));
  EXPECT_FALSE(m.add({{0, 0}, 10.0f, 0.0f}));
  EXPECT_FALSE(m.add({{0, 0}, NAN, 2.0f}));
  EXPECT_FALSE(m.add({{0, 0}, 10.0f, NAN}));
  EXPECT_EQ(m.count(), 0);
  for (uint8_t i = 0; i < nav::Mission::kMaxWaypoints; ++i) EXPECT_TRUE(m.add({{i, 0}, 1.0f, 1.0f}));
  EXPECT_FALSE(m.add({{0, 0}, 1.0f, 1.0f}));        // full
  EXPECT_FALSE(navigator.start_mission(m, frame));  // no origin yet
  frame.set_origin(origin());
  EXPECT_TRUE(navigator.start_mission(m, frame));
  m.clear();
  EXPECT_EQ(m.count(), 0);
}

// The whole chain: noisy 1 Hz GPS fixes as integers -> local frame -> Kalman -> navigator.
// Returns the RMS distance from home while holding there after the mission (-1: not done).
double fly_on_noisy_gps(bool accelerometer, double* done_at_s) {
  Flight f;
  f.add(80, 0, 6.0f);
  f.add(80, 80, 6.0f);
  f.add(0, 0, 6.0f);
  nav::Navigator navigator;
  if (!navigator.start_mission(f.mission, f.frame)) return -1;
  nav::KalmanConfig kc;
  kc.accel_sigma_m_s2 = accelerometer ? 0.5f : 1.0f;
  nav::GpsKalman kf(kc);
  PointMass q;
  std::mt19937 rng(11);
  std::normal_distribution<double> gps_noise(0.0, 5.0), accel_noise(0.0, 0.3);
  const double accel_bias = 0.05;  // what is left after the attitude and gravity are removed
  double done_at = -1, sum = 0;
  int n = 0;
  for (int k = 0; k < 250 * 100; ++k) {
    const double t = k * 0.01;
    if (k % 100 == 0) {
      float north = 0, east = 0;
      const gps::Location fix = f.frame.from_ne_m((float)(q.n + gps_noise(rng)), (float)(q.e + gps_noise(rng)));
      f.frame.to_ne_m(fix, north, east);
      kf.update_position(north, east);
    }
    const nav::NavInput in = {kf.north_m(), kf.east_m(), kf.north_m_s(), kf.east_m_s(), (float)q.yaw, kf.initialized()};
    const nav::NavOutput out = navigator.update(in, 0.01f);
    const double vn0 = q.vn, ve0 = q.ve;
    q.step(out, 0.01);
    if (accelerometer) {
      kf.predict(0.01f, (float)((q.vn - vn0) / 0.01 + accel_bias + accel_noise(rng)),
                 (float)((q.ve - ve0) / 0.01 - accel_bias + accel_noise(rng)));
    } else {
      kf.predict(0.01f);
    }
    if (out.mission_done && done_at < 0) done_at = t;
    if (done_at > 0 && t > done_at + 10) {
      sum += q.n * q.n + q.e * q.e;
      ++n;
    }
  }
  *done_at_s = done_at;
  return n > 1000 ? std::sqrt(sum / n) : -1;
}

TEST(Navigator, FliesTheMissionOnNoisyGpsThroughTheKalmanFilter) {
  double done_with = 0, done_without = 0;
  const double with_accel = fly_on_noisy_gps(true, &done_with);
  const double gps_only = fly_on_noisy_gps(false, &done_without);
  printf(
      "5 m GPS noise: with accelerometer input the mission is done at %.1f s and the hold's RMS "
      "distance from home is %.2f m; constant-velocity filter alone: done at %.1f s, %.2f m "
      "(raw fixes: 7.07 m RMS)\n",
      done_with, with_accel, done_without, gps_only);
  ASSERT_GT(with_accel, 0) << "mission not finished";
  EXPECT_LT(with_accel, 5.0);  // better than steering by each raw fix could be
  // The constant-velocity filter lags the vehicle's own manoeuvres (its bandwidth is about
  // (q/R)^(1/4) = 0.45 rad/s), and the default velocity loop (1.5 1/s) is faster than that: feed
  // the filter the earth-frame acceleration, or slow the navigator down.
  EXPECT_GT(gps_only, with_accel);
}

}  // namespace
