// SPDX-License-Identifier: BSD-3-Clause
// filters.h - the low-pass filters the paper tried on accelerometer, gyro and throttle: a
// first-order low-pass and a second-order Butterworth, both designed at init from a cut-off
// frequency and the sample rate by the bilinear transform with pre-warping, so the -3 dB point
// lands exactly on the cut-off and the magnitude follows the analog prototype with the
// frequency axis warped: |H(f)| = 1 / sqrt(1 + (tan(pi f / fs) / tan(pi fc / fs))^(2 n)).
// The paper's own first-order form y = a y + (1 - a) x ("similar to the complementary filter")
// is design_ema(): an exponential moving average with a = tau / (tau + dt).
//
// Pure, float, no division in update(); design() costs a tanf and a few divisions, once.
#pragma once

#include <stdint.h>

#include "quad_types.h"

namespace filters {

// y[n] = b0 x[n] + b1 x[n-1] - a1 y[n-1]. Until designed it passes its input through.
class LowPass1 {
 public:
  // Bilinear transform of wc / (s + wc). False (and pass-through) unless 0 < fc < fs / 2.
  bool design(float cutoff_hz, float sample_hz);
  // The paper's form: y = a y + (1 - a) x with a = tau / (tau + dt). False unless tau >= 0, dt > 0.
  bool design_ema(float tau_s, float dt_s);
  // Steady state at `value` (no start-up transient from zero).
  void reset(float value);
  float update(float x);
  float output() const { return y1_; }

  float b0() const { return b0_; }
  float b1() const { return b1_; }
  float a1() const { return a1_; }

 private:
  float b0_ = 1.0f, b1_ = 0.0f, a1_ = 0.0f;
  float x1_ = 0.0f, y1_ = 0.0f;
};

// Second-order Butterworth low-pass, bilinear with pre-warping, as a biquad in transposed
// direct form II: y = b0 x + s1; s1 = b1 x - a1 y + s2; s2 = b2 x - a2 y.
class Butterworth2 {
 public:
  bool design(float cutoff_hz, float sample_hz);
  void reset(float value);
  float update(float x);
  float output() const { return y_; }

  float b0() const { return b0_; }
  float b1() const { return b1_; }
  float b2() const { return b2_; }
  float a1() const { return a1_; }
  float a2() const { return a2_; }

 private:
  float b0_ = 1.0f, b1_ = 0.0f, b2_ = 0.0f, a1_ = 0.0f, a2_ = 0.0f;
  float s1_ = 0.0f, s2_ = 0.0f, y_ = 0.0f;
};

// Three filters of one kind for a vector signal (accelerometer, gyro).
template <class F>
class Vec3Filter {
 public:
  bool design(float cutoff_hz, float sample_hz) {
    bool ok = x_.design(cutoff_hz, sample_hz);
    ok = y_.design(cutoff_hz, sample_hz) && ok;
    return z_.design(cutoff_hz, sample_hz) && ok;
  }
  void reset(const quad::Vec3f& v) {
    x_.reset(v.x);
    y_.reset(v.y);
    z_.reset(v.z);
  }
  quad::Vec3f update(const quad::Vec3f& v) { return {x_.update(v.x), y_.update(v.y), z_.update(v.z)}; }
  quad::Vec3f output() const { return {x_.output(), y_.output(), z_.output()}; }
  F& axis(uint8_t i) { return i == 0 ? x_ : i == 1 ? y_ : z_; }

 private:
  F x_, y_, z_;
};

}  // namespace filters
