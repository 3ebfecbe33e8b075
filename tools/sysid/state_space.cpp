// SPDX-License-Identifier: BSD-3-Clause
// Structured state-space identification in the frequency domain (CIFER DERIVID): named
// stability and control derivatives and delays, fitted to the conditioned frequency-response
// matrix with the NAVFIT cost summed over the coherent pairs.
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

using json = nlohmann::json;
constexpr size_t kMaxStates = 24;

std::vector<std::string> names(const json& j, const char* key, size_t max) {
  if (!j.contains(key)) throw Error(std::string("structure: no \"") + key + "\" list");
  const json& v = j.at(key);
  if (!v.is_array() || v.empty())
    throw Error(std::string("structure: \"") + key + "\" must be a non-empty list of names");
  if (v.size() > max) throw Error(std::string("structure: more than ") + std::to_string(max) + " " + key);
  std::vector<std::string> out;
  for (const json& n : v) {
    if (!n.is_string() || n.get<std::string>().empty())
      throw Error(std::string("structure: \"") + key + "\" holds a non-name");
    const std::string s = n.get<std::string>();
    if (std::find(out.begin(), out.end(), s) != out.end())
      throw Error(std::string("structure: \"") + key + "\" names '" + s + "' twice");
    out.push_back(s);
  }
  return out;
}

double finite_number(const json& v, const std::string& where) {
  if (!v.is_number()) throw Error("structure: " + where + " must be a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw Error("structure: " + where + " is not finite");
  return x;
}

}  // namespace

std::vector<double> StateSpaceStructure::values() const {
  std::vector<double> v;
  for (const Param& p : params) v.push_back(p.value);
  return v;
}

