// SPDX-License-Identifier: BSD-3-Clause
// sysid_common.h - the constants and small helpers the sysid sources share (not the public API:
// that is sysid.h). CIFER's cost weights live here once, so fit and ss weigh points alike.
#pragma once

#include <cmath>
#include <complex>
#include <sstream>
#include <string>

namespace sysid {
namespace detail {

using cd = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDbPerNeper = 8.685889638065037;  // 20 / ln 10
constexpr double kDegPerRad = 57.29577951308232;
constexpr double kPhaseWeight = 0.01745;  // CIFER's W_p: 1 dB costs as much as 7.57 deg

// A number for a message, with `precision` significant digits.
inline std::string fmt(double v, int precision = 4) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

// CIFER's coherence weighting W_gamma = [1.58 (1 - exp(-gamma^2))]^2.
inline double coherence_weight(double g2) {
  const double w = 1.58 * (1.0 - std::exp(-g2));
  return w * w;
}

}  // namespace detail
}  // namespace sysid
