// SPDX-License-Identifier: BSD-3-Clause
// riccati.h - algebraic Riccati equations and LQR gains (Eigen has no Riccati solver).
//
// Continuous (CARE):  A'P + PA - P B R^-1 B' P + Q = 0,  K = R^-1 B' P,  u = -K x.
//   Solved with the matrix sign function of the Hamiltonian H = [A, -B R^-1 B'; -Q, -A']
//   (Newton iteration Z <- (cZ + (cZ)^-1) / 2 with determinant scaling c = |det Z|^(-1/2n));
//   the stable invariant subspace [I; P] is the null space of sign(H) + I (Roberts 1971,
//   Byers 1987).
// Discrete (DARE):    P = A'PA - A'PB (R + B'PB)^-1 B'PA + Q,  K = (R + B'PB)^-1 B'PA,
//   u_k = -K x_k. Solved with the structure-preserving doubling algorithm (Chu, Fan, Lin
//   2005), quadratically convergent: A_k+1 = A_k W^-1 A_k, G_k+1 = G_k + A_k W^-1 G_k A_k',
//   H_k+1 = H_k + A_k' H_k W^-1 A_k with W = I + G_k H_k, from A_0 = A, G_0 = B R^-1 B', H_0 = Q;
//   H_k -> P.
// Both need (A, B) stabilizable and (A, Q^(1/2)) detectable; they return false with a one-line
// reason when the iteration does not converge or the result does not stabilize.
#pragma once

#include <string>

#include <Eigen/Dense>

namespace model {

struct RiccatiResult {
  Eigen::MatrixXd P;
  Eigen::MatrixXd K;
  Eigen::VectorXcd closed_loop_poles;  // eig(A - B K)
  double residual = 0;                 // max |Riccati equation entry| / max(1, max |Q|)
  int iterations = 0;
};

bool solve_care(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& q, const Eigen::MatrixXd& r,
                RiccatiResult* out, std::string* error);
bool solve_dare(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& q, const Eigen::MatrixXd& r,
                RiccatiResult* out, std::string* error);

// The residuals themselves, for checking any candidate P.
Eigen::MatrixXd care_residual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& q,
                              const Eigen::MatrixXd& r, const Eigen::MatrixXd& p);
Eigen::MatrixXd dare_residual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& q,
                              const Eigen::MatrixXd& r, const Eigen::MatrixXd& p);

}  // namespace model
