// SPDX-License-Identifier: BSD-3-Clause
// control_law.h - the contract of a control law, the seam a researcher replaces.
//
// A law is a class (no virtual functions: the AVR keeps vtables in RAM, and the firmware calls
// the active law directly, so its update() can be inlined) with exactly this public surface:
//
//   static const char* name_P();   // its folder name, a program-memory string on the AVR
//   void init();                   // configuration defaults (from its config header), then reset()
//   void reset();                  // bumpless restart: integrators zero, derivative histories
//                                  // re-primed and references captured from the next update(), so
//                                  // the first output has no kick from stale memory
//   bool self_test();              // sign and sanity checks on probe inputs; leaves the law reset
//                                  // and disarmed (probe_self_test() below does it for any law)
//   void set_armed(bool armed);    // integrators are held at zero while disarmed or while the
//                                  // collective setpoint is below the law's take-off collective
//   quad::VirtualCommands update(const quad::AttitudeState& state,
//                                const quad::Setpoints& setpoints, float dt_s);
//
// update() inputs: the estimated state (angles, body rates, altitude; a law uses what it needs),
// the setpoints (sticks through libs/stick_mapping, or the navigator) and the time since the
// previous update. Each attitude axis of the setpoints is in angle or rate mode
// (quad::AxisMode) and every law flies both (axis_error() below gives the error to close);
// the vertical modes beyond kCollective are for laws with an altitude loop. Output: U1 collective in [0, 1] and U2..U4 (roll, pitch, yaw) in [-1, 1], in
// the mixer's normalized units (airframe.h says what one unit is in ESC pulses and N m).
// Rules every law keeps (tests/control checks them for every folder in laws/):
//   - dt_s <= 0 or not finite: nothing is updated, the previous output is returned;
//   - a non-finite input the law uses: zero torques, collective from the setpoint if finite
//     (else 0), and the law resets itself;
//   - outputs always finite and in range;
//   - the sign convention of quad_types.h: an angle above its setpoint gives a negative torque.
//
// Laws live in libs/control/laws/<name>/ and register with quad_control_law() (see
// libs/control/README.md); the firmware gets the chosen one as control::ActiveLaw (control.h).
// Several laws can live in one host binary: each is its own class, no shared free functions.
#pragma once

#include <math.h>
#include <stdint.h>

#include "quad_types.h"

