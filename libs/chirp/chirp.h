// SPDX-License-Identifier: BSD-3-Clause
// chirp.h - frequency-sweep and doublet excitation for system identification (the paper's
// automated chirp, after Tischler & Remple, "Aircraft and Rotorcraft System Identification").
//
// The exponential sweep spends more time at low frequencies than a linear one:
//   K(t) = C2 (exp(C1 t / T_rec) - 1),  w(t) = w_min + K(t) (w_max - w_min),
//   theta += w dt (Euler, as the paper's code did),  delta = A sin(theta),
// with C1 = 4.0 and C2 = 0.0187 from the book. With those constants K(T_rec) = 1.0023, so the
// sweep ends 0.23% above w_max; exact_end_c2() gives the C2 that lands on w_max exactly.
// The sweep is framed by trim holds (3 s before and after) in which the excitation is zero.
//
// Pure: time comes in as dt_s on every update.
#pragma once

#include <stdint.h>

#include "quad_types.h"

namespace chirp {

enum class Axis : uint8_t { kRoll, kPitch, kYaw };
// Where the excitation is added: to the pilot's setpoint (angle for roll/pitch, rate for yaw,
// i.e. through the closed loop, as the paper flew it) or straight to the virtual command U2..U4
// (the mixer input, for bare-airframe identification).
enum class Injection : uint8_t { kSetpoint, kVirtualCommand };
enum class Phase : uint8_t { kIdle, kTrimBefore, kSweep, kTrimAfter, kDone };

struct SweepConfig {
  float w_min_rad_s = 0.5f;
  float w_max_rad_s = 20.0f;
  float sweep_s = 60.0f;     // T_rec, the sweep itself (holds not included)
  float amplitude = 0.1f;    // in the units of the injection point (rad, rad/s or normalized)
  float trim_hold_s = 3.0f;  // before and after the sweep
  float c1 = 4.0f;
  float c2 = 0.0187f;
  Axis axis = Axis::kRoll;
  Injection injection = Injection::kSetpoint;
};

// The instantaneous sweep frequency t seconds into the sweep (clamped to [0, sweep_s]).
float sweep_frequency_rad_s(const SweepConfig& config, float t_s);
// C2 such that K(T_rec) = 1 exactly: 1 / (exp(C1) - 1).
constexpr uint8_t kExactEvery = 32;
float exact_end_c2(float c1);

class Sweep {
 public:
  explicit Sweep(const SweepConfig& config = SweepConfig()) : config_(config) {}
  void configure(const SweepConfig& config);
  const SweepConfig& config() const { return config_; }

  // Starts (or restarts) from the first trim hold.
  void start();
  // Stops at once; the excitation is zero from the next update on.
  void abort();
  // Advances by dt_s and returns the excitation for this step (0 outside the sweep).
  float update(float dt_s);

  Phase phase() const { return phase_; }
  bool active() const { return phase_ == Phase::kTrimBefore || phase_ == Phase::kSweep || phase_ == Phase::kTrimAfter; }
  float output() const { return output_; }            // the last update's excitation
  float frequency_rad_s() const { return w_rad_s_; }  // 0 outside the sweep
  float sweep_time_s() const { return t_sweep_s_; }

  // Adds the last output to the configured axis, if the injection point matches.
  void add_to(quad::Setpoints& sp) const;
  void add_to(quad::VirtualCommands& u) const;

 private:
  SweepConfig config_;
  Phase phase_ = Phase::kIdle;
  float t_phase_s_ = 0;  // time in the current phase
  float t_sweep_s_ = 0;  // time into the sweep
  float theta_rad_ = 0;
  float w_rad_s_ = 0;
  // exp(C1 t / T_rec) advanced by a cached per-step ratio and recomputed exactly every
  // kExactEvery steps: expf costs ~2000 cycles on the AVR, a multiply 162.
  float growth_ = 1;
  float step_ratio_ = 1;
  float ratio_dt_s_ = 0;
  uint8_t steps_since_exact_ = 0;
  float output_ = 0;
};

// A doublet for time-domain validation: +A for half_period_s, -A for half_period_s, then 0,
// after an optional trim hold.
struct DoubletConfig {
  float amplitude = 0.1f;
  float half_period_s = 1.0f;
  float trim_hold_s = 0.0f;
  Axis axis = Axis::kRoll;
  Injection injection = Injection::kSetpoint;
};

class Doublet {
 public:
  explicit Doublet(const DoubletConfig& config = DoubletConfig()) : config_(config) {}
  // Stops it and takes the new settings for the next start().
  void configure(const DoubletConfig& config);
  const DoubletConfig& config() const { return config_; }
  void start();
  void abort();
  float update(float dt_s);
  bool active() const { return running_; }
  float output() const { return output_; }
  void add_to(quad::Setpoints& sp) const;
  void add_to(quad::VirtualCommands& u) const;

 private:
  DoubletConfig config_;
  bool running_ = false;
  float t_s_ = 0;
  float output_ = 0;
};

}  // namespace chirp
