// SPDX-License-Identifier: BSD-3-Clause
// events.h - which events a log gets: the flight's discrete changes found by comparing this
// iteration's observations with the last ones (a pure function of the two).
#pragma once

#include <stdint.h>

#include "log_format.h"

namespace logger {

struct EventInputs {
  bool armed;
  bool failsafe;
  uint8_t state;  // safety::State, logged with failsafe events
  bool rc_link;
  bool script_active;
  uint8_t script_kind;  // of the running item, carried by script-start/stop (log_format.h)
  uint8_t script_axis;
  uint8_t script_item;
  uint8_t sensors_healthy;  // quad::SensorBit mask
};

class EventTracker {
 public:
  static constexpr uint8_t kMaxEventsPerUpdate = 6;
  // Writes the events since the last call into out (at most kMaxEventsPerUpdate), returns how
  // many. The first call only records the starting point.
  uint8_t update(const EventInputs& now, uint32_t t_us, format::Event* out);

 private:
  EventInputs last_ = {};
  bool started_ = false;
};

format::Event make_event(uint32_t t_us, uint8_t code, uint16_t a, uint32_t b);

}  // namespace logger
