// SPDX-License-Identifier: BSD-3-Clause
// attitude_lqr.h - LQR gains for libs/control's state-feedback law, and the gain header it
// compiles in.
//
// The law (libs/control/laws/state_feedback, format version 1 of state_feedback_gains.h):
//   x = [roll_rad, pitch_rad, yaw_error_rad, p_rad_s, q_rad_s, r_rad_s],
//   u = [U2, U3, U4] normalized (the mixer's units), u = -K (x - x_ref), U1 passed through.
// The design model is that 6-state subsystem of the hover linearization, with B taken through
// the real mixer (mixer_inputs + input_jacobian_by_fit), so a unit of u here is a unit of the
// mixer's input by construction. At hover it is decoupled from u v w x y z (no drag on the
// rates, no gyroscopic term at a balanced hover).
#pragma once

#include <string>

#include <Eigen/Dense>

#include "riccati.h"

namespace model {

struct AttitudeLqr {
  Eigen::MatrixXd a, b;    // the 6-state design model (continuous)
  Eigen::MatrixXd ad, bd;  // its ZOH discretization at dt_s (discrete design)
  Eigen::MatrixXd q, r;    // the continuous-cost weights as given
  double dt_s = 0;         // 0: continuous design
  RiccatiResult riccati;   // K is 3 x 6, poles of the design model's closed loop
};

// a12, b12: the hover linearization with respect to the normalized U1..U4. q_diag: weights on
// [roll pitch yaw p q r], r_diag on [U2 U3 U4], of the continuous cost integral of
// (x'Q x + u'R u) dt. dt_s > 0: discrete design (DARE) at that loop period on the ZOH model with
// Q dt and R dt (the sampled cost), so the same weights mean the same in both; 0: continuous
// (CARE). False with a one-line reason on a bad weight or a failed solve.
bool design_attitude_lqr(const Eigen::MatrixXd& a12, const Eigen::MatrixXd& b12, const Eigen::VectorXd& q_diag,
                         const Eigen::VectorXd& r_diag, double dt_s, AttitudeLqr* out, std::string* error);

// The whole state_feedback_gains.h (format version 1) for K (3 x 6).
std::string state_feedback_header(const Eigen::MatrixXd& k, double design_dt_s, const std::string& source,
                                  const std::string& comment);

}  // namespace model
