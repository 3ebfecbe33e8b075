// SPDX-License-Identifier: BSD-3-Clause
// cascade_pid.h - law 1, the paper's cascade: roll and pitch angle P loops feeding rate PID
// loops, yaw a rate PI loop, five Beauregard PIDs as in the paper ("roll angle and rate, pitch
// angle and rate, yaw rate"). Gains from cascade_pid_config.h.
//
//   roll:  rate_sp = PID_angle(roll_sp - roll)      [rad/s, limited to +-max tilt rate]
//          tau_x   = PID_rate(rate_sp - p)          [N m, derivative on p]
//          U2      = tau_x / airframe::kRollTorquePerU_Nm
//   pitch: the same with pitch, q, U3
//   yaw:   tau_z   = PID_yaw(yaw_rate_sp - r);  U4 = tau_z / airframe::kYawTorquePerU_Nm
//   U1 = the collective setpoint (no altitude loop in the paper); in vertical_mode kAltitude or
//   kClimbRate the shared height and climb-rate loops of vertical_loop.h
// Rate mode on roll or pitch skips the angle loop (the rate setpoint goes to the rate loop);
// angle mode on yaw adds a heading P loop in front of the yaw-rate loop.
// Contract: control_law.h.
#pragma once

#include "control_law.h"
#include "pid.h"
#include "vertical_loop.h"

namespace control {

class CascadePid {
 public:
  struct Gains {
    float kp;
    float ki_per_s;
    float td_s;
  };
  struct Config {
    Gains roll_angle, pitch_angle;    // rad -> rad/s
    Gains roll_rate, pitch_rate;      // rad/s -> N m
    Gains yaw_rate;                   // rad/s -> N m
    float rate_derivative_cutoff_hz;  // rate loops with a derivative (Td > 0); 0 = unfiltered
    pid::DerivativeSign derivative_sign;
    float max_tilt_rate_rad_s;
    float heading_kp_per_s;    // yaw angle mode: rad -> rad/s
    float max_yaw_rate_rad_s;  // the heading loop's output limit
    float takeoff_collective;
    float sample_time_s;
  };
  // The configuration of cascade_pid_config.h.
  static Config default_config();

  CascadePid() { init(); }

  static const char* name_P();
  void init();
  // False (nothing changed) if a gain is negative or a limit is not positive.
  bool configure(const Config& config);
  void reset();
  bool self_test();
  void set_armed(bool armed) { armed_ = armed; }
  quad::VirtualCommands update(const quad::AttitudeState& state, const quad::Setpoints& setpoints, float dt_s);

  // For the log and for tuning at run time (the PIDs' own setters work on these).
  pid::Pid& roll_angle_pid() { return roll_angle_; }
  pid::Pid& pitch_angle_pid() { return pitch_angle_; }
  pid::Pid& roll_rate_pid() { return roll_rate_; }
  pid::Pid& pitch_rate_pid() { return pitch_rate_; }
  pid::Pid& yaw_rate_pid() { return yaw_rate_; }
  float roll_rate_setpoint_rad_s() const { return roll_angle_.output(); }
  float pitch_rate_setpoint_rad_s() const { return pitch_angle_.output(); }
  float takeoff_collective() const { return takeoff_collective_; }
  bool integrators_held() const { return held_; }

 private:
  void set_sample_time(float dt_s);

  pid::Pid roll_angle_, pitch_angle_, roll_rate_, pitch_rate_, yaw_rate_;
  float takeoff_collective_ = 0;
  float heading_kp_per_s_ = 0;
  float max_yaw_rate_rad_s_ = 0;
  float max_tilt_rate_rad_s_ = 0;
  VerticalLoop vertical_;  // vertical_mode kAltitude / kClimbRate (vertical_loop.h)
  quad::VirtualCommands last_ = {0, 0, 0, 0};
  bool armed_ = false;
  bool held_ = true;
};

}  // namespace control
