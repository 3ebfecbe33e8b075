// SPDX-License-Identifier: BSD-3-Clause
// Transfer-function fit with CIFER's NAVFIT cost: a Sanathanan-Koerner linear start scanned
// over the delay, then Levenberg-Marquardt on all free parameters, then Cramer-Rao bounds.
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include <Eigen/Dense>
#include <unsupported/Eigen/LevenbergMarquardt>

#include "sysid.h"
#include "sysid_common.h"

namespace sysid {
namespace {

using detail::cd;
using detail::coherence_weight;
using detail::fmt;
using detail::kDbPerNeper;
using detail::kDegPerRad;
using detail::kPhaseWeight;

double wrap180(double deg) {
  double d = std::fmod(deg + 180.0, 360.0);
  if (d < 0) d += 360.0;
  return d - 180.0;
}

cd polyval_asc(const std::vector<double>& asc, cd s) {
  cd acc = 0;
  for (size_t i = asc.size(); i-- > 0;) acc = acc * s + asc[i];
  return acc;
}

struct Point {
  double w, nu;  // rad/s, and normalized by w_ref
  cd h;
  double weight;  // W_g
  double mag_db, phase_deg;
};

// The fit problem in normalized frequency nu = w / w_ref, where the coefficients become
// bt_k = b_k w_ref^(k-m), at_k = a_k w_ref^(k-m) and taut = tau w_ref: all of order one, which
// keeps both the linear start and the Jacobian well conditioned.
class Problem {
 public:
  Problem(int n, int m, bool delay, double w_ref) : n_(n), m_(m), delay_(delay), w_ref_(w_ref) {
    b_fixed_.assign(n + 1, false);
    b_val_.assign(n + 1, 0.0);
    a_fixed_.assign(m, false);
    a_val_.assign(m, 0.0);
  }

  void fix(const std::string& name, double value) {
    auto bad = [&]() {
      return Error("--fix " + name + ": no such parameter (b0..b" + std::to_string(n_) +
                   (m_ > 0 ? ", a0..a" + std::to_string(m_ - 1) : std::string()) + ", tau)");
    };
    if (!std::isfinite(value)) throw Error("--fix " + name + ": the value must be finite");
    if (name == "tau") {
      if (value < 0) throw Error("--fix tau: the delay must be >= 0");
      tau_fixed_ = true;
      tau_val_ = value * w_ref_;
      delay_ = true;
      return;
    }
    if (name.size() < 2 || (name[0] != 'a' && name[0] != 'b')) throw bad();
    size_t used = 0;
    int k = -1;
    try {
      k = std::stoi(name.substr(1), &used);
    } catch (const std::exception&) {
      throw bad();
    }
    if (used != name.size() - 1 || k < 0) throw bad();
    if (name[0] == 'b') {
      if (k > n_) throw bad();
      b_fixed_[k] = true;
      b_val_[k] = value * std::pow(w_ref_, k - m_);
    } else {
      if (k >= m_) throw bad();
      a_fixed_[k] = true;
      a_val_[k] = value * std::pow(w_ref_, k - m_);
    }
  }

  bool delay() const { return delay_; }
  bool tau_free() const { return delay_ && !tau_fixed_; }
  int free_coefficients() const {
    int c = 0;
    for (bool f : b_fixed_) c += !f;
    for (bool f : a_fixed_) c += !f;
    return c;
  }
  int free_parameters() const { return free_coefficients() + (tau_free() ? 1 : 0); }

  // Parameter vector: free b_n..b_0, free a_(m-1)..a_0, then tau if free.
  void unpack(const Eigen::VectorXd& x, std::vector<double>* b, std::vector<double>* a, double* taut) const {
    *b = b_val_;
    *a = a_val_;
    int i = 0;
    for (int k = n_; k >= 0; --k) {
      if (!b_fixed_[k]) (*b)[k] = x[i++];
    }
    for (int k = m_ - 1; k >= 0; --k) {
      if (!a_fixed_[k]) (*a)[k] = x[i++];
    }
    *taut = tau_free() ? x[i] : (delay_ ? tau_val_ : 0.0);
  }
  Eigen::VectorXd pack(const std::vector<double>& b, const std::vector<double>& a, double taut) const {
    Eigen::VectorXd x(free_parameters());
    int i = 0;
    for (int k = n_; k >= 0; --k) {
      if (!b_fixed_[k]) x[i++] = b[k];
    }
    for (int k = m_ - 1; k >= 0; --k) {
      if (!a_fixed_[k]) x[i++] = a[k];
    }
    if (tau_free()) x[i] = taut;
    return x;
  }
  double fixed_taut() const { return tau_fixed_ ? tau_val_ : 0.0; }

