// SPDX-License-Identifier: BSD-3-Clause
// airframe.h - every physical constant of the paper's quadcopter, in one place, and what the
// mixer's normalized commands U1..U4 mean in ESC pulses and (near hover) in newtons and N m.
//
// The control laws, the mixer and the host model all read these; change the craft here.
//
// Sources and the paper's slips (see /work/shared/paper/NOTES.md):
//   mass 1800 g and the inertias are the paper's parameter table. The table's l = 8.25 "m" is
//   8.25 in = 0.2096 m. b and d are a thrust factor (N s^2) and a drag factor (N m s^2); only
//   their ratio d/b (metres: rotor drag torque per newton of thrust) is used here, because the
//   table's b would hover at ~99 rad/s, and the thrust stand (1.3 kgf per motor at full power,
//   thrust/weight 2.8) is the better source for thrust.
//   The printed A/B matrices of the paper use 1/1.4 kg, 1/0.081 and 1/0.142 kg m^2, not these
//   values; the paper's PID gains were evidently designed on that model (see libs/control).
//
// Motor model shared by the mixer, the tests' plant and (so the gains mean the same thing) the
// host model: a motor command m in [0, 1] is the pulse 1000 + 1000 m us; rotor speed is taken as
// proportional to m and thrust as b Omega^2, so T(m) = kMaxThrustPerMotor_N * m^2.
//
// The normalized virtual commands (quad::VirtualCommands), as the mixer applies them when
// nothing saturates (signs R, P, Y per motor in libs/mixer):
//   m_i = U1 + kMotorCommandPerU * (R_i U2 + P_i U3 + Y_i U4)
//   pulse_i = kPulseMin_us + m_i (kPulseMax_us - kPulseMin_us)
// so U1 = 1.0 is 2000 us on every motor, and U2 = +1.0 is +500 us on the two left motors and
// -500 us on the two right motors around the collective. Near hover that is a roll torque of
// kRollTorquePerU_Nm = 2 l dT/dm = 6.29 N m, a yaw torque (U4 = 1) of kYawTorquePerU_Nm =
// 2 (d/b) dT/dm = 0.60 N m, and a collective thrust of kCollectiveThrustPerU_N = 60 N per unit.
// A law that computes a torque in N m (the paper's rate loops do) divides by these.
#pragma once

namespace airframe {

constexpr float kGravity_m_s2 = 9.80665f;
constexpr float kMass_kg = 1.8f;

// Moments of inertia (the paper's parameter table).
constexpr float kIxx_kg_m2 = 7.06e-3f;
constexpr float kIyy_kg_m2 = 7.06e-3f;
constexpr float kIzz_kg_m2 = 7.865e-3f;
constexpr float kRotorInertia_kg_m2 = 14.2e-4f;  // J_TP of the table (the host model's gyro term)

// l of Eq. (2): each motor's distance from the roll axis and from the pitch axis (so the
// centre-to-motor distance of the X is l * sqrt(2) = 0.296 m). If you measure a frame's
// centre-to-motor distance instead, divide it by sqrt(2) here.
constexpr float kArm_m = 8.25f * 0.0254f;
// d/b: rotor reaction (drag) torque per newton of thrust, as in the host model's default
// parameters (tools/model/params/default.params: b = 2.95e-5 N s^2 from C_T 0.11, d = 5.85e-7
// N m s^2 from C_P 0.045, checked against the thrust stand's power). The table's 1.8e-5 / 4.5e-4
// = 0.04 m would need 335 W of shaft power per motor at 1.3 kgf, past the stand's 300 W.
// tests/tools/model/laws_test.cpp checks that the two agree.
constexpr float kDragPerThrust_m = 5.85e-7f / 2.95e-5f;

// Thrust stand: 1.3 kgf per motor at full power; hover is a quarter of the weight (0.45 kgf).
constexpr float kMaxThrustPerMotor_N = 1.3f * kGravity_m_s2;
constexpr float kHoverThrustPerMotor_N = kMass_kg * kGravity_m_s2 / 4.0f;

// ESC pulses (SimonK Afro: 1000 us stopped, 2000 us full).
constexpr float kPulseMin_us = 1000.0f;
constexpr float kPulseMax_us = 2000.0f;
constexpr float kPulseIdle_us = 1100.0f;  // armed floor: props turn slowly, the ESC stays synced

// Hover motor command, sqrt(0.45 / 1.3) (no constexpr sqrt in C++14; checked below).
constexpr float kHoverCommand = 0.588348f;
static_assert(kHoverCommand * kHoverCommand * kMaxThrustPerMotor_N > 0.9999f * kHoverThrustPerMotor_N &&
                  kHoverCommand * kHoverCommand * kMaxThrustPerMotor_N < 1.0001f * kHoverThrustPerMotor_N,
              "kHoverCommand must be sqrt(kHoverThrustPerMotor_N / kMaxThrustPerMotor_N)");
// dT/dm at hover: 2 kMaxThrustPerMotor_N kHoverCommand = 15.0 N per unit of motor command.
constexpr float kThrustSlope_N = 2.0f * kMaxThrustPerMotor_N * kHoverCommand;

// The mixer's scaling: one unit of U2, U3 or U4 moves each motor's command by this much.
constexpr float kMotorCommandPerU = 0.5f;

// What one unit of each virtual command is near hover (four motors, each moved by
// kMotorCommandPerU, each at its arm / drag lever).
constexpr float kRollTorquePerU_Nm = 4.0f * kMotorCommandPerU * kArm_m * kThrustSlope_N;
constexpr float kPitchTorquePerU_Nm = kRollTorquePerU_Nm;
constexpr float kYawTorquePerU_Nm = 4.0f * kMotorCommandPerU * kDragPerThrust_m * kThrustSlope_N;
constexpr float kCollectiveThrustPerU_N = 4.0f * kThrustSlope_N;

}  // namespace airframe
