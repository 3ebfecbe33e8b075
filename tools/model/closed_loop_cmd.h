// SPDX-License-Identifier: BSD-3-Clause
// closed_loop_cmd.h - the quad-model subcommands that fly libs/control's laws on the model.
#pragma once

#include <string>

#include "cli_common.h"

namespace cli {

struct LqrOptions {
  // Weights of the continuous cost on roll pitch yaw_err p q r and on U2 U3 U4: about 15 rad/s
  // roll/pitch and 8 rad/s yaw on the rigid body, slow enough for the 50 ms motor lag and the
  // 100 Hz loop (checked on the whole plant by `lqr`).
  std::string q = "1,1,4,0.03,0.03,0.2";
  std::string r = "80,80,20";
  bool continuous = false;
  std::string header;  // write state_feedback_gains.h here
};

struct ClosedLoopOptions {
  double kick_rad_s = 2.0;
  double step_deg = 10.0;
  double yaw_step_deg_s = 30.0;
  double seconds = 3.0;
  std::string plot;
  std::string law;  // a folder of libs/control/laws, "all", or empty: the law the firmware is built with
};

void cmd_lqr(const Common& common, const LqrOptions& opt);
void cmd_closedloop(const Common& common, const ClosedLoopOptions& opt, const LqrOptions& lqr);

}  // namespace cli
