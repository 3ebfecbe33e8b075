// SPDX-License-Identifier: BSD-3-Clause
// cli_common.h - what the quad-model subcommands share: loading the parameter set, the trim,
// text plus JSON output, one-line failures.
#pragma once

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_io.h"
#include "linear.h"
#include "params.h"

namespace cli {

using json = nlohmann::json;
using model::MatrixXd;
using model::Params;

// A bad input: one line on stderr, exit 1.
struct Failure : cli_io::BadInput {
  using cli_io::BadInput::BadInput;
};
// An option value out of range: exit 2, like any other command-line error.
using UsageError = cli_io::CommandLineError;

inline json to_json(const MatrixXd& m) {
  json rows = json::array();
  for (int i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (int j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

// ---------------------------------------------------------------- common plumbing

struct Common {
  std::string params = "default";
  std::string json_path;
  double altitude_m = 10.0;
};

inline Params load(const Common& c, std::string* origin) {
  std::string path = c.params;
  if (path == "default" || path == "paper-literal") path = std::string(QUAD_MODEL_PARAMS_DIR) + "/" + path + ".params";
  Params p;
  std::string err;
  if (!model::load_params(path, Params(), &p, &err)) throw Failure(err);
  if (origin) *origin = path;
  return p;
}

inline model::Trim trim_or_fail(const Params& p, double altitude_m) {
  model::Trim t;
  std::string err;
  if (!(altitude_m >= 0) || !std::isfinite(altitude_m)) throw UsageError("--altitude must be a finite number >= 0");
  if (!model::hover_trim(p, altitude_m, &t, &err)) throw Failure(err);
  return t;
}

// Text goes to stdout unless the JSON does. Files (--json, --plot, --header) are staged in
// `files` and all put in place by finish(), so a command that fails leaves none of them.
struct Out {
  std::ostringstream text;
  json j;
  cli_io::Outputs files;
  void finish(const Common& c) {
    if (!c.json_path.empty()) files.add(c.json_path, j.dump(2) + "\n");
    if (c.json_path != "-") std::cout << text.str();
    files.commit();
  }
};

inline std::string fmt(const char* f, double v) {
  // One number in the caller's format (%.3g, %8.4f, ...): < 64 bytes.
  char buf[64];
  (void)std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

inline void check_finite(const char* name, double v) {
  if (!std::isfinite(v)) throw UsageError(std::string(name) + " must be a finite number");
}

inline model::InputMap input_map(const std::string& name, const Params& p, const model::Trim& t) {
  if (name == "pulse") return model::pulse_inputs(p, t);
  if (name == "rotor") return model::rotor_speed_inputs(t);
  if (name == "virtual") return model::physical_virtual_inputs(p, t);
  throw UsageError("--input must be pulse, rotor or virtual, got " + cli_io::excerpt(name));
}

inline json eig_json(const Eigen::VectorXcd& ev) {
  json a = json::array();
  for (int i = 0; i < ev.size(); ++i) a.push_back({ev[i].real(), ev[i].imag()});
  return a;
}

inline std::string eig_text(Eigen::VectorXcd ev) {
  std::sort(ev.data(), ev.data() + ev.size(), [](const std::complex<double>& a, const std::complex<double>& b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  std::ostringstream s;
  for (int i = 0; i < ev.size(); ++i) {
    const double re = std::fabs(ev[i].real()) < 1e-9 ? 0.0 : ev[i].real();
    const double im = std::fabs(ev[i].imag()) < 1e-9 ? 0.0 : ev[i].imag();
    s << "  " << fmt("%10.4f", re);
    if (im != 0) s << (im > 0 ? " + " : " - ") << fmt("%.4f", std::fabs(im)) << "i";
    s << "\n";
  }
  return s.str();
}

}  // namespace cli
