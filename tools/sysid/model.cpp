// SPDX-License-Identifier: BSD-3-Clause
// Transfer functions: evaluation, roots, and exact simulation of a delayed model on sampled input.
#include <cmath>
#include <sstream>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include "cli_io.h"
#include "sysid.h"

namespace sysid {
namespace {

std::complex<double> polyval(const std::vector<double>& p, std::complex<double> s) {
  std::complex<double> acc = 0;
  for (double c : p) acc = acc * s + c;
  return acc;
}

// One part of a sample step, of length h, over which the (delayed) input is linear from va to
// vb: x <- phi x + g0 va + g1 (vb - va). From exp([[A, B, 0], [0, 0, 1], [0, 0, 0]] h):
// g0 = int_0^h e^{A s} ds B, g1 = int_0^h e^{A (h - s)} B s ds / h.
struct SubStep {
  Eigen::MatrixXd phi;
  Eigen::VectorXd g0, g1;
  bool active = false;
};

SubStep discretize(const Eigen::MatrixXd& a, const Eigen::VectorXd& b, double h) {
  SubStep st;
  const int n = (int)a.rows();
  if (!(h > 0)) return st;
  Eigen::MatrixXd f = Eigen::MatrixXd::Zero(n + 2, n + 2);
  f.topLeftCorner(n, n) = a * h;
  f.block(0, n, n, 1) = b * h;
  f(n, n + 1) = h;
  Eigen::MatrixXd e = f.exp();
  st.phi = e.topLeftCorner(n, n);
  st.g0 = e.block(0, n, n, 1);
  st.g1 = e.block(0, n + 1, n, 1) / h;
  st.active = true;
  return st;
}

}  // namespace

const char* to_string(InputHold hold) { return hold == InputHold::kZeroOrder ? "zoh" : "sampled"; }

InputHold input_hold_from_string(const std::string& name) {
  if (name == "zoh") return InputHold::kZeroOrder;
  if (name == "sampled") return InputHold::kSampled;
  throw Error("input hold " + cli_io::excerpt(name) + ": expected zoh or sampled");
}

std::complex<double> TransferFunction::response(double w_rad_s) const {
  const std::complex<double> s(0, w_rad_s);
  return polyval(num, s) / polyval(den, s) * std::exp(std::complex<double>(0, -w_rad_s * delay_s));
}

void check_model(const TransferFunction& m) {
  if (m.den.empty() || m.num.empty()) throw Error("model: empty numerator or denominator");
  if (m.den[0] != 1.0) throw Error("model: the denominator must be monic (leading coefficient 1)");
  if (m.den_order() > kMaxOrder) {
    throw Error("model: denominator order " + std::to_string(m.den_order()) + " is above " + std::to_string(kMaxOrder) +
                ", the most quad-sysid fit writes");
  }
  if (m.num_order() > m.den_order()) {
    throw Error("model: numerator order " + std::to_string(m.num_order()) + " exceeds denominator order " +
                std::to_string(m.den_order()) + " (not realizable)");
  }
  for (double c : m.num) {
    if (!std::isfinite(c)) throw Error("model: a numerator coefficient is not finite");
  }
  for (double c : m.den) {
    if (!std::isfinite(c)) throw Error("model: a denominator coefficient is not finite");
  }
  if (!std::isfinite(m.delay_s) || m.delay_s < 0) throw Error("model: the delay must be finite and >= 0");
}

std::vector<std::complex<double>> roots(const std::vector<double>& p) {
  size_t first = 0;
  while (first < p.size() && p[first] == 0.0) ++first;
  const int n = (int)(p.size() - first) - 1;
  std::vector<std::complex<double>> out;
  if (n < 1) return out;
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) c(0, j) = -p[first + 1 + j] / p[first];
  for (int i = 1; i < n; ++i) c(i, i - 1) = 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(c, false);
  for (int i = 0; i < n; ++i) out.push_back(es.eigenvalues()(i));
  return out;
}

std::vector<double> simulate(const TransferFunction& model, const std::vector<double>& u, double dt_s, InputHold hold) {
  check_model(model);
  if (!(dt_s > 0) || !std::isfinite(dt_s)) throw Error("simulate: the sample step must be > 0");
  const long n_samples = (long)u.size();
  std::vector<double> y(u.size(), 0.0);
  if (u.empty()) return y;

  // Controllable canonical realization; a proper part goes to the feedthrough d.
  const int m = model.den_order();
  const int nn = model.num_order();
  const double d = nn == m ? model.num[0] : 0.0;
  std::vector<double> c_asc(m, 0.0);  // C: ascending coefficients of num - d * den
  for (int k = 0; k < m; ++k) {
    const int ni = nn - k;  // index of s^k in num (descending)
    const double numk = ni >= 0 ? model.num[ni] : 0.0;
    c_asc[k] = numk - d * model.den[m - k];
  }
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(m, m);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(m);
  Eigen::RowVectorXd c(m);
  for (int i = 0; i + 1 < m; ++i) a(i, i + 1) = 1.0;
  for (int k = 0; k < m; ++k) {
    a(m - 1, k) = -model.den[m - k];
    c(k) = c_asc[k];
  }
  if (m > 0) b(m - 1) = 1.0;

  // Delay = whole steps plus a fraction eps of a step.
  const double q = model.delay_s / dt_s;
  long whole = (long)std::llround(q);
  double eps = 0;
  if (std::fabs(q - (double)whole) > 1e-9) {
    whole = (long)std::floor(q);
    eps = model.delay_s - (double)whole * dt_s;
  }
  const double frac = eps / dt_s;

  auto at = [&](long j) { return u[(size_t)std::min(std::max(j, 0L), n_samples - 1)]; };
  // The sampled input interpolated linearly, at a (possibly fractional) sample index.
  auto lin = [&](double idx) {
    const double f = std::floor(idx);
    const long j = (long)f;
    return at(j) + (idx - f) * (at(j + 1) - at(j));
  };
  // Value of the delayed input u(t - tau) at t = k dt.
  auto delayed_now = [&](long k) {
    if (hold == InputHold::kZeroOrder) return eps > 0 ? at(k - whole - 1) : at(k - whole);
    return lin((double)(k - whole) - frac);
  };

  if (m == 0) {
    for (long k = 0; k < n_samples; ++k) y[(size_t)k] = d * delayed_now(k);
    return y;
  }

  const SubStep first = discretize(a, b, eps);          // [k dt, k dt + eps)
  const SubStep second = discretize(a, b, dt_s - eps);  // [k dt + eps, (k + 1) dt)
  Eigen::VectorXd x = Eigen::VectorXd::Zero(m);
  // In equilibrium with the input held at u[0] before the record (at rest if A is singular).
  Eigen::FullPivLU<Eigen::MatrixXd> lu(a);
  if (lu.isInvertible()) x = -lu.solve(b * u[0]);

  for (long k = 0; k < n_samples; ++k) {
    y[(size_t)k] = c * x + d * delayed_now(k);
    if (k + 1 == n_samples) break;
    double va1, vb1, va2, vb2;
    if (hold == InputHold::kZeroOrder) {
      va1 = vb1 = at(k - whole - 1);
      va2 = vb2 = at(k - whole);
    } else {
      va1 = lin((double)(k - whole) - frac);
      vb1 = at(k - whole);
      va2 = at(k - whole);
      vb2 = lin((double)(k + 1 - whole) - frac);
    }
    if (first.active) x = first.phi * x + first.g0 * va1 + first.g1 * (vb1 - va1);
    x = second.phi * x + second.g0 * va2 + second.g1 * (vb2 - va2);
  }
  return y;
}

}  // namespace sysid
