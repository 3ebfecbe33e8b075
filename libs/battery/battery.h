// SPDX-License-Identifier: BSD-3-Clause
// battery.h - the flight pack's voltage from ADC counts through a resistor divider: filtered,
// per cell, and judged against a warning level (refuse arming, say so) and a critical level that
// must hold for a sustain time before it counts (a sag under a punch of throttle is no reason to
// land; ArduPilot waits BATT_LOW_TIMER = 10 s).
//
// Levels per cell for a LiPo: 3.5 V warning, 3.3 V critical (issue 10; under load a 4S pack at
// 3.3 V/cell has a little left for a controlled descent). The low-pass (time constant
// filter_tau_s) rides out PWM ripple and ADC noise; the first sample sets the filter, so the
// voltage is right from start-up.
// Pure: counts and dt come in as arguments (hal::adc reads the pin).
#pragma once

#include <stdint.h>

namespace battery {

struct Config {
  float divider_ratio = 4.03f;        // pack volts / pin volts: 10 k over 3.3 k
  float reference_v = 5.0f;           // the ADC reference (AVcc)
  uint16_t full_scale_counts = 1024;  // 10-bit ADC: V = counts * reference / 1024
  uint8_t cells = 4;                  // the paper's 4S1P 5000 mAh pack
  float warn_cell_v = 3.5f;
  float critical_cell_v = 3.3f;
  uint16_t critical_ms = 10000;  // critical for this long counts (ArduPilot BATT_LOW_TIMER)
  float filter_tau_s = 0.5f;
};

enum class Level : uint8_t { kUnknown, kOk, kLow, kCritical };

class Monitor {
 public:
  explicit Monitor(const Config& config = Config()) : config_(config) {}

  // One conversion of the pack's pin, dt_s since the previous one.
  void update(uint16_t counts, float dt_s);

  bool measured() const { return measured_; }
  float pack_v() const { return pack_v_; }  // filtered
  float cell_v() const { return config_.cells ? pack_v_ / config_.cells : 0.0f; }
  // kCritical only after critical_ms below the critical level; latched until a new Monitor
  // (the pack does not charge in flight; its voltage recovering under less load is not charge).
  Level level() const;
  bool ok_to_arm() const { return level() == Level::kOk; }
  bool critical() const { return critical_; }

  // Pack volts from raw counts (no filter), with this configuration.
  float counts_to_pack_v(uint16_t counts) const;

 private:
  Config config_;
  bool measured_ = false;
  bool critical_ = false;
  float pack_v_ = 0;
  uint16_t below_critical_ms_ = 0;
};

const char* level_name(Level level);  // "?", "ok", "low", "critical" (program memory)

}  // namespace battery
