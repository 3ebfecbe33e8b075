// SPDX-License-Identifier: BSD-3-Clause
// vertical_loop.h - the height and climb-rate loops a law uses for Setpoints::vertical_mode
// kAltitude and kClimbRate (quad_types.h). Shared by the shipped laws so the vertical axis flies
// the same whatever attitude law is chosen; a law of one's own may close its own loop instead, or
// none (it then flies sp.collective in every vertical mode).
//
//   kAltitude:  climb-rate setpoint = sp.climb_rate_m_s (feed-forward) + height_gain (h_sp - h),
//               limited to [-max_descent, +max_climb]   (ArduCopter PSC_POSZ_P = 1.0 /s)
//   kClimbRate: climb-rate setpoint = sp.climb_rate_m_s, limited the same way
//   then U1 = sp.collective (the hover feed-forward) + rate_gain e + integral(rate_integral_gain e),
//   e = setpoint - climb rate, U1 in [0, 1], the integral within +-integral_limit.
// The integral is held where the law holds its own (disarmed, below take-off), and is zero in
// kCollective, so switching into a vertical mode starts bumpless from the feed-forward. A
// non-finite altitude or climb rate in a vertical mode gives sp.collective (the law's contract:
// a bad input the law uses gives the pilot's collective).
#pragma once

#include <math.h>

#include "quad_types.h"

namespace control {

struct VerticalLoopConfig {
  float height_gain_1_s = 1.0f;  // ArduCopter PSC_POSZ_P
  float max_climb_m_s = 2.5f;    // ArduCopter PILOT_SPEED_UP 250 cm/s
  float max_descent_m_s = 2.5f;  // PILOT_SPEED_DN 0 = PILOT_SPEED_UP
  // Near hover one unit of collective is ~2 g / hover_collective (~40 m/s^2): 0.08 per m/s is a
  // climb-rate loop of ~3 rad/s, well inside the attitude loops and the baro filter's 0.5 rad/s.
  float rate_gain_per_m_s = 0.08f;
  float rate_integral_gain_per_m = 0.06f;
  float integral_limit = 0.2f;  // collective the integral may add or take (0..1 units)
};

class VerticalLoop {
 public:
  void configure(const VerticalLoopConfig& c) {
    config_ = c;
    integral_ = 0.0f;
  }
  void reset() { integral_ = 0.0f; }
  float integral() const { return integral_; }

  // U1 for sp's vertical mode. integrate: the law's integrators run (not held).
  float update(const quad::AttitudeState& s, const quad::Setpoints& sp, float dt_s, bool integrate) {
    const float ff = isfinite(sp.collective) ? clamp(sp.collective, 0.0f, 1.0f) : 0.0f;
    if (sp.vertical_mode == quad::VerticalMode::kCollective || !isfinite(s.altitude_m) || !isfinite(s.climb_rate_m_s)) {
      integral_ = 0.0f;
      return ff;
    }
    float rate_sp = sp.climb_rate_m_s;
    if (sp.vertical_mode == quad::VerticalMode::kAltitude)
      rate_sp += config_.height_gain_1_s * (sp.altitude_m - s.altitude_m);
    rate_sp = clamp(rate_sp, -config_.max_descent_m_s, config_.max_climb_m_s);
    const float e = rate_sp - s.climb_rate_m_s;
    if (integrate) {
      integral_ = clamp(integral_ + config_.rate_integral_gain_per_m * e * dt_s, -config_.integral_limit,
                        config_.integral_limit);
    } else {
      integral_ = 0.0f;
    }
    return clamp(ff + config_.rate_gain_per_m_s * e + integral_, 0.0f, 1.0f);
  }

 private:
  static float clamp(float v, float lo, float hi) { return v < lo ? lo : (v > hi ? hi : v); }
  VerticalLoopConfig config_;
  float integral_ = 0.0f;
};

}  // namespace control