StateSpaceStructure structure_from_json(const json& j) {
  if (!j.is_object()) throw Error("structure: expected a JSON object (docs/sysid.md)");
  for (auto it = j.begin(); it != j.end(); ++it) {
    static const char* known[] = {"states", "inputs", "outputs", "parameters", "A", "B", "delays", "note", "source"};
    if (std::find_if(std::begin(known), std::end(known), [&](const char* k) { return it.key() == k; }) ==
        std::end(known)) {
      throw Error("structure: unknown key \"" + it.key() + "\" (states, inputs, outputs, parameters, A, B, delays)");
    }
  }
  StateSpaceStructure s;
  s.states = names(j, "states", kMaxStates);
  s.inputs = names(j, "inputs", 8);
  s.outputs = names(j, "outputs", kMaxStates);
  std::map<std::string, int> index;
  if (j.contains("parameters")) {
    const json& ps = j.at("parameters");
    if (!ps.is_object())
      throw Error("structure: \"parameters\" must be an object of name: value or {value, fixed, model}");
    for (auto it = ps.begin(); it != ps.end(); ++it) {
      StateSpaceStructure::Param p;
      p.name = it.key();
      if (p.name.empty() || p.name[0] == '-')
        throw Error("structure: parameter name '" + p.name + "' must not start with '-'");
      const std::string where = "parameter " + p.name;
      if (it.value().is_object()) {
        for (auto f = it.value().begin(); f != it.value().end(); ++f) {
          if (f.key() == "value") p.value = finite_number(f.value(), where + " value");
          else if (f.key() == "model") p.model = f.value().is_null() ? NAN : finite_number(f.value(), where + " model");
          else if (f.key() == "fixed") {
            if (!f.value().is_boolean()) throw Error("structure: " + where + " fixed must be true or false");
            p.fixed = f.value().get<bool>();
          } else if (f.key() != "cr_bound" && f.key() != "insensitivity" && f.key() != "cr_percent" &&
                     f.key() != "insensitivity_percent" && f.key() != "correlated_with") {
            throw Error("structure: " + where + ": unknown key \"" + f.key() + "\" (value, fixed, model)");
          }
        }
        if (!it.value().contains("value")) throw Error("structure: " + where + " has no value");
      } else {
        p.value = finite_number(it.value(), where);
      }
      index[p.name] = (int)s.params.size();
      s.params.push_back(p);
    }
  }
  std::vector<bool> referenced(s.params.size(), false);
  auto entry = [&](const json& v, const std::string& where) {
    StateSpaceStructure::Entry e;
    if (v.is_string()) {
      std::string n = v.get<std::string>();
      e.value = 1.0;
      if (!n.empty() && n[0] == '-') {
        e.value = -1.0;
        n.erase(0, 1);
      }
      auto it = index.find(n);
      if (it == index.end()) throw Error("structure: " + where + " names '" + n + "', which is not in \"parameters\"");
      e.parameter = it->second;
      referenced[it->second] = true;
    } else {
      e.value = finite_number(v, where + " (a number or a parameter name)");
    }
    return e;
  };
  auto matrix = [&](const char* key, size_t cols, std::vector<std::vector<StateSpaceStructure::Entry>>* m) {
    if (!j.contains(key)) throw Error(std::string("structure: no \"") + key + "\" matrix");
    const json& v = j.at(key);
    if (!v.is_array() || v.size() != s.states.size()) {
      throw Error(std::string("structure: \"") + key + "\" must have one row per state (" +
                  std::to_string(s.states.size()) + ")");
    }
    for (size_t r = 0; r < v.size(); ++r) {
      if (!v[r].is_array() || v[r].size() != cols) {
        throw Error(std::string("structure: \"") + key + "\" row " + std::to_string(r + 1) + " (" + s.states[r] +
                    ") must have " + std::to_string(cols) + " entries");
      }
      std::vector<StateSpaceStructure::Entry> row;
      for (size_t c = 0; c < cols; ++c) {
        row.push_back(entry(
            v[r][c], std::string(key) + "[" + s.states[r] + "][" + (key[0] == 'A' ? s.states[c] : s.inputs[c]) + "]"));
      }
      m->push_back(row);
    }
  };
  matrix("A", s.states.size(), &s.a);
  matrix("B", s.inputs.size(), &s.b);
  if (j.contains("delays")) {
    const json& v = j.at("delays");
    if (!v.is_array() || v.size() != s.inputs.size())
      throw Error("structure: \"delays\" must have one entry per input");
    for (size_t i = 0; i < v.size(); ++i) s.delays.push_back(entry(v[i], "delays[" + s.inputs[i] + "]"));
  } else {
    s.delays.assign(s.inputs.size(), StateSpaceStructure::Entry());
  }
  for (size_t i = 0; i < s.delays.size(); ++i) {
    const auto& e = s.delays[i];
    const double d = e.parameter >= 0 ? e.value * s.params[e.parameter].value : e.value;
    if (d < 0 || d > 2.0) throw Error("structure: the delay of " + s.inputs[i] + " must be in [0, 2] s");
  }
  for (const std::string& o : s.outputs) {
    auto it = std::find(s.states.begin(), s.states.end(), o);
    if (it == s.states.end()) throw Error("structure: output '" + o + "' is not one of the states");
    s.output_state.push_back((int)(it - s.states.begin()));
  }
  for (size_t p = 0; p < s.params.size(); ++p) {
    if (!referenced[p])
      throw Error("structure: parameter '" + s.params[p].name + "' appears in neither A, B nor delays");
  }
  return s;
}

json to_json(const StateSpaceStructure& s) {
  json j;
  j["states"] = s.states;
  j["inputs"] = s.inputs;
  j["outputs"] = s.outputs;
  json ps = json::object();
  for (const auto& p : s.params) {
    json e = {{"value", p.value}, {"fixed", p.fixed}};
    if (std::isfinite(p.model)) e["model"] = p.model;
    ps[p.name] = e;
  }
  j["parameters"] = ps;
  auto entry = [&](const StateSpaceStructure::Entry& e) -> json {
    if (e.parameter < 0) return e.value;
    return (e.value < 0 ? "-" : "") + s.params[e.parameter].name;
  };
  for (const char* key : {"A", "B"}) {
    json m = json::array();
    for (const auto& row : key[0] == 'A' ? s.a : s.b) {
      json r = json::array();
      for (const auto& e : row) r.push_back(entry(e));
      m.push_back(r);
    }
    j[key] = m;
  }
  json d = json::array();
  for (const auto& e : s.delays) d.push_back(entry(e));
  j["delays"] = d;
  return j;
}

