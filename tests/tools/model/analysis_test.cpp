// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "linear.h"
#include "paper.h"
#include "riccati.h"

namespace {

using Eigen::MatrixXd;
using model::Params;

model::Trim trim_of(const Params& p) {
  model::Trim t;
  std::string err;
  EXPECT_TRUE(model::hover_trim(p, 10, &t, &err)) << err;
  return t;
}

// ---------------------------------------------------------------- trim and open loop

TEST(Trim, ClosedFormHover) {
  const Params p;
  const model::Trim t = trim_of(p);
  const double o = std::sqrt(p.mass_kg * p.gravity_m_s2 / (4 * p.thrust_factor_n_s2));
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(t.rotor_rad_s[i], o, 1e-9);
    // Linear ESC map: pulse = 1000 + 1000 * O / O_max.
    EXPECT_NEAR(t.pulse_us[i], 1000 + 1000 * o / std::sqrt(p.max_thrust_per_motor_n / p.thrust_factor_n_s2), 1e-9);
  }
  EXPECT_LT(t.residual, 1e-12);
  EXPECT_NEAR(t.u.thrust_n, p.mass_kg * p.gravity_m_s2, 1e-9);
}

TEST(Trim, RefusesACraftThatCannotHoverInsideTheEscRange) {
  Params p;
  p.max_thrust_per_motor_n = 5;   // validate() allows it (4 * 5 > 17.66), but hover needs 4.41 N
  p.motor_start_pulse_us = 1950;  // and the motor only starts at 95 % throttle
  model::Trim t;
  std::string err;
  EXPECT_FALSE(model::hover_trim(p, 10, &t, &err));
  EXPECT_NE(err.find("below motor start"), std::string::npos) << err;
}

TEST(OpenLoop, HoverEigenvaluesAreZeroWithoutDragAndMinusKOverMWithIt) {
  Params p;
  p.linear_drag = false;
  const model::Trim t = trim_of(p);
  const model::Linear lin = model::linearize(p, t, model::pulse_inputs(p, t));
  const Eigen::VectorXcd ev = model::eigenvalues(lin.A);
  for (int i = 0; i < ev.size(); ++i) EXPECT_LT(std::abs(ev[i]), 1e-6) << ev[i];
  Params pd;  // drag on: u, v, w decay at -k/m; the rest stays at 0
  const model::Linear lind = model::linearize(pd, trim_of(pd), model::pulse_inputs(pd, trim_of(pd)));
  const Eigen::VectorXcd evd = model::eigenvalues(lind.A);
  int at_xy = 0, at_z = 0, at_zero = 0;
  for (int i = 0; i < evd.size(); ++i) {
    if (std::abs(evd[i] + pd.drag_xy_n_s_m / pd.mass_kg) < 1e-6) ++at_xy;
    else if (std::abs(evd[i] + pd.drag_z_n_s_m / pd.mass_kg) < 1e-6) ++at_z;
    else if (std::abs(evd[i]) < 1e-3) ++at_zero;
  }
  EXPECT_EQ(at_xy, 2);
  EXPECT_EQ(at_z, 1);
  EXPECT_EQ(at_zero, 9);
}

TEST(OpenLoop, ControllableWithFourInputsNotWithoutYaw) {
  const Params p;
  const model::Trim t = trim_of(p);
  const model::Linear lin = model::linearize(p, t, model::physical_virtual_inputs(p, t));
  EXPECT_EQ(model::controllability_rank(lin.A, lin.B), 12);
  // Without U4 nothing moves r or psi: two states lost.
  EXPECT_EQ(model::controllability_rank(lin.A, lin.B.leftCols(3)), 10);
  // Thrust alone reaches only w and z.
  EXPECT_EQ(model::controllability_rank(lin.A, lin.B.leftCols(1)), 2);
}

