// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <random>

#include "closed_loop.h"

namespace {

using Eigen::MatrixXd;
using model::Params;

std::vector<std::complex<double>> sorted(const Eigen::VectorXcd& v) {
  std::vector<std::complex<double>> s(v.data(), v.data() + v.size());
  std::sort(s.begin(), s.end(),
            [](auto a, auto b) { return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag(); });
  return s;
}

TEST(Realize, RecoversAKnownSystemWithAnIntegrator) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n01(0, 1);
  model::DiscreteSystem s;
  s.dt_s = 0.01;
  s.A = MatrixXd::Zero(4, 4);
  s.A(0, 0) = 1.0;  // an integrator
  s.A(1, 1) = 0.8;
  s.A(2, 2) = 0.5;
  s.A(2, 3) = 0.3;
  s.A(3, 2) = -0.3;
  s.A(3, 3) = 0.5;
  s.B = MatrixXd(4, 3);
  s.C = MatrixXd(2, 4);
  s.D = MatrixXd(2, 3);
  for (int i = 0; i < s.B.size(); ++i) s.B.data()[i] = n01(rng);
  for (int i = 0; i < s.C.size(); ++i) s.C.data()[i] = n01(rng);
  for (int i = 0; i < s.D.size(); ++i) s.D.data()[i] = n01(rng);
  const auto y = model::markov_parameters(s, 60);
  const model::DiscreteSystem r = model::realize(y, 0.01, 1e-8);
  ASSERT_EQ(r.A.rows(), 4);
  const auto want = sorted(Eigen::EigenSolver<MatrixXd>(s.A).eigenvalues());
  const auto got = sorted(Eigen::EigenSolver<MatrixXd>(r.A).eigenvalues());
  for (int i = 0; i < 4; ++i) EXPECT_LT(std::abs(want[i] - got[i]), 1e-8) << i;
  const auto yr = model::markov_parameters(r, 60);
  for (int k = 0; k <= 60; ++k) EXPECT_LT((yr[k] - y[k]).cwiseAbs().maxCoeff(), 1e-8) << k;
}

// A hand-written discrete law for the test: roll PD on the measurement plus an integral of the
// yaw-rate error; U1 passes the collective through.
struct TestLaw {
  float last_roll = 0;
  bool primed = false;
  float yaw_sum = 0;
  quad::VirtualCommands operator()(const quad::AttitudeState& s, const quad::Setpoints& sp, float dt) {
    if (!primed) {
      last_roll = s.roll_rad;
      primed = true;
    }
    const float d = (s.roll_rad - last_roll) / dt;
    last_roll = s.roll_rad;
    yaw_sum += 0.5f * (sp.yaw_rate_rad_s - s.yaw_rate_rad_s) * dt;
    return quad::VirtualCommands{sp.collective, -0.2f * (s.roll_rad - sp.roll_rad) - 0.02f * d,
                                 -0.2f * (s.pitch_rad - sp.pitch_rad) - 0.02f * s.pitch_rate_rad_s,
                                 yaw_sum - 0.1f * s.yaw_rate_rad_s};
  }
};

model::LawFactory test_law_factory() {
  return [] {
    auto law = std::make_shared<TestLaw>();
    return model::LawStep(
        [law](const quad::AttitudeState& s, const quad::Setpoints& sp, float dt) { return (*law)(s, sp, dt); });
  };
}

