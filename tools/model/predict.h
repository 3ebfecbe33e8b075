// SPDX-License-Identifier: BSD-3-Clause
// predict.h - the model's prediction of a flight-test record: a registered law closed around the
// 6-DOF model the way the firmware closes it, so what the identification measures on a flight
// can be put beside what the model says it should measure.
//
// What the firmware's loop has and quad-model closedloop's ideal sensing does not:
//  - the estimator: libs/attitude's Estimator (complementary filter, tau 1 s) fed by the model's
//    gyro and accelerometer (the specific force: thrust and drag over mass, not the tilt), so the
//    logged angle is the estimate, and the angle loop closes on it;
//  - the script: the logged chirp/doublet samples added at the firmware's injection point (the
//    axis setpoint, or U2..U4), one per loop period;
//  - the computation delay: the pulses written compute_delay_s after the sensors are read (the
//    sensors and control tasks), the old pulses held until then.
// Everything else (motor lag, actuator/sensor delays, drag) is the Params'.
#pragma once

#include <string>
#include <vector>

#include "closed_loop.h"

namespace model {

struct ScriptRun {
  int axis = 0;                  // 0 roll, 1 pitch, 2 yaw (the log's script_axis)
  bool virtual_command = false;  // added to U2..U4 (bare airframe) instead of the setpoint
  std::vector<double> signal;    // one value per loop period
  bool estimator = true;         // false: the law sees the true state (ideal sensing)
  // The firmware's estimator runs GPS-aided while it has a fix (4 x the filter's time constant,
  // the craft's own acceleration taken out: near zero in a hovering chirp), as in quad-sitl and
  // in an outdoor flight; false for a flight without GPS.
  bool gps_aided = true;
  double lead_in_s = 2.0;        // hover before the first sample (estimator and law settle)
  double compute_delay_s = 0.0;  // sensors read -> pulses written, within one loop period
};

// One sample per loop period from the first signal sample, in the log's column names.
struct ScriptTrace {
  std::vector<std::string> names;            // t_s script roll_sp_rad pitch_sp_rad yaw_rate_sp
                                             // roll_rad pitch_rad yaw_rad p_rad_s q_rad_s r_rad_s
                                             // u2 u3 u4 true_roll_rad true_pitch_rad
  std::vector<std::vector<double>> columns;  // columns[c][k]
  const std::vector<double>* column(const std::string& name) const;  // nullptr if absent
};

// Flies `run` from a level hover (ground contact off) with the law's trim setpoints (level, zero
// yaw rate, the hover collective through `mix`). Returns false with a reason on a trim failure
// or a loop that diverges (|angle| > 60 deg).
bool fly_script(const Params& p, const LawStep& law, const MixStep& mix, const ScriptRun& run, ScriptTrace* out,
                std::string* error, const LoopConfig& loop = LoopConfig());

}  // namespace model