  // Raw-unit names, values and the scale d(normalized)/d(raw) of each free parameter.
  std::vector<Parameter> parameters(const Eigen::VectorXd& x, std::vector<double>* scale) const {
    std::vector<double> b, a;
    double taut;
    unpack(x, &b, &a, &taut);
    std::vector<Parameter> out;
    scale->clear();
    for (int k = n_; k >= 0; --k) {
      const double s = std::pow(w_ref_, k - m_);
      out.push_back({"b" + std::to_string(k), b[k] / s, (bool)b_fixed_[k], 0, 0});
      if (!b_fixed_[k]) scale->push_back(s);
    }
    for (int k = m_ - 1; k >= 0; --k) {
      const double s = std::pow(w_ref_, k - m_);
      out.push_back({"a" + std::to_string(k), a[k] / s, (bool)a_fixed_[k], 0, 0});
      if (!a_fixed_[k]) scale->push_back(s);
    }
    if (delay_) {
      out.push_back({"tau", taut / w_ref_, tau_fixed_, 0, 0});
      if (tau_free()) scale->push_back(w_ref_);
    }
    return out;
  }

  TransferFunction model(const Eigen::VectorXd& x) const {
    std::vector<double> b, a;
    double taut;
    unpack(x, &b, &a, &taut);
    TransferFunction tf;
    tf.num.assign(n_ + 1, 0.0);
    tf.den.assign(m_ + 1, 0.0);
    for (int k = 0; k <= n_; ++k) tf.num[n_ - k] = b[k] / std::pow(w_ref_, k - m_);
    tf.den[0] = 1.0;
    for (int k = 0; k < m_; ++k) tf.den[m_ - k] = a[k] / std::pow(w_ref_, k - m_);
    tf.delay_s = taut / w_ref_;
    return tf;
  }

  // Sanathanan-Koerner: repeated linear least squares on N - H D = 0, each row divided by
  // H D_prev, i.e. the relative (log) error the CIFER cost measures, with the same coherence
  // weights and the dB/degree balance of real and imaginary parts. The delay is held at taut.
  bool linear_start(const std::vector<Point>& pts, double taut, Eigen::VectorXd* x) const {
    const int nc = free_coefficients();
    std::vector<double> b = b_val_, a = a_val_;
    if (nc == 0) {
      *x = pack(b, a, taut);
      return true;
    }
    const int rows = 2 * (int)pts.size();
    Eigen::MatrixXd lhs(rows, nc);
    Eigen::VectorXd rhs(rows);
    const double wr = kDbPerNeper, wi = std::sqrt(kPhaseWeight) * kDegPerRad;
    std::vector<double> a_prev = a;
    bool have_prev = false;
    for (int iter = 0; iter < 25; ++iter) {
      for (size_t i = 0; i < pts.size(); ++i) {
        const cd s(0, pts[i].nu);
        const cd hd = pts[i].h * std::exp(cd(0, pts[i].nu * taut));  // delay removed
        cd dprev = 1.0;
        if (have_prev) {
          std::vector<double> full(a_prev);
          full.push_back(1.0);
          dprev = polyval_asc(full, s);
        }
        const cd c = std::sqrt(pts[i].weight) / (hd * dprev);
        int col = 0;
        cd r = hd * std::pow(s, m_);
        for (int k = n_; k >= 0; --k) {
          const cd sk = std::pow(s, k);
          if (b_fixed_[k]) {
            r -= b_val_[k] * sk;
          } else {
            const cd e = c * sk;
            lhs(2 * i, col) = wr * e.real();
            lhs(2 * i + 1, col) = wi * e.imag();
            ++col;
          }
        }
        for (int k = m_ - 1; k >= 0; --k) {
          const cd sk = std::pow(s, k);
          if (a_fixed_[k]) {
            r += hd * a_val_[k] * sk;
          } else {
            const cd e = -c * hd * sk;
            lhs(2 * i, col) = wr * e.real();
            lhs(2 * i + 1, col) = wi * e.imag();
            ++col;
          }
        }
        const cd cr = c * r;
        rhs(2 * i) = wr * cr.real();
        rhs(2 * i + 1) = wi * cr.imag();
      }
      Eigen::VectorXd sol = lhs.colPivHouseholderQr().solve(rhs);
      if (!sol.allFinite()) return false;
      int col = 0;
      for (int k = n_; k >= 0; --k) {
        if (!b_fixed_[k]) b[k] = sol[col++];
      }
      double change = 0, size = 0;
      for (int k = m_ - 1; k >= 0; --k) {
        if (!a_fixed_[k]) a[k] = sol[col++];
        change = std::max(change, std::fabs(a[k] - a_prev[k]));
        size = std::max(size, std::fabs(a[k]));
      }
      a_prev = a;
      if (have_prev && change <= 1e-10 * std::max(1.0, size)) break;
      have_prev = true;
    }
    *x = pack(b, a, taut);
    return x->allFinite();
  }

