// SPDX-License-Identifier: BSD-3-Clause
// quad-sysid: frequency-domain system identification from flight logs (or any CSV).
//   quad-sysid fit --csv FILE --input COL --output COL --num N --den M [--delay] ...
//   quad-sysid validate --model FIT.json --csv FILE --input COL --output COL ...
//   quad-sysid mimo --csv FILE --inputs A,B,C --outputs X,Y,... [--t0 T,T --t1 T,T] ...
//   quad-sysid ss --model STRUCTURE.json --csv FILE [--inputs ... --outputs ...] ...
//   quad-sysid structure [--params FILE|default]: the default hover structure (docs/sysid.md)
//   quad-sysid report --csv FLIGHT.csv --out DIR: the whole flight against the model (docs/sysid.md)
//   quad-sysid track --track TRACK.csv --waypoints WP.csv --plot PNG: a mission's track
// Exit status (docs/tools.md): 0 done, 1 bad input (one line on stderr), 2 bad command line
// (also an option value out of range), 3 fit refused (too little coherent data; the response
// is still written). Outputs are written all-or-nothing (cli_io::Outputs).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>

#include "cli_io.h"
#include "cli_text.h"
#include "flight_report.h"
#include "hover_structure.h"
#include "params.h"
#include "plot.h"
#include "sysid.h"
#include "track_report.h"

