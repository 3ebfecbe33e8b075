// SPDX-License-Identifier: BSD-3-Clause
#include "flight_report.h"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>

#include "airframe.h"
#include "cli_io.h"
#include "cli_text.h"
#include "hover_structure.h"
#include "laws.h"
#include "params.h"
#include "plot.h"
#include "predict.h"
#include "sysid.h"

namespace sysid {
namespace {

constexpr int kScriptFlag = 0x20;  // flags bit 5: a script runs (firmware/log_task.cpp)
enum Kind { kNone = 0, kChirp = 1, kDoublet = 2, kMission = 3 };
const char* kind_name(int k) {
  return k == kChirp ? "chirp" : k == kDoublet ? "doublet" : k == kMission ? "mission" : "script";
}

struct Axis {
  const char* name;
  const char* setpoint;  // the identification input: the setpoint the law was given
  const char* output;    // the estimate the law closed on (the log's angle or rate)
  const char* unit;
  bool angle;
  TransferFunction paper;  // the paper's identified model (Ji & Turkoglu 2015, Eqs. RollTF-YawTF)
};
const Axis kAxes[3] = {
    {"roll", "roll_sp_rad", "roll_rad", "rad", true, {{2.305, 0}, {1, 3.894, 3.967}, 0.197}},
    {"pitch", "pitch_sp_rad", "pitch_rad", "rad", true, {{2.008, 0}, {1, 3.206, 4.058}, 0.2}},
    {"yaw", "yaw_rate_sp", "r_rad_s", "rad/s", false, {{10.68, 138.8}, {1, 11.64, 163.8}, 0.0592}},
};

struct Span {
  int kind = kChirp, axis = 0;
  size_t row0 = 0, row1 = 0;  // inclusive
  double t0 = 0, t1 = 0;
};

double wrap180(double d) { return d - 360.0 * std::round(d / 360.0); }

int mode_of(const std::vector<double>& c, size_t a, size_t b) {
  std::map<int, int> n;
  for (size_t i = a; i <= b; ++i) {
    if (std::isfinite(c[i])) ++n[(int)std::lround(c[i])];
  }
  int best = 0, count = -1;
  for (auto& kv : n) {
    if (kv.second > count) best = kv.first, count = kv.second;
  }
  return best;
}

const std::vector<double>& need(const Table& t, const std::string& name, const char* why) {
  const int c = t.find(name);
  if (c < 0)
    throw cli_io::BadInput(t.source + ": no column " + cli_io::excerpt(name) + " (" + why +
                           "; quad-log csv writes it)");
  return t.columns[c];
}

std::vector<Span> find_segments(const Table& t, const std::string& time) {
  const auto& ts = need(t, time, "time");
  const auto& flags = need(t, "flags", "bit 5 marks the script");
  const auto& axis = need(t, "script_axis", "which axis the script excites");
  const int kc = t.find("script_kind");
  std::vector<Span> out;
  size_t i = 0;
  while (i < t.rows()) {
    const bool on = std::isfinite(flags[i]) && ((long)flags[i] & kScriptFlag);
    if (!on) {
      ++i;
      continue;
    }
    size_t j = i;
    while (j + 1 < t.rows() && std::isfinite(flags[j + 1]) && ((long)flags[j + 1] & kScriptFlag)) ++j;
    Span s;
    s.row0 = i;
    s.row1 = j;
    s.t0 = ts[i];
    s.t1 = ts[j];
    s.axis = mode_of(axis, i, j);
    // Without script_kind (firmware before the run-time programme) every script is a chirp.
    s.kind = kc < 0 ? kChirp : mode_of(t.columns[kc], i, j);
    out.push_back(s);
    i = j + 1;
  }
  return out;
}

std::string time_column(const Table& t) {
  for (const char* n : {"t_s", "time_s", "t", "time"}) {
    if (t.find(n) >= 0) return n;
  }
  throw cli_io::BadInput(t.source + ": no time column (t_s, time_s, t or time)");
}

Segment segment_of(const Table& t, const std::string& time, const Span& s, const std::string& in,
                   const std::string& out, bool varying) {
  SegmentRequest r;
  r.input = in;
  r.output = out;
  r.time = time;
  r.has_t0 = r.has_t1 = true;
  r.t0_s = s.t0;
  r.t1_s = s.t1;
  r.min_samples = 64;
  r.require_varying_output = varying;
  return extract_segment(t, r);
}

struct Structure {
  std::string name;
  FitOptions options;
};
std::vector<Structure> structures(const Axis& a) {
  std::vector<Structure> v;
  FitOptions o;
  o.fit_delay = true;
  o.delay_max_s = 0.3;
  if (a.angle) {
    o.num_order = 0;
    o.den_order = 2;
    v.push_back({"2nd order K/(s^2+a1 s+a0)", o});
    o.num_order = 1;
    o.fixed = {{"b0", 0.0}};
    v.push_back({"paper form b s/(s^2+a1 s+a0)", o});
  } else {
    o.num_order = 1;
    o.den_order = 2;
    v.push_back({"paper form (b1 s+b0)/(s^2+a1 s+a0)", o});
  }
  return v;
}

struct Match {
  double max_db = 0, max_deg = 0, rms_db = 0, rms_deg = 0;
  double worst_db_w = 0, worst_deg_w = 0;
  int points = 0;
};
// Measured flight response against the model's, point by point where the flight's coherence
// passes the fit threshold within the fit band.
Match compare(const FrequencyResponse& flight, const FitResult& fit, const FrequencyResponse& model) {
  Match m;
  for (size_t i = 0; i < flight.w_rad_s.size() && i < model.w_rad_s.size(); ++i) {
    if (!(i < fit.used.size() && fit.used[i])) continue;
    const double db = flight.magnitude_db[i] - model.magnitude_db[i];
    const double deg = wrap180(flight.phase_deg[i] - model.phase_deg[i]);
    if (std::fabs(db) > m.max_db) m.max_db = std::fabs(db), m.worst_db_w = flight.w_rad_s[i];
    if (std::fabs(deg) > m.max_deg) m.max_deg = std::fabs(deg), m.worst_deg_w = flight.w_rad_s[i];
    m.rms_db += db * db;
    m.rms_deg += deg * deg;
    ++m.points;
  }
  if (m.points) {
    m.rms_db = std::sqrt(m.rms_db / m.points);
    m.rms_deg = std::sqrt(m.rms_deg / m.points);
  }
  return m;
}

// The model's response at one frequency of the measured grid, against the flight's.
std::pair<double, double> diff_at(const FrequencyResponse& a, const FrequencyResponse& b, double w) {
  size_t best = 0;
  for (size_t i = 0; i < a.w_rad_s.size(); ++i) {
    if (std::fabs(std::log(a.w_rad_s[i] / w)) < std::fabs(std::log(a.w_rad_s[best] / w))) best = i;
  }
  return {a.magnitude_db[best] - b.magnitude_db[best], wrap180(a.phase_deg[best] - b.phase_deg[best])};
}

struct ModelSetup {
  model::Params params;
  model::LawFactory law;
  model::MixStep mix;
  std::string law_name;
};

model::ScriptTrace fly(const ModelSetup& m, const Span& s, const std::vector<double>& signal, double dt_s,
                       bool estimator, double compute_delay_s) {
  model::ScriptRun run;
  run.axis = s.axis;
  run.signal = signal;
  run.estimator = estimator;
  run.compute_delay_s = compute_delay_s;
  model::LoopConfig loop;
  loop.loop_dt_s = dt_s;
  model::ScriptTrace tr;
  std::string err;
  if (!model::fly_script(m.params, m.law(), m.mix, run, &tr, &err, loop)) {
    throw cli_io::BadInput("the model's closed loop (" + m.law_name + "): " + err);
  }
  return tr;
}

struct AxisResult {
  const Axis* axis = nullptr;
  Span span;
  bool analysed = false;
  std::string note;
  FrequencyResponse fr, model_fr, ideal_fr;
  std::vector<std::string> structure_names;
  std::vector<FitResult> fits, model_fits;
  size_t best = 0;
  Match match, ideal_match;
  bool pass = false;
  std::string cause;
  std::string bode_png;
};

struct DoubletResult {
  const Axis* axis = nullptr;
  Span span;
  bool have_tf = false;
  Validation identified, model;
  std::string png, note;
};

// A validation record for the model's closed loop flown with the doublet: the same trims and
// figures as sysid::validate, the closed-loop output in place of a transfer function's.
Validation model_validation(const Segment& seg, const std::vector<double>& predicted_raw, double trim_s) {
  Validation v;
  v.t_s = seg.t_s;
  v.measured = seg.output;
  const size_t n = seg.t_s.size();
  size_t nt = std::max<size_t>(1, std::min(n, (size_t)std::lround(trim_s / seg.dt_s)));
  double ti = 0, to = 0;
  for (size_t i = 0; i < nt; ++i) ti += seg.input[i], to += predicted_raw[i];
  v.input_trim = ti / nt;
  v.input.resize(n);
  for (size_t i = 0; i < n; ++i) v.input[i] = seg.input[i] - v.input_trim;
  double bias = 0;
  for (size_t i = 0; i < n; ++i) bias += seg.output[i] - (predicted_raw[i] - to / nt);
  v.output_bias = bias / n;
  v.predicted.resize(n);
  double se = 0, sd = 0, mean = 0, sy = 0, sp = 0;
  for (double y : seg.output) mean += y;
  mean /= n;
  const double trim_y = seg.output.front();
  for (size_t i = 0; i < n; ++i) {
    v.predicted[i] = predicted_raw[i] - to / nt + v.output_bias;
    const double e = seg.output[i] - v.predicted[i];
    se += e * e;
    sd += (seg.output[i] - mean) * (seg.output[i] - mean);
    sy += (seg.output[i] - trim_y) * (seg.output[i] - trim_y);
    sp += (v.predicted[i] - trim_y) * (v.predicted[i] - trim_y);
    if (std::fabs(e) > v.peak_error) v.peak_error = std::fabs(e), v.peak_error_t_s = seg.t_s[i];
    v.measured_peak = std::max(v.measured_peak, std::fabs(seg.output[i] - trim_y));
  }
  v.rms_error = std::sqrt(se / n);
  v.nrmse = sd > 0 ? std::sqrt(se / sd) : NAN;
  v.theil = (sy + sp) > 0 ? std::sqrt(se / n) / (std::sqrt(sy / n) + std::sqrt(sp / n)) : NAN;
  return v;
}

void plot_axis_bode(const std::string& png, const AxisResult& r, const std::string& csv) {
  const FrequencyResponse& fr = r.fr;
  const FitResult& fit = r.fits[r.best];
  plot::Figure fig;
  fig.title = std::string(r.axis->name) + ": " + r.axis->output + " / " + r.axis->setpoint + " (" + csv + ", chirp " +
              f(r.span.t0) + "-" + f(r.span.t1) + " s)";
  fig.height_px = 960;
  plot::Panel mag{"magnitude", "frequency (rad/s)", "dB", true, false, 0, 0, {}};
  plot::Panel ph{"phase", "frequency (rad/s)", "deg", true, false, 0, 0, {}};
  plot::Panel coh{"coherence", "frequency (rad/s)", "g2", true, false, 0, 1.05, {}};
  plot::Series fm{"flight (g2 >= 0.6, in band)", {}, {}, "points", 2}, fp = fm;
  plot::Series pm{"model's prediction (same chirp, closed loop, estimator)", {}, {}, "lines", 3}, pp = pm;
  plot::Series im{"model, ideal sensing (no estimator)", {}, {}, "lines", 1}, ip = im;
  plot::Series tm{"identified " + describe(fit.model), {}, {}, "lines", 2}, tp = tm;
  plot::Series am{"paper " + describe(r.axis->paper), {}, {}, "lines", 1}, ap = am;
  plot::Series cf{"flight", {}, {}, "lines", 2}, cm{"model", {}, {}, "lines", 1};
  size_t first = fr.w_rad_s.size();
  for (size_t i = 0; i < fr.w_rad_s.size(); ++i) {
    if (i < fit.used.size() && fit.used[i] && first == fr.w_rad_s.size()) first = i;
  }
  const double near = first < fr.w_rad_s.size() ? fr.phase_deg[first] : 0;
  const std::vector<double> tph = unwrapped_phase_deg(fit.model, fr.w_rad_s, near, first);
  const std::vector<double> aph = unwrapped_phase_deg(r.axis->paper, fr.w_rad_s, near, first);
  for (size_t i = 0; i < fr.w_rad_s.size(); ++i) {
    const double w = fr.w_rad_s[i];
    cf.x.push_back(w), cf.y.push_back(fr.coherence[i]);
    cm.x.push_back(w), cm.y.push_back(r.model_fr.coherence[i]);
    if (w < fit.band_lo_rad_s / 1.2 || w > fit.band_hi_rad_s * 1.2) continue;
    if (i < fit.used.size() && fit.used[i]) {
      fm.x.push_back(w), fm.y.push_back(fr.magnitude_db[i]);
      fp.x.push_back(w), fp.y.push_back(fr.phase_deg[i]);
    }
    const double shift = 360.0 * std::round((fr.phase_deg[i] - r.model_fr.phase_deg[i]) / 360.0);
    pm.x.push_back(w), pm.y.push_back(r.model_fr.magnitude_db[i]);
    pp.x.push_back(w), pp.y.push_back(r.model_fr.phase_deg[i] + shift);
    const double ishift = 360.0 * std::round((fr.phase_deg[i] - r.ideal_fr.phase_deg[i]) / 360.0);
    im.x.push_back(w), im.y.push_back(r.ideal_fr.magnitude_db[i]);
    ip.x.push_back(w), ip.y.push_back(r.ideal_fr.phase_deg[i] + ishift);
    tm.x.push_back(w), tm.y.push_back(20 * std::log10(std::abs(fit.model.response(w))));
    tp.x.push_back(w), tp.y.push_back(tph[i]);
    am.x.push_back(w), am.y.push_back(20 * std::log10(std::abs(r.axis->paper.response(w))));
    ap.x.push_back(w), ap.y.push_back(aph[i]);
  }
  for (auto* s : {&fm, &pm, &im, &tm, &am}) {
    if (!s->x.empty()) mag.series.push_back(*s);
  }
  for (auto* s : {&fp, &pp, &ip, &tp, &ap}) {
    if (!s->x.empty()) ph.series.push_back(*s);
  }
  coh.series = {cf, cm, {"0.8 (goal)", {fr.w_rad_s.front(), fr.w_rad_s.back()}, {0.8, 0.8}, "lines", 1}};
  for (plot::Panel* p : {&mag, &ph, &coh}) {
    p->x_min = fr.w_rad_s.front();
    p->x_max = fr.w_rad_s.back();
  }
  fig.panels = {mag, ph, coh};
  std::string err;
  if (!plot::render_png(png, fig, &err)) throw cli_io::BadInput(err);
}

void plot_doublet(const std::string& png, const DoubletResult& d) {
  plot::Figure fig;
  fig.title = std::string(d.axis->name) + " doublet " + f(d.span.t0) + "-" + f(d.span.t1) + " s";
  fig.height_px = 700;
  const Validation& m = d.model;
  plot::Panel in{std::string(d.axis->setpoint) + " (less its trim)", "time (s)", d.axis->unit, false, false, 0, 0,
                 {{d.axis->setpoint, m.t_s, m.input, "lines", 2}}};
  plot::Panel out{
      d.axis->output, "time (s)", d.axis->unit, false, false, 0, 0, {{"flight", m.t_s, m.measured, "lines", 2}}};
  out.series.push_back({"model's closed loop (NRMSE " + f(m.nrmse, 3) + ")", m.t_s, m.predicted, "lines", 2});
  if (d.have_tf) {
    out.series.push_back({"identified TF (NRMSE " + f(d.identified.nrmse, 3) + ")", d.identified.t_s,
                          d.identified.predicted, "lines", 1});
  }
  fig.panels = {in, out};
  std::string err;
  if (!plot::render_png(png, fig, &err)) throw cli_io::BadInput(err);
}

void plot_history(const std::string& png, const Table& t, const std::string& time, const std::vector<Span>& spans) {
  const auto& ts = t.columns[t.find(time)];
  plot::Figure fig;
  fig.title = "flight time history (" + t.source + ")";
  // Every second row at most 20,000 points per series: gnuplot stays quick on a long log.
  const size_t step = std::max<size_t>(1, t.rows() / 20000);
  auto series = [&](const std::string& col, const std::string& title, double scale) {
    plot::Series s{title, {}, {}, "lines", 1};
    const int c = t.find(col);
    if (c < 0) return s;
    for (size_t i = 0; i < t.rows(); i += step) {
      if (!std::isfinite(t.columns[c][i]) || !std::isfinite(ts[i])) continue;
      s.x.push_back(ts[i]);
      s.y.push_back(t.columns[c][i] * scale);
    }
    return s;
  };
  const double deg = 57.29577951308232;
  for (const Axis& a : kAxes) {
    plot::Panel p{std::string(a.name), "time (s)", a.angle ? "deg" : "deg/s", false, false, 0, 0, {}};
    for (auto s : {series(a.setpoint, "setpoint", deg), series(a.output, "estimate (logged)", deg)}) {
      if (!s.x.empty()) p.series.push_back(s);
    }
    if (!p.series.empty()) fig.panels.push_back(p);
  }
  plot::Panel sc{"script", "time (s)", "", false, false, 0, 0, {}};
  auto s = series("script", "script signal", 1.0);
  if (!s.x.empty()) sc.series.push_back(s);
  plot::Series seg{"segments (chirp 1, doublet 2, mission 3)", {}, {}, "steps", 1};
  double last = ts.empty() ? 0 : ts.front();
  seg.x.push_back(last), seg.y.push_back(0);
  for (const Span& sp : spans) {
    seg.x.insert(seg.x.end(), {sp.t0, sp.t1});
    seg.y.insert(seg.y.end(), {(double)sp.kind * 0.05, 0.0});
  }
  if (!ts.empty()) seg.x.push_back(ts.back()), seg.y.push_back(0);
  sc.series.push_back(seg);
  const int alt = t.find("collective_sp");
  if (alt >= 0) {
    plot::Panel u{
        "collective setpoint", "time (s)", "", false, false, 0, 0, {series("collective_sp", "collective", 1.0)}};
    if (!u.series[0].x.empty()) fig.panels.push_back(u);
  }
  fig.panels.push_back(sc);
  std::string err;
  if (!plot::render_png(png, fig, &err)) throw cli_io::BadInput(err);
}

nlohmann::json fit_summary(const FitResult& fit) {
  nlohmann::json j;
  j["refused"] = fit.refused;
  if (fit.refused) {
    j["refusal"] = fit.refusal;
    return j;
  }
  j["transfer_function"] = describe(fit.model);
  j["num"] = fit.model.num;
  j["den"] = fit.model.den;
  j["delay_s"] = fit.model.delay_s;
  j["cost_J"] = fit.cost_J;
  j["quality"] = fit.quality;
  j["coherence_mean"] = fit.coherence_mean;
  j["band_rad_s"] = {fit.band_lo_rad_s, fit.band_hi_rad_s};
  return j;
}

std::string cause_of(const AxisResult& r, const ReportOptions& o) {
  std::vector<std::string> why;
  if (r.fits[r.best].coherence_mean < o.coherence_goal) {
    why.push_back("mean coherence " + f(r.fits[r.best].coherence_mean, 3) + " < " + f(o.coherence_goal, 2) +
                  ": too little excitation or too much noise/nonlinearity in the record");
  }
  if (r.match.max_db > o.match_db || r.match.max_deg > o.match_deg) {
    std::string s = "the flight differs from the model's prediction by up to " + f(r.match.max_db, 3) + " dB (at " +
                    f(r.match.worst_db_w, 3) + " rad/s) and " + f(r.match.max_deg, 3) + " deg (at " +
                    f(r.match.worst_deg_w, 3) + " rad/s)";
    if (r.ideal_match.max_db <= o.match_db && r.ideal_match.max_deg <= o.match_deg) {
      s += "; the model with ideal sensing matches: the estimator in the model differs from the one flown";
    } else if (r.match.worst_deg_w > 0.6 * r.fits[r.best].band_hi_rad_s) {
      s += ", worst near the top of the band: a delay or lag the model does not have (sensor sampling, ESC, "
           "motor time constant)";
    } else {
      s += ": the model's plant or law differs from the flown one (parameters, gains)";
    }
    why.push_back(s);
  }
  std::string out;
  for (const auto& w : why) out += (out.empty() ? "" : "; ") + w;
  return out;
}

}  // namespace

// ---- the coupled model (issue 19): chirps on more than one axis -> the bare airframe's
// state-space model from the law's commands U2..U4 (in N m near hover, libs/airframe) to the
// gyro rates, next to quad-model's hover linearization.
struct Coupled {
  bool attempted = false;  // chirps on two or more axes
  std::string note;        // why there is no fit
  std::vector<int> axes;
  StateSpaceFit fit;
};

// The hover structure with only the chirped axes' inputs and rates: the others' B columns,
// delays and the parameters only they use are removed, the rows' own damping of an unswept
// axis is fixed at the model's value.
StateSpaceStructure restrict_to(const StateSpaceStructure& full, const std::vector<int>& axes) {
  StateSpaceStructure s = full;
  s.inputs.clear();
  s.delays.clear();
  for (auto& row : s.b) row.clear();
  for (int i : axes) {
    s.inputs.push_back(full.inputs[i]);
    s.delays.push_back(full.delays[i]);
    for (size_t r = 0; r < s.b.size(); ++r) s.b[r].push_back(full.b[r][i]);
  }
  s.outputs.clear();
  s.output_state.clear();
  for (int i : axes) {
    s.outputs.push_back(full.states[i]);
    s.output_state.push_back(i);
  }
  for (int i = 0; i < 3; ++i) {
    if (std::find(axes.begin(), axes.end(), i) == axes.end() && s.a[i][i].parameter >= 0)
      s.params[s.a[i][i].parameter].fixed = true;
  }
  // Drop parameters no entry uses any more, renumbering the entries.
  std::vector<bool> used(s.params.size(), false);
  auto mark = [&](const StateSpaceStructure::Entry& e) {
    if (e.parameter >= 0) used[e.parameter] = true;
  };
  for (const auto& row : s.a)
    for (const auto& e : row) mark(e);
  for (const auto& row : s.b)
    for (const auto& e : row) mark(e);
  for (const auto& e : s.delays) mark(e);
  std::vector<int> index(s.params.size(), -1);
  std::vector<StateSpaceStructure::Param> kept;
  for (size_t p = 0; p < s.params.size(); ++p) {
    if (!used[p]) continue;
    index[p] = (int)kept.size();
    kept.push_back(s.params[p]);
  }
  auto renumber = [&](StateSpaceStructure::Entry& e) {
    if (e.parameter >= 0) e.parameter = index[e.parameter];
  };
  for (auto& row : s.a)
    for (auto& e : row) renumber(e);
  for (auto& row : s.b)
    for (auto& e : row) renumber(e);
  for (auto& e : s.delays) renumber(e);
  s.params = kept;
  return s;
}

Coupled coupled_model(const Table& t, const std::string& time, const std::vector<Span>& spans,
                      const model::Params& params) {
  Coupled c;
  std::vector<std::pair<double, double>> windows;
  for (const Span& s : spans) {
    if (s.kind != kChirp || s.axis < 0 || s.axis > 2) continue;
    windows.push_back({s.t0, s.t1});
    if (std::find(c.axes.begin(), c.axes.end(), s.axis) == c.axes.end()) c.axes.push_back(s.axis);
  }
  std::sort(c.axes.begin(), c.axes.end());
  if (c.axes.size() < 2) return c;
  c.attempted = true;
  static const char* kCommand[3] = {"u2", "u3", "u4"};
  static const char* kRate[3] = {"p_rad_s", "q_rad_s", "r_rad_s"};
  const double torque_per_u[3] = {airframe::kRollTorquePerU_Nm, airframe::kPitchTorquePerU_Nm,
                                  airframe::kYawTorquePerU_Nm};
  Table scaled = t;
  MimoRequest req;
  req.time = time;
  req.windows_s = windows;
  for (int i : c.axes) {
    for (const char* col : {kCommand[i], kRate[i]}) {
      if (t.find(col) < 0) {
        c.note = std::string("no column ") + col + " in the log (the firmware's log rows have it)";
        return c;
      }
    }
    for (double& v : scaled.columns[scaled.find(kCommand[i])]) v *= torque_per_u[i];
    req.inputs.push_back(kCommand[i]);
    req.outputs.push_back(kRate[i]);
  }
  try {
    const MimoData d = extract_mimo(scaled, req);
    FrequencyResponseOptions fo;
    fo.points_per_decade = 30;
    const MimoResponse fr = estimate_mimo_response(d, fo);
    c.fit = fit_state_space(fr, restrict_to(hover_structure(params), c.axes));
    if (c.fit.refused) c.note = "state-space fit refused: " + c.fit.refusal;
  } catch (const Error& e) {
    c.note = std::string("not identified: ") + e.what();
  }
  return c;
}

int run_report(const ReportOptions& o) {
  if (!(o.compute_delay_s >= 0 && o.compute_delay_s < 0.01)) {
    throw cli_io::CommandLineError("--compute-delay must be in [0, 0.01) s (within one loop period)");
  }
  ModelSetup ms;
  ms.law_name = o.law.empty() ? cli::active_law() : o.law;
  ms.law = cli::registered_law_factory(ms.law_name);
  if (!ms.law) {
    std::string all;
    for (const auto& n : cli::registered_laws()) all += (all.empty() ? "" : ", ") + n;
    throw cli_io::CommandLineError("--law " + cli_io::excerpt(ms.law_name) + ": not a registered law (" + all + ")");
  }
  ms.mix = cli::mixer_as_flown();
  ms.params = load_model_params(o.params);
  std::string note;
  const Table t = read_csv(o.csv, &note);
  if (!note.empty()) std::cerr << "quad-sysid: note: " << note << "\n";
  const std::string time = time_column(t);
  const std::vector<Span> spans = find_segments(t, time);
  if (spans.empty()) {
    throw cli_io::BadInput(o.csv + ": no script segment (no row with flags bit 5 set): fly the programme on channel 5");
  }
  for (const Axis& a : kAxes) {
    need(t, a.setpoint, "the identification input");
    need(t, a.output, "the identification output");
  }
  need(t, "script", "the chirp/doublet signal");
  {
    struct stat st;
    if (stat(o.out_dir.c_str(), &st) == 0 && !S_ISDIR(st.st_mode)) {
      throw cli_io::BadInput(o.out_dir + ": exists and is not a directory");
    }
    if (stat(o.out_dir.c_str(), &st) != 0 && mkdir(o.out_dir.c_str(), 0777) != 0) {
      throw cli_io::BadInput(o.out_dir + ": cannot create the output directory");
    }
  }
  std::cout << "log " << o.csv << ": " << t.rows() << " rows, " << spans.size() << " script segment"
            << (spans.size() == 1 ? "" : "s") << "; model: " << ms.law_name << " on parameters " << o.params
            << ", compute delay " << f(o.compute_delay_s * 1000, 3) << " ms\n";
  for (const Span& s : spans) {
    std::cout << "  " << pad(kind_name(s.kind), 8) << pad(s.axis >= 0 && s.axis < 3 ? kAxes[s.axis].name : "?", 6)
              << f(s.t0, 5) << " - " << f(s.t1, 5) << " s\n";
  }

  std::vector<AxisResult> axes;
  std::vector<DoubletResult> doublets;
  cli_io::Outputs outputs;
  for (const Span& s : spans) {
    if (s.kind != kChirp || s.axis < 0 || s.axis > 2) continue;
    const Axis& a = kAxes[s.axis];
    AxisResult r;
    r.axis = &a;
    r.span = s;
    Segment seg, script;
    try {
      seg = segment_of(t, time, s, a.setpoint, a.output, true);
      script = segment_of(t, time, s, "script", a.setpoint, false);
    } catch (const Error& e) {
      // One unusable segment (a chirp cut short, a constant input) does not sink the flight.
      r.note = std::string("segment skipped: ") + e.what();
      axes.push_back(std::move(r));
      continue;
    }
    FrequencyResponseOptions fo;
    r.fr = estimate_frequency_response(seg.input, seg.output, seg.dt_s, fo);
    fo.windows_s = r.fr.windows_s;
    for (const Structure& st : structures(a)) {
      r.structure_names.push_back(st.name);
      r.fits.push_back(fit_transfer_function(r.fr, st.options));
    }
    for (size_t i = 0; i < r.fits.size(); ++i) {
      if (!r.fits[i].refused && (r.fits[r.best].refused || r.fits[i].cost_J < r.fits[r.best].cost_J)) r.best = i;
    }
    const model::ScriptTrace tr = fly(ms, s, script.input, seg.dt_s, true, o.compute_delay_s);
    const model::ScriptTrace ideal = fly(ms, s, script.input, seg.dt_s, false, o.compute_delay_s);
    r.model_fr = estimate_frequency_response(*tr.column(a.setpoint), *tr.column(a.output), seg.dt_s, fo);
    r.ideal_fr = estimate_frequency_response(*ideal.column(a.setpoint), *ideal.column(a.output), seg.dt_s, fo);
    for (const Structure& st : structures(a)) r.model_fits.push_back(fit_transfer_function(r.model_fr, st.options));
    const FitResult& fit = r.fits[r.best];
    if (fit.refused) {
      r.note = "fit refused: " + fit.refusal;
    } else {
      r.analysed = true;
      r.match = compare(r.fr, fit, r.model_fr);
      r.ideal_match = compare(r.fr, fit, r.ideal_fr);
      r.pass = fit.coherence_mean >= o.coherence_goal && r.match.max_db <= o.match_db &&
               r.match.max_deg <= o.match_deg && r.match.points > 0;
      if (!r.pass) r.cause = cause_of(r, o);
    }
    if (o.plots && r.analysed) {
      r.bode_png = std::string("bode_") + a.name + ".png";
      int n = 0;
      for (const auto& other : axes) n += other.axis == &a;
      if (n) r.bode_png = std::string("bode_") + a.name + "_" + std::to_string(n + 1) + ".png";
      plot_axis_bode(outputs.stage(o.out_dir + "/" + r.bode_png), r, o.csv);
    }
    axes.push_back(std::move(r));
  }
  for (const Span& s : spans) {
    if (s.kind != kDoublet || s.axis < 0 || s.axis > 2) continue;
    const Axis& a = kAxes[s.axis];
    DoubletResult d;
    d.axis = &a;
    d.span = s;
    Segment seg, script;
    try {
      seg = segment_of(t, time, s, a.setpoint, a.output, false);
      script = segment_of(t, time, s, "script", a.setpoint, false);
    } catch (const Error& e) {
      std::cout << "doublet " << a.name << " " << f(s.t0, 5) << "-" << f(s.t1, 5) << " s skipped: " << e.what() << "\n";
      continue;
    }
    for (const AxisResult& r : axes) {
      if (r.axis == &a && r.analysed) {
        d.identified = validate(r.fits[r.best].model, seg, InputHold::kZeroOrder);
        d.have_tf = true;
        break;
      }
    }
    const model::ScriptTrace tr = fly(ms, s, script.input, seg.dt_s, true, o.compute_delay_s);
    d.model = model_validation(seg, *tr.column(a.output), 0.2);
    if (o.plots) {
      d.png = std::string("doublet_") + a.name + (doublets.empty() ? "" : "_" + std::to_string(doublets.size() + 1)) +
              ".png";
      plot_doublet(outputs.stage(o.out_dir + "/" + d.png), d);
    }
    doublets.push_back(d);
  }
  if (o.plots) plot_history(outputs.stage(o.out_dir + "/flight.png"), t, time, spans);
  const Coupled coupled = coupled_model(t, time, spans, ms.params);

  // ---- the table, report.md and report.json
  std::ostringstream md;
  nlohmann::json js;
  js["csv"] = o.csv;
  js["law"] = ms.law_name;
  js["params"] = o.params;
  js["compute_delay_s"] = o.compute_delay_s;
  js["criterion"] = {{"max_db", o.match_db}, {"max_deg", o.match_deg}, {"coherence_mean_min", o.coherence_goal}};
  nlohmann::json jsg = nlohmann::json::array();
  for (const Span& s : spans) {
    jsg.push_back({{"kind", kind_name(s.kind)},
                   {"axis", s.axis >= 0 && s.axis < 3 ? kAxes[s.axis].name : "?"},
                   {"t0_s", s.t0},
                   {"t1_s", s.t1}});
  }
  js["segments"] = jsg;
  md << "# Flight report: " << o.csv << "\n\n"
     << "Identified from the log by `quad-sysid report` (CIFER-style composite frequency response, NAVFIT cost), next "
        "to the model's prediction: the same chirp flown through `quad-model`'s closed loop of the law `"
     << ms.law_name << "` on parameters `" << o.params << "`, with the firmware's estimator on the model's gyro and "
     << "accelerometer and a " << f(o.compute_delay_s * 1000, 3) << " ms computation delay, estimated the same way. "
     << "Acceptance (issue 13): mean coherence >= " << f(o.coherence_goal, 2) << " and the flight within "
     << f(o.match_db, 2) << " dB and " << f(o.match_deg, 2) << " deg of the prediction over the sweep band.\n\n"
     << "![flight](flight.png)\n\n";
  md << "| axis | chirp (s) | band (rad/s) | mean g2 | identified T(s) | J | model's prediction T(s) | max dB | max "
        "deg | "
        "verdict |\n|---|---|---|---|---|---|---|---|---|---|\n";
  std::cout << "\n"
            << pad("axis", 6) << pad("band rad/s", 12) << pad("coh", 6) << pad("J", 7) << pad("delay s", 8)
            << pad("max dB", 7) << pad("max deg", 8) << pad("verdict", 8) << "\n";
  nlohmann::json ja = nlohmann::json::array();
  bool all_pass = true;
  for (const AxisResult& r : axes) {
    nlohmann::json j;
    j["axis"] = r.axis->name;
    j["t0_s"] = r.span.t0;
    j["t1_s"] = r.span.t1;
    j["input"] = r.axis->setpoint;
    j["output"] = r.axis->output;
    j["paper"] = describe(r.axis->paper);
    nlohmann::json jf = nlohmann::json::array(), jm = nlohmann::json::array();
    for (size_t i = 0; i < r.fits.size(); ++i) {
      nlohmann::json x = fit_summary(r.fits[i]);
      x["structure"] = r.structure_names[i];
      jf.push_back(x);
      nlohmann::json y = fit_summary(r.model_fits[i]);
      y["structure"] = r.structure_names[i];
      jm.push_back(y);
    }
    j["identified"] = jf;
    j["model_prediction"] = jm;
    j["best"] = r.best;
    j["analysed"] = r.analysed;
    if (!r.analysed) {
      all_pass = false;
      j["note"] = r.note;
      std::cout << pad(r.axis->name, 6) << r.note << "\n";
      md << "| " << r.axis->name << " | " << f(r.span.t0) << "-" << f(r.span.t1) << " | | | " << r.note
         << " | | | | | refused |\n";
      ja.push_back(j);
      continue;
    }
    const FitResult& fit = r.fits[r.best];
    const FitResult& mfit = r.model_fits[r.best];
    j["coherence_mean"] = fit.coherence_mean;
    j["match"] = {
        {"max_db", r.match.max_db},   {"max_deg", r.match.max_deg},           {"rms_db", r.match.rms_db},
        {"rms_deg", r.match.rms_deg}, {"worst_db_rad_s", r.match.worst_db_w}, {"worst_deg_rad_s", r.match.worst_deg_w},
        {"points", r.match.points}};
    j["match_ideal_sensing"] = {{"max_db", r.ideal_match.max_db}, {"max_deg", r.ideal_match.max_deg}};
    const double w_low = fit.band_lo_rad_s * 1.5;
    const auto est = diff_at(r.model_fr, r.ideal_fr, w_low);
    j["estimator_effect"] = {{"w_rad_s", w_low}, {"db", est.first}, {"deg", est.second}};
    j["pass"] = r.pass;
    if (!r.pass) j["cause"] = r.cause;
    if (!r.bode_png.empty()) j["bode_png"] = r.bode_png;
    all_pass = all_pass && r.pass;
    ja.push_back(j);
    std::cout << pad(r.axis->name, 6) << pad(f(fit.band_lo_rad_s, 3) + "-" + f(fit.band_hi_rad_s, 3), 12)
              << pad(f(fit.coherence_mean, 3), 6) << pad(f(fit.cost_J, 3), 7) << pad(f(fit.model.delay_s, 3), 8)
              << pad(f(r.match.max_db, 2), 7) << pad(f(r.match.max_deg, 2), 8) << pad(r.pass ? "match" : "DIFFERS", 8)
              << "\n";
    for (size_t i = 0; i < r.fits.size(); ++i) {
      const FitResult& x = r.fits[i];
      std::cout << "      identified " << pad(r.structure_names[i], 36)
                << (x.refused ? "refused: " + x.refusal : describe(x.model) + "  J " + f(x.cost_J, 3)) << "\n";
    }
    for (size_t i = 0; i < r.model_fits.size(); ++i) {
      const FitResult& x = r.model_fits[i];
      std::cout << "      model      " << pad(r.structure_names[i], 36)
                << (x.refused ? "refused: " + x.refusal : describe(x.model) + "  J " + f(x.cost_J, 3)) << "\n";
    }
    std::cout << "      paper      " << pad("CIFER, real flight (reference)", 36) << describe(r.axis->paper) << "\n";
    std::cout << "      estimator's filtering in the model: " << f(est.first, 3) << " dB, " << f(est.second, 3)
              << " deg at " << f(w_low, 3) << " rad/s (model with it vs ideal sensing)\n";
    if (!r.pass) std::cout << "      cause: " << r.cause << "\n";
    md << "| " << r.axis->name << " | " << f(r.span.t0) << "-" << f(r.span.t1) << " | " << f(fit.band_lo_rad_s, 3)
       << "-" << f(fit.band_hi_rad_s, 3) << " | " << f(fit.coherence_mean, 3) << " | " << describe(fit.model) << " | "
       << f(fit.cost_J, 3) << " | " << (mfit.refused ? "refused" : describe(mfit.model)) << " | "
       << f(r.match.max_db, 2) << " | " << f(r.match.max_deg, 2) << " | " << (r.pass ? "match" : "**differs**")
       << " |\n";
  }
  js["axes"] = ja;
  nlohmann::json jd = nlohmann::json::array();
  if (!doublets.empty())
    std::cout << "\n"
              << pad("doublet", 8) << pad("t s", 16) << pad("identified NRMSE", 18) << pad("Theil", 8)
              << "model NRMSE  Theil\n";
  for (const DoubletResult& d : doublets) {
    nlohmann::json j;
    j["axis"] = d.axis->name;
    j["t0_s"] = d.span.t0;
    j["t1_s"] = d.span.t1;
    if (d.have_tf)
      j["identified"] = {
          {"nrmse", d.identified.nrmse}, {"theil", d.identified.theil}, {"rms_error", d.identified.rms_error}};
    j["model"] = {{"nrmse", d.model.nrmse}, {"theil", d.model.theil}, {"rms_error", d.model.rms_error}};
    j["measured_peak"] = d.model.measured_peak;
    if (!d.png.empty()) j["png"] = d.png;
    jd.push_back(j);
    std::cout << pad(d.axis->name, 8) << pad(f(d.span.t0, 5) + "-" + f(d.span.t1, 5), 16)
              << pad(d.have_tf ? f(d.identified.nrmse, 3) : "-", 18)
              << pad(d.have_tf ? f(d.identified.theil, 3) : "-", 8) << pad(f(d.model.nrmse, 3), 13)
              << f(d.model.theil, 3) << "\n";
  }
  js["doublets"] = jd;
  js["pass"] = all_pass && !axes.empty();
  md << "\nThe paper's identified models (Ji & Turkoglu 2015, real flight, CIFER) for reference: roll "
     << describe(kAxes[0].paper) << ", pitch " << describe(kAxes[1].paper) << ", yaw rate " << describe(kAxes[2].paper)
     << ".\n\n";
  for (const AxisResult& r : axes) {
    md << "## " << r.axis->name << " (chirp " << f(r.span.t0) << "-" << f(r.span.t1) << " s)\n\n";
    if (!r.analysed) {
      md << r.note << "\n\n";
      continue;
    }
    for (size_t i = 0; i < r.fits.size(); ++i) {
      md << "- identified, " << r.structure_names[i] << ": "
         << (r.fits[i].refused ? "refused" : "`" + describe(r.fits[i].model) + "`, J " + f(r.fits[i].cost_J, 3))
         << "\n";
      md << "- model's prediction, " << r.structure_names[i] << ": "
         << (r.model_fits[i].refused ? "refused"
                                     : "`" + describe(r.model_fits[i].model) + "`, J " + f(r.model_fits[i].cost_J, 3))
         << "\n";
    }
    md << "- flight vs prediction over " << r.match.points << " coherent frequencies: max " << f(r.match.max_db, 3)
       << " dB, " << f(r.match.max_deg, 3) << " deg (rms " << f(r.match.rms_db, 3) << " dB, " << f(r.match.rms_deg, 3)
       << " deg); against the model with ideal sensing (no estimator): max " << f(r.ideal_match.max_db, 3) << " dB, "
       << f(r.ideal_match.max_deg, 3) << " deg\n";
    md << "- verdict: " << (r.pass ? "the flight matches the model's prediction" : "**differs**: " + r.cause) << "\n\n";
    if (!r.bode_png.empty()) md << "![" << r.axis->name << " Bode](" << r.bode_png << ")\n\n";
  }
  if (!doublets.empty())
    md << "## Doublets\n\n| axis | t (s) | identified TF NRMSE | Theil U | model closed loop NRMSE | Theil U "
          "|\n|---|---|---|---|---|---|\n";
  for (const DoubletResult& d : doublets) {
    md << "| " << d.axis->name << " | " << f(d.span.t0) << "-" << f(d.span.t1) << " | "
       << (d.have_tf ? f(d.identified.nrmse, 3) : "-") << " | " << (d.have_tf ? f(d.identified.theil, 3) : "-") << " | "
       << f(d.model.nrmse, 3) << " | " << f(d.model.theil, 3) << " |\n";
  }
  for (const DoubletResult& d : doublets) {
    if (!d.png.empty()) md << "\n![" << d.axis->name << " doublet](" << d.png << ")\n";
  }
  if (coupled.attempted) {
    nlohmann::json jc;
    std::string axes_text;
    for (int a : coupled.axes) axes_text += (axes_text.empty() ? "" : ", ") + std::string(kAxes[a].name);
    jc["axes"] = axes_text;
    md << "## Coupled model (" << axes_text << " chirps)\n\n";
    std::cout << "\ncoupled model (" << axes_text << " chirps: U2..U4 in N m -> p q r, quad-sysid ss)\n";
    if (!coupled.note.empty() || coupled.fit.refused) {
      jc["note"] = coupled.note;
      md << coupled.note << "\n\n";
      std::cout << "  " << coupled.note << "\n";
    } else {
      const StateSpaceFit& fit = coupled.fit;
      jc["fit"] = to_json(fit);
      md << "The bare airframe from the law's commands (U2..U4 times the torque per unit near hover, libs/airframe) "
            "to the gyro rates over every chirp, conditioned on each other (`quad-sysid mimo`), fitted in the "
            "default hover structure (`quad-sysid structure`, DERIVID cost): identified +- Cramer-Rao bound beside "
            "quad-model's hover linearization of `"
         << o.params << "` (the delays start at its delays plus motor lag). J_ave " << f(fit.cost_ave, 3)
         << ".\n\n| parameter | identified | CR bound | CR % | model | note |\n|---|---|---|---|---|---|\n";
      std::cout << "  " << pad("parameter", 13) << pad("identified", 12) << pad("+- CR", 10) << pad("model", 12)
                << "note\n";
      for (size_t p = 0; p < fit.parameters.size(); ++p) {
        const Parameter& par = fit.parameters[p];
        const double model_value = fit.model.params[p].model;
        std::string remark;
        for (const std::string& u : fit.undetermined)
          if (u.rfind(par.name + " ", 0) == 0) remark = "undetermined";
        if (par.fixed) remark = "fixed";
        const double pct = 100 * par.cr_bound / std::fabs(par.value);
        md << "| " << par.name << " | " << f(par.value, 4) << " | " << (par.fixed ? "-" : f(par.cr_bound, 3)) << " | "
           << (par.fixed ? "-" : f(pct, 3)) << " | " << (std::isfinite(model_value) ? f(model_value, 4) : "-") << " | "
           << remark << " |\n";
        std::cout << "  " << pad(par.name, 13) << pad(f(par.value, 4), 12)
                  << pad(par.fixed ? "-" : f(par.cr_bound, 3), 10)
                  << pad(std::isfinite(model_value) ? f(model_value, 4) : "-", 12) << remark << "\n";
      }
      md << "\n| pair | used | J |\n|---|---|---|\n";
      for (const PairFit& pf : fit.pairs) {
        md << "| " << pf.output << " / " << pf.input << " | " << (pf.used ? "yes" : "no") << " | "
           << (std::isfinite(pf.cost_J) ? f(pf.cost_J, 3) : "-") << " |\n";
      }
      md << "\n";
      for (const std::string& u : fit.undetermined) md << "- undetermined: " << u << "\n";
      for (const std::string& w : fit.warnings) md << "- warning: " << w << "\n";
      md << "\n";
      std::cout << "  J_ave " << f(fit.cost_ave, 3) << "\n";
    }
    js["coupled_model"] = jc;
  }
  const std::string json_text = js.dump(1) + "\n";
  outputs.add(o.out_dir + "/report.json", json_text);
  if (!o.json.empty()) outputs.add(o.json, json_text);
  outputs.add(o.out_dir + "/report.md", md.str());
  outputs.commit();
  if (axes.empty()) std::cout << "no chirp segment: nothing identified\n";
  std::cout << "\nreport: " << o.out_dir << "/report.md\n";
  if (o.check && !(all_pass && !axes.empty())) {
    std::cerr << "quad-sysid: the flight does not match the model's prediction on every axis (see the report)\n";
    return 3;
  }
  return 0;
}

}  // namespace sysid