  // Residuals whose sum of squares is J, and their Jacobian.
  void residuals(const std::vector<Point>& pts, const Eigen::VectorXd& x, Eigen::VectorXd* r,
                 Eigen::MatrixXd* jac) const {
    std::vector<double> b, a;
    double taut;
    unpack(x, &b, &a, &taut);
    std::vector<double> afull(a);
    afull.push_back(1.0);
    const double c = 20.0 / (double)pts.size();
    r->resize(2 * pts.size());
    if (jac) jac->resize(2 * pts.size(), free_parameters());
    for (size_t i = 0; i < pts.size(); ++i) {
      const cd s(0, pts[i].nu);
      const cd num = polyval_asc(b, s), den = polyval_asc(afull, s);
      const cd logt = std::log(num) - std::log(den) - cd(0, pts[i].nu * taut);
      const double km = std::sqrt(c * pts[i].weight), kp = std::sqrt(c * kPhaseWeight * pts[i].weight);
      (*r)(2 * i) = km * (kDbPerNeper * logt.real() - pts[i].mag_db);
      (*r)(2 * i + 1) = kp * wrap180(kDegPerRad * logt.imag() - pts[i].phase_deg);
      if (!jac) continue;
      int col = 0;
      auto put = [&](cd dlog) {
        (*jac)(2 * i, col) = km * kDbPerNeper * dlog.real();
        (*jac)(2 * i + 1, col) = kp * kDegPerRad * dlog.imag();
        ++col;
      };
      for (int k = n_; k >= 0; --k) {
        if (!b_fixed_[k]) put(std::pow(s, k) / num);
      }
      for (int k = m_ - 1; k >= 0; --k) {
        if (!a_fixed_[k]) put(-std::pow(s, k) / den);
      }
      if (tau_free()) put(cd(0, -pts[i].nu));
    }
  }