namespace {

struct Common {
  std::string csv, input, output, time, json_out, plot_out;
  double t0 = 0, t1 = 0;
  CLI::Option* t0_opt = nullptr;
  CLI::Option* t1_opt = nullptr;
};

void add_common(CLI::App* app, Common* c, bool single_required = true) {
  app->add_option("--csv", c->csv, "log file: CSV with a header row")->required();
  auto* in = app->add_option("--input", c->input, "input column (e.g. the roll setpoint)");
  auto* out = app->add_option("--output", c->output, "output column (e.g. the roll angle)");
  if (single_required) {
    in->required();
    out->required();
  }
  app->add_option("--time", c->time, "time column in s (default: t_s, time_s, t or time)");
  c->t0_opt = app->add_option("--t0", c->t0, "window start, s")->check(cli_io::finite());
  c->t1_opt = app->add_option("--t1", c->t1, "window end, s")->check(cli_io::finite());
  app->add_option("--json", c->json_out, "write the results as JSON here");
  app->add_option("--plot", c->plot_out, "write a PNG figure here");
}

sysid::SegmentRequest request(const Common& c, size_t min_samples, bool need_varying) {
  sysid::SegmentRequest req;
  req.input = c.input;
  req.output = c.output;
  req.time = c.time;
  req.has_t0 = c.t0_opt->count() > 0;
  req.has_t1 = c.t1_opt->count() > 0;
  req.t0_s = c.t0;
  req.t1_s = c.t1;
  req.min_samples = min_samples;
  req.require_excited_input = true;
  req.require_varying_output = need_varying;
  const std::string window = sysid::window_error(req);
  if (!window.empty()) throw cli_io::CommandLineError(window);
  return req;
}

sysid::Segment load(const Common& c, const sysid::SegmentRequest& req) {
  std::string note;
  sysid::Table table = sysid::read_csv(c.csv, &note);
  if (!note.empty()) std::cerr << "quad-sysid: note: " << note << "\n";
  return sysid::extract_segment(table, req);
}

// --hold: a command-line error when it is neither zoh nor sampled.
CLI::Validator hold_name() {
  return CLI::Validator(
      [](std::string& name) -> std::string {
        try {
          sysid::input_hold_from_string(name);
          return "";
        } catch (const sysid::Error& e) {
          return e.what();
        }
      },
      "zoh|sampled");
}

using sysid::f;
using sysid::pad;

void print_segment(const Common& c, const sysid::Segment& seg) {
  std::cout << "log " << c.csv << ": " << c.input << " -> " << c.output << ", " << seg.t_s.size() << " samples, "
            << f(seg.t_s.front()) << " to " << f(seg.t_s.back()) << " s, dt " << f(seg.dt_s) << " s";
  if (seg.resampled) std::cout << " (resampled: the log's steps vary by up to " << f(100 * seg.jitter, 3) << " %)";
  std::cout << "\n";
}

int run_fit(const Common& c, int num, int den, bool delay, double delay_max, double wmin, double wmax,
            const std::vector<std::string>& fixes, const std::vector<double>& windows, const std::string& hold,
            double coherence_min) {
  sysid::FitOptions fo;
  fo.num_order = num;
  fo.den_order = den;
  fo.fit_delay = delay;
  fo.delay_max_s = delay_max;
  fo.w_min_rad_s = wmin;
  fo.w_max_rad_s = wmax;
  fo.coherence_min = coherence_min;
  for (const std::string& s : fixes) {
    const size_t eq = s.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw cli_io::CommandLineError("--fix " + cli_io::excerpt(s) + ": expected NAME=VALUE, e.g. b0=0");
    }
    const std::string value = s.substr(eq + 1);
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0') {
      throw cli_io::CommandLineError("--fix " + cli_io::excerpt(s) + ": " + cli_io::excerpt(value) +
                                     " is not a number");
    }
    fo.fixed.push_back({s.substr(0, eq), v});
  }
  try {
    sysid::check_fit_options(fo);
  } catch (const sysid::Error& e) {
    throw cli_io::CommandLineError(e.what());
  }
  const sysid::SegmentRequest req = request(c, 128, true);

  const sysid::Segment seg = load(c, req);
  print_segment(c, seg);
  sysid::FrequencyResponseOptions fro;
  fro.windows_s = windows;
  fro.hold = sysid::input_hold_from_string(hold);
  const sysid::FrequencyResponse fr = sysid::estimate_frequency_response(seg.input, seg.output, seg.dt_s, fro);

  const sysid::FitResult fit = sysid::fit_transfer_function(fr, fo);

  std::cout << "windows";
  for (size_t i = 0; i < fr.windows_s.size(); ++i) {
    std::cout << " " << f(fr.windows_s[i], 3) << " s (" << f(fr.averages[i], 2) << " avg)";
  }
  std::cout << ", input hold " << sysid::to_string(fr.hold) << "\n";
  std::cout << "band " << f(fit.band_lo_rad_s) << " to " << f(fit.band_hi_rad_s) << " rad/s: " << fit.points_used
            << " of " << fit.points_in_band << " frequencies with coherence >= " << f(coherence_min, 2)
            << ", mean coherence " << f(fit.coherence_mean, 3) << "\n";
  cli_io::Outputs outputs;
  if (!c.json_out.empty()) {
    outputs.add(c.json_out, sysid::fit_json(fr, fit, {c.csv, c.input, c.output, &seg}).dump(1) + "\n");
  }
  if (!c.plot_out.empty()) {
    sysid::plot_bode(outputs.stage(c.plot_out), fr, fit, c.output + " / " + c.input + " (" + c.csv + ")");
  }
  outputs.commit();
  if (fit.refused) {
    std::cerr << "quad-sysid: fit refused: " << fit.refusal << "\n";
    return 3;
  }
  std::cout << "\n"
            << pad("parameter", 11) << pad("value", 13) << pad("CR bound", 12) << pad("CR %", 9) << "insens. %\n";
  for (const sysid::Parameter& p : fit.parameters) {
    std::cout << pad(p.name == "tau" ? "tau (s)" : p.name, 11) << pad(f(p.value, 6), 13);
    if (p.fixed) {
      std::cout << "(fixed)\n";
      continue;
    }
    const double a = std::fabs(p.value);
    std::cout << pad(f(p.cr_bound, 3), 12) << pad(f(100 * p.cr_bound / a, 3), 9) << f(100 * p.insensitivity / a, 3)
              << "\n";
  }
  std::cout << "\nT(s) = " << sysid::describe(fit.model) << "\n";
  for (const auto& pole : fit.poles) {
    if (pole.imag() < 0) continue;
    const double wn = std::abs(pole);
    std::cout << "pole " << f(pole.real()) << (pole.imag() > 0 ? " +/- " + f(pole.imag()) + "j" : std::string())
              << ": wn " << f(wn) << " rad/s";
    if (pole.imag() > 0) std::cout << ", zeta " << f(-pole.real() / wn, 3);
    std::cout << "\n";
  }
  for (const auto& z : fit.zeros) {
    if (z.imag() < 0) continue;
    std::cout << "zero " << f(z.real()) << (z.imag() > 0 ? " +/- " + f(z.imag()) + "j" : std::string()) << "\n";
  }
  std::cout << "cost J = " << f(fit.cost_J, 4) << ": " << fit.quality << " (J <= 50 good, <= 100 acceptable)\n";
  for (const std::string& w : fit.warnings) std::cout << "warning: " << w << "\n";
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Several inputs: mimo, ss, structure, and validate on a state-space model

