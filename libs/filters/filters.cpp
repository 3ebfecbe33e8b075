// SPDX-License-Identifier: BSD-3-Clause
#include "filters.h"

#include <math.h>

namespace filters {

namespace {
constexpr float kPi = 3.14159265358979f;

// tan(pi fc / fs), the pre-warped analog cut-off; 0 when the design is impossible.
float prewarp(float cutoff_hz, float sample_hz) {
  if (!(sample_hz > 0.0f) || !(cutoff_hz > 0.0f) || !(cutoff_hz < 0.5f * sample_hz)) return 0.0f;
  return tanf(kPi * cutoff_hz / sample_hz);
}
}  // namespace

bool LowPass1::design(float cutoff_hz, float sample_hz) {
  float k = prewarp(cutoff_hz, sample_hz);
  if (k == 0.0f) {
    *this = LowPass1();
    return false;
  }
  b0_ = k / (1.0f + k);
  b1_ = b0_;
  a1_ = (k - 1.0f) / (k + 1.0f);
  reset(y1_);
  return true;
}

bool LowPass1::design_ema(float tau_s, float dt_s) {
  if (!(dt_s > 0.0f) || !(tau_s >= 0.0f)) {
    *this = LowPass1();
    return false;
  }
  float a = tau_s / (tau_s + dt_s);
  b0_ = 1.0f - a;
  b1_ = 0.0f;
  a1_ = -a;
  reset(y1_);
  return true;
}

void LowPass1::reset(float value) {
  x1_ = value;
  y1_ = value;
}

float LowPass1::update(float x) {
  float y = b0_ * x + b1_ * x1_ - a1_ * y1_;
  x1_ = x;
  y1_ = y;
  return y;
}

bool Butterworth2::design(float cutoff_hz, float sample_hz) {
  float k = prewarp(cutoff_hz, sample_hz);
  if (k == 0.0f) {
    *this = Butterworth2();
    return false;
  }
  // H(s) = wc^2 / (s^2 + sqrt(2) wc s + wc^2), s -> (1 - z^-1) / (1 + z^-1) with wc = K.
  const float kSqrt2 = 1.41421356237f;
  float k2 = k * k;
  float norm = 1.0f / (1.0f + kSqrt2 * k + k2);
  b0_ = k2 * norm;
  b1_ = 2.0f * b0_;
  b2_ = b0_;
  a1_ = 2.0f * (k2 - 1.0f) * norm;
  a2_ = (1.0f - kSqrt2 * k + k2) * norm;
  reset(y_);
  return true;
}

void Butterworth2::reset(float value) {
  // The state a constant input `value` leaves behind (unity gain at DC).
  y_ = value;
  s2_ = (b2_ - a2_) * value;
  s1_ = value - b0_ * value;
}

float Butterworth2::update(float x) {
  float y = b0_ * x + s1_;
  s1_ = b1_ * x - a1_ * y + s2_;
  s2_ = b2_ * x - a2_ * y;
  y_ = y;
  return y;
}

}  // namespace filters