namespace {

double value_of(const StateSpaceStructure::Entry& e, const std::vector<double>& theta) {
  return e.parameter < 0 ? e.value : e.value * theta[e.parameter];
}

void matrices(const StateSpaceStructure& s, const std::vector<double>& theta, Eigen::MatrixXd* a, Eigen::MatrixXd* b,
              std::vector<double>* tau) {
  const int n = (int)s.states.size(), m = (int)s.inputs.size();
  a->resize(n, n);
  b->resize(n, m);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) (*a)(r, c) = value_of(s.a[r][c], theta);
    for (int c = 0; c < m; ++c) (*b)(r, c) = value_of(s.b[r][c], theta);
  }
  tau->clear();
  for (const auto& e : s.delays) tau->push_back(value_of(e, theta));
}

}  // namespace

std::vector<cd> state_space_response(const StateSpaceStructure& s, const std::vector<double>& theta, double w) {
  Eigen::MatrixXd a, b;
  std::vector<double> tau;
  matrices(s, theta, &a, &b, &tau);
  const int n = (int)a.rows(), m = (int)b.cols();
  Eigen::MatrixXcd sa = cd(0, w) * Eigen::MatrixXcd::Identity(n, n) - a.cast<cd>();
  const Eigen::MatrixXcd x = sa.partialPivLu().solve(b.cast<cd>());
  std::vector<cd> out(s.outputs.size() * m);
  for (size_t o = 0; o < s.outputs.size(); ++o) {
    for (int i = 0; i < m; ++i) out[o * m + i] = x(s.output_state[o], i) * std::exp(cd(0, -w * tau[i]));
  }
  return out;
}

namespace {

// Equation-error start (all states measured): at each coherent frequency the response columns
// X_i (states per unit of input i) satisfy jw X_i = A X_i + B_i e^(-jw tau_i), linear in the
// parameters of A and B. Each state's row is divided by |jw X_r| (a relative error, as the
// cost's dB) and weighted by the coherence weight. Starting the Levenberg-Marquardt search here
// rather than at the structure's values matters for coupling terms that start at 0: a pair
// whose model response is zero has no log error and no gradient to follow.
bool equation_error_start(const MimoResponse& fr, const StateSpaceStructure& st, const std::vector<int>& free,
                          double coherence_min, std::vector<double>* theta) {
  const size_t n = st.states.size(), m = st.inputs.size();
  std::vector<int> state_output(n, -1);
  for (size_t o = 0; o < st.output_state.size(); ++o) state_output[st.output_state[o]] = (int)o;
  for (int so : state_output)
    if (so < 0) return false;
  std::vector<int> col(st.params.size(), -1);
  int nc = 0;
  for (int p : free) {
    bool in_ab = false;
    for (const auto& row : st.a)
      for (const auto& e : row) in_ab = in_ab || e.parameter == p;
    for (const auto& row : st.b)
      for (const auto& e : row) in_ab = in_ab || e.parameter == p;
    if (in_ab) col[p] = nc++;
  }
  if (nc == 0) return false;
  std::vector<double> rows_re;
  std::vector<std::vector<double>> rows;
  std::vector<double> rhs;
  const std::vector<double>& th = *theta;
  for (size_t i = 0; i < m; ++i) {
    const auto band = fr.input_band(i);
    const double tau = value_of(st.delays[i], th);
    for (size_t g = 0; g < fr.w_rad_s.size(); ++g) {
      const double w = fr.w_rad_s[g];
      if (w < band.first || w > band.second) continue;
      Eigen::VectorXcd x(n);
      std::vector<double> coh(n);
      for (size_t r = 0; r < n; ++r) {
        const MimoElement& el = fr.at(state_output[r], i);
        x(r) = el.h[g];
        coh[r] = el.coherence[g];
      }
      const cd u = std::exp(cd(0, -w * tau));
      for (size_t r = 0; r < n; ++r) {
        // The row's own element and every state its row of A can involve must be coherent.
        double cmin = coh[r];
        for (size_t c = 0; c < n; ++c) {
          if (st.a[r][c].parameter >= 0 || st.a[r][c].value != 0) cmin = std::min(cmin, coh[c]);
        }
        if (cmin < coherence_min) continue;
        const double scale = std::abs(cd(0, w) * x(r));
        if (!(scale > 0)) continue;
        const double k = std::sqrt(coherence_weight(cmin)) / scale;
        std::vector<cd> coef(nc, 0.0);
        cd known = cd(0, w) * x(r);  // jw x_r - (fixed part) = sum coef theta
        bool any = false;
        for (size_t c = 0; c < n; ++c) {
          const auto& e = st.a[r][c];
          if (e.parameter >= 0 && col[e.parameter] >= 0) {
            coef[col[e.parameter]] += e.value * x(c);
            any = true;
          } else {
            known -= value_of(e, th) * x(c);
          }
        }
        const auto& e = st.b[r][i];
        if (e.parameter >= 0 && col[e.parameter] >= 0) {
          coef[col[e.parameter]] += e.value * u;
          any = true;
        } else {
          known -= value_of(e, th) * u;
        }
        if (!any) continue;
        std::vector<double> re(nc), im(nc);
        for (int q = 0; q < nc; ++q) {
          re[q] = k * coef[q].real();
          im[q] = k * coef[q].imag();
        }
        rows.push_back(re);
        rows.push_back(im);
        rhs.push_back(k * known.real());
        rhs.push_back(k * known.imag());
      }
    }
  }
  if ((int)rows.size() < 2 * nc) return false;
  Eigen::MatrixXd a((int)rows.size(), nc);
  Eigen::VectorXd b((int)rows.size());
  for (size_t r = 0; r < rows.size(); ++r) {
    for (int q = 0; q < nc; ++q) a((int)r, q) = rows[r][q];
    b((int)r) = rhs[r];
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < nc) return false;
  const Eigen::VectorXd sol = qr.solve(b);
  if (!sol.allFinite()) return false;
  for (size_t p = 0; p < col.size(); ++p) {
    if (col[p] >= 0) (*theta)[p] = sol[col[p]];
  }
  (void)rows_re;
  return true;
}

struct Point {
  size_t pair;                     // output * inputs + input
  size_t freq;                     // grid index
  double w, weight, sigma, cells;  // W_g, random error, grid points per resolution cell
  cd h;
};

// The problem over the free parameters; residuals whose squares sum to sum_pairs J.
struct Problem {
  const StateSpaceStructure& s;
  std::vector<int> free;  // parameter indices
  std::vector<Point> pts;
  std::vector<double> pair_scale;  // 20 / n of each pair
  std::vector<double> theta0;
  std::vector<double> freqs;                 // distinct grid frequencies used
  std::vector<std::vector<size_t>> at_freq;  // points per distinct frequency