struct Multi {
  std::string csv, time, json_out, plot_out, hold = "zoh";
  std::vector<std::string> inputs, outputs;
  std::vector<double> t0, t1, windows;
};

void add_multi(CLI::App* app, Multi* m, bool names_required) {
  app->add_option("--csv", m->csv, "log file: CSV with a header row")->required();
  auto* i = app->add_option("--inputs", m->inputs, "input columns, e.g. roll_cmd,pitch_cmd,yaw_cmd")->delimiter(',');
  auto* o = app->add_option("--outputs", m->outputs, "output columns, e.g. p,q,r,phi,theta")->delimiter(',');
  if (names_required) {
    i->required();
    o->required();
  }
  app->add_option("--time", m->time, "time column in s (default: t_s, time_s, t or time)");
  app->add_option("--t0", m->t0, "record starts, s: one per record (the sweeps of each axis), e.g. 0,90,180")
      ->delimiter(',')
      ->check(cli_io::finite());
  app->add_option("--t1", m->t1, "record ends, s, as many as --t0")->delimiter(',')->check(cli_io::finite());
  app->add_option("--json", m->json_out, "write the results as JSON here");
  app->add_option("--plot", m->plot_out, "write a PNG figure here");
}

void add_spectral(CLI::App* app, Multi* m) {
  app->add_option("--windows", m->windows, "window lengths in s (default: 5 from half the shortest record)")
      ->delimiter(',')
      ->check(cli_io::above(0));
  app->add_option("--hold", m->hold, "input between samples: zoh (a held command, default) or sampled")
      ->check(hold_name());
}

sysid::MimoRequest multi_request(const Multi& m) {
  sysid::MimoRequest r;
  r.inputs = m.inputs;
  r.outputs = m.outputs;
  r.time = m.time;
  if (m.t0.size() != m.t1.size()) {
    throw cli_io::CommandLineError("--t0 gives " + std::to_string(m.t0.size()) + " record starts, --t1 " +
                                   std::to_string(m.t1.size()) + " ends: one of each per record");
  }
  for (size_t k = 0; k < m.t0.size(); ++k) {
    if (!(m.t1[k] > m.t0[k])) {
      throw cli_io::CommandLineError("record " + std::to_string(k + 1) + ": --t1 " + f(m.t1[k]) +
                                     " s is not after --t0 " + f(m.t0[k]) + " s");
    }
    r.windows_s.push_back({m.t0[k], m.t1[k]});
  }
  auto dup = [](const std::vector<std::string>& v, const char* what) {
    for (size_t a = 0; a < v.size(); ++a)
      for (size_t b = a + 1; b < v.size(); ++b)
        if (v[a] == v[b])
          throw cli_io::CommandLineError(std::string(what) + " names " + cli_io::excerpt(v[a]) + " twice");
  };
  dup(r.inputs, "--inputs");
  dup(r.outputs, "--outputs");
  if (r.inputs.size() > 8) throw cli_io::CommandLineError("--inputs: at most 8 inputs");
  if (r.outputs.size() > 24) throw cli_io::CommandLineError("--outputs: at most 24 outputs");
  return r;
}

sysid::MimoData load_multi(const Multi& m, const sysid::MimoRequest& req) {
  std::string note;
  const sysid::Table table = sysid::read_csv(m.csv, &note);
  if (!note.empty()) std::cerr << "quad-sysid: note: " << note << "\n";
  sysid::MimoData d = sysid::extract_mimo(table, req);
  size_t samples = 0;
  for (const auto& r : d.records) samples += r.t_s.size();
  std::cout << "log " << m.csv << ": " << d.records.size() << " record" << (d.records.size() > 1 ? "s" : "") << ", "
            << samples << " samples, dt " << f(d.dt_s) << " s" << (d.resampled ? " (resampled)" : "") << "\n";
  return d;
}

