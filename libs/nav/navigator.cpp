// SPDX-License-Identifier: BSD-3-Clause
// navigator.cpp - mission sequencing, the position/velocity loop and the angle setpoints.
#include <math.h>

#include "nav.h"

namespace nav {
namespace {

constexpr float kPi = 3.14159265f;

bool is_finite(float x) { return x - x == 0.0f; }

float clamp(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }

// Scales (x, y) down to at most `limit` long, keeping its direction.
void limit_length(float& x, float& y, float limit) {
  const float l2 = x * x + y * y;
  if (l2 > limit * limit && l2 > 0.0f) {
    const float k = limit / sqrtf(l2);
    x *= k;
    y *= k;
  }
}

}  // namespace

constexpr uint8_t Mission::kMaxWaypoints;

float wrap_pi(float angle_rad) {
  if (!is_finite(angle_rad)) return 0.0f;
  if (angle_rad > kPi || angle_rad <= -kPi) {
    angle_rad = fmodf(angle_rad + kPi, 2.0f * kPi);
    if (angle_rad <= 0.0f) angle_rad += 2.0f * kPi;
    angle_rad -= kPi;
  }
  return angle_rad;
}

float speed_demand_m_s(float distance_m, float gain_1_s, float max_accel_m_s2, float max_speed_m_s) {
  if (!(distance_m > 0.0f) || !(gain_1_s > 0.0f)) return 0.0f;
  float v;
  const float linear_m = max_accel_m_s2 / (gain_1_s * gain_1_s);
  if (max_accel_m_s2 > 0.0f && distance_m > linear_m) {
    v = sqrtf(2.0f * max_accel_m_s2 * (distance_m - 0.5f * linear_m));
  } else {
    v = gain_1_s * distance_m;
  }
  return v < max_speed_m_s ? v : max_speed_m_s;
}

bool Mission::add(const Waypoint& w) {
  if (count_ >= kMaxWaypoints) return false;
  const int32_t kLat = 90 * gps::kE7PerDegree, kLon = 180 * gps::kE7PerDegree;
  if (w.position.lat_e7 < -kLat || w.position.lat_e7 > kLat) return false;
  if (w.position.lon_e7 < -kLon || w.position.lon_e7 > kLon) return false;
  if (!(w.acceptance_radius_m > 0.0f) || !is_finite(w.acceptance_radius_m) || !is_finite(w.alt_m)) return false;
  items_[count_++] = w;
  return true;
}

void Navigator::configure(const NavConfig& config) {
  config_ = config;
  max_horizontal_accel_m_s2_ = config.gravity_m_s2 * tanf(clamp(config.max_tilt_rad, 0.0f, 1.2f));
}

bool Navigator::start_mission(const Mission& mission, const gps::LocalFrame& frame) {
  if (mission.count() == 0 || !frame.has_origin()) return false;
  mission_ = &mission;
  frame_ = &frame;
  mode_ = Mode::kMission;
  done_ = false;
  activate(0);
  return true;
}

void Navigator::hold(float north_m, float east_m, float alt_m) {
  mode_ = Mode::kHold;
  done_ = false;
  target_n_ = is_finite(north_m) ? north_m : 0.0f;
  target_e_ = is_finite(east_m) ? east_m : 0.0f;
  target_alt_m_ = alt_m;
}

void Navigator::stop() {
  mode_ = Mode::kIdle;
  integral_n_ = 0.0f;
  integral_e_ = 0.0f;
}

void Navigator::activate(uint8_t index) {
  index_ = index;
  const Waypoint& w = mission_->at(index);
  frame_->to_ne_m(w.position, target_n_, target_e_);
  target_alt_m_ = w.alt_m;
  radius_m_ = w.acceptance_radius_m;
}

NavOutput Navigator::update(const NavInput& in, float dt_s) {
  NavOutput out = NavOutput();
  out.target_alt_m = target_alt_m_;
  out.waypoint = index_;
  out.mission_done = done_;
  const bool inputs_ok = in.position_valid && is_finite(in.north_m) && is_finite(in.east_m) &&
                         is_finite(in.north_m_s) && is_finite(in.east_m_s) && is_finite(in.heading_rad) &&
                         dt_s > 0.0f && dt_s < 1.0f;
  if (mode_ == Mode::kIdle || !inputs_ok) {
    // Let go: level setpoints, and no integral carried into the next engagement.
    integral_n_ = 0.0f;
    integral_e_ = 0.0f;
    return out;
  }

  float dn = target_n_ - in.north_m;
  float de = target_e_ - in.east_m;
  float distance = sqrtf(dn * dn + de * de);
  float reach_m = radius_m_ - config_.reach_margin_m;
  if (reach_m < kMinReachFraction * radius_m_) reach_m = kMinReachFraction * radius_m_;
  if (mode_ == Mode::kMission && distance <= reach_m) {
    if (index_ + 1 < mission_->count()) {
      activate((uint8_t)(index_ + 1));
      dn = target_n_ - in.north_m;
      de = target_e_ - in.east_m;
      distance = sqrtf(dn * dn + de * de);
    } else {
      done_ = true;
      mode_ = Mode::kHold;  // stay over the last waypoint
    }
  }

  // Position loop: the speed demand points at the target.
  const float speed =
      speed_demand_m_s(distance, config_.position_gain_1_s, config_.max_accel_m_s2, config_.max_speed_m_s);
  float want_vn = 0.0f, want_ve = 0.0f;
  if (distance > 1e-3f) {
    const float k = speed / distance;
    want_vn = dn * k;
    want_ve = de * k;
  }
  // Velocity loop (PI) -> earth-frame acceleration demand.
  const float err_vn = want_vn - in.north_m_s;
  const float err_ve = want_ve - in.east_m_s;
  integral_n_ += config_.velocity_integral_1_s2 * err_vn * dt_s;
  integral_e_ += config_.velocity_integral_1_s2 * err_ve * dt_s;
  limit_length(integral_n_, integral_e_, config_.max_integral_m_s2);
  float accel_n = config_.velocity_gain_1_s * err_vn + integral_n_;
  float accel_e = config_.velocity_gain_1_s * err_ve + integral_e_;
  limit_length(accel_n, accel_e, max_horizontal_accel_m_s2_);

  // Into the heading frame, then the tilt that makes that acceleration while holding altitude:
  // forward = -g tan(pitch), right = g tan(roll) / cos(pitch).
  const float heading = in.heading_rad + config_.declination_rad;
  const float c = cosf(heading), s = sinf(heading);
  const float accel_forward = c * accel_n + s * accel_e;
  const float accel_right = -s * accel_n + c * accel_e;
  const float g = config_.gravity_m_s2;
  out.pitch_rad = atan2f(-accel_forward, g);
  out.roll_rad = atan2f(accel_right * cosf(out.pitch_rad), g);

  out.bearing_rad = distance > 1e-3f ? atan2f(de, dn) : wrap_pi(heading);
  out.heading_error_rad = wrap_pi(out.bearing_rad - heading);
  if (mode_ == Mode::kMission && config_.face_waypoint && distance > config_.face_min_distance_m) {
    out.yaw_rate_rad_s =
        clamp(config_.yaw_gain_1_s * out.heading_error_rad, -config_.max_yaw_rate_rad_s, config_.max_yaw_rate_rad_s);
  }
  out.distance_m = distance;
  out.speed_demand_m_s = speed;
  out.target_alt_m = target_alt_m_;
  out.waypoint = index_;
  out.mission_done = done_;
  out.steering = true;
  return out;
}

void apply(const NavOutput& out, quad::Setpoints& setpoints) {
  if (!out.steering) return;
  setpoints.roll_rad = out.roll_rad;
  setpoints.pitch_rad = out.pitch_rad;
  setpoints.yaw_rate_rad_s = out.yaw_rate_rad_s;
  setpoints.roll_mode = setpoints.pitch_mode = quad::AxisMode::kAngle;  // what it steers with
  setpoints.yaw_mode = quad::AxisMode::kRate;
}

}  // namespace nav