  std::vector<double> full(const Eigen::VectorXd& x) const {
    std::vector<double> t = theta0;
    for (size_t k = 0; k < free.size(); ++k) t[free[k]] = x[(int)k];
    return t;
  }
  void residuals(const Eigen::VectorXd& x, Eigen::VectorXd* r) const {
    const std::vector<double> t = full(x);
    r->resize(2 * (int)pts.size());
    for (size_t f = 0; f < freqs.size(); ++f) {
      const std::vector<cd> t_model = state_space_response(s, t, freqs[f]);
      for (size_t k : at_freq[f]) {
        const Point& p = pts[k];
        const cd e = std::log(t_model[p.pair] / p.h);
        const double c = pair_scale[p.pair] * p.weight;
        const bool ok = std::isfinite(e.real()) && std::isfinite(e.imag());
        (*r)(2 * (int)k) = ok ? std::sqrt(c) * kDbPerNeper * e.real() : 1e6;
        (*r)(2 * (int)k + 1) = ok ? std::sqrt(c * kPhaseWeight) * kDegPerRad * e.imag() : 1e6;
      }
    }
  }
  void jacobian(const Eigen::VectorXd& x, Eigen::MatrixXd* jac) const {
    jac->resize(2 * (int)pts.size(), (int)free.size());
    Eigen::VectorXd rp, rm;
    for (int k = 0; k < (int)free.size(); ++k) {
      const double h = 1e-6 * std::max(std::fabs(x[k]), 1e-3);
      Eigen::VectorXd xp = x, xm = x;
      xp[k] += h;
      xm[k] -= h;
      residuals(xp, &rp);
      residuals(xm, &rm);
      jac->col(k) = (rp - rm) / (2 * h);
    }
  }
};

struct Functor : Eigen::DenseFunctor<double> {
  Functor(const Problem& p) : Eigen::DenseFunctor<double>((int)p.free.size(), 2 * (int)p.pts.size()), problem(p) {}
  int operator()(const InputType& x, ValueType& f) const {
    Eigen::VectorXd r;
    problem.residuals(x, &r);
    f = r;
    return 0;
  }
  int df(const InputType& x, JacobianType& j) const {
    Eigen::MatrixXd m;
    problem.jacobian(x, &m);
    j = m;
    return 0;
  }
  const Problem& problem;
};

}  // namespace