sysid::MimoResponse response_of(const Multi& m, const sysid::MimoData& d) {
  sysid::FrequencyResponseOptions o;
  o.windows_s = m.windows;
  o.hold = sysid::input_hold_from_string(m.hold);
  o.points_per_decade = 30;
  sysid::MimoResponse fr = sysid::estimate_mimo_response(d, o);
  std::cout << "windows";
  for (size_t i = 0; i < fr.windows_s.size(); ++i)
    std::cout << " " << f(fr.windows_s[i], 3) << " s (" << f(fr.averages[i], 2) << " avg)";
  std::cout << ", input hold " << sysid::to_string(fr.hold) << "\n";
  return fr;
}

void print_pairs(const sysid::MimoResponse& fr, double coherence_min) {
  std::cout << "\n"
            << pad("output / input", 34) << pad("band rad/s", 16) << pad("partial g2", 12) << pad("single g2", 11)
            << "points g2 >= " << f(coherence_min, 2) << "\n";
  for (size_t o = 0; o < fr.outputs(); ++o) {
    for (size_t i = 0; i < fr.inputs(); ++i) {
      const auto band = fr.input_band(i);
      const sysid::MimoElement& e = fr.at(o, i);
      double cp = 0, cs = 0;
      int n = 0, good = 0;
      for (size_t g = 0; g < fr.w_rad_s.size(); ++g) {
        if (fr.w_rad_s[g] < band.first || fr.w_rad_s[g] > band.second) continue;
        cp += e.coherence[g];
        cs += e.coherence_single[g];
        good += e.coherence[g] >= coherence_min;
        ++n;
      }
      std::cout << pad(fr.output_names[o] + " / " + fr.input_names[i], 34)
                << pad(f(band.first, 3) + "-" + f(band.second, 3), 16) << pad(f(n ? cp / n : 0, 3), 12)
                << pad(f(n ? cs / n : 0, 3), 11) << good << " of " << n << "\n";
    }
  }
}

int run_mimo(const Multi& m) {
  const sysid::MimoRequest req = multi_request(m);
  const sysid::MimoData d = load_multi(m, req);
  const sysid::MimoResponse fr = response_of(m, d);
  print_pairs(fr, sysid::kCoherenceMin);
  cli_io::Outputs outputs;
  if (!m.json_out.empty()) {
    nlohmann::json j = sysid::to_json(fr);
    j["csv"] = m.csv;
    outputs.add(m.json_out, j.dump(1) + "\n");
  }
  if (!m.plot_out.empty()) sysid::plot_mimo(outputs.stage(m.plot_out), fr, "frequency-response matrix (" + m.csv + ")");
  outputs.commit();
  return 0;
}

nlohmann::json read_json_file(const std::string& path, const char* what, const char* hint) {
  cli_io::InputOptions o;
  o.what = what;
  o.max_bytes = 64 << 20;
  const std::string text = cli_io::read_text_file(path, o);
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) throw cli_io::BadInput(path + ": not valid JSON (" + hint + ")");
  return j;
}

sysid::StateSpaceStructure structure_file(const std::string& path) {
  nlohmann::json j = read_json_file(path, "structure", "see docs/sysid.md, or quad-sysid structure --json");
  if (j.is_object() && j.contains("state_space")) j = j["state_space"];  // an ss result
  try {
    return sysid::structure_from_json(j);
  } catch (const sysid::Error& e) {
    throw cli_io::BadInput(path + ": " + e.what());
  }
}

// --inputs/--outputs default to the structure's names; given, they map onto them in order.
void map_names(Multi* m, const sysid::StateSpaceStructure& s) {
  if (m->inputs.empty()) m->inputs = s.inputs;
  if (m->outputs.empty()) m->outputs = s.outputs;
  if (m->inputs.size() != s.inputs.size()) {
    throw cli_io::CommandLineError("--inputs names " + std::to_string(m->inputs.size()) + " columns, the model has " +
                                   std::to_string(s.inputs.size()) + " inputs");
  }
  if (m->outputs.size() != s.outputs.size()) {
    throw cli_io::CommandLineError("--outputs names " + std::to_string(m->outputs.size()) + " columns, the model has " +
                                   std::to_string(s.outputs.size()) + " outputs");
  }
}