TEST(OpenLoop, ZeroOrderHoldOfADoubleIntegrator) {
  MatrixXd a(2, 2), b(2, 1), ad, bd;
  a << 0, 1, 0, 0;
  b << 0, 1;
  model::c2d_zoh(a, b, 0.1, &ad, &bd);
  EXPECT_NEAR(ad(0, 1), 0.1, 1e-15);
  EXPECT_NEAR(ad(0, 0), 1, 1e-15);
  EXPECT_NEAR(bd(0, 0), 0.005, 1e-15);  // T^2 / 2
  EXPECT_NEAR(bd(1, 0), 0.1, 1e-15);
}

TEST(OpenLoop, RollPulseResponseGrowsLinearly) {
  Params p;
  const model::Trim t = trim_of(p);
  const model::Linear lin = model::linearize(p, t, model::physical_virtual_inputs(p, t));
  // 0.01 N m for 10 ms: p = 1e-4 / Ixx after the pulse, phi = p (t - 5 ms).
  const model::Response r = model::linear_pulse_response(lin.A, lin.B, 1, 0.01, 0.01, 0.01, 10);
  const double rate = 1e-4 / p.ixx_kg_m2;
  EXPECT_NEAR(r.x.back()[model::kP], rate, 1e-9);
  EXPECT_NEAR(r.x.back()[model::kRoll], rate * (10 - 0.005), 1e-9);
}

// ---------------------------------------------------------------- the paper's matrices

TEST(Paper, FrameChangeGivesThePrintedGravitySigns) {
  Params p;
  p.linear_drag = false;
  const model::Trim t = trim_of(p);
  const model::Linear lin = model::linearize(p, t, model::physical_virtual_inputs(p, t));
  const MatrixXd a = model::to_paper_frame_a(lin.A), b = model::to_paper_frame_b(lin.B);
  const MatrixXd pa = model::paper_printed_a();
  EXPECT_NEAR(a(model::kU, model::kPitch), pa(model::kU, model::kPitch), 1e-9);  // +9.81
  EXPECT_NEAR(a(model::kV, model::kRoll), pa(model::kV, model::kRoll), 1e-9);    // -9.81
  for (int i = 0; i < 6; ++i) EXPECT_EQ(a(6 + i, i), 1.0);                       // kinematics
  EXPECT_GT(b(model::kW, 0), 0);                                                 // +U1/m on w' in the z-up frame
  EXPECT_GT(b(model::kQ, 2), 0);
  EXPECT_GT(b(model::kR, 3), 0);
}

TEST(Paper, DifferencesAreExactlyTheCataloguedOnes) {
  Params p;
  p.linear_drag = false;  // the paper's model has no drag
  const model::Trim t = trim_of(p);
  const model::Linear lin = model::linearize(p, t, model::physical_virtual_inputs(p, t));
  const auto diffs = model::compare_with_paper(p, model::to_paper_frame_a(lin.A), model::to_paper_frame_b(lin.B));
  // NOTES.md slip 4: A(w, phi) = -9.81, the +-1.63 gyroscopic pair, and the four B entries
  // 1/1.4, 1/0.081 (twice) and 1/0.142.
  std::vector<std::string> where;
  for (const auto& d : diffs) where.push_back(d.matrix + "(" + d.row_label + "," + d.col_label + ")");
  const std::vector<std::string> expected = {"A(w,phi)", "A(p,q)",  "A(q,p)", "B(w,U1)",
                                             "B(p,U2)",  "B(q,U3)", "B(r,U4)"};
  EXPECT_EQ(where, expected);
  for (const auto& d : diffs) EXPECT_FALSE(d.reason.empty());
  EXPECT_NEAR(diffs[3].ours, 1 / 1.8, 1e-9);
  EXPECT_NEAR(diffs[4].ours, 1 / 7.06e-3, 1e-6);
  EXPECT_NEAR(diffs[6].ours, 1 / 7.865e-3, 1e-6);
}

// ---------------------------------------------------------------- Riccati