StateSpaceFit fit_state_space(const MimoResponse& fr, const StateSpaceStructure& st, const StateSpaceFitOptions& opt) {
  const size_t nin = st.inputs.size(), nout = st.outputs.size();
  if (fr.inputs() != nin || fr.outputs() != nout) {
    throw Error("ss: the response has " + std::to_string(fr.inputs()) + " inputs and " + std::to_string(fr.outputs()) +
                " outputs, the structure " + std::to_string(nin) + " and " + std::to_string(nout));
  }
  StateSpaceFit res;
  res.model = st;
  Problem pb{st, {}, {}, {}, st.values(), {}, {}};
  for (size_t p = 0; p < st.params.size(); ++p) {
    if (!st.params[p].fixed) pb.free.push_back((int)p);
  }
  if (pb.free.empty()) throw Error("ss: every parameter is fixed: nothing to fit");
  // A pair the structure cannot couple (its response is zero for any values) stays out.
  std::vector<bool> structural(nin * nout, false);
  {
    std::vector<double> t = st.values();
    for (size_t k = 0; k < t.size(); ++k) t[k] = t[k] + 0.37 * (1.0 + std::fabs(t[k])) * std::sin(1.0 + (double)k);
    for (int trial = 0; trial < 2; ++trial) {
      const std::vector<cd> r = state_space_response(st, trial ? st.values() : t, fr.w_rad_s[fr.w_rad_s.size() / 3]);
      for (size_t e = 0; e < r.size(); ++e) structural[e] = structural[e] || std::abs(r[e]) > 1e-12;
    }
  }
  pb.pair_scale.assign(nin * nout, 0.0);
  std::map<size_t, size_t> freq_index;
  for (size_t o = 0; o < nout; ++o) {
    for (size_t i = 0; i < nin; ++i) {
      const size_t e = o * nin + i;
      PairFit pf;
      pf.input = st.inputs[i];
      pf.output = st.outputs[o];
      const auto band = fr.input_band(i);
      const MimoElement& el = fr.at(o, i);
      std::vector<size_t> use;
      for (size_t g = 0; g < fr.w_rad_s.size(); ++g) {
        const double w = fr.w_rad_s[g];
        if (w < band.first * (1 - 1e-9) || w > band.second * (1 + 1e-9)) continue;
        if (el.coherence[g] >= opt.coherence_min && std::abs(el.h[g]) > 0) use.push_back(g);
      }
      pf.points = (int)use.size();
      pf.used = structural[e] && (int)use.size() >= opt.min_points;
      if (pf.used) {
        pb.pair_scale[e] = 20.0 / (double)use.size();
        for (size_t g : use) {
          const double cells = el.points_per_cell[g];
          pb.pts.push_back(
              {e, g, fr.w_rad_s[g], coherence_weight(el.coherence[g]), el.random_error[g], cells, el.h[g]});
        }
      }
      res.pairs.push_back(pf);
    }
  }
  int used_pairs = 0;
  for (const PairFit& p : res.pairs) used_pairs += p.used;
  if (used_pairs == 0 || pb.pts.size() < 2 * pb.free.size()) {
    res.refused = true;
    res.refusal = "no input/output pair has " + std::to_string(opt.min_points) +
                  " frequencies with partial coherence >= " + fmt(opt.coherence_min, 2) +
                  " in its input's band: nothing to fit";
    return res;
  }
  for (size_t k = 0; k < pb.pts.size(); ++k) {
    auto it = freq_index.find(pb.pts[k].freq);
    if (it == freq_index.end()) {
      it = freq_index.emplace(pb.pts[k].freq, pb.freqs.size()).first;
      pb.freqs.push_back(pb.pts[k].w);
      pb.at_freq.emplace_back();
    }
    pb.at_freq[it->second].push_back(k);
  }

  // Two starts: the structure's values and the equation-error estimate; the lower cost wins.
  std::vector<Eigen::VectorXd> starts;
  Eigen::VectorXd x0((int)pb.free.size());
  for (size_t k = 0; k < pb.free.size(); ++k) x0[(int)k] = pb.theta0[pb.free[k]];
  starts.push_back(x0);
  std::vector<double> eq = pb.theta0;
  if (equation_error_start(fr, st, pb.free, opt.coherence_min, &eq)) {
    Eigen::VectorXd x1 = x0;
    for (size_t k = 0; k < pb.free.size(); ++k) x1[(int)k] = eq[pb.free[k]];
    starts.push_back(x1);
  }
  Eigen::VectorXd x;
  double best = INFINITY;
  for (Eigen::VectorXd xs : starts) {
    Functor f(pb);
    Eigen::LevenbergMarquardt<Functor> lm(f);
    lm.setXtol(1e-10);
    lm.setFtol(1e-10);
    lm.setMaxfev(400);
    lm.minimize(xs);
    Eigen::VectorXd r;
    pb.residuals(xs, &r);
    const double j = r.squaredNorm();
    if (xs.allFinite() && j < best) {
      best = j;
      x = xs;
      res.iterations = (int)lm.iterations();
    }
  }
  if (x.size() == 0) x = x0;
  if (!x.allFinite()) {
    res.refused = true;
    res.refusal = "the fit diverged from the structure's starting values: give values nearer the craft's";
    return res;
  }
  const std::vector<double> theta = pb.full(x);
  for (size_t p = 0; p < theta.size(); ++p) res.model.params[p].value = theta[p];

  // Per-pair costs at the solution, also for the pairs left out (CIFER reports them too).
  double total = 0;
  for (size_t o = 0; o < nout; ++o) {
    for (size_t i = 0; i < nin; ++i) {
      PairFit& pf = res.pairs[o * nin + i];
      const MimoElement& el = fr.at(o, i);
      const auto band = fr.input_band(i);
      double sum = 0;
      int n = 0;
      for (size_t g = 0; g < fr.w_rad_s.size(); ++g) {
        const double w = fr.w_rad_s[g];
        if (w < band.first * (1 - 1e-9) || w > band.second * (1 + 1e-9)) continue;
        if (!(el.coherence[g] >= opt.coherence_min) || !(std::abs(el.h[g]) > 0)) continue;
        const cd e = std::log(state_space_response(st, theta, w)[o * nin + i] / el.h[g]);
        const double dm = kDbPerNeper * e.real(), dp = kDegPerRad * e.imag();
        sum += coherence_weight(el.coherence[g]) * (dm * dm + kPhaseWeight * dp * dp);
        ++n;
      }
      pf.cost_J = n > 0 && std::isfinite(sum) ? 20.0 / n * sum : NAN;
      if (pf.used) total += pf.cost_J;
    }
  }
  res.cost_ave = total / used_pairs;

  // Cramer-Rao bounds: covariance of this estimator for each point's random error, counted
  // once per resolution cell (the grid samples each cell `cells` times).
  Eigen::MatrixXd jac;
  pb.jacobian(x, &jac);
  Eigen::VectorXd var(jac.rows());
  for (size_t k = 0; k < pb.pts.size(); ++k) {
    const Point& p = pb.pts[k];
    const double c = pb.pair_scale[p.pair] * p.weight;
    const double sig = std::isfinite(p.sigma) ? p.sigma : 10.0;
    var(2 * (int)k) = c * std::pow(kDbPerNeper * sig, 2) * p.cells;
    var(2 * (int)k + 1) = c * kPhaseWeight * std::pow(kDegPerRad * sig, 2) * p.cells;
  }
  const Eigen::MatrixXd jtj = jac.transpose() * jac;
  const Eigen::MatrixXd meat = jac.transpose() * var.asDiagonal() * jac;
  const int nf = (int)pb.free.size();
  // CIFER's order (Tischler & Remple ch. 12): insensitive parameters first - each moved alone
  // changes the cost by less than the noise over more than 10 % of its value - then the
  // Cramer-Rao bounds of the rest with those held. A parameter the data do not excite has a
  // near-zero Jacobian column whose direction is arbitrary; left in the inverse it removes
  // information from the well-excited ones beside it (the Schur complement does not shrink
  // with the column), so that on uncoupled data every direct derivative read as undetermined.
  std::vector<double> ins(nf);
  std::vector<int> kept;  // indices into free of the sensitive parameters
  for (int k = 0; k < nf; ++k) {
    const double d = jtj(k, k);
    ins[k] = d > 0 ? std::sqrt(meat(k, k)) / d : INFINITY;
    if (ins[k] <= 0.1 * std::fabs(theta[pb.free[k]])) kept.push_back(k);
  }
  auto sandwich = [&](const std::vector<int>& set, Eigen::MatrixXd* cov) {
    const int n = (int)set.size();
    Eigen::MatrixXd a(n, n), m(n, n);
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) a(r, c) = jtj(set[r], set[c]), m(r, c) = meat(set[r], set[c]);
    Eigen::FullPivLU<Eigen::MatrixXd> lu(a);
    if (n == 0 || !lu.isInvertible()) return false;
    const Eigen::MatrixXd inv = lu.inverse();
    *cov = inv * m * inv;
    return true;
  };
  std::vector<int> all(nf);
  for (int k = 0; k < nf; ++k) all[k] = k;
  Eigen::MatrixXd cov_all, cov_kept;
  const bool invertible = sandwich(all, &cov_all);
  const bool kept_ok = sandwich(kept, &cov_kept);
  res.correlated_with.assign(st.params.size(), "");
  for (size_t p = 0; p < st.params.size(); ++p) {
    Parameter par;
    par.name = st.params[p].name;
    par.value = theta[p];
    par.fixed = st.params[p].fixed;
    auto it = std::find(pb.free.begin(), pb.free.end(), (int)p);
    if (it != pb.free.end()) {
      const int k = (int)(it - pb.free.begin());
      const auto in_kept = std::find(kept.begin(), kept.end(), k);
      const bool sensitive = in_kept != kept.end();
      par.insensitivity = ins[k];
      // The set the bound is taken over: the sensitive parameters (this one among them), or
      // for an insensitive one all of them (it is named either way).
      const std::vector<int>& set = sensitive && kept_ok ? kept : all;
      const Eigen::MatrixXd* cov = sensitive && kept_ok ? &cov_kept : (invertible ? &cov_all : nullptr);
      const int kk = sensitive && kept_ok ? (int)(in_kept - kept.begin()) : k;
      par.cr_bound = cov && (*cov)(kk, kk) > 0 ? std::sqrt((*cov)(kk, kk)) : INFINITY;
      if (cov) {
        double strongest = 0;
        for (int q = 0; q < (int)set.size(); ++q) {
          if (q == kk || !((*cov)(q, q) > 0) || !((*cov)(kk, kk) > 0)) continue;
          const double r = std::fabs((*cov)(kk, q)) / std::sqrt((*cov)(kk, kk) * (*cov)(q, q));
          if (r > strongest) {
            strongest = r;
            res.correlated_with[p] = st.params[pb.free[set[q]]].name;
          }
        }
      }
      const double a = std::fabs(par.value);
      if (!sensitive || !(par.cr_bound <= 0.2 * a)) {
        std::string why = par.name + " (CR " + fmt(100 * par.cr_bound / a, 3) + " %, insensitivity " +
                          fmt(100 * par.insensitivity / a, 3) + " %";
        if (!sensitive) why += ", insensitive: the data hardly excite it";
        else if (!res.correlated_with[p].empty()) why += ", correlated with " + res.correlated_with[p];
        res.undetermined.push_back(why + ")");
      }
    }
    res.parameters.push_back(par);
  }
  if (!invertible)
    res.warnings.push_back("the parameters are not all identifiable from these pairs (singular information matrix)");
  for (const PairFit& p : res.pairs) {
    if (p.used && p.cost_J > 200) {
      res.warnings.push_back(p.output + "/" + p.input + ": J = " + fmt(p.cost_J) +
                             " > 200: the structure misses this response");
    }
  }
  if (res.cost_ave > kAcceptableCost) res.warnings.push_back("J_ave = " + fmt(res.cost_ave) + " > 100");
  Eigen::MatrixXd a, b;
  std::vector<double> tau;
  matrices(st, theta, &a, &b, &tau);
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(a).eigenvalues();
  for (int k = 0; k < ev.size(); ++k) {
    if (ev(k).real() > 1e-9) {
      res.warnings.push_back("the identified A has an unstable eigenvalue " + fmt(ev(k).real()) +
                             (ev(k).imag() != 0 ? " +/- " + fmt(std::fabs(ev(k).imag())) + "j" : std::string()));
      break;
    }
  }
  for (size_t i = 0; i < tau.size(); ++i) {
    if (tau[i] < 0)
      res.warnings.push_back("the delay of " + st.inputs[i] + " went negative (" + fmt(tau[i]) + " s): fix it at 0");
  }
  return res;
}

