// SPDX-License-Identifier: BSD-3-Clause
// control.h - the control law the firmware flies: control::ActiveLaw, chosen by ONE line
// (QUAD_CONTROL_LAW_DEFAULT in libs/control/CMakeLists.txt, or -DQUAD_CONTROL_LAW=<folder>).
// The contract every law keeps is in control_law.h; QUAD_CONTROL_LAW_NAME is the chosen folder.
#pragma once

#include "control_active_law.h"
#include "control_law.h"
