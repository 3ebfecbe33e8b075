// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "params.h"

namespace {

const std::string kDir = QUAD_MODEL_PARAMS_DIR;
constexpr double kInch_m = 0.0254;
constexpr double kKgf_n = 9.80665;

TEST(Params, DefaultFileIsTheBuiltInDefaultSet) {
  model::Params p;
  std::string err;
  std::vector<std::string> keys;
  // Start from a deliberately different base so every key must come from the file.
  model::Params base;
  base.mass_kg = 99;
  base.substeps = 7;
  base.motor_lag = false;
  ASSERT_TRUE(model::load_params(kDir + "/default.params", base, &p, &err, &keys)) << err;
  const auto file = model::param_entries(p);
  const auto builtin = model::param_entries(model::Params());
  ASSERT_EQ(file.size(), builtin.size());
  EXPECT_EQ(keys.size(), builtin.size()) << "default.params must set every key";
  for (size_t i = 0; i < file.size(); ++i) EXPECT_EQ(file[i], builtin[i]) << file[i].first;
}

TEST(Params, PaperLiteralFileHoldsThePrintedTable) {
  model::Params p;
  std::string err;
  std::vector<std::string> keys;
  ASSERT_TRUE(model::load_params(kDir + "/paper-literal.params", model::Params(), &p, &err, &keys)) << err;
  EXPECT_EQ(keys.size(), model::param_entries(p).size()) << "paper-literal.params must set every key";
  // The table as printed in the paper.
  EXPECT_DOUBLE_EQ(p.mass_kg, 1800e-3);
  EXPECT_DOUBLE_EQ(p.ixx_kg_m2, 7.06e-3);
  EXPECT_DOUBLE_EQ(p.izz_kg_m2, 7.865e-3);
  EXPECT_DOUBLE_EQ(p.rotor_inertia_kg_m2, 14.2e-4);
  EXPECT_DOUBLE_EQ(p.thrust_factor_n_s2, 4.5e-4);
  EXPECT_DOUBLE_EQ(p.drag_factor_n_m_s2, 1.8e-5);
  EXPECT_DOUBLE_EQ(p.arm_length_m, 8.25);
  EXPECT_DOUBLE_EQ(p.moment_arm_factor, 1.0);
  EXPECT_FALSE(p.motor_lag || p.linear_drag || p.ground_contact);
  // NOTES.md: the table's b hovers the 1.8 kg craft at about 99 rad/s.
  EXPECT_NEAR(p.hover_rotor_speed_rad_s(), 99.0, 0.1);
}

TEST(Params, UnitsOfTheDefaultSet) {
  const model::Params p;
  EXPECT_NEAR(p.arm_length_m, 8.25 * kInch_m, 1e-9);          // 8.25 in
  EXPECT_NEAR(p.moment_arm_m(), 8.25 * kInch_m, 1e-9);        // l is the projected arm
  EXPECT_NEAR(p.max_thrust_per_motor_n, 1.3 * kKgf_n, 1e-3);  // 1.3 kgf
  // Thrust to weight from the thrust stand: 4 * 1.3 kgf / 1.8 kg = 2.89 (the paper: "2.8").
  EXPECT_NEAR(4 * p.max_thrust_per_motor_n / (p.mass_kg * p.gravity_m_s2), 2.89, 0.01);
  // b from C_T = 0.11 for a 12 in prop at sea level: C_T rho D^4 / (2 pi)^2.
  const double d_m = 12 * kInch_m;
  EXPECT_NEAR(p.thrust_factor_n_s2, 0.11 * 1.225 * std::pow(d_m, 4) / (4 * M_PI * M_PI), 0.01e-5);
  EXPECT_NEAR(p.drag_factor_n_m_s2, 0.045 * 1.225 * std::pow(d_m, 5) / std::pow(2 * M_PI, 3), 0.01e-7);
  // The thrust stand's 0.9 kgf at ~150 W and 1.3 kgf at 300 W: shaft power d O^3 must stay
  // below the electrical power at both points, at a plausible 50-80 % efficiency.
  const double points[2][2] = {{0.9, 150}, {1.3, 300}};
  for (const auto& pt : points) {
    const double o = std::sqrt(pt[0] * kKgf_n / p.thrust_factor_n_s2);
    const double shaft_w = p.drag_factor_n_m_s2 * o * o * o;
    EXPECT_GT(shaft_w / pt[1], 0.5) << pt[0] << " kgf";
    EXPECT_LT(shaft_w / pt[1], 0.8) << pt[0] << " kgf";
  }
  // Hover in rpm: between 3000 and 4500 for 12x6 props lifting 450 g each.
  const double hover_rpm = p.hover_rotor_speed_rad_s() * 60 / (2 * M_PI);
  EXPECT_GT(hover_rpm, 3000);
  EXPECT_LT(hover_rpm, 4500);
}

TEST(Params, OverridesOnlyTheKeysGiven) {
  model::Params p;
  std::string err;
  ASSERT_TRUE(model::parse_params("mass_kg = 2.0   # heavier\n\n  # comment\nmotor_lag = off\n", "t", model::Params(),
                                  &p, &err))
      << err;
  EXPECT_DOUBLE_EQ(p.mass_kg, 2.0);
  EXPECT_FALSE(p.motor_lag);
  EXPECT_DOUBLE_EQ(p.ixx_kg_m2, model::Params().ixx_kg_m2);
}

struct BadCase {
  const char* text;
  const char* expect;
};

TEST(Params, RejectsBadInputWithOneLineReasons) {
  const BadCase cases[] = {
      {"mass_kg = 1\nmass = 2\n", "t:2: unknown key 'mass'"},
      {"mass_kg 1.8\n", "t:1: expected 'key = value'"},
      {"mass_kg =\n", "t:1: expected 'key = value'"},
      {"mass_kg = 1.8kg\n", "is not a finite number"},
      {"mass_kg = nan\n", "is not a finite number"},
      {"mass_kg = 1e999\n", "is not a finite number"},
      {"mass_kg = -1.8\n", "mass_kg must be positive"},
      {"mass_kg = 1\nmass_kg = 2\n", "t:2: key 'mass_kg' given twice"},
      {"motor_lag = maybe\n", "is not on/off"},
      {"substeps = 2.5\n", "is not an integer"},
      {"substeps = 0\n", "substeps must be 1..1000"},
      {"max_thrust_per_motor_n = 4\n", "cannot lift"},
      {"ixx_kg_m2 = 1\n", "not a rigid body"},
      {"motor_start_pulse_us = 900\n", "esc_min_pulse_us < motor_start_pulse_us"},
      {"sensor_delay_s = -0.1\n", "must not be negative"},
      {"moment_arm_factor = 1.5\n", "at most 1"},
  };
  for (const BadCase& c : cases) {
    model::Params p;
    std::string err;
    EXPECT_FALSE(model::parse_params(c.text, "t", model::Params(), &p, &err)) << c.text;
    EXPECT_NE(err.find(c.expect), std::string::npos) << c.text << " -> " << err;
    EXPECT_EQ(err.find('\n'), std::string::npos) << err;
  }
}

TEST(Params, MissingFileIsAnError) {
  model::Params p;
  std::string err;
  EXPECT_FALSE(model::load_params("/nonexistent/x.params", model::Params(), &p, &err));
  EXPECT_NE(err.find("/nonexistent/x.params: no such parameter file"), std::string::npos) << err;
}

}  // namespace