json to_json(const StateSpaceFit& fit) {
  json j;
  json model = to_json(fit.model);
  for (size_t p = 0; p < fit.parameters.size(); ++p) {
    const Parameter& par = fit.parameters[p];
    json& e = model["parameters"][par.name];
    if (par.fixed) continue;
    auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
    const double a = std::fabs(par.value);
    e["cr_bound"] = num(par.cr_bound);
    e["insensitivity"] = num(par.insensitivity);
    e["cr_percent"] = num(100 * par.cr_bound / a);
    e["insensitivity_percent"] = num(100 * par.insensitivity / a);
    if (!fit.correlated_with[p].empty()) e["correlated_with"] = fit.correlated_with[p];
  }
  j["state_space"] = model;
  json pairs = json::array();
  for (const PairFit& p : fit.pairs) {
    pairs.push_back({{"input", p.input},
                     {"output", p.output},
                     {"used", p.used},
                     {"points", p.points},
                     {"cost_J", std::isfinite(p.cost_J) ? json(p.cost_J) : json(nullptr)}});
  }
  j["pairs"] = pairs;
  j["cost_ave"] = fit.cost_ave;
  j["undetermined"] = fit.undetermined;
  j["warnings"] = fit.warnings;
  j["refused"] = fit.refused;
  if (fit.refused) j["refusal"] = fit.refusal;
  return j;
}

