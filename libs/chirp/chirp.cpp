// SPDX-License-Identifier: BSD-3-Clause
#include "chirp.h"

#include <math.h>

namespace chirp {
namespace {
constexpr float kTwoPi = 6.28318530718f;

void add_axis(Axis axis, float value, quad::Setpoints& sp) {
  switch (axis) {
    case Axis::kRoll: sp.roll_rad += value; break;
    case Axis::kPitch: sp.pitch_rad += value; break;
    case Axis::kYaw: sp.yaw_rate_rad_s += value; break;
  }
}
void add_axis(Axis axis, float value, quad::VirtualCommands& u) {
  switch (axis) {
    case Axis::kRoll: u.roll += value; break;
    case Axis::kPitch: u.pitch += value; break;
    case Axis::kYaw: u.yaw += value; break;
  }
}
}  // namespace

float sweep_frequency_rad_s(const SweepConfig& c, float t_s) {
  if (t_s < 0) t_s = 0;
  if (t_s > c.sweep_s) t_s = c.sweep_s;
  float k = c.c2 * (expf(c.c1 * t_s / c.sweep_s) - 1.0f);
  return c.w_min_rad_s + k * (c.w_max_rad_s - c.w_min_rad_s);
}

float exact_end_c2(float c1) { return 1.0f / (expf(c1) - 1.0f); }

void Sweep::configure(const SweepConfig& config) {
  config_ = config;
  abort();
  phase_ = Phase::kIdle;
}

void Sweep::start() {
  phase_ = config_.trim_hold_s > 0 ? Phase::kTrimBefore : Phase::kSweep;
  t_phase_s_ = 0;
  t_sweep_s_ = 0;
  theta_rad_ = 0;
  w_rad_s_ = 0;
  output_ = 0;
  growth_ = 1;
  ratio_dt_s_ = 0;
  steps_since_exact_ = 0;
}

void Sweep::abort() {
  if (phase_ != Phase::kIdle) phase_ = Phase::kDone;
  output_ = 0;
  w_rad_s_ = 0;
}

float Sweep::update(float dt_s) {
  output_ = 0;
  w_rad_s_ = 0;
  if (!(dt_s > 0) || config_.sweep_s <= 0) return 0;
  switch (phase_) {
    case Phase::kIdle:
    case Phase::kDone: return 0;
    case Phase::kTrimBefore:
      t_phase_s_ += dt_s;
      if (t_phase_s_ >= config_.trim_hold_s) {
        phase_ = Phase::kSweep;  // the sweep's first sample comes on the next update
        t_phase_s_ = 0;
      }
      return 0;
    case Phase::kSweep: {
      // Sample at the current sweep time, then integrate the phase over this step.
      const SweepConfig& c = config_;
      float k = c.c2 * (growth_ - 1.0f);
      w_rad_s_ = c.w_min_rad_s + k * (c.w_max_rad_s - c.w_min_rad_s);
      output_ = config_.amplitude * sinf(theta_rad_);
      theta_rad_ += w_rad_s_ * dt_s;
      if (theta_rad_ > kTwoPi) theta_rad_ -= kTwoPi;  // keep sinf's argument small on float
      t_sweep_s_ += dt_s;
      if (dt_s != ratio_dt_s_) {
        ratio_dt_s_ = dt_s;
        step_ratio_ = expf(c.c1 * dt_s / c.sweep_s);
        steps_since_exact_ = kExactEvery;  // a new step size: resynchronise now
      }
      if (++steps_since_exact_ >= kExactEvery) {
        growth_ = expf(c.c1 * (t_sweep_s_ < c.sweep_s ? t_sweep_s_ : c.sweep_s) / c.sweep_s);
        steps_since_exact_ = 0;
      } else if (t_sweep_s_ < c.sweep_s) {
        growth_ *= step_ratio_;
      }
      if (t_sweep_s_ > config_.sweep_s + 0.5f * dt_s) {
        phase_ = config_.trim_hold_s > 0 ? Phase::kTrimAfter : Phase::kDone;
        t_phase_s_ = 0;
      }
      return output_;
    }
    case Phase::kTrimAfter:
      t_phase_s_ += dt_s;
      if (t_phase_s_ >= config_.trim_hold_s) phase_ = Phase::kDone;
      return 0;
  }
  return 0;
}

void Sweep::add_to(quad::Setpoints& sp) const {
  if (config_.injection == Injection::kSetpoint) add_axis(config_.axis, output_, sp);
}
void Sweep::add_to(quad::VirtualCommands& u) const {
  if (config_.injection == Injection::kVirtualCommand) add_axis(config_.axis, output_, u);
}

void Doublet::configure(const DoubletConfig& config) {
  config_ = config;
  abort();
}

void Doublet::start() {
  running_ = true;
  t_s_ = 0;
  output_ = 0;
}

void Doublet::abort() {
  running_ = false;
  output_ = 0;
}

float Doublet::update(float dt_s) {
  output_ = 0;
  if (!running_ || !(dt_s > 0)) return 0;
  // Phase boundaries with half a step of slack: t_s_ accumulates dt in float, and 100 steps
  // of 0.01 s must land on 1 s, not on 0.9999999.
  float t = t_s_ - config_.trim_hold_s + 0.5f * dt_s;
  float h = config_.half_period_s;
  if (t >= 0 && t < h) {
    output_ = config_.amplitude;
  } else if (t >= h && t < 2 * h) {
    output_ = -config_.amplitude;
  } else if (t >= 2 * h) {
    running_ = false;
  }
  t_s_ += dt_s;
  return output_;
}

void Doublet::add_to(quad::Setpoints& sp) const {
  if (config_.injection == Injection::kSetpoint) add_axis(config_.axis, output_, sp);
}
void Doublet::add_to(quad::VirtualCommands& u) const {
  if (config_.injection == Injection::kVirtualCommand) add_axis(config_.axis, output_, u);
}

}  // namespace chirp
