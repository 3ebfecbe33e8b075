// SPDX-License-Identifier: BSD-3-Clause
// Reports: JSON, a one-line model description, and the PNG figures.
#include <cmath>
#include <sstream>

#include "cli_io.h"
#include "plot.h"
#include "sysid.h"

namespace sysid {
namespace {

constexpr double kDegPerRad = 57.29577951308232;

std::string num_str(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

std::string poly_str(const std::vector<double>& p) {
  std::string out;
  const int n = (int)p.size() - 1;
  for (int i = 0; i <= n; ++i) {
    const double c = p[i];
    const int k = n - i;
    if (c == 0 && !(n == 0)) continue;
    const double a = std::fabs(c);
    std::string term;
    if (k == 0 || a != 1.0) term = num_str(a);
    if (k >= 1) term += (term.empty() ? "" : " ") + std::string("s");
    if (k >= 2) term += "^" + std::to_string(k);
    if (out.empty()) {
      out = (c < 0 ? "-" : "") + term;
    } else {
      out += (c < 0 ? " - " : " + ") + term;
    }
  }
  return out.empty() ? "0" : out;
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// Unwrapped model phase on the response's grid, shifted by whole turns to sit on the measured
// phase at the first fitted frequency.
std::vector<double> model_phase(const FrequencyResponse& fr, const FitResult& fit) {
  size_t at = 0;
  while (at < fit.used.size() && !fit.used[at]) ++at;
  if (at >= fr.w_rad_s.size()) return unwrapped_phase_deg(fit.model, fr.w_rad_s, 0, fr.w_rad_s.size());
  return unwrapped_phase_deg(fit.model, fr.w_rad_s, fr.phase_deg[at], at);
}

}  // namespace

std::vector<double> unwrapped_phase_deg(const TransferFunction& model, const std::vector<double>& w_rad_s,
                                        double near_deg, size_t at) {
  std::vector<double> ph(w_rad_s.size());
  double prev = 0;
  for (size_t i = 0; i < ph.size(); ++i) {
    double p = std::arg(model.response(w_rad_s[i])) * kDegPerRad;
    if (i > 0) p += 360.0 * std::round((prev - p) / 360.0);
    ph[i] = prev = p;
  }
  if (at < ph.size()) {
    const double shift = 360.0 * std::round((near_deg - ph[at]) / 360.0);
    for (double& p : ph) p += shift;
  }
  return ph;
}

std::string describe(const TransferFunction& m) {
  std::string s = "(" + poly_str(m.num) + ") / (" + poly_str(m.den) + ")";
  if (m.delay_s != 0) s += " e^(-" + num_str(m.delay_s) + " s)";
  return s;
}

nlohmann::json to_json(const FrequencyResponse& fr, const FitResult& fit) {
  nlohmann::json j;
  j["refused"] = fit.refused;
  if (fit.refused) j["refusal"] = fit.refusal;
  j["quality"] = fit.quality;
  if (fit.refused) {
    j["num"] = nlohmann::json::array();
    j["den"] = nlohmann::json::array();
    j["delay_s"] = nullptr;
    j["cost_J"] = nullptr;
  } else {
    j["num"] = fit.model.num;
    j["den"] = fit.model.den;
    j["delay_s"] = fit.model.delay_s;
    j["cost_J"] = fit.cost_J;
    j["model"] = describe(fit.model);
  }
  j["coherence_mean"] = fit.coherence_mean;
  j["band_rad_s"] = {fit.band_lo_rad_s, fit.band_hi_rad_s};
  j["points_in_band"] = fit.points_in_band;
  j["points_used"] = fit.points_used;
  nlohmann::json params = nlohmann::json::array();
  for (const Parameter& p : fit.parameters) {
    nlohmann::json q;
    q["name"] = p.name;
    q["value"] = p.value;
    q["fixed"] = p.fixed;
    if (!p.fixed) {
      const double a = std::fabs(p.value);
      q["cr_bound"] = number_or_null(p.cr_bound);
      q["cr_percent"] = number_or_null(a > 0 ? 100 * p.cr_bound / a : INFINITY);
      q["insensitivity"] = number_or_null(p.insensitivity);
      q["insensitivity_percent"] = number_or_null(a > 0 ? 100 * p.insensitivity / a : INFINITY);
    }
    params.push_back(q);
  }
  j["parameters"] = params;
  nlohmann::json poles = nlohmann::json::array(), zeros = nlohmann::json::array();
  for (const auto& p : fit.poles) poles.push_back({p.real(), p.imag()});
  for (const auto& z : fit.zeros) zeros.push_back({z.real(), z.imag()});
  j["poles"] = poles;
  j["zeros"] = zeros;
  j["warnings"] = fit.warnings;
  j["input_hold"] = to_string(fr.hold);
  j["dt_s"] = fr.dt_s;
  j["windows_s"] = fr.windows_s;
  j["window_averages"] = fr.averages;
  j["frequencies_rad_s"] = fr.w_rad_s;
  j["magnitude_db"] = fr.magnitude_db;
  j["phase_deg"] = fr.phase_deg;
  j["coherence"] = fr.coherence;
  std::vector<nlohmann::json> err;
  for (double e : fr.random_error) err.push_back(number_or_null(e));
  j["random_error"] = err;
  j["used"] = fit.used;
  if (!fit.refused) {
    std::vector<double> mag;
    for (double w : fr.w_rad_s) mag.push_back(20.0 * std::log10(std::abs(fit.model.response(w))));
    j["model_magnitude_db"] = mag;
    j["model_phase_deg"] = model_phase(fr, fit);
  }
  return j;
}

nlohmann::json to_json(const Validation& v) {
  nlohmann::json j;
  j["samples"] = v.t_s.size();
  j["t0_s"] = v.t_s.empty() ? 0.0 : v.t_s.front();
  j["t1_s"] = v.t_s.empty() ? 0.0 : v.t_s.back();
  j["input_trim"] = v.input_trim;
  j["output_bias"] = v.output_bias;
  j["rms_error"] = v.rms_error;
  j["nrmse"] = number_or_null(v.nrmse);
  j["theil"] = number_or_null(v.theil);
  j["peak_error"] = v.peak_error;
  j["peak_error_t_s"] = v.peak_error_t_s;
  j["measured_peak"] = v.measured_peak;
  return j;
}

nlohmann::json fit_json(const FrequencyResponse& fr, const FitResult& fit, const FitSource& source) {
  nlohmann::json j = to_json(fr, fit);
  j["csv"] = source.csv;
  j["input"] = source.input;
  j["output"] = source.output;
  if (source.segment) {
    j["window_s"] = {source.segment->t_s.front(), source.segment->t_s.back()};
    j["samples"] = source.segment->t_s.size();
    j["resampled"] = source.segment->resampled;
  } else {
    j["window_s"] = nlohmann::json::array();
    j["samples"] = 0;
    j["resampled"] = false;
  }
  return j;
}

TransferFunction model_from_json(const nlohmann::json& j, InputHold* hold) {
  if (!j.is_object()) throw Error("model: the JSON is not an object");
  // Every key a fit writes, refused or not: the keys of an accepted fit with one parameter.
  static const nlohmann::json known = [] {
    FitResult fit;
    fit.parameters.push_back(Parameter{});
    FitResult refused;
    refused.refused = true;
    nlohmann::json k = fit_json(FrequencyResponse(), fit, FitSource());
    k.update(fit_json(FrequencyResponse(), refused, FitSource()));
    return k;
  }();
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!known.contains(it.key())) {
      throw Error("model: unknown key " + cli_io::excerpt(it.key()) +
                  " (a model has num, den, delay_s and input_hold, as quad-sysid fit --json writes)");
    }
  }
  if (j.value("refused", false)) {
    throw Error("model: that fit was refused (" + j.value("refusal", std::string("no reason recorded")) + ")");
  }
  TransferFunction m;
  try {
    m.num = j.at("num").get<std::vector<double>>();
    m.den = j.at("den").get<std::vector<double>>();
    m.delay_s = j.contains("delay_s") && !j["delay_s"].is_null() ? j["delay_s"].get<double>() : 0.0;
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("model: num, den and delay_s must be numbers (") + e.what() + ")");
  }
  if (j.contains("input_hold")) {
    if (!j["input_hold"].is_string()) throw Error("model: input_hold must be \"zoh\" or \"sampled\"");
    const std::string name = j["input_hold"].get<std::string>();
    if (name != "zoh" && name != "sampled") {
      throw Error("model: input_hold " + cli_io::excerpt(name) + ": expected zoh or sampled");
    }
    if (hold) *hold = input_hold_from_string(name);
  }
  check_model(m);
  return m;
}

