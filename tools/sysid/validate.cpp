// SPDX-License-Identifier: BSD-3-Clause
// Time-domain validation (CIFER VERIFY): the identified model, with its delay, driven by the
// logged input of another manoeuvre, against the logged output.
#include <algorithm>
#include <cmath>

#include "sysid.h"

namespace sysid {
namespace {

// The model predicts deviations from trim; the one output bias that fits best is the trim.
// Fills predicted, output_bias and the figures.
void score(const std::vector<double>& measured, const std::vector<double>& sim, Validation* out) {
  Validation& v = *out;
  const size_t n = measured.size();
  double bias = 0;
  for (size_t i = 0; i < n; ++i) bias += measured[i] - sim[i];
  v.output_bias = bias / (double)n;

  double e2 = 0, y2 = 0, p2 = 0, ymean = 0;
  for (double y : measured) ymean += y;
  ymean /= (double)n;
  double var = 0;
  v.predicted.resize(n);
  for (size_t i = 0; i < n; ++i) {
    v.predicted[i] = sim[i] + v.output_bias;
    const double e = measured[i] - v.predicted[i];
    e2 += e * e;
    const double dev = measured[i] - v.output_bias;
    y2 += dev * dev;
    p2 += sim[i] * sim[i];
    var += (measured[i] - ymean) * (measured[i] - ymean);
    if (std::fabs(e) > v.peak_error) {
      v.peak_error = std::fabs(e);
      v.peak_error_t_s = v.t_s[i];
    }
    v.measured_peak = std::max(v.measured_peak, std::fabs(dev));
  }
  // Figures of null would look like a result: a model whose response overflows is no model.
  if (!std::isfinite(e2) || !std::isfinite(p2) || !std::isfinite(v.output_bias)) {
    throw Error("the model's simulated output is not finite on this log (it overflows): check the model");
  }
  v.rms_error = std::sqrt(e2 / (double)n);
  v.nrmse = var > 0 ? std::sqrt(e2 / var) : INFINITY;
  const double denom = std::sqrt(y2 / (double)n) + std::sqrt(p2 / (double)n);
  v.theil = denom > 0 ? v.rms_error / denom : INFINITY;
}

}  // namespace

Validation validate(const TransferFunction& model, const Segment& seg, InputHold hold, double trim_s) {
  check_model(model);
  const size_t n = seg.input.size();
  if (n < 3 || seg.output.size() != n || seg.t_s.size() != n) throw Error("validate: the segment is too short");
  if (!(trim_s >= 0) || !std::isfinite(trim_s)) throw Error("validate: --trim must be >= 0");
  const size_t n_trim = std::min(n, std::max<size_t>(1, (size_t)std::lround(trim_s / seg.dt_s)));

  Validation v;
  v.t_s = seg.t_s;
  v.measured = seg.output;
  for (size_t i = 0; i < n_trim; ++i) v.input_trim += seg.input[i];
  v.input_trim /= (double)n_trim;
  std::vector<double> du(n);
  for (size_t i = 0; i < n; ++i) du[i] = seg.input[i] - v.input_trim;
  v.input = du;
  score(seg.output, simulate(model, du, seg.dt_s, hold), &v);
  return v;
}

}  // namespace sysid

namespace sysid {

std::vector<Validation> validate_state_space(const StateSpaceStructure& model, const MimoRecord& record, double dt_s,
                                             double trim_s) {
  const size_t n = record.t_s.size();
  if (n < 3) throw Error("validate: the segment is too short");
  if (!(trim_s >= 0) || !std::isfinite(trim_s)) throw Error("validate: --trim must be >= 0");
  const size_t n_trim = std::min(n, std::max<size_t>(1, (size_t)std::lround(trim_s / dt_s)));
  std::vector<std::vector<double>> du = record.inputs;
  std::vector<double> trims;
  for (auto& u : du) {
    double m = 0;
    for (size_t i = 0; i < n_trim; ++i) m += u[i];
    m /= (double)n_trim;
    for (double& x : u) x -= m;
    trims.push_back(m);
  }
  const std::vector<std::vector<double>> sim = simulate_state_space(model, du, dt_s);
  std::vector<Validation> out;
  for (size_t o = 0; o < record.outputs.size(); ++o) {
    Validation v;
    v.t_s = record.t_s;
    v.measured = record.outputs[o];
    v.input = du.empty() ? std::vector<double>() : du[0];
    v.input_trim = trims.empty() ? 0.0 : trims[0];
    score(record.outputs[o], sim[o], &v);
    out.push_back(v);
  }
  return out;
}

}  // namespace sysid