TEST(ProbeLaw, MarkovParametersOfAKnownLaw) {
  const quad::Setpoints sp = {0, 0, 0, 0.5f};
  const quad::AttitudeState trim = {0, 0, 0, 0, 0, 0, 10, 0};
  const auto y = model::probe_law(test_law_factory(), sp, trim, 0.01, 50);
  // Roll column: Y0 = -0.2 - 0.02 / dt, Y1 = +0.02 / dt, then 0.
  EXPECT_NEAR(y[0](1, 0), -0.2 - 2.0, 1e-3);
  EXPECT_NEAR(y[1](1, 0), 2.0, 1e-3);
  EXPECT_NEAR(y[2](1, 0), 0.0, 1e-4);
  // Pitch: static.
  EXPECT_NEAR(y[0](2, 1), -0.2, 1e-4);
  EXPECT_NEAR(y[0](2, 4), -0.02, 1e-4);
  EXPECT_NEAR(y[1](2, 1), 0.0, 1e-5);
  // Yaw rate: -0.1 - 0.5 dt now, then -0.5 dt forever (the integrator).
  EXPECT_NEAR(y[0](3, 5), -0.1 - 0.005, 1e-4);
  EXPECT_NEAR(y[30](3, 5), -0.005, 1e-5);
  // The law's order is 2: one derivative memory, one integrator; poles 0 and 1.
  const model::DiscreteSystem r = model::realize(y, 0.01, 1e-4);
  ASSERT_EQ(r.A.rows(), 2);
  const auto ev = sorted(Eigen::EigenSolver<MatrixXd>(r.A).eigenvalues());
  EXPECT_NEAR(std::abs(ev[0]), 0.0, 1e-3);
  EXPECT_NEAR(ev[1].real(), 1.0, 1e-4);
}

TEST(CloseLoop, StaticGainOnADoubleIntegratorMatchesTheCharacteristicPolynomial) {
  // x'' = b u, ZOH at T, u = -(k1 x + k2 x'): (z - 1)^2 + k1 b T^2/2 (z + 1) + k2 b T (z - 1) = 0.
  const double b = 3, T = 0.01, k1 = 40, k2 = 4;
  MatrixXd a(2, 2), bb(2, 1), c = MatrixXd::Identity(2, 2);
  a << 0, 1, 0, 0;
  bb << 0, b;
  model::DiscreteSystem law;
  law.dt_s = T;
  law.A = MatrixXd::Zero(0, 0);
  law.B = MatrixXd::Zero(0, 2);
  law.C = MatrixXd::Zero(1, 0);
  law.D = MatrixXd(1, 2);
  law.D << -k1, -k2;
  const MatrixXd z = model::close_loop(a, bb, c, law);
  const auto ev = sorted(Eigen::EigenSolver<MatrixXd>(z).eigenvalues());
  const double p1 = -(2 - k1 * b * T * T / 2 - k2 * b * T), p0 = 1 + k1 * b * T * T / 2 - k2 * b * T;
  const std::complex<double> disc = std::sqrt(std::complex<double>(p1 * p1 - 4 * p0));
  auto want = std::vector<std::complex<double>>{(-p1 - disc) / 2.0, (-p1 + disc) / 2.0};
  std::sort(want.begin(), want.end(),
            [](auto x, auto y) { return x.real() != y.real() ? x.real() < y.real() : x.imag() < y.imag(); });
  for (int i = 0; i < 2; ++i) EXPECT_LT(std::abs(ev[i] - want[i]), 1e-10);
  // One sample of delay adds the law's output as a state: three poles, with the polynomial
  // z^3 - 2 z^2 + z + (k1 b T^2/2 + k2 b T) z + (k1 b T^2/2 - k2 b T) = 0.
  const MatrixXd zd = model::close_loop(a, bb, c, law, 1);
  ASSERT_EQ(zd.rows(), 3);
  Eigen::Vector4d poly(1, -2, 1 + k1 * b * T * T / 2 + k2 * b * T, k1 * b * T * T / 2 - k2 * b * T);
  for (const auto& e : sorted(Eigen::EigenSolver<MatrixXd>(zd).eigenvalues())) {
    const std::complex<double> v = ((poly[0] * e + poly[1]) * e + poly[2]) * e + poly[3];
    EXPECT_LT(std::abs(v), 1e-9);
  }
}

TEST(ResponseFigures, ExponentialDecay) {
  std::vector<double> t, y;
  for (int k = 0; k <= 500; ++k) {
    t.push_back(k * 0.01);
    y.push_back(k * 0.01 < 1 ? 0 : std::exp(-(k * 0.01 - 1) / 0.4));
  }
  const model::ResponseFigures f = model::response_figures(t, y, 1.0, 0.0, 0.05);
  EXPECT_NEAR(f.peak, 1.0, 1e-12);
  EXPECT_NEAR(f.settle_s, 0.4 * std::log(20.0), 0.011);  // within one sample
  EXPECT_TRUE(f.settled);
}