namespace control {

constexpr float kPi = 3.14159265359f;

inline bool finite(float v) { return isfinite(v); }

inline float clampf(float v, float lo, float hi) { return v < lo ? lo : (v > hi ? hi : v); }

// For angles already in (-pi, pi] plus a step smaller than 2 pi (no fmodf in the loop).
inline float wrap_pi(float a) {
  if (a > kPi) a -= 2.0f * kPi;
  if (a <= -kPi) a += 2.0f * kPi;
  return a;
}

// What every law does with a bad input: no torque, the pilot's collective if it is a number.
inline quad::VirtualCommands safe_commands(const quad::Setpoints& sp) {
  quad::VirtualCommands u = {finite(sp.collective) ? clampf(sp.collective, 0.0f, 1.0f) : 0.0f, 0.0f, 0.0f, 0.0f};
  return u;
}

// The setpoint fields the modes use are numbers (the others are ignored).
inline bool setpoints_finite(const quad::Setpoints& sp) {
  const bool roll = sp.roll_mode == quad::AxisMode::kRate ? finite(sp.roll_rate_rad_s) : finite(sp.roll_rad);
  const bool pitch = sp.pitch_mode == quad::AxisMode::kRate ? finite(sp.pitch_rate_rad_s) : finite(sp.pitch_rad);
  const bool yaw = sp.yaw_mode == quad::AxisMode::kAngle ? finite(sp.yaw_rad) : finite(sp.yaw_rate_rad_s);
  const bool vertical = sp.vertical_mode == quad::VerticalMode::kAltitude    ? finite(sp.altitude_m)
                        : sp.vertical_mode == quad::VerticalMode::kClimbRate ? finite(sp.climb_rate_m_s)
                                                                             : true;
  return roll && pitch && yaw && vertical && finite(sp.collective);
}

// The error one attitude axis closes, measured minus wanted, whatever its mode: angle mode gives
// the angle error and the rate (its reference is zero); rate mode no angle error and the rate
// error. A law computing u = -(Ka angle_rad + Kr rate_rad_s) per axis honours both modes.
struct AxisError {
  float angle_rad;
  float rate_rad_s;
};
inline AxisError axis_error(quad::AxisMode mode, float angle_sp_rad, float rate_sp_rad_s, float angle_rad,
                            float rate_rad_s) {
  AxisError e;
  if (mode == quad::AxisMode::kRate) {
    e.angle_rad = 0.0f;
    e.rate_rad_s = rate_rad_s - rate_sp_rad_s;
  } else {
    e.angle_rad = angle_rad - angle_sp_rad;
    e.rate_rad_s = rate_rad_s;
  }
  return e;
}
inline AxisError roll_error(const quad::AttitudeState& s, const quad::Setpoints& sp) {
  return axis_error(sp.roll_mode, sp.roll_rad, sp.roll_rate_rad_s, s.roll_rad, s.roll_rate_rad_s);
}
inline AxisError pitch_error(const quad::AttitudeState& s, const quad::Setpoints& sp) {
  return axis_error(sp.pitch_mode, sp.pitch_rad, sp.pitch_rate_rad_s, s.pitch_rad, s.pitch_rate_rad_s);
}
// Heading error wrapped to (-pi, pi] (the short way round).
inline AxisError yaw_error(const quad::AttitudeState& s, const quad::Setpoints& sp) {
  AxisError e = axis_error(sp.yaw_mode, sp.yaw_rad, sp.yaw_rate_rad_s, s.yaw_rad, s.yaw_rate_rad_s);
  e.angle_rad = wrap_pi(e.angle_rad);
  return e;
}

// Integrators are held (the paper's reset before take-off) while this is true.
inline bool hold_integrators(bool armed, float collective, float takeoff_collective) {
  return !armed || !(collective >= takeoff_collective);
}

// The loop's dt as a law should use it: false when it is no sample at all.
inline bool valid_dt(float dt_s) { return finite(dt_s) && dt_s > 0.0f; }

// The contract's self-test, for any law: on probe inputs at rest, disarmed, a level trim gives no
// torque and passes the collective, and each axis pushed off its setpoint, in angle mode and in
// rate mode, is pushed back. Every probe starts from reset(); the law is left reset and
// disarmed (the loop sets the arming every iteration). A law adds its own checks (gain signs,
// say) with &&.
template <class Law>
bool probe_self_test(Law& law, float dt_s = 0.01f) {
  const quad::AttitudeState level = {0, 0, 0, 0, 0, 0, 0, 0};
  const quad::Setpoints trim = {0, 0, 0, 0.5f};
  law.set_armed(false);
  law.reset();
  const quad::VirtualCommands u = law.update(level, trim, dt_s);
  bool ok = u.roll == 0.0f && u.pitch == 0.0f && u.yaw == 0.0f && u.collective == 0.5f;
  quad::AttitudeState s = level;
  quad::Setpoints sp = trim;
  // Angle mode (roll, pitch, and the heading) ...
  sp.yaw_mode = quad::AxisMode::kAngle;
  s.roll_rad = 0.1f;
  law.reset();
  ok = ok && law.update(s, sp, dt_s).roll < 0.0f;
  s = level;
  s.pitch_rad = 0.1f;
  law.reset();
  ok = ok && law.update(s, sp, dt_s).pitch < 0.0f;
  s = level;
  s.yaw_rad = 0.1f;
  law.reset();
  ok = ok && law.update(s, sp, dt_s).yaw < 0.0f;
  // ... and rate mode: a rate above its setpoint is braked, whatever the angle.
  sp = trim;
  sp.roll_mode = sp.pitch_mode = sp.yaw_mode = quad::AxisMode::kRate;
  s = level;
  s.roll_rad = s.pitch_rad = 0.3f;
  s.roll_rate_rad_s = s.pitch_rate_rad_s = s.yaw_rate_rad_s = 0.5f;
  law.reset();
  const quad::VirtualCommands r = law.update(s, sp, dt_s);
  ok = ok && r.roll < 0.0f && r.pitch < 0.0f && r.yaw < 0.0f;
  law.reset();
  return ok;
}

}  // namespace control