std::vector<std::vector<double>> simulate_state_space(const StateSpaceStructure& s,
                                                      const std::vector<std::vector<double>>& u, double dt) {
  Eigen::MatrixXd a, b;
  std::vector<double> tau;
  matrices(s, s.values(), &a, &b, &tau);
  const int n = (int)a.rows(), m = (int)b.cols();
  if ((int)u.size() != m)
    throw Error("simulate: " + std::to_string(u.size()) + " inputs for a model of " + std::to_string(m));
  const size_t len = u.empty() ? 0 : u[0].size();
  // Sub-steps of dt/10 resolve the delays to a twentieth of a step; each sub-step holds the
  // delayed, held input (exact zoh on the sub-step).
  const int sub = 10;
  const double h = dt / sub;
  Eigen::MatrixXd big = Eigen::MatrixXd::Zero(n + m, n + m);
  big.topLeftCorner(n, n) = a * h;
  big.topRightCorner(n, m) = b * h;
  // exp by scaling and squaring of a Taylor series (small h: converges fast).
  Eigen::MatrixXd e = Eigen::MatrixXd::Identity(n + m, n + m), term = e;
  int squarings = 0;
  double norm = big.lpNorm<Eigen::Infinity>();
  while (norm > 0.5) {
    norm /= 2;
    ++squarings;
  }
  const Eigen::MatrixXd scaled = big / std::pow(2.0, squarings);
  for (int k = 1; k < 20; ++k) {
    term = term * scaled / k;
    e += term;
  }
  for (int k = 0; k < squarings; ++k) e = e * e;
  const Eigen::MatrixXd phi = e.topLeftCorner(n, n), gam = e.topRightCorner(n, m);
  std::vector<std::vector<double>> y(s.outputs.size(), std::vector<double>(len, 0.0));
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n), uk(m);
  for (size_t k = 0; k < len; ++k) {
    for (size_t o = 0; o < s.outputs.size(); ++o) y[o][k] = x(s.output_state[o]);
    for (int q = 0; q < sub; ++q) {
      const double t = ((double)k + (q + 0.5) / sub) * dt;
      for (int i = 0; i < m; ++i) {
        const double td = t - std::max(0.0, tau[i]);
        const long idx = (long)std::floor(td / dt + 1e-9);
        uk(i) = u[i][(size_t)std::min<long>((long)len - 1, std::max<long>(0, idx))];
      }
      x = phi * x + gam * uk;
    }
    if (!x.allFinite()) throw Error("the model's simulated output is not finite on this log (it overflows)");
  }
  return y;
}

}  // namespace sysid
