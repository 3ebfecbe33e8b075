// SPDX-License-Identifier: BSD-3-Clause
#include "riccati.h"

#include <cmath>

namespace model {
namespace {

using Eigen::MatrixXd;

bool fail(std::string* error, const std::string& why) {
  if (error) *error = why;
  return false;
}

bool check_shapes(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q, const MatrixXd& r, std::string* error) {
  const long n = a.rows(), m = b.cols();
  if (a.cols() != n || b.rows() != n || q.rows() != n || q.cols() != n || r.rows() != m || r.cols() != m) {
    return fail(error, "riccati: A n x n, B n x m, Q n x n, R m x m expected");
  }
  if (!a.allFinite() || !b.allFinite() || !q.allFinite() || !r.allFinite()) {
    return fail(error, "riccati: non-finite entry in A, B, Q or R");
  }
  if ((q - q.transpose()).cwiseAbs().maxCoeff() > 1e-12 * std::max(1.0, q.cwiseAbs().maxCoeff())) {
    return fail(error, "riccati: Q is not symmetric");
  }
  Eigen::SelfAdjointEigenSolver<MatrixXd> qe(q);
  if (qe.eigenvalues().minCoeff() < -1e-12 * std::max(1.0, q.cwiseAbs().maxCoeff())) {
    return fail(error, "riccati: Q is not positive semidefinite");
  }
  Eigen::LLT<MatrixXd> rl(r);
  if (rl.info() != Eigen::Success || (r - r.transpose()).cwiseAbs().maxCoeff() > 1e-12 * r.cwiseAbs().maxCoeff()) {
    return fail(error, "riccati: R is not symmetric positive definite");
  }
  return true;
}

double scale_of(const MatrixXd& q) { return std::max(1.0, q.cwiseAbs().maxCoeff()); }

}  // namespace

MatrixXd care_residual(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q, const MatrixXd& r, const MatrixXd& p) {
  return a.transpose() * p + p * a - p * b * r.llt().solve(b.transpose() * p) + q;
}

MatrixXd dare_residual(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q, const MatrixXd& r, const MatrixXd& p) {
  const MatrixXd btpa = b.transpose() * p * a;
  const MatrixXd s = r + b.transpose() * p * b;
  return a.transpose() * p * a - btpa.transpose() * s.llt().solve(btpa) + q - p;
}

bool solve_care(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q, const MatrixXd& r, RiccatiResult* out,
                std::string* error) {
  if (!check_shapes(a, b, q, r, error)) return false;
  const long n = a.rows();
  const MatrixXd g = b * r.llt().solve(b.transpose());
  MatrixXd z(2 * n, 2 * n);
  z << a, -g, -q, -a.transpose();
  int it = 0;
  bool converged = false;
  for (; it < 100; ++it) {
    Eigen::PartialPivLU<MatrixXd> lu(z);
    const double det = lu.determinant();
    if (!std::isfinite(det) || det == 0) {
      return fail(
          error, "riccati: the Hamiltonian has eigenvalues on the imaginary axis (not stabilizable or not detectable)");
    }
    // Determinant scaling speeds the early iterations; dropped near convergence.
    double c = std::pow(std::fabs(det), -1.0 / static_cast<double>(2 * n));
    if (!std::isfinite(c) || it > 20) c = 1.0;
    const MatrixXd next = 0.5 * (c * z + lu.inverse() / c);
    const double change = (next - z).cwiseAbs().maxCoeff() / std::max(1.0, next.cwiseAbs().maxCoeff());
    z = next;
    if (change < 1e-13) {
      converged = true;
      ++it;
      break;
    }
  }
  if (!converged) return fail(error, "riccati: sign iteration did not converge in 100 steps");
  // [W12; W22 + I] P = -[W11 + I; W21]
  const MatrixXd id = MatrixXd::Identity(n, n);
  MatrixXd lhs(2 * n, n), rhs(2 * n, n);
  lhs << z.topRightCorner(n, n), z.bottomRightCorner(n, n) + id;
  rhs << -(z.topLeftCorner(n, n) + id), -z.bottomLeftCorner(n, n);
  MatrixXd p = lhs.colPivHouseholderQr().solve(rhs);
  p = 0.5 * (p + p.transpose());
  RiccatiResult res;
  res.P = p;
  res.K = r.llt().solve(b.transpose() * p);
  res.closed_loop_poles = Eigen::EigenSolver<MatrixXd>(a - b * res.K, false).eigenvalues();
  res.residual = care_residual(a, b, q, r, p).cwiseAbs().maxCoeff() / scale_of(q);
  res.iterations = it;
  if (!p.allFinite()) return fail(error, "riccati: the solution is not finite");
  if (res.closed_loop_poles.real().maxCoeff() >= 0) {
    return fail(error, "riccati: the gain does not stabilize A - B K (max Re(pole) = " +
                           std::to_string(res.closed_loop_poles.real().maxCoeff()) + ")");
  }
  *out = res;
  return true;
}

bool solve_dare(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q, const MatrixXd& r, RiccatiResult* out,
                std::string* error) {
  if (!check_shapes(a, b, q, r, error)) return false;
  const long n = a.rows();
  const MatrixXd id = MatrixXd::Identity(n, n);
  MatrixXd ak = a;
  MatrixXd gk = b * r.llt().solve(b.transpose());
  MatrixXd hk = q;
  int it = 0;
  bool converged = false;
  for (; it < 100; ++it) {
    Eigen::PartialPivLU<MatrixXd> w(id + gk * hk);
    const MatrixXd w_a = w.solve(ak);  // W^-1 A_k
    const MatrixXd w_g = w.solve(gk);  // W^-1 G_k
    const MatrixXd h_next = hk + ak.transpose() * hk * w_a;
    const MatrixXd g_next = gk + ak * w_g * ak.transpose();
    const MatrixXd a_next = ak * w_a;
    if (!h_next.allFinite()) return fail(error, "riccati: doubling diverged (not stabilizable or not detectable)");
    const double change = (h_next - hk).cwiseAbs().maxCoeff() / std::max(1.0, h_next.cwiseAbs().maxCoeff());
    ak = a_next;
    gk = 0.5 * (g_next + g_next.transpose());
    hk = 0.5 * (h_next + h_next.transpose());
    if (change < 1e-14) {
      converged = true;
      ++it;
      break;
    }
  }
  if (!converged) return fail(error, "riccati: doubling did not converge in 100 steps");
  RiccatiResult res;
  res.P = hk;
  const MatrixXd s = r + b.transpose() * hk * b;
  res.K = s.llt().solve(b.transpose() * hk * a);
  res.closed_loop_poles = Eigen::EigenSolver<MatrixXd>(a - b * res.K, false).eigenvalues();
  res.residual = dare_residual(a, b, q, r, hk).cwiseAbs().maxCoeff() / scale_of(q);
  res.iterations = it;
  if (res.closed_loop_poles.cwiseAbs().maxCoeff() >= 1) {
    return fail(error, "riccati: the gain does not stabilize A - B K (max |pole| = " +
                           std::to_string(res.closed_loop_poles.cwiseAbs().maxCoeff()) + ")");
  }
  *out = res;
  return true;
}

}  // namespace model
