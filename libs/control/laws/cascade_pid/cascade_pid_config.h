// SPDX-License-Identifier: BSD-3-Clause
// cascade_pid_config.h - the gains and limits of the paper's cascade, in one place.
//
// Table "Initial PID values" of the paper, in its units: the rate loops output a torque in N m
// (the paper's linear model divides U2..U4 in N m by the inertia), the angle loops a rate
// setpoint in rad/s. The law converts torque to the mixer's normalized U with airframe.h.
//
// Choices that are not the paper's (see libs/control/README.md for the measurements):
//  - kRateDerivativeCutoff_Hz: a 5 Hz first-order low-pass on the rate loops' derivative. With
//    the table's Ixx = 7.06e-3 kg m^2 the paper's Td = 0.014 N m s^2 is twice the inertia, and a
//    sampled (backward-difference) derivative then has a pole at z = -Td/Ixx = -1.98: the rate
//    loop is unstable at any sample rate. Set 0 for PID_v1's unfiltered derivative.
//  - kDerivativeSign: the standard sign. The paper flipped it (kPaperFlipped); on these
//    inertias that is unstable with or without the filter.
//  - kMaxTiltRate_rad_s, kTakeoffCollective: the paper gives no numbers.
#pragma once

#include "pid.h"

namespace control {
namespace cascade_pid_config {

// Roll/pitch angle loops: rad -> rad/s.
constexpr float kAngleKp = 3.604f;
constexpr float kAngleKi_per_s = 0.0f;
constexpr float kAngleTd_s = 0.0f;
// Roll/pitch rate loops: rad/s -> N m.
constexpr float kRateKp = 0.2209f;
constexpr float kRateKi_per_s = 0.0f;
constexpr float kRateTd_s = 0.014f;
// Yaw rate loop: rad/s -> N m.
constexpr float kYawRateKp = 0.1141f;
constexpr float kYawRateKi_per_s = 0.6340f;
constexpr float kYawRateTd_s = 0.0f;

constexpr float kRateDerivativeCutoff_Hz = 5.0f;
constexpr pid::DerivativeSign kDerivativeSign = pid::DerivativeSign::kStandard;

// Heading hold (yaw in AxisMode::kAngle; the paper flies yaw rate only): a P loop, rad -> rad/s,
// a fifth of the yaw-rate loop's speed so the inner loop follows it; limited to the sticks'
// full-scale yaw rate (135 deg/s).
constexpr float kHeadingKp_per_s = 1.0f;
constexpr float kMaxYawRate_rad_s = 2.356f;

// Outer-loop output limit: the largest roll/pitch rate the angle loops ask for (200 deg/s).
constexpr float kMaxTiltRate_rad_s = 3.5f;
// Integrators held at zero below this collective (and while disarmed): the paper's reset
// before take-off. Hover is about 0.59 (airframe::kHoverCommand).
constexpr float kTakeoffCollective = 0.3f;
// The loop period the PIDs are scaled for (the firmware's 100 Hz). update() rescales when the
// dt it is given differs from this by more than 1 %.
constexpr float kSampleTime_s = 0.01f;

}  // namespace cascade_pid_config
}  // namespace control
