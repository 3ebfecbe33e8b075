// SPDX-License-Identifier: BSD-3-Clause
#include "cascade_pid.h"

#include "airframe.h"
#include "cascade_pid_config.h"
#include "hal/progmem.h"

namespace control {
namespace {

const char kName[] PROGMEM = "cascade_pid";

constexpr float kRollUPerNm = 1.0f / airframe::kRollTorquePerU_Nm;
constexpr float kPitchUPerNm = 1.0f / airframe::kPitchTorquePerU_Nm;
constexpr float kYawUPerNm = 1.0f / airframe::kYawTorquePerU_Nm;

bool gains_ok(const CascadePid::Gains& g) {
  return finite(g.kp) && finite(g.ki_per_s) && finite(g.td_s) && g.kp >= 0 && g.ki_per_s >= 0 && g.td_s >= 0;
}

pid::Config loop(const CascadePid::Gains& g, float limit, float cutoff_hz, const CascadePid::Config& c) {
  pid::Config p;
  p.kp = g.kp;
  p.ki_per_s = g.ki_per_s;
  p.td_s = g.td_s;
  p.sample_time_s = c.sample_time_s;
  p.out_min = -limit;
  p.out_max = limit;
  p.derivative_cutoff_hz = cutoff_hz;
  p.derivative_sign = c.derivative_sign;
  return p;
}

}  // namespace

const char* CascadePid::name_P() { return kName; }

CascadePid::Config CascadePid::default_config() {
  namespace k = cascade_pid_config;
  Config c;
  c.roll_angle = {k::kAngleKp, k::kAngleKi_per_s, k::kAngleTd_s};
  c.pitch_angle = c.roll_angle;
  c.roll_rate = {k::kRateKp, k::kRateKi_per_s, k::kRateTd_s};
  c.pitch_rate = c.roll_rate;
  c.yaw_rate = {k::kYawRateKp, k::kYawRateKi_per_s, k::kYawRateTd_s};
  c.rate_derivative_cutoff_hz = k::kRateDerivativeCutoff_Hz;
  c.derivative_sign = k::kDerivativeSign;
  c.max_tilt_rate_rad_s = k::kMaxTiltRate_rad_s;
  c.heading_kp_per_s = k::kHeadingKp_per_s;
  c.max_yaw_rate_rad_s = k::kMaxYawRate_rad_s;
  c.takeoff_collective = k::kTakeoffCollective;
  c.sample_time_s = k::kSampleTime_s;
  return c;
}

void CascadePid::init() {
  configure(default_config());
  armed_ = false;
  reset();
}

bool CascadePid::configure(const Config& c) {
  if (!gains_ok(c.roll_angle) || !gains_ok(c.pitch_angle) || !gains_ok(c.roll_rate) || !gains_ok(c.pitch_rate) ||
      !gains_ok(c.yaw_rate)) {
    return false;
  }
  if (!(finite(c.max_tilt_rate_rad_s) && c.max_tilt_rate_rad_s > 0) || !finite(c.takeoff_collective) ||
      !(finite(c.heading_kp_per_s) && c.heading_kp_per_s >= 0) ||
      !(finite(c.max_yaw_rate_rad_s) && c.max_yaw_rate_rad_s > 0) ||
      !(finite(c.sample_time_s) && c.sample_time_s > 0) ||
      !(finite(c.rate_derivative_cutoff_hz) && c.rate_derivative_cutoff_hz >= 0)) {
    return false;
  }
  // The angle loops have no derivative to filter; the rate loops' torque limits are one unit
  // of U, the mixer's full authority.
  roll_angle_.configure(loop(c.roll_angle, c.max_tilt_rate_rad_s, 0.0f, c));
  pitch_angle_.configure(loop(c.pitch_angle, c.max_tilt_rate_rad_s, 0.0f, c));
  roll_rate_.configure(loop(c.roll_rate, airframe::kRollTorquePerU_Nm, c.rate_derivative_cutoff_hz, c));
  pitch_rate_.configure(loop(c.pitch_rate, airframe::kPitchTorquePerU_Nm, c.rate_derivative_cutoff_hz, c));
  // The paper's yaw loop is PI: filtering a derivative it does not have would only cost an expf
  // whenever the period changes.
  yaw_rate_.configure(
      loop(c.yaw_rate, airframe::kYawTorquePerU_Nm, c.yaw_rate.td_s > 0 ? c.rate_derivative_cutoff_hz : 0.0f, c));
  takeoff_collective_ = c.takeoff_collective;
  heading_kp_per_s_ = c.heading_kp_per_s;
  max_yaw_rate_rad_s_ = c.max_yaw_rate_rad_s;
  max_tilt_rate_rad_s_ = c.max_tilt_rate_rad_s;
  return true;
}

void CascadePid::reset() {
  vertical_.reset();
  roll_angle_.reset();
  pitch_angle_.reset();
  roll_rate_.reset();
  pitch_rate_.reset();
  yaw_rate_.reset();
  last_ = {0, 0, 0, 0};
}

void CascadePid::set_sample_time(float dt_s) {
  roll_angle_.set_sample_time(dt_s);
  pitch_angle_.set_sample_time(dt_s);
  roll_rate_.set_sample_time(dt_s);
  pitch_rate_.set_sample_time(dt_s);
  yaw_rate_.set_sample_time(dt_s);
}

quad::VirtualCommands CascadePid::update(const quad::AttitudeState& s, const quad::Setpoints& sp, float dt_s) {
  if (!valid_dt(dt_s)) return last_;
  if (!setpoints_finite(sp) || !finite(s.roll_rad) || !finite(s.pitch_rad) || !finite(s.roll_rate_rad_s) ||
      !finite(s.pitch_rate_rad_s) || !finite(s.yaw_rate_rad_s)) {
    reset();
    last_ = safe_commands(sp);
    return last_;
  }
  // The PIDs assume a fixed period (pid.h). A period that really changed (a different loop
  // rate, a late iteration) rescales them; ordinary timer jitter below 1 % does not.
  float ts = roll_rate_.sample_time_s();
  float diff = dt_s - ts;
  if (diff > 0.01f * ts || diff < -0.01f * ts) set_sample_time(dt_s);

  held_ = hold_integrators(armed_, sp.collective, takeoff_collective_);
  roll_angle_.set_integral_hold(held_);
  pitch_angle_.set_integral_hold(held_);
  roll_rate_.set_integral_hold(held_);
  pitch_rate_.set_integral_hold(held_);
  yaw_rate_.set_integral_hold(held_);

  // Rate mode bypasses the angle loop, which restarts bumplessly when angle mode comes back.
  float roll_rate_sp, pitch_rate_sp, yaw_rate_sp;
  if (sp.roll_mode == quad::AxisMode::kRate) {
    roll_angle_.reset();
    roll_rate_sp = clampf(sp.roll_rate_rad_s, -max_tilt_rate_rad_s_, max_tilt_rate_rad_s_);
  } else {
    roll_rate_sp = roll_angle_.compute(sp.roll_rad, s.roll_rad);
  }
  if (sp.pitch_mode == quad::AxisMode::kRate) {
    pitch_angle_.reset();
    pitch_rate_sp = clampf(sp.pitch_rate_rad_s, -max_tilt_rate_rad_s_, max_tilt_rate_rad_s_);
  } else {
    pitch_rate_sp = pitch_angle_.compute(sp.pitch_rad, s.pitch_rad);
  }
  if (sp.yaw_mode == quad::AxisMode::kAngle) {
    if (!finite(s.yaw_rad)) {
      reset();
      last_ = safe_commands(sp);
      return last_;
    }
    yaw_rate_sp = clampf(-heading_kp_per_s_ * yaw_error(s, sp).angle_rad, -max_yaw_rate_rad_s_, max_yaw_rate_rad_s_);
  } else {
    yaw_rate_sp = sp.yaw_rate_rad_s;
  }
  float tau_x = roll_rate_.compute(roll_rate_sp, s.roll_rate_rad_s);
  float tau_y = pitch_rate_.compute(pitch_rate_sp, s.pitch_rate_rad_s);
  float tau_z = yaw_rate_.compute(yaw_rate_sp, s.yaw_rate_rad_s);

  last_.collective = vertical_.update(s, sp, dt_s, !held_);
  last_.roll = clampf(tau_x * kRollUPerNm, -1.0f, 1.0f);
  last_.pitch = clampf(tau_y * kPitchUPerNm, -1.0f, 1.0f);
  last_.yaw = clampf(tau_z * kYawUPerNm, -1.0f, 1.0f);
  return last_;
}

bool CascadePid::self_test() { return probe_self_test(*this, roll_rate_.sample_time_s()); }

}  // namespace control
