// SPDX-License-Identifier: BSD-3-Clause
#include "state_feedback.h"

#include "hal/progmem.h"

#ifdef QUAD_SF_GAINS_HEADER
#include QUAD_SF_GAINS_HEADER
#else
#include "state_feedback_gains.h"
#endif

namespace control {

static_assert(sf_gains::kFormatVersion == 1, "state_feedback_gains.h: this law reads format version 1");
static_assert(sf_gains::kStates == StateFeedback::kStates && sf_gains::kInputs == StateFeedback::kInputs,
              "state_feedback_gains.h: K must be 3 inputs x 6 states");

namespace {
const char kName[] PROGMEM = "state_feedback";
}  // namespace

constexpr uint8_t StateFeedback::kStates;
constexpr uint8_t StateFeedback::kInputs;

const char* StateFeedback::name_P() { return kName; }
const char* StateFeedback::gains_source_P() { return sf_gains::kSource; }

StateFeedback::Config StateFeedback::default_config() {
  Config c;
  for (uint8_t i = 0; i < kInputs; ++i) {
    for (uint8_t j = 0; j < kStates; ++j) c.k[i][j] = pgm_read_float(&sf_gains::kK[i][j]);
  }
  c.takeoff_collective = 0.3f;
  c.max_yaw_error_rad = 0.5f;
  return c;
}

void StateFeedback::init() {
  configure(default_config());
  armed_ = false;
  reset();
}

bool StateFeedback::configure(const Config& c) {
  for (uint8_t i = 0; i < kInputs; ++i) {
    for (uint8_t j = 0; j < kStates; ++j) {
      if (!finite(c.k[i][j])) return false;
    }
  }
  if (!finite(c.takeoff_collective) || !(finite(c.max_yaw_error_rad) && c.max_yaw_error_rad > 0)) return false;
  for (uint8_t i = 0; i < kInputs; ++i) {
    nonzero_[i] = 0;
    for (uint8_t j = 0; j < kStates; ++j) {
      k_[i][j] = c.k[i][j];
      if (c.k[i][j] != 0.0f) nonzero_[i] |= (uint8_t)(1u << j);
    }
  }
  takeoff_collective_ = c.takeoff_collective;
  max_yaw_error_rad_ = c.max_yaw_error_rad;
  return true;
}

void StateFeedback::reset() {
  vertical_.reset();
  prime_ = true;
  last_ = {0, 0, 0, 0};
}

quad::VirtualCommands StateFeedback::update(const quad::AttitudeState& s, const quad::Setpoints& sp, float dt_s) {
  if (!valid_dt(dt_s)) return last_;
  if (!setpoints_finite(sp) || !finite(s.roll_rad) || !finite(s.pitch_rad) || !finite(s.yaw_rad) ||
      !finite(s.roll_rate_rad_s) || !finite(s.pitch_rate_rad_s) || !finite(s.yaw_rate_rad_s)) {
    reset();
    last_ = safe_commands(sp);
    return last_;
  }
  held_ = hold_integrators(armed_, sp.collective, takeoff_collective_);
  // The heading reference: the setpoint in angle mode; in rate mode the integral of the rate
  // setpoint, started from the measured heading.
  if (sp.yaw_mode == quad::AxisMode::kAngle) {
    yaw_ref_rad_ = sp.yaw_rad;
    prime_ = false;
  } else if (held_ || prime_) {
    yaw_ref_rad_ = s.yaw_rad;
    prime_ = false;
  } else {
    yaw_ref_rad_ = wrap_pi(yaw_ref_rad_ + sp.yaw_rate_rad_s * dt_s);
  }
  float yaw_error = wrap_pi(s.yaw_rad - yaw_ref_rad_);
  if (yaw_error > max_yaw_error_rad_) {
    yaw_error = max_yaw_error_rad_;
    if (sp.yaw_mode == quad::AxisMode::kRate) yaw_ref_rad_ = wrap_pi(s.yaw_rad - max_yaw_error_rad_);
  } else if (yaw_error < -max_yaw_error_rad_) {
    yaw_error = -max_yaw_error_rad_;
    if (sp.yaw_mode == quad::AxisMode::kRate) yaw_ref_rad_ = wrap_pi(s.yaw_rad + max_yaw_error_rad_);
  }
  // Roll and pitch: no angle error in rate mode, the rate error instead of the rate.
  const AxisError roll = roll_error(s, sp), pitch = pitch_error(s, sp);
  const float yaw_rate_error =
      sp.yaw_mode == quad::AxisMode::kRate ? s.yaw_rate_rad_s - sp.yaw_rate_rad_s : s.yaw_rate_rad_s;
  const float dx[kStates] = {roll.angle_rad,  pitch.angle_rad,  yaw_error,
                             roll.rate_rad_s, pitch.rate_rad_s, yaw_rate_error};
  float u[kInputs];
  for (uint8_t i = 0; i < kInputs; ++i) {
    float acc = 0;
    for (uint8_t j = 0; j < kStates; ++j) {
      // The mask (set in configure) skips a K's zeros without a float compare: the shipped LQR K
      // has exact zeros between the axes; a dense K costs 18 multiply-adds.
      if (nonzero_[i] & (1u << j)) acc -= k_[i][j] * dx[j];
    }
    u[i] = clampf(acc, -1.0f, 1.0f);
  }
  last_.collective = vertical_.update(s, sp, dt_s, !held_);
  last_.roll = u[0];
  last_.pitch = u[1];
  last_.yaw = u[2];
  return last_;
}

bool StateFeedback::self_test() {
  // K must push each axis back toward its reference (positive diagonal on the angle and rate
  // columns of its own axis), then the contract's probes.
  bool ok = true;
  for (uint8_t i = 0; i < kInputs; ++i) ok = ok && k_[i][i] > 0 && k_[i][i + 3] >= 0;
  return probe_self_test(*this) && ok;
}

}  // namespace control
