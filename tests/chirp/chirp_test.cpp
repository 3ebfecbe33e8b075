// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "chirp.h"

namespace {
constexpr float kDt = 0.01f;

chirp::SweepConfig paper_roll_sweep() {
  chirp::SweepConfig c;
  c.w_min_rad_s = 0.5f;
  c.w_max_rad_s = 15.0f;
  c.sweep_s = 40.0f;
  c.amplitude = 0.08f;
  return c;
}

TEST(Chirp, InstantaneousFrequencyFollowsTheFormula) {
  chirp::SweepConfig c = paper_roll_sweep();
  for (int step = 0; step <= 16; ++step) {
    const double t = 2.5 * step;
    double k = 0.0187 * (std::exp(4.0 * t / 40.0) - 1.0);
    double w = 0.5 + k * (15.0 - 0.5);
    EXPECT_NEAR(chirp::sweep_frequency_rad_s(c, (float)t), w, 1e-4 * w) << "t=" << t;
  }
}

TEST(Chirp, FrequencyReachesMaximumAtTheRecordLength) {
  chirp::SweepConfig c = paper_roll_sweep();
  EXPECT_FLOAT_EQ(chirp::sweep_frequency_rad_s(c, 0), 0.5f);
  // With the book's C2 the end overshoots w_max by 0.23%; the exact C2 lands on it.
  EXPECT_NEAR(chirp::sweep_frequency_rad_s(c, 40.0f), 15.0f, 0.003f * 15.0f);
  EXPECT_GT(chirp::sweep_frequency_rad_s(c, 40.0f), 15.0f);
  c.c2 = chirp::exact_end_c2(c.c1);
  EXPECT_NEAR(c.c2, 0.018657f, 1e-6f);
  EXPECT_NEAR(chirp::sweep_frequency_rad_s(c, 40.0f), 15.0f, 1e-4f);
  EXPECT_FLOAT_EQ(chirp::sweep_frequency_rad_s(c, 99.0f), chirp::sweep_frequency_rad_s(c, 40.0f));
}

TEST(Chirp, TrimHoldsAreZeroAndLastThreeSeconds) {
  chirp::Sweep s(paper_roll_sweep());
  s.start();
  int before = 0, sweep = 0, after = 0;
  float max_hold = 0;
  for (int i = 0; i < 5000 && s.phase() != chirp::Phase::kDone; ++i) {
    chirp::Phase p = s.phase();
    float out = s.update(kDt);
    if (p == chirp::Phase::kTrimBefore) {
      ++before;
      max_hold = std::max(max_hold, std::fabs(out));
    }
    if (p == chirp::Phase::kSweep) ++sweep;
    if (p == chirp::Phase::kTrimAfter) {
      ++after;
      max_hold = std::max(max_hold, std::fabs(out));
    }
  }
  EXPECT_EQ(s.phase(), chirp::Phase::kDone);
  EXPECT_EQ(max_hold, 0.0f);
  EXPECT_NEAR(before, 300, 1);
  EXPECT_NEAR(sweep, 4000, 1);
  EXPECT_NEAR(after, 300, 1);
}

TEST(Chirp, ExactSamplesAtKnownTimes) {
  // Reference: the same Euler phase recursion in double precision.
  chirp::SweepConfig c = paper_roll_sweep();
  c.trim_hold_s = 0;
  chirp::Sweep s(c);
  s.start();
  double theta = 0;
  for (int n = 0; n < 4000; ++n) {
    double t = n * 0.01;
    double w = 0.5 + 0.0187 * (std::exp(4.0 * t / 40.0) - 1.0) * 14.5;
    double want = 0.08 * std::sin(theta);
    float got = s.update(kDt);
    theta += w * 0.01;
    if (n % 400 == 0 || n == 3999) {
      EXPECT_NEAR(got, want, 2e-4) << "sample " << n;
      EXPECT_NEAR(s.frequency_rad_s(), w, 1e-3 * w) << "sample " << n;
    }
  }
}

TEST(Chirp, AmplitudeIsBoundedAndTheSignalSweeps) {
  chirp::SweepConfig c = paper_roll_sweep();
  c.trim_hold_s = 0;
  chirp::Sweep s(c);
  s.start();
  float peak = 0;
  int crossings_first_10s = 0, crossings_last_10s = 0;
  float prev = 0;
  for (int n = 0; n < 4000; ++n) {
    float v = s.update(kDt);
    peak = std::max(peak, std::fabs(v));
    if (n > 0 && (prev < 0) != (v < 0))
      (n < 1000 ? crossings_first_10s : crossings_last_10s) += (n >= 3000 || n < 1000);
    prev = v;
  }
  EXPECT_LE(peak, 0.08f + 1e-6f);
  EXPECT_GT(peak, 0.079f);
  EXPECT_GT(crossings_last_10s, 4 * crossings_first_10s);  // much faster at the end
}

TEST(Chirp, AbortStopsAtOnce) {
  chirp::Sweep s(paper_roll_sweep());
  s.start();
  for (int i = 0; i < 400; ++i) s.update(kDt);
  ASSERT_EQ(s.phase(), chirp::Phase::kSweep);
  s.abort();
  EXPECT_EQ(s.update(kDt), 0.0f);
  EXPECT_EQ(s.phase(), chirp::Phase::kDone);
  EXPECT_FALSE(s.active());
}

TEST(Chirp, BadTimeStepsProduceNothing) {
  chirp::Sweep s(paper_roll_sweep());
  s.start();
  EXPECT_EQ(s.update(0.0f), 0.0f);
  EXPECT_EQ(s.update(-0.01f), 0.0f);
  EXPECT_EQ(s.update(NAN), 0.0f);
}

TEST(Chirp, AddsToTheChosenAxisAtTheChosenPoint) {
  chirp::SweepConfig c = paper_roll_sweep();
  c.trim_hold_s = 0;
  c.axis = chirp::Axis::kYaw;
  chirp::Sweep s(c);
  s.start();
  for (int i = 0; i < 50; ++i) s.update(kDt);
  ASSERT_NE(s.output(), 0.0f);
  quad::Setpoints sp = {0.1f, 0.2f, 0.3f, 0.5f};
  s.add_to(sp);
  EXPECT_FLOAT_EQ(sp.yaw_rate_rad_s, 0.3f + s.output());
  EXPECT_FLOAT_EQ(sp.roll_rad, 0.1f);
  quad::VirtualCommands u = {0.5f, 0, 0, 0};
  s.add_to(u);  // configured for the setpoint: the command is untouched
  EXPECT_EQ(u.yaw, 0.0f);
}

TEST(Doublet, PlusThenMinusThenZero) {
  chirp::DoubletConfig c;
  c.amplitude = 0.2f;
  c.half_period_s = 0.5f;
  c.trim_hold_s = 1.0f;
  chirp::Doublet d(c);
  d.start();
  std::vector<float> out;
  out.reserve(300);
  for (int i = 0; i < 300; ++i) out.push_back(d.update(kDt));
  EXPECT_EQ(out[0], 0.0f);
  EXPECT_EQ(out[99], 0.0f);
  EXPECT_EQ(out[100], 0.2f);
  EXPECT_EQ(out[149], 0.2f);
  EXPECT_EQ(out[150], -0.2f);
  EXPECT_EQ(out[199], -0.2f);
  EXPECT_EQ(out[200], 0.0f);
  EXPECT_FALSE(d.active());
  int plus = 0, minus = 0;
  for (float v : out) {
    plus += v > 0;
    minus += v < 0;
  }
  EXPECT_EQ(plus, 50);
  EXPECT_EQ(minus, 50);
}

}  // namespace

