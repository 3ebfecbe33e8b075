// SPDX-License-Identifier: BSD-3-Clause
// stick_mapping.h - the paper's receiver mapping: pilot stick pulses to setpoints.
//
// Receiver channels 1..4 (quad::ReceiverPulses index 0..3: throttle, roll, pitch, yaw) map to
// roll and pitch angle setpoints of +-45 deg, a yaw-rate setpoint of +-135 deg/s (the paper's
// pilot wanted three times the roll/pitch figure) and a collective of 0..1.
//
// Each channel has a calibration (endpoints, centre, dead band, reversal); the defaults are the
// paper's 1024..2048 us with the centre at 1536 us. Pulses outside the endpoints are clamped to
// them. For the centred sticks a pulse within deadband_us of the centre is 0, and the output
// then rises linearly from the edge of the dead band to +-1 at the endpoint (so there is no step
// at the dead band's edge, and an asymmetric centre still reaches both endpoints exactly). The
// throttle's dead band sits at the bottom (the stick down reads exactly 0).
//
// Signs: a longer pulse is a positive setpoint (roll right = right side down, pitch nose up,
// yaw nose right) unless the channel is reversed; set `reversed` to match your transmitter.
//
// Not this library's job: whether a pulse is valid or fresh, failsafe, arming (the safety
// supervisor decides what to do with a receiver that has gone quiet). A dead receiver's zero
// pulses clamp to the minimum endpoints here.
#pragma once

#include <stdint.h>

#include "quad_types.h"

namespace stick_mapping {

constexpr float kDegToRad = 0.01745329252f;

struct ChannelCalibration {
  uint16_t min_us = 1024;
  uint16_t center_us = 1536;  // unused for the throttle
  uint16_t max_us = 2048;
  uint16_t deadband_us = 8;  // each side of the centre (the throttle: above min_us)
  bool reversed = false;
};

struct Config {
  ChannelCalibration throttle;
  ChannelCalibration roll;
  ChannelCalibration pitch;
  ChannelCalibration yaw;
  float max_tilt_rad = 45.0f * kDegToRad;
  float max_yaw_rate_rad_s = 135.0f * kDegToRad;
};

// Receiver channel index of each stick (quad::ReceiverPulses).
constexpr uint8_t kThrottleChannel = 0;
constexpr uint8_t kRollChannel = 1;
constexpr uint8_t kPitchChannel = 2;
constexpr uint8_t kYawChannel = 3;

class StickMapping {
 public:
  StickMapping() { configure(Config()); }
  // False (nothing changed) if a calibration is not min < center < max with the dead band
  // inside both halves (throttle: min < max, dead band below max - min), or a limit is not a
  // positive finite number.
  bool configure(const Config& config);

  quad::Setpoints map(const quad::ReceiverPulses& rx) const;

  // The building blocks: a centred stick as -1..1, the throttle as 0..1.
  static float centered(const ChannelCalibration& cal, uint16_t pulse_us, float scale_below, float scale_above);
  float roll_normalized(uint16_t pulse_us) const { return centered(config_.roll, pulse_us, roll_.below, roll_.above); }
  float pitch_normalized(uint16_t pulse_us) const {
    return centered(config_.pitch, pulse_us, pitch_.below, pitch_.above);
  }
  float yaw_normalized(uint16_t pulse_us) const { return centered(config_.yaw, pulse_us, yaw_.below, yaw_.above); }
  float throttle_normalized(uint16_t pulse_us) const;

  const Config& config() const { return config_; }

 private:
  struct Scales {
    float below;  // per us below the dead band (1 / (center - deadband - min))
    float above;  // per us above the dead band
  };
  Config config_;
  Scales roll_ = {0, 0}, pitch_ = {0, 0}, yaw_ = {0, 0};
  float throttle_scale_ = 0;
};

}  // namespace stick_mapping
