// SPDX-License-Identifier: BSD-3-Clause
// linear.h - hover trim, numerical linearization and the open-loop analysis tools (eigenvalues,
// controllability, zero-order-hold discretization, impulse responses).
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "model.h"

namespace model {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using Vec4 = Eigen::Vector4d;

struct Trim {
  Vec12 x = Vec12::Zero();  // level, still, heading north, at the requested altitude
  Rotors rotor_rad_s{};
  Pulses pulse_us{};
  VirtualInputs u;
  double residual = 0;  // max |x'| of the 12-state right-hand side at the trim
  int iterations = 0;   // Newton iterations taken
};

// Level hover: the four rotor speeds that zero w', p', q', r' (Newton from the closed form
// sqrt(m g / 4 b), so an asymmetric parameter set would still trim). Fails (returns false, with
// a one-line reason) if the trim needs a pulse outside the ESC's running range.
bool hover_trim(const Params& p, double altitude_m, Trim* trim, std::string* error);

// How the four linearization inputs reach the rotors (steady state, i.e. with the motor lag
// settled): the input choice decides what B means.
struct InputMap {
  std::string name;
  std::array<std::string, 4> labels;
  std::array<std::string, 4> units;
  std::function<Rotors(const Vec4&)> to_rotors;
  Vec4 at_trim = Vec4::Zero();
};
InputMap rotor_speed_inputs(const Trim& trim);                        // O1..O4, rad/s
InputMap pulse_inputs(const Params& p, const Trim& trim);             // ESC pulses, us
InputMap physical_virtual_inputs(const Params& p, const Trim& trim);  // U1 N, U2..U4 N m (the paper's B)

struct Linear {
  MatrixXd A;  // 12 x 12
  MatrixXd B;  // 12 x 4
  Vec12 x0;
  Vec4 u0;
  std::string input_name;
};

// Central differences of derivative12 at (trim.x, map.at_trim): column j of A is
// (f(x + h e_j) - f(x - h e_j)) / 2h with h = rel_step * max(1, |x_j|), the same for B.
// Entries below noise_floor * max|entry| of their matrix are set to exactly zero (the
// differencing leaves ~1e-9 where the true derivative is 0, which would otherwise scatter the
// repeated zero eigenvalues of the hover's Jordan chains by (1e-9)^(1/4)).
Linear linearize(const Params& p, const Trim& trim, const InputMap& map, double rel_step = 1e-6,
                 double noise_floor = 1e-9);

// The 12-state model plus the four rotor speeds as states (x16 = [x12, O1..O4]) for when the
// motor lag is on: O' = (O_ss(u) - O) / tau. `rotor` must be linearized with rotor_speed_inputs,
// `map` is the input the 16-state model takes (its O_ss Jacobian is differenced here, with a
// step of rel_step * max(1, |u|): the maps are piecewise linear, and a mixer computing in float
// needs a step well above its rounding).
Linear augment_motor_lag(const Linear& rotor, const InputMap& map, double tau_s, double rel_step = 1e-3);

Eigen::VectorXcd eigenvalues(const MatrixXd& a);
// Rank of [B AB ... A^(n-1) B] with each column scaled to unit length; singular values below
// tol * largest count as zero. *sv_ratio receives smallest/largest singular value.
int controllability_rank(const MatrixXd& a, const MatrixXd& b, double tol = 1e-9, double* sv_ratio = nullptr);

// Zero-order-hold discretization by the matrix exponential of [[A B] [0 0]] dt.
void c2d_zoh(const MatrixXd& a, const MatrixXd& b, double dt, MatrixXd* ad, MatrixXd* bd);

// Response of x' = A x + B u to an input pulse of height `amplitude` on input `input` lasting
// `pulse_s` from t = 0, sampled every dt_s to t_end_s (exact ZOH discretization).
struct Response {
  std::vector<double> t_s;
  std::vector<VectorXd> x;
};
Response linear_pulse_response(const MatrixXd& a, const MatrixXd& b, int input, double amplitude, double pulse_s,
                               double dt_s, double t_end_s);
// The same for an input vector (e.g. a differential pulse on several motors).
Response linear_pulse_response(const MatrixXd& a, const MatrixXd& b, const VectorXd& input, double pulse_s, double dt_s,
                               double t_end_s);

// The nonlinear model's response to a pulse-width pulse: from the trim, pulses trim + delta_us
// for pulse_s, then the trim pulses again, integrated at dt_s (RK4) and sampled every sample_s
// to t_end_s. Ground contact is switched off (free air); everything else as in p.
Response nonlinear_pulse_response(const Params& p, const Trim& trim, const Pulses& delta_us, double pulse_s,
                                  double dt_s, double sample_s, double t_end_s);

// Human-readable matrix with row/column labels.
std::string format_matrix(const MatrixXd& m, const std::vector<std::string>& row_labels,
                          const std::vector<std::string>& col_labels, int width = 10, int precision = 4);
std::vector<std::string> state_labels();  // u v w p q r x y z phi theta psi

}  // namespace model
