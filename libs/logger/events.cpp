// SPDX-License-Identifier: BSD-3-Clause
#include "events.h"

namespace logger {

format::Event make_event(uint32_t t_us, uint8_t code, uint16_t a, uint32_t b) {
  format::Event e;
  e.type = format::kRecordEvent;
  e.t_s = t_us;
  e.event = code;
  e.a = a;
  e.b = b;
  return e;
}

uint8_t EventTracker::update(const EventInputs& now, uint32_t t_us, format::Event* out) {
  uint8_t n = 0;
  if (started_) {
    if (now.armed != last_.armed) {
      out[n++] = make_event(t_us, now.armed ? format::kEventArmed : format::kEventDisarmed, now.state, 0);
    }
    if (now.failsafe != last_.failsafe || (now.failsafe && now.state != last_.state)) {
      out[n++] = make_event(t_us, now.failsafe ? format::kEventFailsafe : format::kEventFailsafeEnd, now.state, 0);
    }
    if (now.rc_link != last_.rc_link) {
      out[n++] = make_event(t_us, now.rc_link ? format::kEventRcRegained : format::kEventRcLost, 0, 0);
    }
    if (now.script_active != last_.script_active) {
      const EventInputs& item = now.script_active ? now : last_;  // a stop names what stopped
      out[n++] = make_event(t_us, now.script_active ? format::kEventScriptStart : format::kEventScriptStop,
                            item.script_kind, (uint32_t)item.script_axis | (uint32_t)item.script_item << 8);
    }
    const uint8_t lost = (uint8_t)(last_.sensors_healthy & ~now.sensors_healthy);
    const uint8_t back = (uint8_t)(now.sensors_healthy & ~last_.sensors_healthy);
    if (lost) out[n++] = make_event(t_us, format::kEventSensorFault, now.sensors_healthy, last_.sensors_healthy);
    if (back) out[n++] = make_event(t_us, format::kEventSensorRecovered, now.sensors_healthy, last_.sensors_healthy);
  }
  started_ = true;
  last_ = now;
  return n;
}

}  // namespace logger