 private:
  int n_, m_;
  bool delay_;
  double w_ref_;
  std::vector<bool> b_fixed_, a_fixed_;
  std::vector<double> b_val_, a_val_;
  bool tau_fixed_ = false;
  double tau_val_ = 0;
};

struct Functor : Eigen::DenseFunctor<double> {
  Functor(const Problem& p, const std::vector<Point>& pts)
      : Eigen::DenseFunctor<double>(p.free_parameters(), 2 * (int)pts.size()), problem(p), points(pts) {}
  int operator()(const InputType& x, ValueType& f) const {
    Eigen::VectorXd r;
    problem.residuals(points, x, &r, nullptr);
    f = r;
    return 0;
  }
  int df(const InputType& x, JacobianType& j) const {
    Eigen::VectorXd r;
    Eigen::MatrixXd jac;
    problem.residuals(points, x, &r, &jac);
    j = jac;
    return 0;
  }
  const Problem& problem;
  const std::vector<Point>& points;
};

double cost_of(const Problem& p, const std::vector<Point>& pts, const Eigen::VectorXd& x) {
  Eigen::VectorXd r;
  p.residuals(pts, x, &r, nullptr);
  const double j = r.squaredNorm();
  return std::isfinite(j) ? j : INFINITY;
}

Eigen::VectorXd refine(const Problem& p, const std::vector<Point>& pts, Eigen::VectorXd x) {
  if (x.size() == 0) return x;
  Functor f(p, pts);
  Eigen::LevenbergMarquardt<Functor> lm(f);
  lm.setXtol(1e-12);
  lm.setFtol(1e-12);
  lm.setMaxfev(2000);
  Eigen::VectorXd start = x;
  lm.minimize(x);
  if (!x.allFinite() || cost_of(p, pts, x) > cost_of(p, pts, start)) return start;
  return x;
}

// Linear start at one delay (normalized), refined; returns J.
double solve_at(const Problem& p, const std::vector<Point>& pts, double taut, Eigen::VectorXd* x) {
  if (!p.linear_start(pts, taut, x)) return INFINITY;
  return cost_of(p, pts, *x);
}

}  // namespace

double cifer_cost(const FrequencyResponse& fr, const std::vector<bool>& used, const TransferFunction& model) {
  double sum = 0;
  int count = 0;
  for (size_t i = 0; i < fr.w_rad_s.size() && i < used.size(); ++i) {
    if (!used[i]) continue;
    const cd t = model.response(fr.w_rad_s[i]);
    const double mag = 20.0 * std::log10(std::abs(t));
    const double dphase = wrap180(std::arg(t) * kDegPerRad - fr.phase_deg[i]);
    const double dmag = mag - fr.magnitude_db[i];
    sum += coherence_weight(fr.coherence[i]) * (dmag * dmag + kPhaseWeight * dphase * dphase);
    ++count;
  }
  if (count == 0) return INFINITY;
  return 20.0 / count * sum;
}

void check_fit_options(const FitOptions& opt) {
  if (opt.num_order < 0 || opt.den_order < 0) throw Error("fit: orders must be >= 0");
  if (opt.den_order > kMaxOrder || opt.num_order > kMaxOrder) {
    throw Error("fit: orders above " + std::to_string(kMaxOrder) + " are not supported");
  }
  if (opt.num_order > opt.den_order) {
    throw Error("fit: numerator order " + std::to_string(opt.num_order) + " exceeds denominator order " +
                std::to_string(opt.den_order) + " (not realizable)");
  }
  if (!(opt.coherence_min >= 0 && opt.coherence_min < 1)) throw Error("fit: --coherence-min must be in [0, 1)");
  if (opt.fit_delay && !(opt.delay_max_s > 0 && std::isfinite(opt.delay_max_s))) {
    throw Error("fit: --delay-max must be > 0");
  }
  const double lo = opt.w_min_rad_s, hi = opt.w_max_rad_s;
  if (lo < 0 || hi < 0 || !std::isfinite(lo) || !std::isfinite(hi)) throw Error("fit: band edges must be >= 0");
  if (lo > 0 && hi > 0 && !(hi > lo)) throw Error("fit: --wmax must be above --wmin");
  // The names and values of --fix, checked as the fit will take them.
  Problem names(opt.num_order, opt.den_order, opt.fit_delay, 1.0);
  for (const auto& f : opt.fixed) names.fix(f.first, f.second);
}

FitResult fit_transfer_function(const FrequencyResponse& fr, const FitOptions& opt) {
  check_fit_options(opt);
  if (fr.w_rad_s.empty()) throw Error("fit: empty frequency response");
  const size_t g_count = fr.w_rad_s.size();

  FitResult res;
  // Band: given, or where the input carries power (within 30 dB of its peak).
  double lo = opt.w_min_rad_s, hi = opt.w_max_rad_s;
  const bool lo_given = lo > 0, hi_given = hi > 0;
  if (lo == 0 || hi == 0) {
    const double peak = *std::max_element(fr.gxx.begin(), fr.gxx.end());
    double alo = INFINITY, ahi = 0;
    for (size_t i = 0; i < g_count; ++i) {
      if (fr.gxx[i] >= 1e-3 * peak) {
        alo = std::min(alo, fr.w_rad_s[i]);
        ahi = std::max(ahi, fr.w_rad_s[i]);
      }
    }
    if (lo == 0) lo = alo;
    if (hi == 0) hi = ahi;
  }
  res.band_lo_rad_s = lo;
  res.band_hi_rad_s = hi;
  res.used.assign(g_count, false);
  double coh_sum = 0;
  std::vector<Point> pts;
  double wmin_used = INFINITY, wmax_used = 0;
  for (size_t i = 0; i < g_count; ++i) {
    const double w = fr.w_rad_s[i];
    if (w < lo * (1 - 1e-9) || w > hi * (1 + 1e-9)) continue;
    ++res.points_in_band;
    coh_sum += fr.coherence[i];
    if (fr.coherence[i] >= opt.coherence_min && std::abs(fr.h[i]) > 0) {
      res.used[i] = true;
      wmin_used = std::min(wmin_used, w);
      wmax_used = std::max(wmax_used, w);
    }
  }
  if (res.points_in_band == 0) {
    const std::string have =
        " (the response spans " + fmt(fr.w_rad_s.front()) + " to " + fmt(fr.w_rad_s.back()) + " rad/s";
    if (lo_given && !hi_given && !(hi > lo)) {
      throw Error("fit: --wmin " + fmt(lo) + " rad/s is above where the input has power (up to " + fmt(hi) +
                  " rad/s): give --wmax too, or a lower --wmin");
    }
    if (hi_given && !lo_given && !(hi > lo)) {
      throw Error("fit: --wmax " + fmt(hi) + " rad/s is below where the input has power (from " + fmt(lo) +
                  " rad/s): give --wmin too, or a higher --wmax");
    }
    throw Error("fit: no frequency of the response lies between " + fmt(lo) + " and " + fmt(hi) + " rad/s" + have +
                "): choose --wmin and --wmax inside it");
  }
  res.coherence_mean = coh_sum / res.points_in_band;

  int used_count = 0;
  for (bool u : res.used) used_count += u;
  res.points_used = used_count;

  const double wref = used_count > 0 ? std::sqrt(wmin_used * wmax_used) : 1.0;
  Problem problem(opt.num_order, opt.den_order, opt.fit_delay, wref);
  for (const auto& f : opt.fixed) problem.fix(f.first, f.second);
  const int p = problem.free_parameters();
  if (p == 0) throw Error("fit: every parameter is fixed: nothing to fit");

  const int needed = std::max(10, 3 * p);
  if (used_count < needed || used_count < 0.2 * res.points_in_band) {
    res.refused = true;
    res.quality = "refused";
    res.refusal = "only " + std::to_string(used_count) + " of " + std::to_string(res.points_in_band) +
                  " frequencies in [" + fmt(lo) + ", " + fmt(hi) +
                  "] rad/s have coherence >= " + fmt(opt.coherence_min, 2) + " (mean " + fmt(res.coherence_mean, 2) +
                  "; need " + std::to_string(needed) +
                  " and a fifth of the band): the output is not explained by the input";
    return res;
  }
  for (size_t i = 0; i < g_count; ++i) {
    if (!res.used[i]) continue;
    pts.push_back({fr.w_rad_s[i], fr.w_rad_s[i] / wref, fr.h[i], coherence_weight(fr.coherence[i]), fr.magnitude_db[i],
                   fr.phase_deg[i]});
  }

  // Delay scan: the linear start at each delay, then refine the best few local minima.
  Eigen::VectorXd best_x;
  double best_j = INFINITY;
  bool at_scan_limit = false;
  if (problem.tau_free()) {
    const int steps = 200;
    std::vector<double> taus, costs;
    std::vector<Eigen::VectorXd> xs;
    for (int i = 0; i <= steps; ++i) {
      const double tau = opt.delay_max_s * i / steps;
      Eigen::VectorXd x;
      const double j = solve_at(problem, pts, tau * wref, &x);
      taus.push_back(tau);
      costs.push_back(j);
      xs.push_back(x);
    }
    std::vector<int> minima;
    for (int i = 0; i <= steps; ++i) {
      if (!std::isfinite(costs[i])) continue;
      const bool left = i == 0 || costs[i] <= costs[i - 1];
      const bool right = i == steps || costs[i] <= costs[i + 1];
      if (left && right) minima.push_back(i);
    }
    std::sort(minima.begin(), minima.end(), [&](int a, int b) { return costs[a] < costs[b]; });
    if (minima.size() > 3) minima.resize(3);
    for (int i : minima) {
      Eigen::VectorXd x = refine(problem, pts, xs[i]);
      const double j = cost_of(problem, pts, x);
      if (j < best_j) {
        best_j = j;
        best_x = x;
        at_scan_limit = i == steps;
      }
    }
    if (best_x.size() > 0 && best_x[p - 1] < 0) {
      // A negative delay is not physical: hold it at zero.
      FitOptions held = opt;
      held.fixed.push_back({"tau", 0.0});
      FitResult r0 = fit_transfer_function(fr, held);
      r0.warnings.insert(r0.warnings.begin(), "the fitted delay went negative; it is held at 0");
      return r0;
    }
  } else {
    Eigen::VectorXd x;
    if (std::isfinite(solve_at(problem, pts, problem.fixed_taut(), &x))) {
      best_x = refine(problem, pts, x);
      best_j = cost_of(problem, pts, best_x);
    }
  }
  if (best_x.size() == 0 || !std::isfinite(best_j)) {
    res.refused = true;
    res.quality = "refused";
    res.refusal = "the least-squares start failed (singular problem): try other orders";
    return res;
  }

  res.model = problem.model(best_x);
  res.cost_J = cifer_cost(fr, res.used, res.model);
  std::vector<double> scale;
  res.parameters = problem.parameters(best_x, &scale);

  // Cramer-Rao bounds and insensitivities from the Gauss-Newton Hessian of J, H = 2 J'J.
  Eigen::VectorXd r;
  Eigen::MatrixXd jac;
  problem.residuals(pts, best_x, &r, &jac);
  Eigen::MatrixXd hess = 2.0 * jac.transpose() * jac;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(hess);
  Eigen::MatrixXd hinv;
  const bool invertible = lu.isInvertible();
  if (invertible) hinv = lu.inverse();
  int fi = 0;
  for (Parameter& par : res.parameters) {
    if (par.fixed) continue;
    const double s = scale[fi];
    par.insensitivity = hess(fi, fi) > 0 ? 1.0 / (s * std::sqrt(hess(fi, fi))) : INFINITY;
    par.cr_bound = invertible && hinv(fi, fi) > 0 ? std::sqrt(hinv(fi, fi)) / s : INFINITY;
    ++fi;
  }

  res.poles = roots(res.model.den);
  res.zeros = roots(res.model.num);
  res.quality = res.cost_J <= kGoodCost ? "good" : res.cost_J <= kAcceptableCost ? "acceptable" : "poor";
  if (res.cost_J > kAcceptableCost) {
    res.warnings.push_back("cost J = " + fmt(res.cost_J) + " > 100: the model does not match the response");
  }
  if (res.coherence_mean < opt.coherence_min) {
    res.warnings.push_back("mean coherence in the band is " + fmt(res.coherence_mean, 2) +
                           ": noisy, nonlinear or poorly excited; narrow the band or fly a better sweep");
  }
  if (res.points_used < 0.5 * res.points_in_band) {
    res.warnings.push_back("only " + std::to_string(res.points_used) + " of " + std::to_string(res.points_in_band) +
                           " frequencies in the band have coherence >= " + fmt(opt.coherence_min, 2));
  }
  for (const cd& pole : res.poles) {
    if (pole.real() > 0) {
      res.warnings.push_back("the model has a pole in the right half-plane");
      break;
    }
  }
  for (const Parameter& par : res.parameters) {
    if (par.fixed) continue;
    const double a = std::fabs(par.value);
    if (!(par.cr_bound <= 0.2 * a)) {
      res.warnings.push_back(par.name + ": Cramer-Rao bound " + fmt(100 * par.cr_bound / a, 3) +
                             " % > 20 %: poorly determined (correlated with another parameter?)");
    }
    if (!(par.insensitivity <= 0.1 * a)) {
      res.warnings.push_back(par.name + ": insensitivity " + fmt(100 * par.insensitivity / a, 3) +
                             " % > 10 %: the cost hardly depends on it");
    }
  }
  if (at_scan_limit) {
    res.warnings.push_back("the delay started at the end of the scan (" + fmt(opt.delay_max_s) +
                           " s): raise --delay-max");
  }
  return res;
}

}  // namespace sysid
