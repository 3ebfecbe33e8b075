// SPDX-License-Identifier: BSD-3-Clause
// hover_structure.h - the default state-space structure for this craft in hover, from
// quad-model's linearization (tools/model), so identified derivatives sit beside the model's.
#pragma once

#include "params.h"
#include "sysid.h"

namespace sysid {

// States p q r (rad/s), phi theta (rad); inputs the roll, pitch and yaw torques U2..U4 (N m,
// quad-model linearize --input virtual); outputs all five states. Free: the direct derivatives
// Lp Mq Nr, L_delta_lat M_delta_lon N_delta_ped, the roll-pitch cross-coupling the model can
// have (Lq Mp: rotor gyroscopics; L_delta_lon M_delta_lat: products of inertia, a misaligned
// IMU) and a delay per input (tau_lat tau_lon tau_ped, starting at the model's actuator and
// sensor delays plus its motor lag). Every other entry is fixed at the linearization's value
// (the kinematic rows phi' = p, theta' = q). Throws Error if the model does not trim.
StateSpaceStructure hover_structure(const model::Params& params, double altitude_m = 10.0);

}  // namespace sysid
