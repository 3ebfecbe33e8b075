// SPDX-License-Identifier: BSD-3-Clause
#include "stick_mapping.h"

#include <math.h>

namespace stick_mapping {
namespace {

bool centred_ok(const ChannelCalibration& c) {
  return c.min_us < c.center_us && c.center_us < c.max_us && c.deadband_us < c.center_us - c.min_us &&
         c.deadband_us < c.max_us - c.center_us;
}

bool positive(float v) { return isfinite(v) && v > 0; }

uint16_t clamp_pulse(const ChannelCalibration& c, uint16_t p) {
  return p < c.min_us ? c.min_us : (p > c.max_us ? c.max_us : p);
}

}  // namespace

bool StickMapping::configure(const Config& c) {
  if (!centred_ok(c.roll) || !centred_ok(c.pitch) || !centred_ok(c.yaw)) return false;
  if (!(c.throttle.min_us < c.throttle.max_us) || !(c.throttle.deadband_us < c.throttle.max_us - c.throttle.min_us)) {
    return false;
  }
  if (!positive(c.max_tilt_rad) || !positive(c.max_yaw_rate_rad_s)) return false;
  config_ = c;
  // The divisions happen here, once, not in the loop.
  auto scales = [](const ChannelCalibration& cal) {
    Scales s;
    s.below = 1.0f / (float)(cal.center_us - cal.deadband_us - cal.min_us);
    s.above = 1.0f / (float)(cal.max_us - cal.center_us - cal.deadband_us);
    return s;
  };
  roll_ = scales(c.roll);
  pitch_ = scales(c.pitch);
  yaw_ = scales(c.yaw);
  throttle_scale_ = 1.0f / (float)(c.throttle.max_us - c.throttle.min_us - c.throttle.deadband_us);
  return true;
}

float StickMapping::centered(const ChannelCalibration& cal, uint16_t pulse_us, float scale_below, float scale_above) {
  int16_t off = (int16_t)((int16_t)clamp_pulse(cal, pulse_us) - (int16_t)cal.center_us);
  int16_t db = (int16_t)cal.deadband_us;
  float v;
  if (off > db) {
    v = (float)(off - db) * scale_above;
  } else if (off < -db) {
    v = (float)(off + db) * scale_below;
  } else {
    return 0.0f;
  }
  if (v > 1.0f) v = 1.0f;  // float rounding at the endpoint
  if (v < -1.0f) v = -1.0f;
  return cal.reversed ? -v : v;
}

float StickMapping::throttle_normalized(uint16_t pulse_us) const {
  const ChannelCalibration& cal = config_.throttle;
  int16_t off = (int16_t)((int16_t)clamp_pulse(cal, pulse_us) - (int16_t)cal.min_us - (int16_t)cal.deadband_us);
  float v = off > 0 ? (float)off * throttle_scale_ : 0.0f;
  if (v > 1.0f) v = 1.0f;
  return cal.reversed ? 1.0f - v : v;
}

quad::Setpoints StickMapping::map(const quad::ReceiverPulses& rx) const {
  quad::Setpoints sp;
  sp.roll_rad = roll_normalized(rx.pulse_us[kRollChannel]) * config_.max_tilt_rad;
  sp.pitch_rad = pitch_normalized(rx.pulse_us[kPitchChannel]) * config_.max_tilt_rad;
  sp.yaw_rate_rad_s = yaw_normalized(rx.pulse_us[kYawChannel]) * config_.max_yaw_rate_rad_s;
  sp.collective = throttle_normalized(rx.pulse_us[kThrottleChannel]);
  return sp;
}

}  // namespace stick_mapping
