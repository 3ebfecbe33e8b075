// SPDX-License-Identifier: BSD-3-Clause
// predict_cmd.h - quad-model predict: the frequency response a flight-test chirp should measure,
// flown through the closed loop of a law the way the firmware flies it (predict.h), estimated by
// quad-sysid's own frequency-response code.
#pragma once

#include <string>

#include "cli_common.h"

namespace cli {

struct PredictOptions {
  std::string law;  // "" : the firmware's
  std::string axis = "roll";
  double w_min_rad_s = 0.5, w_max_rad_s = 25, sweep_s = 75, amplitude = 0.08, trim_hold_s = 3;
  bool virtual_command = false;  // inject at U2..U4 instead of the setpoint
  bool ideal = false;            // the law sees the true state (no estimator)
  double compute_delay_s = 0.006;
  std::string csv;  // write the flown record (the log's column names) here
};

void cmd_predict(const Common& common, const PredictOptions& opt);

}  // namespace cli
