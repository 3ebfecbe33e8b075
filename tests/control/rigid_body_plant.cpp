// SPDX-License-Identifier: BSD-3-Clause
#include "rigid_body_plant.h"

#include <cmath>

#include "airframe.h"

namespace plant {
namespace {
const double kPosX[4] = {+1, -1, -1, +1};
const double kPosY[4] = {+1, +1, -1, -1};
const bool kCwFromAbove[4] = {true, false, true, false};
}  // namespace

Params paper_table() {
  return Params{airframe::kIxx_kg_m2,
                airframe::kIyy_kg_m2,
                airframe::kIzz_kg_m2,
                airframe::kArm_m,
                airframe::kDragPerThrust_m,
                airframe::kMaxThrustPerMotor_N,
                0.0};
}

Params paper_printed_b() {
  Params p = paper_table();
  p.ixx_kg_m2 = 1.0 / 12.3457;
  p.iyy_kg_m2 = 1.0 / 12.3457;
  p.izz_kg_m2 = 1.0 / 7.0423;
  return p;
}

RigidBody::RigidBody(const Params& params) : params_(params) {}

void RigidBody::set_pulses(const quad::MotorPulses& pulses) {
  for (int i = 0; i < 4; ++i) {
    double m = (pulses.pulse_us[i] - 1000.0) / 1000.0;
    if (m < 0) m = 0;
    if (m > 1) m = 1;
    thrust_cmd_[i] = params_.max_thrust_N * m * m;
  }
}

void RigidBody::settle_motors() {
  for (int i = 0; i < 4; ++i) thrust_[i] = thrust_cmd_[i];
}

void RigidBody::kick(double dp, double dq, double dr) {
  x_[3] += dp;
  x_[4] += dq;
  x_[5] += dr;
}

void RigidBody::derivative(const double* x, const double* thrust, double* dx) const {
  double tx = 0, ty = 0, tz = 0;
  for (int i = 0; i < 4; ++i) {
    tx += -kPosY[i] * params_.arm_m * thrust[i];
    ty += kPosX[i] * params_.arm_m * thrust[i];
    tz += (kCwFromAbove[i] ? -1.0 : 1.0) * params_.drag_per_thrust_m * thrust[i];
  }
  const double phi = x[0], theta = x[1], p = x[3], q = x[4], r = x[5];
  const double ixx = params_.ixx_kg_m2, iyy = params_.iyy_kg_m2, izz = params_.izz_kg_m2;
  dx[0] = p + (q * std::sin(phi) + r * std::cos(phi)) * std::tan(theta);
  dx[1] = q * std::cos(phi) - r * std::sin(phi);
  dx[2] = (q * std::sin(phi) + r * std::cos(phi)) / std::cos(theta);
  dx[3] = ((iyy - izz) * q * r + tx) / ixx;
  dx[4] = ((izz - ixx) * p * r + ty) / iyy;
  dx[5] = ((ixx - iyy) * p * q + tz) / izz;
}

void RigidBody::advance(double dt_s, int substeps) {
  const double h = dt_s / substeps;
  for (int n = 0; n < substeps; ++n) {
    // The thrust lag is integrated exactly over the substep and held for the RK4 stages.
    if (params_.motor_lag_s > 0) {
      double a = 1.0 - std::exp(-h / params_.motor_lag_s);
      for (int i = 0; i < 4; ++i) thrust_[i] += a * (thrust_cmd_[i] - thrust_[i]);
    } else {
      for (int i = 0; i < 4; ++i) thrust_[i] = thrust_cmd_[i];
    }
    double k1[6], k2[6], k3[6], k4[6], t[6];
    derivative(x_, thrust_, k1);
    for (int i = 0; i < 6; ++i) t[i] = x_[i] + 0.5 * h * k1[i];
    derivative(t, thrust_, k2);
    for (int i = 0; i < 6; ++i) t[i] = x_[i] + 0.5 * h * k2[i];
    derivative(t, thrust_, k3);
    for (int i = 0; i < 6; ++i) t[i] = x_[i] + h * k3[i];
    derivative(t, thrust_, k4);
    for (int i = 0; i < 6; ++i) x_[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    // Keep the heading in (-pi, pi] as the estimator reports it.
    if (x_[2] > M_PI) x_[2] -= 2 * M_PI;
    if (x_[2] <= -M_PI) x_[2] += 2 * M_PI;
  }
}

quad::AttitudeState RigidBody::state() const {
  quad::AttitudeState s;
  s.roll_rad = (float)x_[0];
  s.pitch_rad = (float)x_[1];
  s.yaw_rad = (float)x_[2];
  s.roll_rate_rad_s = (float)x_[3];
  s.pitch_rate_rad_s = (float)x_[4];
  s.yaw_rate_rad_s = (float)x_[5];
  s.altitude_m = 0;
  s.climb_rate_m_s = 0;
  return s;
}

}  // namespace plant
