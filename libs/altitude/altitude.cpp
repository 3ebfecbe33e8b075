// SPDX-License-Identifier: BSD-3-Clause
#include "altitude.h"

#include <math.h>

namespace altitude {
namespace {
float clampf(float v, float lo, float hi) { return v < lo ? lo : (v > hi ? hi : v); }
}  // namespace

float up_acceleration_m_s2(const quad::Vec3f& f, float sin_roll, float cos_roll, float sin_pitch, float cos_pitch) {
  const float down = -sin_pitch * f.x + sin_roll * cos_pitch * f.y + cos_roll * cos_pitch * f.z;
  return -down - kGravity_m_s2;
}

// ---- VerticalEstimator ----------------------------------------------------------------------

void VerticalEstimator::configure(const EstimatorConfig& config) {
  config_ = config;
  const float tau = config.time_constant_s > 0.1f ? config.time_constant_s : 0.1f;
  k1_ = 3.0f / tau;
  k2_ = 3.0f / (tau * tau);
  k3_ = 1.0f / (tau * tau * tau);
  reset();
}

void VerticalEstimator::reset() {
  h_ = v_ = c_ = offset_ = 0.0f;
  since_baro_s_ = 0.0f;
  baro_seen_ = false;
}

void VerticalEstimator::predict(float up_accel_m_s2, float dt_s) {
  if (!(dt_s > 0.0f && dt_s <= 0.1f)) return;
  if (since_baro_s_ < 1000.0f) since_baro_s_ += dt_s;
  if (!isfinite(up_accel_m_s2)) return;
  const float a = up_accel_m_s2 + c_;
  if (on_ground_) {
    // Still on the ground: whatever the accelerometer reads is its bias.
    c_ = clampf(c_ - a * dt_s / config_.ground_tau_s, -config_.max_bias_m_s2, config_.max_bias_m_s2);
    h_ = v_ = 0.0f;
    return;
  }
  h_ += (v_ + 0.5f * a * dt_s) * dt_s;
  v_ += a * dt_s;
}

void VerticalEstimator::correct(float baro_height_m) {
  if (!isfinite(baro_height_m)) return;
  if (!valid()) {
    // First reading, or back after the estimate ran out: start over from the barometer. The
    // take-off point stays where it was unless this is the very first reading.
    if (!baro_seen_) offset_ = baro_height_m;
    h_ = on_ground_ ? 0.0f : baro_height_m - offset_;
    v_ = 0.0f;
    baro_seen_ = true;
    since_baro_s_ = 0.0f;
    return;
  }
  const float dt = since_baro_s_ < config_.max_baro_dt_s ? since_baro_s_ : config_.max_baro_dt_s;
  since_baro_s_ = 0.0f;
  if (on_ground_) {
    // The barometer drifts with its temperature while the craft sits still: the take-off point
    // follows it, so the height at arming is zero.
    offset_ += (baro_height_m - offset_) * (dt / (config_.ground_tau_s + dt));
    return;
  }
  float err = baro_height_m - offset_ - h_;
  if (rotors_ && h_ < config_.ground_effect_height_m && err < 0.0f) {
    err = err + config_.ground_effect_dead_zone_m < 0.0f ? err + config_.ground_effect_dead_zone_m : 0.0f;
  }
  h_ += k1_ * err * dt;
  v_ += k2_ * err * dt;
  c_ = clampf(c_ + k3_ * err * dt, -config_.max_bias_m_s2, config_.max_bias_m_s2);
}

// ---- altitude hold ----------------------------------------------------------------------------

float stick_climb_rate_m_s(float stick, const HoldConfig& c) {
  if (!isfinite(stick)) return 0.0f;
  const float d = clampf(stick, 0.0f, 1.0f) - 0.5f;
  const float span = 0.5f - c.deadband;
  if (span <= 0.0f) return 0.0f;
  if (d > c.deadband) return (d - c.deadband) / span * c.climb_max_m_s;
  if (d < -c.deadband) return (d + c.deadband) / span * c.descend_max_m_s;
  return 0.0f;
}

bool AltitudeHold::update(bool requested, bool valid, bool flying, float height_m, float climb_rate_m_s, float dt_s,
                          float stick) {
  if (!(requested && valid && flying) || !isfinite(height_m)) {
    active_ = false;
    return false;
  }
  if (!active_) {
    if (height_m < config_.engage_height_m) return false;
    active_ = true;
    target_m_ = height_m;
    rate_m_s_ =
        isfinite(climb_rate_m_s) ? clampf(climb_rate_m_s, -config_.descend_max_m_s, config_.climb_max_m_s) : 0.0f;
  }
  const float wanted = stick_climb_rate_m_s(stick, config_);
  const float step = config_.accel_max_m_s2 * (dt_s > 0.0f && dt_s < 0.1f ? dt_s : 0.0f);
  rate_m_s_ = clampf(wanted, rate_m_s_ - step, rate_m_s_ + step);
  target_m_ = clampf(target_m_ + rate_m_s_ * (dt_s > 0.0f && dt_s < 0.1f ? dt_s : 0.0f), height_m - config_.leash_m,
                     height_m + config_.leash_m);
  return true;
}

quad::Setpoints AltitudeHold::apply(const quad::Setpoints& pilot, float hover_collective) const {
  quad::Setpoints sp = pilot;
  if (!active_) return sp;
  sp.vertical_mode = quad::VerticalMode::kAltitude;
  sp.altitude_m = target_m_;
  sp.climb_rate_m_s = rate_m_s_;
  sp.collective = hover_collective;
  return sp;
}

// ---- hover learning ----------------------------------------------------------------------------

void HoverLearner::update(float collective, bool flying, float height_m, float climb_rate_m_s, float body_z_up,
                          float dt_s) {
  if (!flying || !isfinite(collective) || !(height_m >= config_.min_height_m) ||
      !(fabsf(climb_rate_m_s) < config_.max_climb_rate_m_s) || !(body_z_up > config_.min_body_z_up) ||
      !(dt_s > 0.0f && dt_s < 1.0f)) {
    return;
  }
  if (dt_s != weight_dt_s_) {
    weight_ = dt_s / (config_.time_constant_s + dt_s);
    weight_dt_s_ = dt_s;
  }
  hover_ = clampf(hover_ + (collective - hover_) * weight_, config_.min, config_.max);
}

// ---- landing detector ----------------------------------------------------------------------------

bool LandDetector::update(quad::VerticalMode mode, float climb_rate_m_s, float collective, float hover_collective,
                          uint16_t dt_ms) {
  const bool active = mode != quad::VerticalMode::kCollective;
  const bool still = fabsf(climb_rate_m_s) < config_.max_climb_rate_m_s;
  const bool pushing_down = collective < config_.collective_fraction * hover_collective;
  if (active && still && pushing_down) {
    ms_ = (uint16_t)(ms_ + dt_ms > 60000u ? 60000u : ms_ + dt_ms);
  } else {
    ms_ = 0;
  }
  return landed();
}

float throttle_for_safety(float stick_collective, bool hold_active, bool landed, float hover_collective) {
  if (!hold_active) return stick_collective;
  return landed ? 0.0f : hover_collective;
}

}  // namespace altitude
