// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "attitude_lqr.h"
#include "closed_loop.h"

namespace {

using Eigen::MatrixXd;

model::Pulses test_mix_pulses(const quad::VirtualCommands& u) {
  const int r[4] = {-1, -1, 1, 1}, p[4] = {1, -1, -1, 1}, y[4] = {-1, 1, -1, 1};
  model::Pulses out;
  for (int i = 0; i < 4; ++i) {
    const double m = u.collective + 0.5 * (r[i] * u.roll + p[i] * u.pitch + y[i] * u.yaw);
    out[i] = static_cast<double>(std::lround(1000 + 1000 * std::min(1.0, std::max(0.0, m))));
  }
  return out;
}

struct Design {
  model::Linear lin;
  model::AttitudeLqr lqr;
};

Design design(double dt_s) {
  const model::Params p;
  model::Trim trim;
  std::string err;
  EXPECT_TRUE(model::hover_trim(p, 10, &trim, &err)) << err;
  const model::InputMap map = model::mixer_inputs(p, test_mix_pulses);
  Design d;
  d.lin = model::linearize(p, trim, map);
  d.lin.B = model::input_jacobian_by_fit(p, trim, map, model::Vec4::Constant(0.004), 25);
  Eigen::VectorXd q(6), r(3);
  q << 100, 100, 25, 1, 1, 1;
  r << 2500, 2500, 2500;  // poles near 13 rad/s: slow against the 100 Hz loop
  EXPECT_TRUE(model::design_attitude_lqr(d.lin.A, d.lin.B, q, r, dt_s, &d.lqr, &err)) << err;
  return d;
}

// The roll axis alone, a 2-state DARE solved by the plain Riccati recursion.
MatrixXd roll_axis_gain_by_recursion(const model::AttitudeLqr& l) {
  MatrixXd a(2, 2), b(2, 1), q(2, 2), r(1, 1);
  a << l.ad(0, 0), l.ad(0, 3), l.ad(3, 0), l.ad(3, 3);
  b << l.bd(0, 0), l.bd(3, 0);
  q << l.q(0, 0) * l.dt_s, 0, 0, l.q(3, 3) * l.dt_s;  // the sampled cost
  r << l.r(0, 0) * l.dt_s;
  MatrixXd p = q;
  for (int k = 0; k < 200000; ++k) {
    const MatrixXd s = r + b.transpose() * p * b;
    p = a.transpose() * p * a - a.transpose() * p * b * s.inverse() * b.transpose() * p * a + q;
  }
  return (r + b.transpose() * p * b).inverse() * b.transpose() * p * a;
}

TEST(AttitudeLqr, DiscreteDesignIsDecoupledAndMatchesTheRollAxisAlone) {
  const Design d = design(0.01);
  const MatrixXd& k = d.lqr.riccati.K;
  ASSERT_EQ(k.rows(), 3);
  ASSERT_EQ(k.cols(), 6);
  const MatrixXd k2 = roll_axis_gain_by_recursion(d.lqr);
  EXPECT_NEAR(k(0, 0), k2(0, 0), 1e-6 * std::fabs(k2(0, 0)));
  EXPECT_NEAR(k(0, 3), k2(0, 1), 1e-6 * std::fabs(k2(0, 1)));
  EXPECT_NEAR(k(1, 1), k(0, 0), 1e-6 * k(0, 0));  // pitch = roll (Ixx = Iyy)
  EXPECT_NEAR(k(0, 1), 0, 1e-9);
  EXPECT_NEAR(k(0, 2), 0, 1e-9);
  EXPECT_GT(k(2, 2), 0);
  EXPECT_LT(d.lqr.riccati.closed_loop_poles.cwiseAbs().maxCoeff(), 1);
  // The law's own self-test wants a positive angle and rate diagonal.
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(k(i, i), 0);
    EXPECT_GT(k(i, i + 3), 0);
  }
}

TEST(AttitudeLqr, ContinuousDesignStabilizes) {
  const Design d = design(0);
  EXPECT_LT(d.lqr.riccati.closed_loop_poles.real().maxCoeff(), 0);
  // Continuous double integrator: K_angle = sqrt(q / r) exactly.
  EXPECT_NEAR(d.lqr.riccati.K(0, 0), std::sqrt(100.0 / 2500.0), 1e-9);
  // A discrete design sampled ten times faster than the loop approaches it (at the loop's own
  // 100 Hz the sampled design is about 12 % softer: the hold's half-sample delay).
  const Design dd = design(0.001);
  for (int j : {0, 3}) EXPECT_NEAR(d.lqr.riccati.K(0, j), dd.lqr.riccati.K(0, j), 0.02 * d.lqr.riccati.K(0, j)) << j;
}

TEST(AttitudeLqr, RejectsBadWeights) {
  const Design d = design(0.01);
  model::AttitudeLqr out;
  std::string err;
  Eigen::VectorXd q = Eigen::VectorXd::Ones(6), r = Eigen::VectorXd::Ones(3);
  r[1] = 0;
  EXPECT_FALSE(model::design_attitude_lqr(d.lin.A, d.lin.B, q, r, 0.01, &out, &err));
  EXPECT_NE(err.find("R weights"), std::string::npos);
  r[1] = 1;
  q[0] = NAN;
  EXPECT_FALSE(model::design_attitude_lqr(d.lin.A, d.lin.B, q, r, 0.01, &out, &err));
  EXPECT_FALSE(model::design_attitude_lqr(d.lin.A, d.lin.B, Eigen::VectorXd::Ones(5), r, 0.01, &out, &err));
}

TEST(AttitudeLqr, HeaderRoundTripsTheGains) {
  MatrixXd k(3, 6);
  k << 0.25, 0, 0, 0.0312345678, -0, 1e-18, 0, 0.25, 0, 0, 0.03123, 0, 0, 0, 1.5, 0, 0, 0.125;
  const std::string h = model::state_feedback_header(k, 0.01, "lqr \"test\"", "line one\nline two");
  EXPECT_NE(h.find("constexpr uint8_t kFormatVersion = 1;"), std::string::npos);
  EXPECT_NE(h.find("constexpr float kDesignSampleTime_s = 0.01f;"), std::string::npos);
  EXPECT_NE(h.find("const char kSource[] PROGMEM = \"lqr \\\"test\\\"\";"), std::string::npos);
  EXPECT_NE(h.find("// line two\n"), std::string::npos);
  EXPECT_EQ(h.rfind("// SPDX-License-Identifier: BSD-3-Clause\n", 0), 0u);    // tools/license-headers
  EXPECT_NE(h.find("// clang-format off\n#pragma once"), std::string::npos);  // tools/format
  EXPECT_EQ(h.find("-0f"), std::string::npos);
  EXPECT_EQ(h.find("e-18"), std::string::npos);
  const std::regex row(R"(\{([^{}]*)\},  // U([234]))");
  int rows = 0;
  for (std::sregex_iterator it(h.begin(), h.end(), row), end; it != end; ++it, ++rows) {
    const int i = std::stoi((*it)[2]) - 2;
    std::string body = (*it)[1];
    std::regex num(R"(([-0-9.e]+)f)");
    int j = 0;
    for (std::sregex_iterator n(body.begin(), body.end(), num); n != std::sregex_iterator(); ++n, ++j) {
      EXPECT_NEAR(std::stod((*n)[1]), std::fabs(k(i, j)) < 1e-12 ? 0.0 : k(i, j), 1e-9) << i << "," << j;
    }
    EXPECT_EQ(j, 6);
  }
  EXPECT_EQ(rows, 3);
}

}  // namespace
