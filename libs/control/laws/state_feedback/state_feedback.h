// SPDX-License-Identifier: BSD-3-Clause
// state_feedback.h - law 2: full state feedback u = -K (x - x_ref), K from a generated header
// (state_feedback_gains.h; the state, input and header format are defined there and in this
// folder's README.md). Contract: control_law.h.
//
// The heading reference integrates the yaw-rate setpoint (heading hold); while the integrators
// are held (disarmed, or collective below take-off) and after reset() it is the measured yaw, so
// the yaw-error column acts as the reset-before-take-off integral of the yaw-rate error. The
// yaw error is limited to +-max_yaw_error_rad (the reference is dragged along beyond that), its
// anti-windup.
#pragma once

#include "control_law.h"
#include "vertical_loop.h"

namespace control {

class StateFeedback {
 public:
  static constexpr uint8_t kStates = 6;
  static constexpr uint8_t kInputs = 3;
  struct Config {
    float k[kInputs][kStates];
    float takeoff_collective;
    float max_yaw_error_rad;
  };
  // K from the gain header, take-off collective 0.3, yaw error limit 0.5 rad.
  static Config default_config();
  static const char* gains_source_P();

  StateFeedback() { init(); }

  static const char* name_P();
  void init();
  // False (nothing changed) if a gain is not finite or a limit is not positive. Host tools use
  // this to fly a K computed at run time without recompiling.
  bool configure(const Config& config);
  void reset();
  bool self_test();
  void set_armed(bool armed) { armed_ = armed; }
  quad::VirtualCommands update(const quad::AttitudeState& state, const quad::Setpoints& setpoints, float dt_s);

  float gain(uint8_t input, uint8_t state) const { return k_[input][state]; }
  float heading_reference_rad() const { return yaw_ref_rad_; }
  bool integrators_held() const { return held_; }

 private:
  float k_[kInputs][kStates];
  uint8_t nonzero_[kInputs];  // bit j: k_[i][j] != 0
  float takeoff_collective_ = 0.3f;
  float max_yaw_error_rad_ = 0.5f;
  float yaw_ref_rad_ = 0;
  VerticalLoop vertical_;  // vertical_mode kAltitude / kClimbRate (vertical_loop.h)
  quad::VirtualCommands last_ = {0, 0, 0, 0};
  bool armed_ = false;
  bool held_ = true;
  bool prime_ = true;
};

}  // namespace control
