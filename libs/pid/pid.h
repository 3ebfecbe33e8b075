// SPDX-License-Identifier: BSD-3-Clause
// pid.h - Brett Beauregard's Arduino PID library semantics ("Improving the Beginner's PID",
// PID_v1), rewritten for a timer-driven loop, plus the paper's two modifications.
//
// Gains in the paper's form PID(s) = Kp + Ki/s + Td s (Ki in output units per input unit per
// second, Td in seconds times Kp's units). Internally, as in PID_v1, the sample time is folded
// into the gains (ki = Ki Ts, kd = Td / Ts), so compute() is a handful of multiplies and adds:
//   e = setpoint - input,  dIn = input - last_input
//   sum += ki e  [- kp dIn if proportional-on-measurement];  sum clamped to the output limits
//   out  = [kp e if proportional-on-error] + sum - s kd dIn_f;  out clamped to the output limits
// Derivative on measurement (no kick on setpoint steps); Ki inside the sum (retuning Ki causes
// no bump); the sum clamped (anti-windup); DIRECT / REVERSE negate all three gains.
//
// Timing: THE LOOP GUARANTEES THE SAMPLE TIME. Unlike PID_v1 there is no millis() gate (which
// skips a sample whenever a 10 ms caller happens to read 9 ms): every compute() call is one
// sample of set_sample_time() seconds. A caller whose period changes calls set_sample_time()
// (PID_v1's SetSampleTime: ki and kd are rescaled, the sum is untouched, so it is bumpless).
//
// The paper's modifications:
//  (1) integral reset before take-off: set_integral_hold(true) keeps the sum at zero (feed it
//      "disarmed or collective below the take-off throttle" every loop);
//  (2) derivative sign: DerivativeSign::kPaperFlipped adds +s kd dIn instead of subtracting it.
//      The paper needed it because PID_v1 rejects negative gains; on a pure inertia it is
//      destabilizing (see libs/control/README.md), so kStandard is the default.
// And one addition the paper does not have: an optional first-order low-pass on the derivative
// (dIn_f += alpha (dIn - dIn_f), alpha = 1 - exp(-2 pi fc Ts)); cut-off 0 = off (PID_v1 exact).
//
// MANUAL / AUTOMATIC: in MANUAL compute() returns the manual output (set_manual_output) and
// keeps no history; switching to AUTOMATIC initializes bumplessly (PID_v1's Initialize: sum =
// the current output, clamped; last_input = the input of the first automatic compute()).
//
// Bad input: a non-finite setpoint or input leaves the state untouched and returns the previous
// output; invalid settings are rejected (false) and change nothing.
#pragma once

#include <stdint.h>

namespace pid {

enum class Direction : uint8_t { kDirect, kReverse };
enum class Mode : uint8_t { kManual, kAutomatic };
enum class ProportionalOn : uint8_t { kError, kMeasurement };
enum class DerivativeSign : uint8_t { kStandard, kPaperFlipped };

struct Config {
  float kp = 0.0f;
  float ki_per_s = 0.0f;
  float td_s = 0.0f;
  float sample_time_s = 0.01f;
  float out_min = -1.0f;
  float out_max = 1.0f;
  float derivative_cutoff_hz = 0.0f;  // 0: no derivative filter
  Direction direction = Direction::kDirect;
  ProportionalOn proportional_on = ProportionalOn::kError;
  DerivativeSign derivative_sign = DerivativeSign::kStandard;
};

class Pid {
 public:
  // Starts in AUTOMATIC with the default Config (all gains zero).
  Pid();
  explicit Pid(const Config& config);

  // Applies everything at once; false (and nothing changed) if any field is invalid.
  bool configure(const Config& config);

  // PID_v1's SetTunings: negative or non-finite gains are rejected.
  bool set_tunings(float kp, float ki_per_s, float td_s);
  bool set_tunings(float kp, float ki_per_s, float td_s, ProportionalOn proportional_on);
  // PID_v1's SetSampleTime (seconds here); <= 0 or non-finite rejected.
  bool set_sample_time(float sample_time_s);
  // PID_v1's SetOutputLimits: min >= max rejected; in AUTOMATIC the output and sum are clamped.
  bool set_output_limits(float out_min, float out_max);
  void set_direction(Direction direction);
  void set_mode(Mode mode);
  void set_derivative_sign(DerivativeSign sign);
  bool set_derivative_cutoff(float cutoff_hz);  // 0 = off; < 0 or non-finite rejected
  void set_integral_hold(bool hold);
  void set_manual_output(float output);  // the output while MANUAL (clamped to the limits)

  // Zero integral, derivative history re-primed by the next compute() (no kick), output 0.
  void reset();

  // One sample. Returns the (clamped) output.
  float compute(float setpoint, float input);

  float output() const { return output_; }
  float integral() const { return sum_; }
  float kp() const { return kp_user_; }
  float ki_per_s() const { return ki_user_; }
  float td_s() const { return td_user_; }
  float sample_time_s() const { return ts_; }
  float out_min() const { return out_min_; }
  float out_max() const { return out_max_; }
  float derivative_cutoff_hz() const { return cutoff_hz_; }
  Mode mode() const { return (flags_ & kFlagAutomatic) ? Mode::kAutomatic : Mode::kManual; }
  Direction direction() const { return (flags_ & kFlagReverse) ? Direction::kReverse : Direction::kDirect; }
  ProportionalOn proportional_on() const {
    return (flags_ & kFlagPOnM) ? ProportionalOn::kMeasurement : ProportionalOn::kError;
  }
  DerivativeSign derivative_sign() const {
    return (flags_ & kFlagDFlipped) ? DerivativeSign::kPaperFlipped : DerivativeSign::kStandard;
  }
  bool integral_held() const { return (flags_ & kFlagHold) != 0; }

 private:
  enum : uint8_t {
    kFlagAutomatic = 1u << 0,
    kFlagReverse = 1u << 1,
    kFlagPOnM = 1u << 2,
    kFlagDFlipped = 1u << 3,
    kFlagHold = 1u << 4,
    kFlagPrime = 1u << 5,    // next compute() takes its input as last_input_
    kFlagFilterD = 1u << 6,  // alpha_ < 1: a bit test in compute(), not a float compare
  };
  void set_flag(uint8_t flag, bool on) { flags_ = on ? (uint8_t)(flags_ | flag) : (uint8_t)(flags_ & ~flag); }
  void update_internal_gains();
  float clamp(float v) const { return v > out_max_ ? out_max_ : (v < out_min_ ? out_min_ : v); }

  float kp_user_ = 0, ki_user_ = 0, td_user_ = 0;  // as given
  float ts_ = 0.01f;
  float cutoff_hz_ = 0;
  float out_min_ = -1.0f, out_max_ = 1.0f;
  float kp_ = 0, ki_ = 0, kd_ = 0;  // sample-time scaled, direction signed
  float alpha_ = 1.0f;              // derivative filter coefficient (1 = unfiltered)
  float sum_ = 0, last_input_ = 0, d_filtered_ = 0, output_ = 0;
  uint8_t flags_ = kFlagAutomatic | kFlagPrime;
};

}  // namespace pid
