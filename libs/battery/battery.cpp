// SPDX-License-Identifier: BSD-3-Clause
#include "battery.h"

#include "hal/progmem.h"

namespace battery {

float Monitor::counts_to_pack_v(uint16_t counts) const {
  return (float)counts * (config_.reference_v / (float)config_.full_scale_counts) * config_.divider_ratio;
}

void Monitor::update(uint16_t counts, float dt_s) {
  const float v = counts_to_pack_v(counts);
  if (!measured_) {
    pack_v_ = v;
    measured_ = true;
  } else {
    const float a = dt_s / (config_.filter_tau_s + dt_s);
    pack_v_ += a * (v - pack_v_);
  }
  if (cell_v() < config_.critical_cell_v) {
    const uint32_t ms = (uint32_t)below_critical_ms_ + (uint32_t)(dt_s * 1000.0f + 0.5f);
    below_critical_ms_ = ms > 0xFFFF ? 0xFFFF : (uint16_t)ms;
    if (below_critical_ms_ >= config_.critical_ms) critical_ = true;
  } else {
    below_critical_ms_ = 0;
  }
}

Level Monitor::level() const {
  if (critical_) return Level::kCritical;
  if (!measured_) return Level::kUnknown;
  return cell_v() < config_.warn_cell_v ? Level::kLow : Level::kOk;
}

namespace {
const char kUnknown[] PROGMEM = "?";
const char kOk[] PROGMEM = "ok";
const char kLow[] PROGMEM = "low";
const char kCritical[] PROGMEM = "critical";
const char* const kNames[] PROGMEM = {kUnknown, kOk, kLow, kCritical};
}  // namespace

const char* level_name(Level level) {
  const uint8_t i = (uint8_t)level;
  return (const char*)pgm_read_ptr(&kNames[i < 4 ? i : 0]);
}

}  // namespace battery
