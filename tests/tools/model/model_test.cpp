// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>

#include "linear.h"
#include "model.h"

namespace {

using model::Params;
using model::Quadcopter;
using model::Rotors;
using model::Vec12;

Params airborne_params() {
  Params p;
  p.ground_contact = false;
  return p;
}

Vec12 hover_state(double altitude_m) {
  Vec12 x = Vec12::Zero();
  x[model::kZ] = -altitude_m;
  return x;
}

Rotors all(double o) { return Rotors{o, o, o, o}; }

// ---------------------------------------------------------------- ESC map and Eq. (2)

TEST(EscMap, LinearInThrottleBetweenTheEndpoints) {
  const Params p;
  const double omax = std::sqrt(p.max_thrust_per_motor_n / p.thrust_factor_n_s2);
  EXPECT_DOUBLE_EQ(model::esc_rotor_speed_rad_s(p, 2000), omax);
  EXPECT_DOUBLE_EQ(model::esc_rotor_speed_rad_s(p, 2500), omax);
  EXPECT_NEAR(model::esc_rotor_speed_rad_s(p, 1500), 0.5 * omax, 1e-9);
  EXPECT_NEAR(model::esc_rotor_speed_rad_s(p, 1250), 0.25 * omax, 1e-9);
  EXPECT_EQ(model::esc_rotor_speed_rad_s(p, 1039), 0.0);  // below motor start: stopped
  EXPECT_EQ(model::esc_rotor_speed_rad_s(p, 0), 0.0);
  EXPECT_EQ(model::esc_rotor_speed_rad_s(p, NAN), 0.0);
  EXPECT_NEAR(model::esc_pulse_us(p, 0.5 * omax), 1500, 1e-9);
  // Full pulse gives the thrust stand's 1.3 kgf.
  EXPECT_NEAR(p.thrust_factor_n_s2 * omax * omax, 1.3 * 9.80665, 1e-3);
}

// The model's own per-step ESC map (constants folded) is the free function's.
TEST(EscMap, TheModelAppliesTheSameMap) {
  Params p = airborne_params();
  p.motor_lag = false;
  Quadcopter q(p);
  const double pulses[] = {-5,     0,    999,  1000, 1039.9, 1040, 1200.5,   1588.45,
                           1999.9, 2000, 2001, 3e3,  1e12,   NAN,  INFINITY, -INFINITY};
  for (double u : pulses) {
    q.reset(hover_state(10), all(0));
    q.set_pulses_us(model::Pulses{u, u, u, u});
    q.step(1e-6);
    EXPECT_EQ(q.output().rotor_rad_s[0], model::esc_rotor_speed_rad_s(p, u)) << u;
  }
  EXPECT_EQ(model::esc_rotor_speed_rad_s(p, INFINITY), 0.0);
  EXPECT_EQ(model::esc_rotor_speed_rad_s(p, 1e12), 0.0);
}

TEST(Eq2, EachMotorMovesTheRightAxisTheRightWay) {
  const Params p;
  const double o = p.hover_rotor_speed_rad_s();
  const model::VirtualInputs base = model::virtual_inputs(p, all(o));
  EXPECT_NEAR(base.thrust_n, p.mass_kg * p.gravity_m_s2, 1e-9);
  EXPECT_NEAR(base.roll_n_m, 0, 1e-12);
  // The paper's sign table: motor 1 front right CW, 2 rear right CCW, 3 rear left CW, 4 front left CCW.
  // Speeding up one motor: roll + for left motors (3, 4), pitch + (nose up) for front (1, 4),
  // yaw + (nose right) for CCW motors (2, 4), whose drag turns the body clockwise.
  const int roll_sign[4] = {-1, -1, +1, +1};
  const int pitch_sign[4] = {+1, -1, -1, +1};
  const int yaw_sign[4] = {-1, +1, -1, +1};
  for (int i = 0; i < 4; ++i) {
    Rotors r = all(o);
    r[i] += 10;
    const model::VirtualInputs u = model::virtual_inputs(p, r);
    const double dt = p.thrust_factor_n_s2 * ((o + 10) * (o + 10) - o * o);
    EXPECT_NEAR(u.thrust_n - base.thrust_n, dt, 1e-9);
    EXPECT_NEAR(u.roll_n_m, roll_sign[i] * dt * 0.20955, 1e-9) << "motor " << i + 1;
    EXPECT_NEAR(u.pitch_n_m, pitch_sign[i] * dt * 0.20955, 1e-9) << "motor " << i + 1;
    EXPECT_NEAR(u.yaw_n_m, yaw_sign[i] * p.drag_factor_n_m_s2 * ((o + 10) * (o + 10) - o * o), 1e-12);
  }
}

TEST(Eq2, InverseRoundTrips) {
  const Params p;
  const Rotors r{400, 380, 395, 410};
  Rotors back{};
  ASSERT_TRUE(model::rotor_speeds_for(p, model::virtual_inputs(p, r), &back));
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(back[i], r[i], 1e-9);
  model::VirtualInputs impossible;
  impossible.thrust_n = 1;
  impossible.roll_n_m = 5;  // far more torque than 1 N of thrust can give
  EXPECT_FALSE(model::rotor_speeds_for(p, impossible, &back));
}

// ---------------------------------------------------------------- the right-hand side

TEST(Derivative, TiltedHoverThrustMatchesHandComputation) {
  const Params p = airborne_params();
  const double o = p.hover_rotor_speed_rad_s();
  Vec12 x = hover_state(10);
  x[model::kRoll] = M_PI / 6;  // 30 deg right side down, thrust still m g along body -z
  const Vec12 dx = model::derivative12(p, x, all(o));
  EXPECT_NEAR(dx[model::kV], p.gravity_m_s2 * 0.5, 1e-12);                       // g sin 30
  EXPECT_NEAR(dx[model::kW], p.gravity_m_s2 * (std::cos(M_PI / 6) - 1), 1e-12);  // sinks
  EXPECT_NEAR(dx[model::kU], 0, 1e-12);
  // A body velocity forward with 30 deg of roll moves the craft north only.
  x[model::kU] = 2;
  const Vec12 dx2 = model::derivative12(p, x, all(o));
  EXPECT_NEAR(dx2[model::kX], 2, 1e-12);
  EXPECT_NEAR(dx2[model::kY], 0, 1e-12);
  EXPECT_NEAR(dx2[model::kU], -p.drag_xy_n_s_m / p.mass_kg * 2, 1e-12);
  // Nose up 20 deg: gravity pulls back along body x.
  Vec12 y = hover_state(10);
  y[model::kPitch] = 20 * M_PI / 180;
  EXPECT_NEAR(model::derivative12(p, y, all(o))[model::kU], -p.gravity_m_s2 * std::sin(20 * M_PI / 180), 1e-12);
}

TEST(Derivative, EulerRatesAndTransportTerms) {
  const Params p = airborne_params();
  Vec12 x = hover_state(10);
  x[model::kRoll] = 0.3;
  x[model::kPitch] = 0.2;
  x[model::kQ] = 0.5;
  x[model::kR] = -0.4;
  x[model::kP] = 0.1;
  x[model::kV] = 1.5;
  const Vec12 dx = model::derivative12(p, x, all(0));  // rotors stopped: free fall
  const double sr = std::sin(0.3), cr = std::cos(0.3), tp = std::tan(0.2), cp = std::cos(0.2);
  EXPECT_NEAR(dx[model::kRoll], 0.1 + tp * (0.5 * sr - 0.4 * cr), 1e-12);
  EXPECT_NEAR(dx[model::kPitch], 0.5 * cr + 0.4 * sr, 1e-12);
  EXPECT_NEAR(dx[model::kYaw], (0.5 * sr - 0.4 * cr) / cp, 1e-12);
  // u' = r v - q w - g sin(theta) - k u / m, with u = w = 0.
  EXPECT_NEAR(dx[model::kU], -0.4 * 1.5 - p.gravity_m_s2 * std::sin(0.2), 1e-12);
  // w' = q u - p v + g cos(theta) cos(phi).
  EXPECT_NEAR(dx[model::kW], -0.1 * 1.5 + p.gravity_m_s2 * cp * cr, 1e-12);
  // Euler's equations: p' = (Iyy - Izz) q r / Ixx.
  EXPECT_NEAR(dx[model::kP], (p.iyy_kg_m2 - p.izz_kg_m2) * 0.5 * -0.4 / p.ixx_kg_m2, 1e-12);
  EXPECT_NEAR(dx[model::kR], (p.ixx_kg_m2 - p.iyy_kg_m2) * 0.1 * 0.5 / p.izz_kg_m2, 1e-12);
}

// The numerical Jacobian (central differences, the library's linearize) against one derived by
// hand at hover.
TEST(Jacobian, NumericalMatchesAnalyticAtHover) {
  Params p = airborne_params();
  p.rotational_drag_n_m_s = 0.002;  // so the rate-damping entries are tested too
  model::Trim trim;
  std::string err;
  ASSERT_TRUE(model::hover_trim(p, 10, &trim, &err)) << err;
  const model::Linear lin = model::linearize(p, trim, model::rotor_speed_inputs(trim));
  const double g = p.gravity_m_s2, m = p.mass_kg, b = p.thrust_factor_n_s2, d = p.drag_factor_n_m_s2;
  const double o = std::sqrt(m * g / (4 * b)), a = 0.20955;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(12, 12), B = Eigen::MatrixXd::Zero(12, 4);
  A(model::kU, model::kU) = -p.drag_xy_n_s_m / m;
  A(model::kV, model::kV) = -p.drag_xy_n_s_m / m;
  A(model::kW, model::kW) = -p.drag_z_n_s_m / m;
  A(model::kU, model::kPitch) = -g;
  A(model::kV, model::kRoll) = g;
  A(model::kP, model::kP) = -0.002 / p.ixx_kg_m2;
  A(model::kQ, model::kQ) = -0.002 / p.iyy_kg_m2;
  A(model::kR, model::kR) = -0.002 / p.izz_kg_m2;
  A(model::kX, model::kU) = A(model::kY, model::kV) = A(model::kZ, model::kW) = 1;
  A(model::kRoll, model::kP) = A(model::kPitch, model::kQ) = A(model::kYaw, model::kR) = 1;
  const int roll_sign[4] = {-1, -1, +1, +1}, pitch_sign[4] = {+1, -1, -1, +1}, yaw_sign[4] = {-1, +1, -1, +1};
  for (int i = 0; i < 4; ++i) {
    B(model::kW, i) = -2 * b * o / m;
    B(model::kP, i) = roll_sign[i] * 2 * b * o * a / p.ixx_kg_m2;
    B(model::kQ, i) = pitch_sign[i] * 2 * b * o * a / p.iyy_kg_m2;
    B(model::kR, i) = yaw_sign[i] * 2 * d * o / p.izz_kg_m2;
  }
  for (int i = 0; i < 12; ++i) {
    for (int j = 0; j < 12; ++j)
      EXPECT_NEAR(lin.A(i, j), A(i, j), 1e-7 * std::max(1.0, std::fabs(A(i, j)))) << i << "," << j;
    for (int j = 0; j < 4; ++j)
      EXPECT_NEAR(lin.B(i, j), B(i, j), 1e-7 * std::max(1.0, std::fabs(B(i, j)))) << i << "," << j;
  }
}

// Away from hover the gyroscopic terms appear: with a yaw-differential rotor set (CW rotors
// faster), A(p, q) = -J Or / Ixx and A(q, p) = +J Or / Iyy (Bresciani's signs).
TEST(Jacobian, GyroscopicTermsWithAResidual) {
  const Params p = airborne_params();
  const double o = p.hover_rotor_speed_rad_s();
  const Rotors r{o + 20, o - 20, o + 20, o - 20};
  const double residual = 80;
  model::Trim point;
  point.x = hover_state(10);
  point.rotor_rad_s = r;
  const model::Linear lin = model::linearize(p, point, model::rotor_speed_inputs(point));
  EXPECT_NEAR(lin.A(model::kP, model::kQ), -p.rotor_inertia_kg_m2 * residual / p.ixx_kg_m2, 1e-7);
  EXPECT_NEAR(lin.A(model::kQ, model::kP), p.rotor_inertia_kg_m2 * residual / p.iyy_kg_m2, 1e-7);
  EXPECT_NEAR(model::gyro_residual_rad_s(p, r), residual, 1e-12);
}

// ---------------------------------------------------------------- the integrator

// Plain RK4 on the Euler-angle, body-velocity right-hand side: a reference for the quaternion,
// NED-velocity integrator.
Vec12 reference_rk4(const Params& p, Vec12 x, const Rotors& o, double h, int steps) {
  for (int k = 0; k < steps; ++k) {
    const Vec12 k1 = model::derivative12(p, x, o);
    const Vec12 k2 = model::derivative12(p, x + 0.5 * h * k1, o);
    const Vec12 k3 = model::derivative12(p, x + 0.5 * h * k2, o);
    const Vec12 k4 = model::derivative12(p, x + h * k3, o);
    x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

TEST(Integrator, AgreesWithAnEulerAngleReferenceOnAManoeuvre) {
  Params p = airborne_params();
  p.motor_lag = false;
  const double o = p.hover_rotor_speed_rad_s();
  const Rotors r{o * 1.004, o * 0.998, o * 1.001, o * 0.999};  // roll, pitch and yaw at once
  Vec12 x0 = hover_state(20);
  x0[model::kU] = 1;
  x0[model::kYaw] = 0.5;
  Quadcopter q(p);
  q.reset(x0, r);
  q.set_rotor_speed_commands(r);
  for (int k = 0; k < 1500; ++k) q.step(0.001);
  const Vec12 ref = reference_rk4(p, x0, r, 0.001, 1500);
  const Vec12 got = q.state();
  EXPECT_GT(std::fabs(ref[model::kRoll]), 0.1);  // it did manoeuvre
  for (int i = 0; i < 12; ++i) EXPECT_NEAR(got[i], ref[i], 1e-8 * std::max(1.0, std::fabs(ref[i]))) << i;
}

TEST(Integrator, SubstepsConvergeAtFourthOrder) {
  Params p = airborne_params();
  p.motor_lag = false;
  const double o = p.hover_rotor_speed_rad_s();
  const Rotors r{o * 1.01, o * 0.99, o * 1.0, o * 0.995};
  auto run = [&](int substeps) {
    Params ps = p;
    ps.substeps = substeps;
    Quadcopter q(ps);
    q.reset(hover_state(20), r);
    q.set_rotor_speed_commands(r);
    for (int k = 0; k < 100; ++k) q.step(0.02);  // coarse steps so the error is visible
    return q.state();
  };
  const Vec12 fine = run(64), one = run(1), two = run(2);
  const double e1 = (one - fine).norm(), e2 = (two - fine).norm();
  EXPECT_GT(e1, 0);
  // Halving the step divides the error by about 2^4.
  EXPECT_GT(e1 / e2, 10);
  EXPECT_LT(e1 / e2, 24);
}

TEST(Integrator, HoverTrimHoldsForSixtySeconds) {
  const Params p;  // default set: motor lag, drag and ground contact all on
  model::Trim trim;
  std::string err;
  ASSERT_TRUE(model::hover_trim(p, 10, &trim, &err)) << err;
  Quadcopter q(p);
  q.reset(trim.x, trim.rotor_rad_s);
  double worst_pos = 0, worst_angle = 0;
  for (int k = 0; k < 60000; ++k) {
    q.set_pulses_us(trim.pulse_us);
    q.step(0.001);
    const Vec12 x = q.state();
    worst_pos = std::max({worst_pos, std::fabs(x[model::kX]), std::fabs(x[model::kY]), std::fabs(x[model::kZ] + 10)});
    worst_angle =
        std::max({worst_angle, std::fabs(x[model::kRoll]), std::fabs(x[model::kPitch]), std::fabs(x[model::kYaw])});
  }
  EXPECT_NEAR(q.time_s(), 60.0, 1e-9);
  EXPECT_FALSE(q.on_ground());
  EXPECT_LT(worst_pos, 1e-6);
  EXPECT_LT(worst_angle, 1e-9);
}

TEST(Integrator, PureCollectiveMovesOnlyZ) {
  const Params p;
  model::Trim trim;
  std::string err;
  ASSERT_TRUE(model::hover_trim(p, 10, &trim, &err)) << err;
  Quadcopter q(p);
  q.reset(trim.x, trim.rotor_rad_s);
  model::Pulses up = trim.pulse_us;
  for (double& u : up) u += 20;
  for (int k = 0; k < 30000; ++k) {
    q.set_pulses_us(up);
    q.step(0.001);
  }
  const Vec12 x = q.state();
  for (int i : {model::kU, model::kV, model::kP, model::kQ, model::kR, model::kX, model::kY, model::kRoll,
                model::kPitch, model::kYaw}) {
    EXPECT_EQ(x[i], 0.0) << i;
  }
  EXPECT_LT(x[model::kZ], -10 - 1);  // climbed
  // After 30 s (8 time constants m / kz) the climb rate is the terminal one: extra thrust / kz.
  const double o = model::esc_rotor_speed_rad_s(p, up[0]);
  const double extra_n = 4 * p.thrust_factor_n_s2 * o * o - p.mass_kg * p.gravity_m_s2;
  EXPECT_NEAR(-x[model::kW], extra_n / p.drag_z_n_s_m, 1e-3 * extra_n / p.drag_z_n_s_m);
}

TEST(Integrator, PureRollTorqueMovesOnlyRoll) {
  Params p = airborne_params();
  p.motor_lag = false;
  const double o = p.hover_rotor_speed_rad_s(), e = 2000;  // rad^2/s^2
  const Rotors r{std::sqrt(o * o - e), std::sqrt(o * o - e), std::sqrt(o * o + e), std::sqrt(o * o + e)};
  Quadcopter q(p);
  q.reset(hover_state(10), r);
  q.set_rotor_speed_commands(r);
  for (int k = 0; k < 500; ++k) q.step(0.001);
  const Vec12 x = q.state();
  const double alpha = 4 * p.moment_arm_m() * p.thrust_factor_n_s2 * e / p.ixx_kg_m2;  // U2 / Ixx
  EXPECT_NEAR(x[model::kP], alpha * 0.5, 1e-9 * alpha);
  EXPECT_NEAR(x[model::kRoll], alpha * 0.125, 1e-9 * alpha);  // alpha t^2 / 2
  for (int i : {model::kQ, model::kR, model::kPitch, model::kYaw, model::kU, model::kX}) {
    EXPECT_NEAR(x[i], 0.0, 1e-12) << i;
  }
}

TEST(Integrator, AccelerometerReadsMinusGravityInHover) {
  const Params p = airborne_params();
  model::Trim trim;
  std::string err;
  ASSERT_TRUE(model::hover_trim(p, 10, &trim, &err)) << err;
  Quadcopter q(p);
  q.reset(trim.x, trim.rotor_rad_s);
  q.set_pulses_us(trim.pulse_us);
  q.step(0.001);
  const Eigen::Vector3d f = q.output().specific_force_body_m_s2;
  EXPECT_NEAR(f[0], 0, 1e-9);
  EXPECT_NEAR(f[1], 0, 1e-9);
  EXPECT_NEAR(f[2], -p.gravity_m_s2, 1e-9);
  // Free fall reads only the drag: -kz w / m along body z.
  q.reset(trim.x, all(0));
  q.set_rotor_speed_commands(all(0));
  q.step(0.001);
  const model::Output out = q.output();
  EXPECT_NEAR(out.specific_force_body_m_s2[0], 0, 1e-12);
  EXPECT_NEAR(out.specific_force_body_m_s2[2], -p.drag_z_n_s_m / p.mass_kg * out.x[model::kW], 1e-12);
  EXPECT_GT(out.x[model::kW], 0.009);
}

// ---------------------------------------------------------------- the extras

TEST(Extras, MotorLagIsFirstOrder) {
  const Params p = airborne_params();
  Quadcopter q(p);
  q.reset(hover_state(10), all(300));
  q.set_rotor_speed_commands(all(400));
  const int steps = static_cast<int>(std::lround(p.motor_time_constant_s / 0.001));
  for (int k = 0; k < steps; ++k) q.step(0.001);
  EXPECT_NEAR(q.output().rotor_rad_s[0], 300 + 100 * (1 - std::exp(-1.0)), 1e-9);
}

TEST(Extras, GroundHoldsUntilThrustExceedsWeight) {
  const Params p;
  Quadcopter q(p);
  q.reset_on_ground();
  EXPECT_TRUE(q.on_ground());
  const double hover_pulse = model::esc_pulse_us(p, p.hover_rotor_speed_rad_s());
  model::Pulses idle{hover_pulse - 10, hover_pulse - 2, hover_pulse - 10, hover_pulse - 2};  // below weight, yawing
  for (int k = 0; k < 2000; ++k) {
    q.set_pulses_us(idle);
    q.step(0.001);
  }
  EXPECT_TRUE(q.on_ground());
  EXPECT_EQ(q.state().norm(), 0.0);
  EXPECT_NEAR(q.output().specific_force_body_m_s2[2], -p.gravity_m_s2, 1e-12);
  const model::Pulses climb{hover_pulse + 30, hover_pulse + 30, hover_pulse + 30, hover_pulse + 30};
  for (int k = 0; k < 2000; ++k) {
    q.set_pulses_us(climb);
    q.step(0.001);
  }
  EXPECT_FALSE(q.on_ground());
  EXPECT_LT(q.state()[model::kZ], -0.1);
  // Cut the motors: it falls back and stays down, with the descent speed recorded.
  for (int k = 0; k < 5000; ++k) {
    q.set_pulses_us(model::Pulses{1000, 1000, 1000, 1000});
    q.step(0.001);
  }
  EXPECT_TRUE(q.on_ground());
  EXPECT_EQ(q.state()[model::kZ], 0.0);
  EXPECT_GT(q.last_touchdown_speed_m_s(), 1.0);
}

TEST(Extras, ActuatorDelayShiftsTheCommand) {
  Params p = airborne_params();
  p.motor_lag = false;
  p.actuator_delay_s = 0.02;
  Quadcopter q(p);
  q.reset(hover_state(10), all(380));
  q.set_rotor_speed_commands(all(380));
  q.step(0.001);
  q.set_rotor_speed_commands(all(420));  // issued at t = 1 ms
  for (int k = 0; k < 20; ++k) {
    q.step(0.001);
    EXPECT_EQ(q.output().rotor_rad_s[0], 380) << k;  // t up to 21 ms: steps that started before 21 ms
  }
  q.step(0.001);  // starts at 21 ms = 1 ms + 20 ms
  EXPECT_EQ(q.output().rotor_rad_s[0], 420);
}

TEST(Extras, SensorDelayReportsAnOlderState) {
  Params p = airborne_params();
  p.sensor_delay_s = 0.05;
  Quadcopter q(p);
  q.reset(hover_state(10), all(0));
  q.set_rotor_speed_commands(all(0));  // free fall
  for (int k = 0; k < 200; ++k) q.step(0.001);
  const model::Output now = q.output(), old = q.sensed_output();
  EXPECT_NEAR(now.t_s, 0.2, 1e-12);
  EXPECT_NEAR(old.t_s, 0.15, 1e-9);
  EXPECT_LT(old.x[model::kW], now.x[model::kW]);
  const double k = p.drag_z_n_s_m / p.mass_kg;  // w(t) = (g / k) (1 - exp(-k t)) in free fall
  EXPECT_NEAR(old.x[model::kW], p.gravity_m_s2 / k * (1 - std::exp(-k * 0.15)), 1e-9);
}

TEST(Extras, BadCommandsAreSafe) {
  const Params p = airborne_params();
  Quadcopter q(p);
  q.reset(hover_state(10), all(380));
  q.set_pulses_us(model::Pulses{NAN, 1500, INFINITY, -5});
  q.step(0.001);
  q.step(-1);   // ignored
  q.step(NAN);  // ignored
  EXPECT_NEAR(q.time_s(), 0.001, 1e-15);
  EXPECT_TRUE(q.state().allFinite());
  Params bad;
  bad.mass_kg = -1;
  EXPECT_THROW(Quadcopter{bad}, std::invalid_argument);
}

}  // namespace
