// SPDX-License-Identifier: BSD-3-Clause
// libs/control's laws and libs/mixer on the model, through tools/model's bindings.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include <cmath>

#include "airframe.h"
#include "closed_loop.h"
#include "laws.h"

namespace {

using Eigen::MatrixXd;
using model::Params;

struct Plant {
  Params p;
  model::Trim trim;
  model::InputMap map;
  MatrixXd a, b, c;
};

Plant plant() {
  Plant s;
  std::string err;
  EXPECT_TRUE(model::hover_trim(s.p, 100, &s.trim, &err)) << err;
  s.map = model::mixer_inputs(s.p, cli::mixer_unrounded());
  const model::Linear rotor = model::linearize(s.p, s.trim, model::rotor_speed_inputs(s.trim));
  const model::Linear aug = model::augment_motor_lag(rotor, s.map, s.p.motor_time_constant_s);
  s.a = aug.A;
  s.b = aug.B;
  s.c = MatrixXd::Zero(model::kSensed, 16);
  s.c.leftCols(12) = model::sensed_matrix_at_hover();
  return s;
}

quad::AttitudeState level(double altitude) {
  model::Output o;
  o.x[model::kZ] = -altitude;
  return model::attitude_state_of(o);
}

TEST(Laws, RollAuthorityThroughTheMixerIsTheAirframesNumber) {
  const Plant s = plant();
  const MatrixXd b = model::input_jacobian_by_fit(s.p, s.trim, s.map, model::Vec4::Constant(1e-3), 5);
  // libs/airframe derives one unit of U2 as 6.29 N m near hover from the same thrust stand
  // figures; the model gets it by differentiating through the mixer, ESC map and rotors.
  const double expected = airframe::kRollTorquePerU_Nm / s.p.ixx_kg_m2;
  EXPECT_NEAR(b(model::kP, 1), expected, 0.002 * expected);
  EXPECT_NEAR(b(model::kQ, 2), expected, 0.002 * expected);
  // Yaw: the same for U4, through the rotors' drag torque (libs/airframe's d/b is the model's).
  const double expected_yaw = airframe::kYawTorquePerU_Nm / s.p.izz_kg_m2;
  EXPECT_NEAR(b(model::kR, 3), expected_yaw, 0.005 * expected_yaw);
  // Hover collective: libs/airframe's sqrt(0.45 kgf / 1.3 kgf), within its g = 9.80665 vs 9.81.
  EXPECT_NEAR(s.map.at_trim[0], airframe::kHoverCommand, 3e-4);
}

TEST(Laws, CascadeRealizationHasOneStatePerDerivativeFilterAndTheYawIntegrator) {
  const Plant s = plant();
  const quad::Setpoints sp = {0, 0, 0, static_cast<float>(s.map.at_trim[0])};
  const auto y = model::probe_law(cli::registered_law_factory("cascade_pid"), sp, level(100), 0.01, 300);
  const model::DiscreteSystem law = model::realize(y, 0.01, 1e-6, 40);
  EXPECT_EQ(law.A.rows(), 3);
  const auto back = model::markov_parameters(law, 300);
  double err = 0;
  for (int k = 0; k <= 300; ++k) err = std::max(err, (back[k] - y[k]).cwiseAbs().maxCoeff());
  EXPECT_LT(err, 1e-6);
  // Direct feedthrough from roll to U2: -(angle Kp * rate Kp) / roll torque per U (the rate
  // loop's derivative acts on p only).
  EXPECT_NEAR(y[0](1, 0), -3.604 * 0.2209 / airframe::kRollTorquePerU_Nm, 1e-4);
}

// The linear closed loop (plant ZOH + the law's realization) against the nonlinear model with
// the law's own code in the loop, for a small kick (unrounded pulses, so no 1 us steps).
void expect_linear_predicts_nonlinear(const model::LawFactory& make_law, const char* name) {
  const Plant s = plant();
  const quad::Setpoints sp = {0, 0, 0, static_cast<float>(s.map.at_trim[0])};
  const auto y = model::probe_law(make_law, sp, level(100), 0.01, 300);
  const model::DiscreteSystem law = model::realize(y, 0.01, 1e-6, 40);
  const MatrixXd m = model::close_loop(s.a, s.b, s.c, law);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(m.rows());
  const double kick = 0.2;
  z[model::kP] = kick;
  model::Excitation ex;
  ex.initial_offset[model::kP] = kick;
  const model::Trace tr = model::fly(s.p, s.trim, s.map.at_trim[0], make_law(), cli::mixer_unrounded(), ex, 3.0);
  double peak = 0, worst = 0;
  for (size_t k = 0; k < tr.t_s.size(); ++k) {
    peak = std::max(peak, std::fabs(z[model::kRoll]));
    worst = std::max(worst, std::fabs(z[model::kRoll] - tr.x[k][model::kRoll]));
    z = m * z;
  }
  EXPECT_GT(peak, 0.003) << name;
  EXPECT_LT(worst, 0.01 * peak) << name;
}

TEST(Laws, LinearClosedLoopPredictsTheNonlinearFlightOfEveryRegisteredLaw) {
  for (const std::string& name : cli::registered_laws())
    expect_linear_predicts_nonlinear(cli::registered_law_factory(name), name.c_str());
}

TEST(Laws, TheRegistryIsTheGeneratedListAndKnowsNothingElse) {
  const char* names[] = {QUAD_CONTROL_LAW_NAMES};
  const std::vector<std::string> got = cli::registered_laws();
  ASSERT_EQ(got.size(), static_cast<size_t>(QUAD_CONTROL_LAW_COUNT));
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i], names[i]);
    EXPECT_TRUE(static_cast<bool>(cli::registered_law_factory(got[i]))) << got[i];
  }
  EXPECT_FALSE(static_cast<bool>(cli::registered_law_factory("no_such_law")));
  EXPECT_FALSE(static_cast<bool>(cli::registered_law_factory("all")));
  EXPECT_NE(std::find(got.begin(), got.end(), cli::active_law()), got.end());
}

TEST(Laws, StateFeedbackWithARunTimeKFliesThatK) {
  // The LQR path's factory: a K with a zero roll row gives no roll torque for a roll error.
  control::StateFeedback::Config c = control::StateFeedback::default_config();
  for (int j = 0; j < 6; ++j) c.k[0][j] = 0;
  const model::LawStep law = cli::state_feedback_factory(c)();
  quad::AttitudeState s = level(100);
  s.roll_rad = 0.1f;
  const quad::Setpoints sp = {0, 0, 0, 0.5f};
  EXPECT_EQ(law(s, sp, 0.01f).roll, 0.0f);
  EXPECT_LT(cli::registered_law_factory("state_feedback")()(s, sp, 0.01f).roll, 0.0f);
}

TEST(Laws, StateFeedbackConfigCarriesK) {
  MatrixXd k = MatrixXd::Zero(3, 6);
  k(0, 0) = 0.3;
  k(2, 5) = 0.1;
  const control::StateFeedback::Config c = cli::state_feedback_config(k);
  EXPECT_FLOAT_EQ(c.k[0][0], 0.3f);
  EXPECT_FLOAT_EQ(c.k[2][5], 0.1f);
  EXPECT_FLOAT_EQ(c.k[1][1], 0.0f);
}

}  // namespace