// ---- added in the control issue's review of libs/chirp --------------------------------------
namespace {

TEST(Chirp, TheSampledRunReachesMaximumFrequencyAtTheEndOfTheSweep) {
  // The last sweep sample is taken at T_rec - dt: w = 0.5 + 0.0187 (e^(4 (40 - 0.01) / 40) - 1)
  // 14.5 = 15.018 rad/s, within 0.2 % of w_max = 15; the frequency never decreases on the way.
  chirp::SweepConfig c = paper_roll_sweep();
  c.trim_hold_s = 0;
  chirp::Sweep s(c);
  s.start();
  float last_w = 0;
  while (s.phase() == chirp::Phase::kSweep) {
    s.update(kDt);
    if (s.frequency_rad_s() > 0) {
      ASSERT_GE(s.frequency_rad_s(), last_w);
      last_w = s.frequency_rad_s();
    }
  }
  double want = 0.5 + 0.0187 * (std::exp(4.0 * 39.99 / 40.0) - 1.0) * 14.5;
  EXPECT_NEAR(last_w, want, 1e-3 * want);
  EXPECT_NEAR(last_w, 15.0f, 0.003f * 15.0f);
}

TEST(Doublet, AddsToTheChosenAxisAtTheChosenPoint) {
  chirp::DoubletConfig c;
  c.amplitude = 0.3f;
  c.axis = chirp::Axis::kPitch;
  c.injection = chirp::Injection::kVirtualCommand;
  chirp::Doublet d(c);
  d.start();
  d.update(kDt);
  quad::VirtualCommands u = {0.5f, 0.1f, 0.2f, 0.0f};
  d.add_to(u);
  EXPECT_FLOAT_EQ(u.pitch, 0.5f);
  EXPECT_FLOAT_EQ(u.roll, 0.1f);
  quad::Setpoints sp = {0, 0, 0, 0.5f};
  d.add_to(sp);  // configured for the virtual command: the setpoint is untouched
  EXPECT_EQ(sp.pitch_rad, 0.0f);
  d.abort();
  EXPECT_EQ(d.update(kDt), 0.0f);
  EXPECT_FALSE(d.active());
}

}  // namespace