TEST(Care, DoubleIntegratorClosedForm) {
  // x'' = u, Q = I, R = 1: P = [[sqrt 3, 1], [1, sqrt 3]], K = [1, sqrt 3].
  MatrixXd a(2, 2), b(2, 1), q = MatrixXd::Identity(2, 2), r = MatrixXd::Identity(1, 1);
  a << 0, 1, 0, 0;
  b << 0, 1;
  model::RiccatiResult res;
  std::string err;
  ASSERT_TRUE(model::solve_care(a, b, q, r, &res, &err)) << err;
  EXPECT_NEAR(res.P(0, 0), std::sqrt(3.0), 1e-10);
  EXPECT_NEAR(res.P(0, 1), 1, 1e-10);
  EXPECT_NEAR(res.P(1, 1), std::sqrt(3.0), 1e-10);
  EXPECT_NEAR(res.K(0, 0), 1, 1e-10);
  EXPECT_NEAR(res.K(0, 1), std::sqrt(3.0), 1e-10);
  EXPECT_LT(res.residual, 1e-10);
}

TEST(Care, ScalarUnstablePlant) {
  // 2 a p - b^2 p^2 / r + q = 0 -> p = r (a + sqrt(a^2 + b^2 q / r)) / b^2.
  const double a = 2, b = 0.5, q = 3, r = 0.7;
  MatrixXd A(1, 1), B(1, 1), Q(1, 1), R(1, 1);
  A << a;
  B << b;
  Q << q;
  R << r;
  model::RiccatiResult res;
  std::string err;
  ASSERT_TRUE(model::solve_care(A, B, Q, R, &res, &err)) << err;
  const double p = r * (a + std::sqrt(a * a + b * b * q / r)) / (b * b);
  EXPECT_NEAR(res.P(0, 0), p, 1e-9 * p);
  EXPECT_NEAR(res.closed_loop_poles[0].real(), -std::sqrt(a * a + b * b * q / r), 1e-9);
}

TEST(Dare, ScalarClosedForm) {
  // p = a^2 p r / (r + b^2 p) + q  ->  b^2 p^2 + (r - a^2 r - q b^2) p - q r = 0.
  const double a = 1.3, b = 0.4, q = 2, r = 0.5;
  MatrixXd A(1, 1), B(1, 1), Q(1, 1), R(1, 1);
  A << a;
  B << b;
  Q << q;
  R << r;
  model::RiccatiResult res;
  std::string err;
  ASSERT_TRUE(model::solve_dare(A, B, Q, R, &res, &err)) << err;
  const double qa = b * b, qb = r - a * a * r - q * b * b, qc = -q * r;
  const double p = (-qb + std::sqrt(qb * qb - 4 * qa * qc)) / (2 * qa);
  EXPECT_NEAR(res.P(0, 0), p, 1e-9 * p);
}

// A plain reference: the Riccati recursion iterated to its fixed point.
MatrixXd dare_by_recursion(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q, const MatrixXd& r) {
  MatrixXd p = q;
  for (int k = 0; k < 20000; ++k) {
    const MatrixXd s = r + b.transpose() * p * b;
    const MatrixXd next = a.transpose() * p * a - a.transpose() * p * b * s.inverse() * b.transpose() * p * a + q;
    if ((next - p).cwiseAbs().maxCoeff() < 1e-13 * std::max(1.0, p.cwiseAbs().maxCoeff())) return next;
    p = next;
  }
  return p;
}

TEST(Dare, MatchesTheRecursionOnRandomSystems) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0, 1);
  for (int trial = 0; trial < 10; ++trial) {
    const int n = 4 + trial % 3, m = 1 + trial % 2;
    MatrixXd a(n, n), b(n, m);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) a(i, j) = 0.4 * n01(rng);
      for (int j = 0; j < m; ++j) b(i, j) = n01(rng);
    }
    const MatrixXd q = MatrixXd::Identity(n, n), r = MatrixXd::Identity(m, m) * 0.3;
    model::RiccatiResult res;
    std::string err;
    ASSERT_TRUE(model::solve_dare(a, b, q, r, &res, &err)) << err;
    const MatrixXd ref = dare_by_recursion(a, b, q, r);
    EXPECT_LT((res.P - ref).cwiseAbs().maxCoeff(), 1e-8 * std::max(1.0, ref.cwiseAbs().maxCoeff())) << trial;
    EXPECT_LT(res.residual, 1e-9);
  }
}

