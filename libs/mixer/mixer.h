// SPDX-License-Identifier: BSD-3-Clause
// mixer.h - the X-formation mixer of the paper's Eq. (2): virtual commands U1..U4 to four ESC
// pulses, keeping attitude authority when a motor saturates.
//
// Motors (index 0..3 = the paper's motor 1..4), seen from above, x forward, y right:
//   4 front left CCW   1 front right CW
//   3 rear left CW     2 rear right CCW
// Motor i sits at x = +-l (front +), y = +-l (right +) in the body frame of quad_types.h
// (x forward, y right, z down). Its thrust T points up, i.e. along -z, so its torque is
// r x F = (x, y, 0) x (0, 0, -T) = (-y T, x T, 0):
//   roll  (about x, positive = right side down): tau_x = -y T, so LEFT motors (y < 0) give
//         positive roll: R = -1 for motors 1, 2 (right), +1 for 3, 4 (left);
//   pitch (about y, positive = nose up): tau_y = x T, so FRONT motors give positive pitch:
//         P = +1 for motors 1, 4 (front), -1 for 2, 3 (rear);
//   yaw   (about z down, positive = nose right = clockwise seen from above): a propeller
//         turning CW seen from above drags the body CCW, i.e. negative yaw, so Y = -1 for the
//         CW motors 1, 3 and +1 for the CCW motors 2, 4.
// These are exactly the signs of Eq. (2): U2 ~ -O1^2 - O2^2 + O3^2 + O4^2, U3 ~ O1^2 - O2^2 -
// O3^2 + O4^2, U4 ~ -O1^2 + O2^2 - O3^2 + O4^2.
//
// Mixing (h = airframe::kMotorCommandPerU = 0.5, m_idle = the idle pulse as a command):
//   m_i = U1 + h (R_i U2 + P_i U3 + Y_i U4),  pulse_i = min + m_i (max - min)  [us]
// so U2 = +1.0 is +500 us on motors 3, 4 and -500 us on motors 1, 2 about the collective (see
// airframe.h for the torque that is near hover). Inputs are clamped to U1 in [0, 1], U2..U4 in
// [-1, 1] (non-finite: 0). When the motors cannot all stay in [m_idle, 1]:
//   1. roll and pitch first: if their spread alone exceeds 1 - m_idle they are scaled down
//      together (direction kept) and yaw gets nothing;
//   2. yaw then gets what is left of the range (its magnitude is reduced, its sign kept);
//   3. the collective is shifted (raised off idle or lowered from full) so every motor fits.
// Attitude authority thus wins over the collective, roll/pitch over yaw, as in PX4 and
// Betaflight. Armed: every pulse in [idle, max]. Disarmed: every pulse = min (motors stopped).
// Ground idle: with U1 below ground_idle_collective (the throttle stick at the bottom) the craft
// is on the ground and U2..U4 are dropped, so the motors idle evenly instead of step 3 lifting the
// collective to realise torques a law computes against the ground.
#pragma once

#include <stdint.h>

#include "airframe.h"
#include "quad_types.h"

namespace mixer {

constexpr int8_t kRollSign[quad::kMotorCount] = {-1, -1, +1, +1};
constexpr int8_t kPitchSign[quad::kMotorCount] = {+1, -1, -1, +1};
constexpr int8_t kYawSign[quad::kMotorCount] = {-1, +1, -1, +1};

// The collective below which the craft counts as on the ground (throttle stick at the bottom);
// the firmware's arming check uses the same value (config::kThrottleLowCollective).
constexpr float kGroundIdleCollective = 0.05f;

struct Config {
  uint16_t min_pulse_us = (uint16_t)airframe::kPulseMin_us;    // disarmed: stopped
  uint16_t idle_pulse_us = (uint16_t)airframe::kPulseIdle_us;  // armed floor
  uint16_t max_pulse_us = (uint16_t)airframe::kPulseMax_us;
  float ground_idle_collective = kGroundIdleCollective;  // 0: torques at any collective
};

// Bits of saturation(): what the last mix() had to give up.
enum SaturationBit : uint8_t {
  kSatInputClamped = 1u << 0,       // an input was non-finite or out of its range
  kSatRollPitchScaled = 1u << 1,    // step 1 above
  kSatYawReduced = 1u << 2,         // step 1 or 2
  kSatCollectiveRaised = 1u << 3,   // step 3, off the idle floor
  kSatCollectiveLowered = 1u << 4,  // step 3, down from full
  kSatGroundIdle = 1u << 5,         // torques dropped: collective below ground idle
};

class Mixer {
 public:
  Mixer() { configure(Config()); }
  explicit Mixer(const Config& config) {
    if (!configure(config)) configure(Config());
  }
  // False (nothing changed) unless min <= idle < max and the ground idle collective is in [0, 1].
  bool configure(const Config& config);
  const Config& config() const { return config_; }

  quad::MotorPulses mix(const quad::VirtualCommands& u, bool armed);
  // The same mix before rounding to whole microseconds: motor commands m_i, pulse_i = min +
  // m_i (max - min); in [idle command, 1] when armed, 0 (the minimum pulse) when disarmed. For
  // a model that drives its motors with the mixer's output or differentiates through it (the
  // pulses move in 1 us steps, i.e. 0.002 units of U2 per step).
  void mix_commands(const quad::VirtualCommands& u, bool armed, float motor_command[quad::kMotorCount]);

  uint8_t saturation() const { return saturation_; }
  // The virtual commands the last mix() realized (equal to the input when nothing saturated;
  // all zero when disarmed): for the log, and for a law that wants to know.
  const quad::VirtualCommands& applied() const { return applied_; }
  float idle_command() const { return m_idle_; }

 private:
  Config config_;
  float m_idle_ = 0;
  float span_us_ = 1000.0f;
  float min_us_rounding_ = 1000.5f;  // min pulse + 0.5 (rounds to the nearest us)
  quad::VirtualCommands applied_ = {0, 0, 0, 0};
  uint8_t saturation_ = 0;
};

}  // namespace mixer
