// SPDX-License-Identifier: BSD-3-Clause
// rigid_body_plant.h - a host test helper: the attitude dynamics of a rigid quadcopter driven
// by four ESC pulses, for closed-loop tests of the control laws through the real mixer.
//
// Deliberately independent of the mixer's sign table: each motor's torque comes from where it
// sits and which way it spins. Motor i (index 0..3 = paper's 1..4) at (x, y) = (+-l, +-l):
// 1 front right CW, 2 rear right CCW, 3 rear left CW, 4 front left CCW; thrust T_i up (-z),
// torque r x F = (-y T, x T, 0) plus a reaction torque -+kappa T about z (CW seen from above
// drags the body CCW, i.e. negative yaw in the z-down body frame).
// Motor: command m = (pulse - 1000) / 1000, thrust Tmax m^2 (airframe.h), optionally through a
// first-order lag. Rigid body: Euler's equations I w' = tau - w x I w, ZYX Euler-angle
// kinematics, RK4. No translation, no aerodynamics, no rotor gyroscopic term.
//
// Why a second plant next to tools/model's quad_model: this one is a cross-check written from the
// airframe's geometry, independent of the model's parameter files, and small enough for the
// control tests (no Eigen). The two differ in one thing that matters for the figures: quad_model's
// default parameters have a 50 ms motor lag, this plant none by default. The cascade's 5 % roll
// settling after a 2 rad/s kick is 0.82 s here and 0.71 s in `quad-model closedloop`; with the
// model's motor lag switched off (motor_lag = off) quad-model gives 0.80 s, and yaw 0.46 s
// against 0.48 s here (measured when this comment was written).
#pragma once

#include "quad_types.h"

namespace plant {

struct Params {
  double ixx_kg_m2, iyy_kg_m2, izz_kg_m2;
  double arm_m;              // l, each motor's distance from the roll and pitch axes
  double drag_per_thrust_m;  // kappa = d/b
  double max_thrust_N;       // per motor at m = 1
  double motor_lag_s;        // first-order thrust lag time constant, 0 = none
};

// The paper's table (airframe.h).
Params paper_table();
// The inertias the paper's printed B matrix actually used (1/12.3457 and 1/7.0423 kg m^2).
Params paper_printed_b();

class RigidBody {
 public:
  explicit RigidBody(const Params& params);
  void set_pulses(const quad::MotorPulses& pulses);
  // Thrusts settled at the commanded values (no lag transient), e.g. at trim.
  void settle_motors();
  void advance(double dt_s, int substeps = 10);
  // An angular impulse: adds an angular velocity (rad/s) to the body rates.
  void kick(double dp, double dq, double dr);
  quad::AttitudeState state() const;
  double roll() const { return x_[0]; }
  double pitch() const { return x_[1]; }
  double yaw() const { return x_[2]; }
  double p() const { return x_[3]; }
  double q() const { return x_[4]; }
  double r() const { return x_[5]; }

 private:
  void derivative(const double* x, const double* thrust, double* dx) const;
  Params params_;
  double x_[6] = {0, 0, 0, 0, 0, 0};  // phi theta psi p q r
  double thrust_[4] = {0, 0, 0, 0};
  double thrust_cmd_[4] = {0, 0, 0, 0};
};

}  // namespace plant