TEST(Care, MatchesTheDiscreteSolutionInTheFastSamplingLimit) {
  // The DARE of the ZOH discretization with Q dt and R dt tends to the CARE as dt -> 0.
  MatrixXd a(3, 3), b(3, 1);
  a << 0, 1, 0, 0, 0, 1, 0.5, -1, -0.2;
  b << 0, 0, 1;
  const MatrixXd q = MatrixXd::Identity(3, 3), r = MatrixXd::Identity(1, 1);
  model::RiccatiResult c, d;
  std::string err;
  ASSERT_TRUE(model::solve_care(a, b, q, r, &c, &err)) << err;
  MatrixXd ad, bd;
  const double dt = 1e-4;
  model::c2d_zoh(a, b, dt, &ad, &bd);
  ASSERT_TRUE(model::solve_dare(ad, bd, q * dt, r * dt, &d, &err)) << err;
  EXPECT_LT((c.P - d.P).cwiseAbs().maxCoeff(), 1e-3 * c.P.cwiseAbs().maxCoeff());
  EXPECT_LT((c.K - d.K).cwiseAbs().maxCoeff(), 1e-3 * c.K.cwiseAbs().maxCoeff());
}

TEST(Riccati, RefusesUnstabilizableAndBadWeights) {
  // An unstable mode the input cannot reach.
  MatrixXd a(2, 2), b(2, 1), q = MatrixXd::Identity(2, 2), r = MatrixXd::Identity(1, 1);
  a << 1, 0, 0, -1;
  b << 0, 1;
  model::RiccatiResult res;
  std::string err;
  EXPECT_FALSE(model::solve_care(a, b, q, r, &res, &err));
  EXPECT_FALSE(err.empty());
  MatrixXd ad(2, 2);
  ad << 1.2, 0, 0, 0.5;
  EXPECT_FALSE(model::solve_dare(ad, b, q, r, &res, &err));
  MatrixXd rbad = -MatrixXd::Identity(1, 1);
  EXPECT_FALSE(model::solve_care(a, b, q, rbad, &res, &err));
  EXPECT_NE(err.find("R is not symmetric positive definite"), std::string::npos) << err;
  MatrixXd qbad = q;
  qbad(0, 0) = -1;
  EXPECT_FALSE(model::solve_dare(ad, b, qbad, r, &res, &err));
  EXPECT_NE(err.find("Q is not positive semidefinite"), std::string::npos) << err;
}

TEST(Lqr, StabilizesTheHoverModel) {
  const Params p;
  const model::Trim t = trim_of(p);
  const model::Linear lin = model::linearize(p, t, model::physical_virtual_inputs(p, t));
  const MatrixXd q = MatrixXd::Identity(12, 12), r = MatrixXd::Identity(4, 4);
  model::RiccatiResult c;
  std::string err;
  ASSERT_TRUE(model::solve_care(lin.A, lin.B, q, r, &c, &err)) << err;
  EXPECT_LT(c.closed_loop_poles.real().maxCoeff(), 0);
  EXPECT_LT(c.residual, 1e-8);
  MatrixXd ad, bd;
  model::c2d_zoh(lin.A, lin.B, 0.01, &ad, &bd);
  model::RiccatiResult d;
  ASSERT_TRUE(model::solve_dare(ad, bd, q, r, &d, &err)) << err;
  EXPECT_LT(d.closed_loop_poles.cwiseAbs().maxCoeff(), 1);
  EXPECT_LT(d.residual, 1e-8);
}

}  // namespace