int run_ss(Multi m, const std::string& model_path, double coherence_min) {
  if (!(coherence_min < 1)) throw cli_io::CommandLineError("--coherence-min must be below 1");
  multi_request(m);  // command-line checks before the files are read
  const sysid::StateSpaceStructure st = structure_file(model_path);
  map_names(&m, st);
  const sysid::MimoRequest req = multi_request(m);
  const sysid::MimoData d = load_multi(m, req);
  const sysid::MimoResponse fr = response_of(m, d);
  sysid::StateSpaceFitOptions so;
  so.coherence_min = coherence_min;
  const sysid::StateSpaceFit fit = sysid::fit_state_space(fr, st, so);
  cli_io::Outputs outputs;
  if (!m.json_out.empty()) {
    nlohmann::json j = sysid::to_json(fit);
    j["csv"] = m.csv;
    j["columns"] = {{"inputs", m.inputs}, {"outputs", m.outputs}};
    outputs.add(m.json_out, j.dump(1) + "\n");
  }
  if (!m.plot_out.empty()) sysid::plot_mimo(outputs.stage(m.plot_out), fr, "frequency-response matrix (" + m.csv + ")");
  outputs.commit();
  if (fit.refused) {
    std::cerr << "quad-sysid: fit refused: " << fit.refusal << "\n";
    return 3;
  }
  std::cout << "\n"
            << pad("parameter", 14) << pad("value", 13) << pad("model", 13) << pad("CR bound", 12) << pad("CR %", 9)
            << "insens. %\n";
  for (size_t p = 0; p < fit.parameters.size(); ++p) {
    const sysid::Parameter& par = fit.parameters[p];
    const double model = st.params[p].model;
    std::cout << pad(par.name, 14) << pad(f(par.value, 6), 13) << pad(std::isfinite(model) ? f(model, 6) : "-", 13);
    if (par.fixed) {
      std::cout << "(fixed)\n";
      continue;
    }
    const double a = std::fabs(par.value);
    std::cout << pad(f(par.cr_bound, 3), 12) << pad(f(100 * par.cr_bound / a, 3), 9)
              << f(100 * par.insensitivity / a, 3) << "\n";
  }
  std::cout << "\n" << pad("output / input", 34) << pad("used", 6) << pad("points", 8) << "J\n";
  for (const sysid::PairFit& p : fit.pairs) {
    std::cout << pad(p.output + " / " + p.input, 34) << pad(p.used ? "yes" : "no", 6)
              << pad(std::to_string(p.points), 8) << f(p.cost_J, 4) << "\n";
  }
  std::cout << "J_ave = " << f(fit.cost_ave, 4) << " over the pairs used (<= 100 acceptable; pairs <= 150-200)\n";
  for (const std::string& u : fit.undetermined)
    std::cout << "undetermined: " << u << ": fix or drop it and fit again\n";
  for (const std::string& w : fit.warnings) std::cout << "warning: " << w << "\n";
  return 0;
}

