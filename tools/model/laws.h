// SPDX-License-Identifier: BSD-3-Clause
// laws.h - libs/control's laws and libs/mixer bound to the model's closed-loop callables: the
// analysis flies the library's own code, not a copy of it.
#pragma once

#include <string>
#include <vector>

#include "closed_loop.h"
#include "control_all_laws.h"

namespace cli {

// Every law registered in libs/control/laws (the generated list), by folder name, and the one
// the firmware is built with (QUAD_CONTROL_LAW).
std::vector<std::string> registered_laws();
std::string active_law();

// A fresh, initialized, armed instance of the registered law `name` per call, through the
// contract only (init, set_armed, update): what the firmware flies. Empty for an unknown name.
model::LawFactory registered_law_factory(const std::string& name);

// The state_feedback law with a K computed at run time (its own configure(), outside the
// contract: the LQR design is made for that law).
model::LawFactory state_feedback_factory(const control::StateFeedback::Config& config);

// libs/mixer with its default configuration, armed: the whole-microsecond pulses the firmware
// writes, and the unrounded pulses of its motor commands (min + m (max - min), mixer.h) for
// differentiating through it.
model::MixStep mixer_as_flown();
model::MixStep mixer_unrounded();

// K (3 x 6) into a state-feedback configuration (the other fields at their defaults).
control::StateFeedback::Config state_feedback_config(const Eigen::MatrixXd& k);

}  // namespace cli
