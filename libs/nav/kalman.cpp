// SPDX-License-Identifier: BSD-3-Clause
// kalman.cpp - the constant-velocity GPS Kalman filter (see nav.h).
#include "nav.h"

namespace nav {
namespace {

bool is_finite(float x) { return x - x == 0.0f; }  // false for NaN and both infinities

}  // namespace

void GpsKalman::initialize(float north_m, float east_m) {
  n_.pos = north_m;
  e_.pos = east_m;
  n_.vel = 0.0f;
  e_.vel = 0.0f;
  p00_ = config_.position_sigma_m * config_.position_sigma_m;
  p01_ = 0.0f;
  p11_ = config_.initial_velocity_sigma_m_s * config_.initial_velocity_sigma_m_s;
  initialized_ = true;
  rejections_ = 0;
}

void GpsKalman::predict(float dt_s, float accel_north_m_s2, float accel_east_m_s2) {
  if (!initialized_ || !(dt_s > 0.0f && dt_s <= 10.0f)) return;
  if (!is_finite(accel_north_m_s2) || !is_finite(accel_east_m_s2)) {
    accel_north_m_s2 = 0.0f;
    accel_east_m_s2 = 0.0f;
  }
  const float dt2 = dt_s * dt_s;
  n_.pos += n_.vel * dt_s + 0.5f * accel_north_m_s2 * dt2;
  e_.pos += e_.vel * dt_s + 0.5f * accel_east_m_s2 * dt2;
  n_.vel += accel_north_m_s2 * dt_s;
  e_.vel += accel_east_m_s2 * dt_s;
  accel_n_m_s2_ = accel_north_m_s2;
  accel_e_m_s2_ = accel_east_m_s2;
  since_fix_n_m_s_ += accel_north_m_s2 * dt_s;
  since_fix_e_m_s_ += accel_east_m_s2 * dt_s;
  // P = F P F' + Q, F = [[1, dt], [0, 1]], Q = q [[dt^3/3, dt^2/2], [dt^2/2, dt]]
  const float q = config_.accel_sigma_m_s2 * config_.accel_sigma_m_s2;
  p00_ += dt_s * (2.0f * p01_ + dt_s * p11_) + q * dt2 * dt_s * (1.0f / 3.0f);
  p01_ += dt_s * p11_ + 0.5f * q * dt2;
  p11_ += q * dt_s;
}

bool GpsKalman::measure(float c0, float c1, float c_measured, float r, float in_n, float in_e) {
  const float inv_s = 1.0f / (c_measured + r);
  // Normalized innovation squared against the gate (a chi-square with 2 degrees of freedom).
  if (config_.gate_sigmas > 0.0f && (in_n * in_n + in_e * in_e) * inv_s > config_.gate_sigmas * config_.gate_sigmas) {
    return false;
  }
  const float k0 = c0 * inv_s;
  const float k1 = c1 * inv_s;
  n_.pos += k0 * in_n;
  e_.pos += k0 * in_e;
  n_.vel += k1 * in_n;
  e_.vel += k1 * in_e;
  // P = (I - K H) P = P - K c'
  p00_ -= k0 * c0;
  p01_ -= k0 * c1;
  p11_ -= k1 * c1;
  return true;
}

GpsKalman::Result GpsKalman::update_position(float north_m, float east_m, float age_s) {
  if (!is_finite(north_m) || !is_finite(east_m)) {
    if (total_rejections_ != 0xFFFF) ++total_rejections_;
    return Result::kRejected;
  }
  if (!(age_s >= 0.0f && age_s <= 2.0f)) age_s = 0.0f;
  // The velocity of this epoch (a later RMC) is compared with the velocity of then: the
  // acceleration since, the last input held over the fix's age.
  since_fix_n_m_s_ = accel_n_m_s2_ * age_s;
  since_fix_e_m_s_ = accel_e_m_s2_ * age_s;
  if (!initialized_) {
    initialize(north_m, east_m);
    return Result::kInitialized;
  }
  // H = [1, -age]. A fix outside the gate (a corrupted sentence the checksum missed, multipath)
  // is dropped, but a run of them means the estimate is what is wrong, and the filter starts over.
  const float r = config_.position_sigma_m * config_.position_sigma_m;
  const float c0 = p00_ - age_s * p01_, c1 = p01_ - age_s * p11_;
  if (!measure(c0, c1, c0 - age_s * c1, r, north_m - (n_.pos - age_s * n_.vel), east_m - (e_.pos - age_s * e_.vel))) {
    if (total_rejections_ != 0xFFFF) ++total_rejections_;
    if (config_.max_rejections != 0 && ++rejections_ >= config_.max_rejections) {
      initialize(north_m, east_m);
      return Result::kRestarted;
    }
    return Result::kRejected;
  }
  rejections_ = 0;
  return Result::kAccepted;
}

GpsKalman::Result GpsKalman::update_velocity(float north_m_s, float east_m_s) {
  if (!initialized_ || !is_finite(north_m_s) || !is_finite(east_m_s)) return Result::kRejected;
  // H = [0, 1]
  const float r = config_.velocity_sigma_m_s * config_.velocity_sigma_m_s;
  return measure(p01_, p11_, p11_, r, north_m_s - n_.vel, east_m_s - e_.vel) ? Result::kAccepted : Result::kRejected;
}

GpsKalman::Result GpsKalman::update_fix_velocity(float north_m_s, float east_m_s) {
  return update_velocity(north_m_s + since_fix_n_m_s_, east_m_s + since_fix_e_m_s_);
}

}  // namespace nav
