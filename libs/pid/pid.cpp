// SPDX-License-Identifier: BSD-3-Clause
#include "pid.h"

#include <math.h>

namespace pid {
namespace {
constexpr float kTwoPi = 6.28318530718f;
bool finite(float v) { return isfinite(v); }
}  // namespace

Pid::Pid() { update_internal_gains(); }

Pid::Pid(const Config& config) {
  if (!configure(config)) update_internal_gains();
}

bool Pid::configure(const Config& c) {
  if (!finite(c.kp) || !finite(c.ki_per_s) || !finite(c.td_s) || c.kp < 0 || c.ki_per_s < 0 || c.td_s < 0) return false;
  if (!finite(c.sample_time_s) || !(c.sample_time_s > 0)) return false;
  if (!finite(c.out_min) || !finite(c.out_max) || !(c.out_min < c.out_max)) return false;
  if (!finite(c.derivative_cutoff_hz) || c.derivative_cutoff_hz < 0) return false;
  kp_user_ = c.kp;
  ki_user_ = c.ki_per_s;
  td_user_ = c.td_s;
  ts_ = c.sample_time_s;
  cutoff_hz_ = c.derivative_cutoff_hz;
  set_flag(kFlagReverse, c.direction == Direction::kReverse);
  set_flag(kFlagPOnM, c.proportional_on == ProportionalOn::kMeasurement);
  set_flag(kFlagDFlipped, c.derivative_sign == DerivativeSign::kPaperFlipped);
  update_internal_gains();
  set_output_limits(c.out_min, c.out_max);
  return true;
}

void Pid::update_internal_gains() {
  // Recomputed from the gains as given rather than rescaled by ratios (PID_v1 multiplies ki and
  // kd by new/old), so repeated sample-time changes do not accumulate rounding.
  float sign = (flags_ & kFlagReverse) ? -1.0f : 1.0f;
  kp_ = sign * kp_user_;
  ki_ = sign * ki_user_ * ts_;
  kd_ = sign * td_user_ / ts_;
  if (cutoff_hz_ > 0) {
    alpha_ = 1.0f - expf(-kTwoPi * cutoff_hz_ * ts_);
  } else {
    alpha_ = 1.0f;
  }
  set_flag(kFlagFilterD, alpha_ < 1.0f);
}

bool Pid::set_tunings(float kp, float ki_per_s, float td_s) {
  return set_tunings(kp, ki_per_s, td_s, proportional_on());
}

bool Pid::set_tunings(float kp, float ki_per_s, float td_s, ProportionalOn proportional_on) {
  if (!finite(kp) || !finite(ki_per_s) || !finite(td_s) || kp < 0 || ki_per_s < 0 || td_s < 0) return false;
  kp_user_ = kp;
  ki_user_ = ki_per_s;
  td_user_ = td_s;
  set_flag(kFlagPOnM, proportional_on == ProportionalOn::kMeasurement);
  update_internal_gains();
  return true;
}

bool Pid::set_sample_time(float sample_time_s) {
  if (!finite(sample_time_s) || !(sample_time_s > 0)) return false;
  ts_ = sample_time_s;
  update_internal_gains();
  return true;
}

bool Pid::set_output_limits(float out_min, float out_max) {
  if (!finite(out_min) || !finite(out_max) || !(out_min < out_max)) return false;
  out_min_ = out_min;
  out_max_ = out_max;
  if (flags_ & kFlagAutomatic) {
    output_ = clamp(output_);
    sum_ = clamp(sum_);
  }
  return true;
}

void Pid::set_direction(Direction direction) {
  set_flag(kFlagReverse, direction == Direction::kReverse);
  update_internal_gains();
}

void Pid::set_mode(Mode mode) {
  bool automatic = mode == Mode::kAutomatic;
  if (automatic && !(flags_ & kFlagAutomatic)) {
    // PID_v1's Initialize(): continue from the output the process sees now.
    sum_ = (flags_ & kFlagHold) ? 0.0f : clamp(output_);
    d_filtered_ = 0;
    flags_ |= kFlagPrime;
  }
  set_flag(kFlagAutomatic, automatic);
}

void Pid::set_derivative_sign(DerivativeSign sign) { set_flag(kFlagDFlipped, sign == DerivativeSign::kPaperFlipped); }

bool Pid::set_derivative_cutoff(float cutoff_hz) {
  if (!finite(cutoff_hz) || cutoff_hz < 0) return false;
  cutoff_hz_ = cutoff_hz;
  update_internal_gains();
  return true;
}

void Pid::set_integral_hold(bool hold) {
  set_flag(kFlagHold, hold);
  if (hold) sum_ = 0;
}

void Pid::set_manual_output(float output) {
  if (!finite(output)) return;
  if (!(flags_ & kFlagAutomatic)) output_ = clamp(output);
}

void Pid::reset() {
  sum_ = 0;
  d_filtered_ = 0;
  output_ = 0;
  flags_ |= kFlagPrime;
}

float Pid::compute(float setpoint, float input) {
  if (!(flags_ & kFlagAutomatic)) return output_;
  if (!finite(setpoint) || !finite(input)) return output_;
  if (flags_ & kFlagPrime) {
    last_input_ = input;
    flags_ &= (uint8_t)~kFlagPrime;
  }
  float error = setpoint - input;
  float d_input = input - last_input_;
  if (flags_ & kFlagHold) {
    sum_ = 0;
  } else {
    sum_ += ki_ * error;
    if (flags_ & kFlagPOnM) sum_ -= kp_ * d_input;
    sum_ = clamp(sum_);
  }
  if (flags_ & kFlagFilterD) {
    d_filtered_ += alpha_ * (d_input - d_filtered_);
  } else {
    d_filtered_ = d_input;
  }
  float out = sum_;
  if (!(flags_ & kFlagPOnM)) out += kp_ * error;
  if (flags_ & kFlagDFlipped) {
    out += kd_ * d_filtered_;
  } else {
    out -= kd_ * d_filtered_;
  }
  output_ = clamp(out);
  last_input_ = input;
  return output_;
}

}  // namespace pid