int run_validate_ss(Multi m, const sysid::StateSpaceStructure& st, double trim) {
  map_names(&m, st);
  const sysid::MimoRequest req = multi_request(m);
  const sysid::MimoData d = load_multi(m, req);
  nlohmann::json out;
  out["csv"] = m.csv;
  nlohmann::json recs = nlohmann::json::array();
  std::vector<sysid::Validation> first;
  for (size_t r = 0; r < d.records.size(); ++r) {
    const std::vector<sysid::Validation> v = sysid::validate_state_space(st, d.records[r], d.dt_s, trim);
    if (r == 0) first = v;
    nlohmann::json per = nlohmann::json::object();
    std::cout << "record " << r + 1 << " (" << f(d.records[r].t_s.front()) << " to " << f(d.records[r].t_s.back())
              << " s):\n";
    for (size_t o = 0; o < v.size(); ++o) {
      std::cout << "  " << pad(m.outputs[o], 14) << "NRMSE " << pad(f(v[o].nrmse, 4), 9) << "Theil U "
                << pad(f(v[o].theil, 4), 9) << "RMS error " << pad(f(v[o].rms_error, 4), 11) << "(measured peak "
                << f(v[o].measured_peak, 4) << ")\n";
      nlohmann::json j = sysid::to_json(v[o]);
      per[m.outputs[o]] = {{"nrmse", j["nrmse"]},
                           {"theil", j["theil"]},
                           {"rms_error", j["rms_error"]},
                           {"peak_error", j["peak_error"]},
                           {"measured_peak", j["measured_peak"]},
                           {"output_bias", j["output_bias"]}};
    }
    recs.push_back({{"t0_s", d.records[r].t_s.front()}, {"t1_s", d.records[r].t_s.back()}, {"outputs", per}});
  }
  out["records"] = recs;
  cli_io::Outputs outputs;
  if (!m.json_out.empty()) outputs.add(m.json_out, out.dump(1) + "\n");
  if (!m.plot_out.empty()) {
    plot::Figure fig;
    fig.title = "state-space model vs measured (" + m.csv + ", record 1)";
    for (size_t o = 0; o < first.size(); ++o) {
      plot::Panel p{m.outputs[o], "t (s)", m.outputs[o], false, false, 0, 0, {}};
      p.series.push_back({"measured", first[o].t_s, first[o].measured, "lines", 1});
      p.series.push_back({"model", first[o].t_s, first[o].predicted, "lines", 2});
      fig.panels.push_back(p);
    }
    fig.height_px = 220 * (int)fig.panels.size();
    std::string err;
    if (!plot::render_png(outputs.stage(m.plot_out), fig, &err)) throw cli_io::BadInput(err);
  }
  outputs.commit();
  return 0;
}

int run_structure(const std::string& params_path, const std::string& json_out) {
  const model::Params p = sysid::load_model_params(params_path);
  sysid::StateSpaceStructure s;
  try {
    s = sysid::hover_structure(p);
  } catch (const sysid::Error& e) {
    throw cli_io::BadInput(e.what());
  }
  nlohmann::json j = sysid::to_json(s);
  j["source"] = "quad-model linearization at hover, parameters " + params_path;
  const std::string text = j.dump(1) + "\n";
  if (json_out.empty()) {
    std::cout << text;
  } else {
    cli_io::write_file(json_out, text);
  }
  return 0;
}