void plot_bode(const std::string& png_path, const FrequencyResponse& fr, const FitResult& fit,
               const std::string& title) {
  plot::Figure f;
  f.title = title;
  f.height_px = 900;
  plot::Panel mag{"magnitude", "frequency (rad/s)", "dB", true, false, 0, 0, {}};
  plot::Panel ph{"phase", "frequency (rad/s)", "deg", true, false, 0, 0, {}};
  plot::Panel coh{"coherence", "frequency (rad/s)", "g2", true, false, 0, 1.05, {}};
  // Measured points: those the fit used, and the others that carry some coherence (below
  // 0.3 the response is mostly noise and would only stretch the axes).
  plot::Series m_used{"measured, fitted (in band, g2 >= 0.6)", {}, {}, "points", 2};
  plot::Series p_used{"measured, fitted", {}, {}, "points", 2};
  plot::Series m_other{"measured, not fitted (g2 >= 0.3)", {}, {}, "points", 1};
  plot::Series p_other{"measured, not fitted", {}, {}, "points", 1};
  plot::Series c_meas{"coherence (composite)", {}, {}, "lines", 2};
  for (size_t i = 0; i < fr.w_rad_s.size(); ++i) {
    c_meas.x.push_back(fr.w_rad_s[i]);
    c_meas.y.push_back(fr.coherence[i]);
    if (!(fr.gxx[i] > 0) || std::abs(fr.h[i]) == 0) continue;
    const bool used = i < fit.used.size() && fit.used[i];
    if (!used && fr.coherence[i] < 0.3) continue;
    plot::Series& m = used ? m_used : m_other;
    plot::Series& p = used ? p_used : p_other;
    m.x.push_back(fr.w_rad_s[i]);
    m.y.push_back(fr.magnitude_db[i]);
    p.x.push_back(fr.w_rad_s[i]);
    p.y.push_back(fr.phase_deg[i]);
  }
  for (plot::Series* s : {&m_used, &m_other}) {
    if (!s->x.empty()) mag.series.push_back(*s);
  }
  for (plot::Series* s : {&p_used, &p_other}) {
    if (!s->x.empty()) ph.series.push_back(*s);
  }
  if (!fit.refused) {
    // The model over the fit band and half an octave either side.
    const std::vector<double> phase = model_phase(fr, fit);
    plot::Series m_mod{"model " + describe(fit.model), {}, {}, "lines", 2};
    plot::Series p_mod{"model", {}, {}, "lines", 2};
    for (size_t i = 0; i < fr.w_rad_s.size(); ++i) {
      const double w = fr.w_rad_s[i];
      if (w < fit.band_lo_rad_s / 1.4 || w > fit.band_hi_rad_s * 1.4) continue;
      m_mod.x.push_back(w);
      m_mod.y.push_back(20.0 * std::log10(std::abs(fit.model.response(w))));
      p_mod.x.push_back(w);
      p_mod.y.push_back(phase[i]);
    }
    if (!m_mod.x.empty()) {
      mag.series.push_back(m_mod);
      ph.series.push_back(p_mod);
    }
  }
  coh.series.push_back(c_meas);
  coh.series.push_back({"0.6 (fit threshold)", {fr.w_rad_s.front(), fr.w_rad_s.back()}, {0.6, 0.6}, "lines", 1});
  // The frequency axis spans the estimated points, not the next whole decades.
  for (plot::Panel* p : {&mag, &ph, &coh}) {
    p->x_min = fr.w_rad_s.front();
    p->x_max = fr.w_rad_s.back();
  }
  f.panels = {coh};
  if (!mag.series.empty()) f.panels = {mag, ph, coh};
  std::string err;
  if (!plot::render_png(png_path, f, &err)) throw Error(err);
}

void plot_validation(const std::string& png_path, const Validation& v, const std::string& title,
                     const std::string& input_name, const std::string& output_name) {
  plot::Figure f;
  f.title = title;
  f.height_px = 900;
  std::vector<double> err(v.t_s.size());
  for (size_t i = 0; i < err.size(); ++i) err[i] = v.measured[i] - v.predicted[i];
  plot::Panel in{input_name + " (less its trim " + num_str(v.input_trim) + ")",
                 "time (s)",
                 input_name,
                 false,
                 false,
                 0,
                 0,
                 {{input_name, v.t_s, v.input, "lines", 2}}};
  plot::Panel out{
      output_name, "time (s)",
      output_name, false,
      false,       0,
      0,           {{"measured", v.t_s, v.measured, "lines", 2}, {"model", v.t_s, v.predicted, "lines", 2}}};
  plot::Panel e{"error (measured - model): Theil U " + num_str(v.theil) + ", NRMSE " + num_str(v.nrmse),
                "time (s)",
                output_name,
                false,
                false,
                0,
                0,
                {{"error", v.t_s, err, "lines", 1}}};
  f.panels = {in, out, e};
  std::string msg;
  if (!plot::render_png(png_path, f, &msg)) throw Error(msg);
}

}  // namespace sysid
