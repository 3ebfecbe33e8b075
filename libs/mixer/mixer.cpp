// SPDX-License-Identifier: BSD-3-Clause
#include "mixer.h"

#include <math.h>

namespace mixer {
namespace {

float sanitize(float v, float lo, float hi, uint8_t& flags) {
  if (!isfinite(v)) {
    flags |= kSatInputClamped;
    return 0.0f;
  }
  if (v < lo) {
    flags |= kSatInputClamped;
    return lo;
  }
  if (v > hi) {
    flags |= kSatInputClamped;
    return hi;
  }
  return v;
}

float fabs_(float v) { return v < 0 ? -v : v; }

}  // namespace

bool Mixer::configure(const Config& c) {
  if (!(c.min_pulse_us <= c.idle_pulse_us && c.idle_pulse_us < c.max_pulse_us)) return false;
  if (!(c.ground_idle_collective >= 0.0f && c.ground_idle_collective <= 1.0f)) return false;
  config_ = c;
  span_us_ = (float)(c.max_pulse_us - c.min_pulse_us);
  m_idle_ = (float)(c.idle_pulse_us - c.min_pulse_us) / span_us_;
  min_us_rounding_ = (float)c.min_pulse_us + 0.5f;
  return true;
}

void Mixer::mix_commands(const quad::VirtualCommands& u, bool armed, float motor_command[quad::kMotorCount]) {
  saturation_ = 0;
  if (!armed) {
    for (uint8_t i = 0; i < quad::kMotorCount; ++i) motor_command[i] = 0.0f;
    applied_ = {0, 0, 0, 0};
    return;
  }
  const float h = airframe::kMotorCommandPerU;
  float collective = sanitize(u.collective, 0.0f, 1.0f, saturation_);
  float roll = h * sanitize(u.roll, -1.0f, 1.0f, saturation_);
  float pitch = h * sanitize(u.pitch, -1.0f, 1.0f, saturation_);
  float yaw = h * sanitize(u.yaw, -1.0f, 1.0f, saturation_);
  const float range = 1.0f - m_idle_;
  if (collective < config_.ground_idle_collective && (roll != 0 || pitch != 0 || yaw != 0)) {
    roll = pitch = yaw = 0;
    saturation_ |= kSatGroundIdle;
  }

  // Closed forms of the X with the sign table of mixer.h (adds only: on the AVR a float
  // multiply by an int8_t sign would cost a conversion and a multiply each):
  //   rp = R roll + P pitch = (-r + p, -r - p, r - p, r + p)
  //   d  = rp + Y yaw       = rp + (-y, +y, -y, +y)
  // 1. Roll and pitch: their spread is max(rp) - min(rp) = 2 (|roll| + |pitch|).
  float ar = fabs_(roll), ap = fabs_(pitch);
  float rp_spread = 2.0f * (ar + ap);
  if (rp_spread > range) {
    float scale = range / rp_spread;
    roll *= scale;
    pitch *= scale;
    ar *= scale;
    ap *= scale;
    saturation_ |= kSatRollPitchScaled;
    if (yaw != 0) saturation_ |= kSatYawReduced;
    yaw = 0;
  }

  // 2. Yaw raises the motors of one spin direction by |yaw| and lowers the other two, so the
  // spread becomes max(rp of the raised) - min(rp of the lowered) + 2 |yaw|; for either sign of
  // yaw that first part is |r + p| + |r - p| = 2 max(|roll|, |pitch|).
  if (yaw != 0) {
    float room = 0.5f * range - (ar > ap ? ar : ap);  // >= 0 after step 1
    if (room < 0) room = 0;
    if (fabs_(yaw) > room) {
      yaw = yaw > 0 ? room : -room;
      saturation_ |= kSatYawReduced;
    }
  }

  // 3. Shift the collective so the lowest motor is at least idle and the highest at most full.
  float d[quad::kMotorCount];
  float a = roll - pitch, b = roll + pitch;
  d[0] = -a - yaw;  // -r + p - y
  d[1] = -b + yaw;  // -r - p + y
  d[2] = a - yaw;   //  r - p - y
  d[3] = b + yaw;   //  r + p + y
  float lo = d[0], hi = d[0];
  for (uint8_t i = 1; i < quad::kMotorCount; ++i) {
    if (d[i] < lo) lo = d[i];
    if (d[i] > hi) hi = d[i];
  }
  if (collective + lo < m_idle_) {
    float raised = m_idle_ - lo;
    // A collective below idle with no torque is just the idle floor, not a saturation.
    if (raised > collective && raised > m_idle_) saturation_ |= kSatCollectiveRaised;
    collective = raised;
  }
  if (collective + hi > 1.0f) {
    collective = 1.0f - hi;
    saturation_ |= kSatCollectiveLowered;
  }

  for (uint8_t i = 0; i < quad::kMotorCount; ++i) motor_command[i] = collective + d[i];
  applied_.collective = collective;
  constexpr float kInvH = 1.0f / airframe::kMotorCommandPerU;
  applied_.roll = roll * kInvH;
  applied_.pitch = pitch * kInvH;
  applied_.yaw = yaw * kInvH;
}

quad::MotorPulses Mixer::mix(const quad::VirtualCommands& u, bool armed) {
  quad::MotorPulses out;
  float m[quad::kMotorCount];
  mix_commands(u, armed, m);
  if (!armed) {
    for (uint8_t i = 0; i < quad::kMotorCount; ++i) out.pulse_us[i] = config_.min_pulse_us;
    return out;
  }
  for (uint8_t i = 0; i < quad::kMotorCount; ++i) {
    // m >= m_idle - rounding here, so the conversion never sees a negative number; the clamp
    // to [idle, max] (only float rounding needs it) is done on the integer, which is cheap.
    uint16_t pulse = (uint16_t)(min_us_rounding_ + m[i] * span_us_);
    if (pulse < config_.idle_pulse_us) pulse = config_.idle_pulse_us;
    if (pulse > config_.max_pulse_us) pulse = config_.max_pulse_us;
    out.pulse_us[i] = pulse;
  }
  return out;
}

}  // namespace mixer
