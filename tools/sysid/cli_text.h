// SPDX-License-Identifier: BSD-3-Clause
// cli_text.h - what quad-sysid's subcommands share for their printed tables and the model's
// parameter sets.
#pragma once

#include <cmath>
#include <sstream>
#include <string>

#include "cli_io.h"
#include "params.h"

namespace sysid {

// A number with `precision` significant digits, "-" if not finite.
inline std::string f(double v, int precision = 4) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

// Left-aligned in a column of width w (at least one space after).
inline std::string pad(const std::string& s, size_t w) {
  return s.size() >= w ? s + " " : s + std::string(w - s.size(), ' ');
}

// A parameter set by name (default, paper-literal: tools/model/params) or a file path.
inline model::Params load_model_params(const std::string& name) {
  const std::string path = name.find('/') == std::string::npos && name.find('.') == std::string::npos
                               ? std::string(QUAD_MODEL_PARAMS_DIR) + "/" + name + ".params"
                               : name;
  model::Params p;
  std::string err;
  if (!model::load_params(path, model::Params(), &p, &err)) throw cli_io::BadInput(err);
  return p;
}

}  // namespace sysid