// A test mixer: the X signs of Eq. (2), 500 us per unit of torque command, rounded to whole us.
model::Pulses test_mix_pulses(const quad::VirtualCommands& u) {
  const int r[4] = {-1, -1, 1, 1}, p[4] = {1, -1, -1, 1}, y[4] = {-1, 1, -1, 1};
  model::Pulses out;
  for (int i = 0; i < 4; ++i) {
    const double m = u.collective + 0.5 * (r[i] * u.roll + p[i] * u.pitch + y[i] * u.yaw);
    out[i] = static_cast<double>(std::lround(1000 + 1000 * std::min(1.0, std::max(0.0, m))));
  }
  return out;
}

TEST(MixerInputs, FitDifferencesThroughWholeMicrosecondPulses) {
  const Params p;
  const model::InputMap map = model::mixer_inputs(p, test_mix_pulses);
  // Hover collective: the pulse closest to the hover pulse.
  const double hover_pulse = model::esc_pulse_us(p, p.hover_rotor_speed_rad_s());
  EXPECT_NEAR(1000 + 1000 * map.at_trim[0], hover_pulse, 0.51);
  model::Trim trim;
  std::string err;
  ASSERT_TRUE(model::hover_trim(p, 10, &trim, &err)) << err;
  const MatrixXd b = model::input_jacobian_by_fit(p, trim, map, model::Vec4(0.004, 0.004, 0.004, 0.004), 25);
  // Chain rule at hover: dO/dU2 = 0.5 * 1000 us * O_max / 1000 us per motor, roll torque slope
  // 2 b O arm per rad/s on each of 4 motors.
  const double o = p.hover_rotor_speed_rad_s(), omax = p.max_rotor_speed_rad_s();
  const double do_du = 0.5 * omax;
  const double roll = 4 * p.moment_arm_m() * 2 * p.thrust_factor_n_s2 * o * do_du / p.ixx_kg_m2;
  const double yaw = 4 * 2 * p.drag_factor_n_m_s2 * o * do_du / p.izz_kg_m2;
  const double climb = -4 * 2 * p.thrust_factor_n_s2 * o * omax / p.mass_kg;
  EXPECT_NEAR(b(model::kP, 1), roll, 2e-3 * roll);
  EXPECT_NEAR(b(model::kQ, 2), roll, 2e-3 * roll);
  EXPECT_NEAR(b(model::kR, 3), yaw, 2e-3 * yaw);
  EXPECT_NEAR(b(model::kW, 0), climb, 2e-3 * std::fabs(climb));
  EXPECT_NEAR(b(model::kP, 2), 0, 1e-9);
}

TEST(Fly, ATestLawDampsARollImpulseOnTheModel) {
  Params p;
  p.motor_lag = false;
  const model::InputMap map = model::mixer_inputs(p, test_mix_pulses);
  model::Trim trim;
  std::string err;
  ASSERT_TRUE(model::hover_trim(p, 50, &trim, &err)) << err;
  model::Excitation ex;
  ex.add.roll = 0.1f;
  ex.add_t0_s = 0.5;
  ex.add_duration_s = 0.01;
  const model::LawStep law = test_law_factory()();
  const model::Trace tr = model::fly(p, trim, map.at_trim[0], law, test_mix_pulses, ex, 4.0);
  ASSERT_EQ(tr.t_s.size(), 401u);
  std::vector<double> roll;
  for (const auto& x : tr.x) roll.push_back(x[model::kRoll]);
  const model::ResponseFigures f = model::response_figures(tr.t_s, roll, 0.5, 0.0, 0.05);
  EXPECT_GT(f.peak, 0.005);                          // the impulse moved it
  EXPECT_LT(std::fabs(roll.back()), 0.05 * f.peak);  // and the law brought it back
  EXPECT_TRUE(f.settled);
  EXPECT_GT(roll[55], 0);                               // positive U2 rolls right side down
  EXPECT_EQ(tr.pulses[50][2] - tr.pulses[50][1], 100);  // +-50 us on the pairs at t0
}

}  // namespace
