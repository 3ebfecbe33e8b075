// SPDX-License-Identifier: BSD-3-Clause
// The done-when test of the control issue: the cascade, and every other registered law, flown on
// a rigid-body roll/pitch/yaw plant through the real mixer, impulse by impulse, printing the
// settling times it measured. The paper claims roll, pitch and yaw "return back to the trim
// value at zero within a second" after an impulse.
//
// Run it directly to see the table:  build/host/tests/control/closed_loop_test
#include <gtest/gtest.h>

#include <cstdio>

#include "closed_loop.h"
#include "control_all_laws.h"

namespace {

using closed_loop::Axis;
using closed_loop::Response;

struct AxisSet {
  Response roll, pitch, yaw;
};

template <class Law>
AxisSet fly_all(Law& law, const plant::Params& params, const closed_loop::Options& o = closed_loop::Options()) {
  AxisSet a;
  a.roll = closed_loop::fly_impulse(law, params, Axis::kRoll, o);
  a.pitch = closed_loop::fly_impulse(law, params, Axis::kPitch, o);
  a.yaw = closed_loop::fly_impulse(law, params, Axis::kYaw, o);
  return a;
}

void print_row(const char* what, const AxisSet& a) {
  // peak (deg or deg/s) | 5 % settling | 2 % settling | residual over the last 2 s
  auto cell = [](const Response& r, char* buf, size_t n) {
    const double deg = 180.0 / M_PI;
    int length = 0;
    if (r.diverged) {
      length = std::snprintf(buf, n, "%-30s", "diverged");
    } else if (!r.settled) {
      length = std::snprintf(buf, n, "%5.2f  no settling, +-%.2f left", r.peak * deg, r.residual * deg);
    } else if (r.settle_2pct_s > r.t_s.back() - 2.0) {
      length = std::snprintf(buf, n, "%5.2f %5.2f   -    +-%5.3f", r.peak * deg, r.settle_5pct_s, r.residual * deg);
    } else {
      length = std::snprintf(buf, n, "%5.2f %5.2f %5.2f  +-%5.3f", r.peak * deg, r.settle_5pct_s, r.settle_2pct_s,
                             r.residual * deg);
    }
    EXPECT_TRUE(length >= 0 && (size_t)length < n) << "a table cell does not fit its " << n << " bytes";
  };
  char r[64], p[64], y[64];
  cell(a.roll, r, sizeof r);
  cell(a.pitch, p, sizeof p);
  cell(a.yaw, y, sizeof y);
  std::printf("  %-60s| %-30s| %-30s| %-30s\n", what, r, p, y);
}

void print_header() {
  std::printf(
      "\n  Impulse: +2 rad/s added to one body rate after 1 s at hover trim. Columns per axis: peak\n"
      "  (deg, yaw: deg/s), 5 %% and 2 %% settling time (s, last excursion beyond that fraction of\n"
      "  the peak; '-': the residual never drops below 2 %%), residual amplitude over the last 2 s\n"
      "  (deg or deg/s; the mixer's 1 us pulse steps leave a limit cycle of about 0.1 deg).\n"
      "  %-60s| %-30s| %-30s| %-30s\n",
      "", "roll angle", "pitch angle", "yaw rate");
}

constexpr double kDeg = M_PI / 180.0;

control::CascadePid cascade_with(void (*edit)(control::CascadePid::Config&)) {
  control::CascadePid law;
  control::CascadePid::Config c = control::CascadePid::default_config();
  if (edit) edit(c);
  EXPECT_TRUE(law.configure(c));
  return law;
}

// Impulses on the table plant, then again with 10 ms of output latency and a 30 ms motor lag:
// every axis back within `settle_s` (5 %), a limit cycle below `residual_rad`, and still settling
// (within `lagged_settle_s`) with the latency and the lag.
template <class Law>
void expect_returns_to_trim(Law& law, const char* what, double settle_s, double residual_rad, double lagged_settle_s) {
  AxisSet a = fly_all(law, plant::paper_table());
  print_row(what, a);
  for (const Response* r : {&a.roll, &a.pitch, &a.yaw}) {
    ASSERT_FALSE(r->diverged);
    EXPECT_TRUE(r->settled);
    EXPECT_LE(r->settle_5pct_s, settle_s);
    EXPECT_LT(r->residual, residual_rad);
    EXPECT_GT(r->peak, 0.0);
  }
  closed_loop::Options o;
  o.delay_loops = 1;
  plant::Params lag = plant::paper_table();
  lag.motor_lag_s = 0.03;
  AxisSet slow = fly_all(law, lag, o);
  print_row("  same, + 10 ms latency + 30 ms motor lag", slow);
  for (const Response* r : {&slow.roll, &slow.pitch, &slow.yaw}) {
    EXPECT_FALSE(r->diverged);
    EXPECT_TRUE(r->settled);
    EXPECT_LE(r->settle_5pct_s, lagged_settle_s);
  }
}

TEST(ClosedLoop, PaperCascadeReturnsToTrimWithinAboutOneSecond) {
  print_header();
  control::CascadePid law;  // cascade_pid_config.h: the paper's gains, 5 Hz derivative filter
  expect_returns_to_trim(law, "cascade, paper gains, table inertias (default config)", 1.0, 0.2 * kDeg, 2.0);
}

TEST(ClosedLoop, UnfilteredDerivativeOfPidV1IsUnstableOnTheTableInertia) {
  // The sampled derivative -Td (p_k - p_k-1) / Ts on p' = tau / Ixx closes the loop
  // p_k+1 = p_k - (Td / Ixx) (p_k - p_k-1) + ..., a pole at about z = -Td / Ixx = -1.98: any
  // sample rate, any Kp. The paper's Td (0.014) is twice the table's Ixx (7.06e-3).
  control::CascadePid law = cascade_with([](control::CascadePid::Config& c) { c.rate_derivative_cutoff_hz = 0; });
  AxisSet a = fly_all(law, plant::paper_table());
  print_row("cascade, PID_v1 unfiltered derivative, table inertias", a);
  EXPECT_TRUE(a.roll.diverged || !a.roll.settled);
  EXPECT_TRUE(a.pitch.diverged || !a.pitch.settled);
  EXPECT_TRUE(a.yaw.settled);  // the yaw loop has no derivative
}

TEST(ClosedLoop, PaperDerivativeSignFlipIsUnstableOnTheTableInertia) {
  // Flipped, the derivative adds inertia with the wrong sign: (Ixx - Td) p' = ..., Ixx < Td.
  control::CascadePid law =
      cascade_with([](control::CascadePid::Config& c) { c.derivative_sign = pid::DerivativeSign::kPaperFlipped; });
  AxisSet a = fly_all(law, plant::paper_table());
  print_row("cascade, paper's derivative sign flip, table inertias", a);
  EXPECT_TRUE(a.roll.diverged || !a.roll.settled);
  EXPECT_TRUE(a.pitch.diverged || !a.pitch.settled);
}

TEST(ClosedLoop, OnTheInertiasOfThePrintedBMatrixTheCascadeIsStableButSlow) {
  // The printed B uses 1/0.081 and 1/0.142 kg m^2. There the continuous-time closed loop is
  //   roll: s^2 + (B Kp / (1 + B Td)) s + 3.604 B Kp / (1 + B Td) = s^2 + 2.33 s + 8.39,
  //         zeta wn = 1.16 -> 2 % settling about 4 / 1.16 = 3.4 s;
  //   yaw:  s^2 + B Kp s + B Ki = s^2 + 0.80 s + 4.46, zeta wn = 0.40 -> about 10 s.
  control::CascadePid law;
  closed_loop::Options o;
  o.duration_s = 20.0;
  AxisSet a = fly_all(law, plant::paper_printed_b(), o);
  print_row("cascade, paper gains, printed-B inertias 0.081/0.081/0.142", a);
  ASSERT_TRUE(a.roll.settled);
  ASSERT_TRUE(a.yaw.settled);
  EXPECT_GT(a.roll.settle_2pct_s, 2.5);
  EXPECT_LT(a.roll.settle_2pct_s, 4.5);
  EXPECT_GT(a.yaw.settle_2pct_s, 6.0);
  EXPECT_LT(a.yaw.settle_2pct_s, 14.0);
  EXPECT_GT(a.roll.settle_5pct_s, 1.5);  // the paper's claim does not hold on its own printed model
}

TEST(ClosedLoop, LqrStateFeedbackReturnsToTrimWithinOneSecond) {
  control::StateFeedback law;  // state_feedback_gains.h, the K quad-model lqr generates
  AxisSet a = fly_all(law, plant::paper_table());
  print_row("state feedback, LQR K from quad-model", a);
  for (const Response* r : {&a.roll, &a.pitch, &a.yaw}) {
    ASSERT_FALSE(r->diverged);
    EXPECT_TRUE(r->settled);
    EXPECT_LE(r->settle_5pct_s, 1.0);
    EXPECT_LT(r->residual, 0.2 * kDeg);
  }
}

template <class Law>
double step_settle(Law& law, double step_rad) {
  // A roll-angle setpoint step: returns the 2 % settling time of the roll angle to the setpoint.
  plant::RigidBody body(plant::paper_table());
  mixer::Mixer mix;
  quad::Setpoints sp = {0, 0, 0, airframe::kHoverCommand};
  body.set_pulses(mix.mix(quad::VirtualCommands{airframe::kHoverCommand, 0, 0, 0}, true));
  body.settle_motors();
  law.set_armed(true);
  law.reset();
  sp.roll_rad = (float)step_rad;
  double last_out = 0;
  for (int k = 1; k <= 500; ++k) {
    body.set_pulses(mix.mix(law.update(body.state(), sp, 0.01f), true));
    body.advance(0.01);
    if (std::fabs(body.roll() - step_rad) > 0.02 * std::fabs(step_rad)) last_out = k * 0.01;
  }
  return last_out;
}

// Every registered law (the generated list: a new law folder is flown here without editing this
// file), with its own defaults, as the firmware would fly it.
template <class Law>
class EveryLaw : public ::testing::Test {};
typedef ::testing::Types<QUAD_CONTROL_LAW_TYPES> AllLaws;
TYPED_TEST_SUITE(EveryLaw, AllLaws);

TYPED_TEST(EveryLaw, ReturnsToTrimAfterAnImpulseAlsoWithLatencyAndMotorLag) {
  TypeParam law;
  char what[64];
  ASSERT_LT(std::snprintf(what, sizeof what, "%s, its defaults, table inertias", TypeParam::name_P()),
            (int)sizeof what);
  expect_returns_to_trim(law, what, 2.0, 0.5 * kDeg, 8.0);
}

TYPED_TEST(EveryLaw, TracksARollStepSideBySideWithTheOthers) {
  // Several laws in one binary, as the closed-loop analysis tool runs them.
  TypeParam law;
  const double t = step_settle(law, 10 * M_PI / 180);
  std::printf("  %s: 10 deg roll step, 2 %% settling %.2f s\n", TypeParam::name_P(), t);
  EXPECT_GT(t, 0.0);
  EXPECT_LT(t, 2.0);
}

}  // namespace