int run_validate(const Common& c, Multi m, const std::string& model_path, const std::string& hold_name, double trim) {
  nlohmann::json j = read_json_file(model_path, "model", "write it with quad-sysid fit --json or ss --json");
  if (j.is_object() && (j.contains("state_space") || j.contains("states"))) {
    if (!c.input.empty() || !c.output.empty()) {
      throw cli_io::CommandLineError("a state-space model takes --inputs and --outputs (lists), not --input/--output");
    }
    m.csv = c.csv;
    m.time = c.time;
    if (c.t0_opt->count() || c.t1_opt->count()) {
      if (!(c.t0_opt->count() && c.t1_opt->count()))
        throw cli_io::CommandLineError("a state-space validation takes --t0 with --t1");
      m.t0 = {c.t0};
      m.t1 = {c.t1};
    }
    m.json_out = c.json_out;
    m.plot_out = c.plot_out;
    multi_request(m);
    return run_validate_ss(m, structure_file(model_path), trim);
  }
  if (c.input.empty() || c.output.empty()) {
    throw cli_io::CommandLineError("a transfer-function model needs --input and --output");
  }
  if (!m.inputs.empty() || !m.outputs.empty()) {
    throw cli_io::CommandLineError("--inputs/--outputs are for a state-space model; this one is a transfer function");
  }
  const sysid::SegmentRequest req = request(c, 10, false);
  sysid::InputHold hold = sysid::InputHold::kZeroOrder;
  sysid::TransferFunction model;
  try {
    model = sysid::model_from_json(j, &hold);
  } catch (const sysid::Error& e) {
    std::string why = e.what();
    if (why.rfind("model: ", 0) == 0) why.erase(0, 7);
    throw cli_io::BadInput(model_path + ": " + why);
  }
  if (!hold_name.empty()) hold = sysid::input_hold_from_string(hold_name);
  const sysid::Segment seg = load(c, req);
  print_segment(c, seg);
  const sysid::Validation v = sysid::validate(model, seg, hold, trim);
  std::cout << "model T(s) = " << sysid::describe(model) << ", input hold " << sysid::to_string(hold) << "\n";
  std::cout << "NRMSE " << f(v.nrmse, 4) << "   Theil U " << f(v.theil, 4) << "   RMS error " << f(v.rms_error, 4)
            << "   peak error " << f(v.peak_error, 4) << " at " << f(v.peak_error_t_s, 4) << " s (measured peak "
            << f(v.measured_peak, 4) << ")\n";
  nlohmann::json out = sysid::to_json(v);
  out["model"] = sysid::describe(model);
  out["csv"] = c.csv;
  out["input"] = c.input;
  out["output"] = c.output;
  cli_io::Outputs outputs;
  if (!c.json_out.empty()) outputs.add(c.json_out, out.dump(1) + "\n");
  if (!c.plot_out.empty()) {
    sysid::plot_validation(outputs.stage(c.plot_out), v, c.output + ": measured vs " + sysid::describe(model), c.input,
                           c.output);
  }
  outputs.commit();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "quad-sysid: frequency responses, transfer-function fits with delay (CIFER cost) and time-domain "
      "validation from flight logs"};
  app.set_version_flag("--version", QUAD_TOOL_VERSION);
  app.require_subcommand(1);

  Common fc;
  int num = 0, den = 0;
  bool delay = false;
  double delay_max = 0.5, wmin = 0, wmax = 0, coherence_min = sysid::kCoherenceMin;
  std::vector<std::string> fixes;
  std::vector<double> windows;
  std::string hold = "zoh";
  CLI::App* fit = app.add_subcommand("fit", "frequency response and a transfer-function fit");
  add_common(fit, &fc);
  fit->add_option("--num", num, "numerator order")->required()->check(CLI::Range(0, sysid::kMaxOrder));
  fit->add_option("--den", den, "denominator order (monic)")->required()->check(CLI::Range(0, sysid::kMaxOrder));
  fit->add_flag("--delay", delay, "fit a pure time delay e^(-tau s)");
  fit->add_option("--delay-max", delay_max, "upper end of the delay scan, s (default 0.5)")->check(cli_io::above(0));
  fit->add_option("--wmin", wmin, "fit band start, rad/s (default: where the input has power)")
      ->check(cli_io::at_least(0));
  fit->add_option("--wmax", wmax, "fit band end, rad/s")->check(cli_io::at_least(0));
  fit->add_option("--fix", fixes, "hold a parameter: b<k>, a<k> (s^k terms) or tau, e.g. --fix b0=0")->delimiter(',');
  fit->add_option("--windows", windows, "window lengths in s, e.g. 30,20,10,5 (default: 5 from record/2)")
      ->delimiter(',')
      ->check(cli_io::above(0));
  fit->add_option("--hold", hold, "input between samples: zoh (a held command, default) or sampled")
      ->check(hold_name());
  fit->add_option("--coherence-min", coherence_min, "fit only where coherence >= this (default 0.6)")
      ->check(cli_io::at_least(0));

  Common vc;
  std::string model_path, vhold;
  double trim = 0.2;
  CLI::App* val = app.add_subcommand("validate", "simulate a fitted model on another segment and compare");
  add_common(val, &vc, false);
  Multi vm;
  val->add_option("--inputs", vm.inputs, "a state-space model's input columns (default: its own names)")
      ->delimiter(',');
  val->add_option("--outputs", vm.outputs, "a state-space model's output columns (default: its own names)")
      ->delimiter(',');
  val->add_option("--model", model_path, "a fit's JSON (quad-sysid fit --json) or a state-space model (ss --json)")
      ->required();
  val->add_option("--hold", vhold, "zoh or sampled (default: as the fit used)")->check(hold_name());
  val->add_option("--trim", trim, "seconds at the start whose mean input is the trim (default 0.2)")
      ->check(cli_io::at_least(0));

  Multi mm;
  CLI::App* mimo = app.add_subcommand("mimo", "frequency-response matrix from several inputs, conditioned (MISOSA)");
  add_multi(mimo, &mm, true);
  add_spectral(mimo, &mm);

  Multi sm;
  std::string structure_path;
  double ss_coherence_min = sysid::kCoherenceMin;
  CLI::App* ss = app.add_subcommand("ss", "state-space model with named derivatives fitted to the response matrix");
  add_multi(ss, &sm, false);
  add_spectral(ss, &sm);
  ss->add_option("--model", structure_path, "the structure (JSON, docs/sysid.md; quad-sysid structure writes one)")
      ->required();
  ss->add_option("--coherence-min", ss_coherence_min, "fit only where partial coherence >= this (default 0.6)")
      ->check(cli_io::at_least(0));

  std::string params_path = "default", structure_out;
  CLI::App* stc = app.add_subcommand("structure", "the default hover structure from quad-model's linearization");
  stc->add_option("--params", params_path, "parameter set: default, paper-literal or a file")->capture_default_str();
  stc->add_option("--json", structure_out, "write it here (default: standard output)");

  sysid::ReportOptions ro;
  CLI::App* rep = app.add_subcommand("report",
                                     "the whole flight: every chirp and doublet segment identified and set "
                                     "beside the model's prediction; figures and report.md in --out");
  rep->add_option("--csv", ro.csv, "the flight log as CSV (quad-log csv LOG.BIN)")->required();
  rep->add_option("--out", ro.out_dir, "output directory (created; report.md, report.json, PNGs)")->required();
  rep->add_option("--json", ro.json, "also write the results as JSON here");
  rep->add_option("--law", ro.law, "the control law flown (default: the firmware's)");
  rep->add_option("--params", ro.params, "model parameters: default, paper-literal or a file")->capture_default_str();
  rep->add_option("--compute-delay", ro.compute_delay_s, "sensors read to ESC pulse in the model, s (default 0.006)")
      ->check(cli_io::at_least(0));
  rep->add_option("--max-db", ro.match_db, "acceptance: |flight - prediction| magnitude, dB (default 2)")
      ->check(cli_io::above(0));
  rep->add_option("--max-deg", ro.match_deg, "acceptance: phase, deg (default 10)")->check(cli_io::above(0));
  rep->add_option("--coherence-goal", ro.coherence_goal, "acceptance: mean coherence over the band (default 0.8)")
      ->check(cli_io::within(0, 1));
  rep->add_flag("--check", ro.check, "exit 3 when an axis misses the acceptance criterion");
  bool no_plots = false;
  rep->add_flag("--no-plots", no_plots, "skip the PNG figures");

  sysid::TrackOptions to;
  CLI::App* trk = app.add_subcommand("track",
                                     "a flown track against the mission's waypoints: closest approach, "
                                     "reached or not, a north-east plot");
  trk->add_option("--track", to.track, "track CSV: t_s, north_m, east_m (docs/sysid.md)")->required();
  trk->add_option("--waypoints", to.waypoints, "waypoints CSV: north_m, east_m [, radius_m]")->required();
  trk->add_option("--radius", to.default_radius_m, "acceptance radius where the file gives none, m (default 3)")
      ->check(cli_io::above(0));
  trk->add_option("--plot", to.plot, "write the PNG here");
  trk->add_option("--json", to.json, "write the results as JSON here");
  trk->add_flag("--check", to.check, "exit 3 when a waypoint was not reached");

  int code = 0;
  if (!cli_io::parse(app, argc, argv, "quad-sysid", &code)) return code;
  ro.plots = !no_plots;
  return cli_io::run("quad-sysid", [&] {
    if (fit->parsed()) return run_fit(fc, num, den, delay, delay_max, wmin, wmax, fixes, windows, hold, coherence_min);
    if (mimo->parsed()) return run_mimo(mm);
    if (ss->parsed()) return run_ss(sm, structure_path, ss_coherence_min);
    if (stc->parsed()) return run_structure(params_path, structure_out);
    if (rep->parsed()) return sysid::run_report(ro);
    if (trk->parsed()) return sysid::run_track(to);
    return run_validate(vc, vm, model_path, vhold, trim);
  });
}
