// SPDX-License-Identifier: BSD-3-Clause
#include "log_task.h"

#include "app.h"
#include "config.h"
#include "console.h"
#include "flight.h"
#include "hal/clock.h"
#include "hal/progmem.h"
#include "hal/system.h"

namespace log_task {
namespace {
namespace fmt = logger::format;

// 4-aligned: a block is lent out as a calibration's working sums (floats), lend_block().
alignas(4) uint8_t g_ring[config::kLogRingBlocks * fmt::kBlockBytes];
logger::FlightLog g_log(g_ring, config::kLogRingBlocks);
logger::EventTracker g_events;
uint32_t g_last_fix_tod_ms = 0xFFFFFFFFUL;
uint16_t g_status_countdown = 0;
uint8_t g_height_countdown = 0;
bool g_height_due = false;  // an HGT record waits for the card to catch up (append_optional)
uint16_t g_stack_unused = 0xFFFF;

uint32_t now_us() { return hal::clock::now_us(); }

void append_row(uint32_t t_us, const flight::Status& s, const flight::Telemetry& tm) {
  fmt::Row r;
  r.type = fmt::kRecordRow;
  r.t_s = t_us;
  const sched::LoopStats& loop = app::loop_stats();
  r.loop_cycles = (uint16_t)(loop.last_cycles() / 16 > 0xFFFF ? 0xFFFF : loop.last_cycles() / 16);
  r.overruns = (uint16_t)loop.overruns();
  r.state = (uint8_t)s.state;
  r.refusal = s.last_refusal;
  r.flags = (uint8_t)((s.imu_healthy & 0x0F) | (s.rc_link ? 0x10 : 0) | (s.script_active ? 0x20 : 0) |
                      (s.gyro_calibrated ? 0x40 : 0) | (s.position_valid ? 0x80 : 0));
  r.rc1_us = tm.receiver.pulse_us[0];
  r.rc2_us = tm.receiver.pulse_us[1];
  r.rc3_us = tm.receiver.pulse_us[2];
  r.rc4_us = tm.receiver.pulse_us[3];
  r.rc5_us = fmt::to_u8(tm.receiver.pulse_us[4], fmt::row_per_unit::rc5_us);
  r.rc6_us = tm.receiver.pulse_us[5];
  r.roll_sp_rad = fmt::to_i16(tm.setpoints.roll_rad, fmt::row_per_unit::roll_sp_rad);
  r.pitch_sp_rad = fmt::to_i16(tm.setpoints.pitch_rad, fmt::row_per_unit::pitch_sp_rad);
  r.yaw_rate_sp = fmt::to_i16(tm.setpoints.yaw_rate_rad_s, fmt::row_per_unit::yaw_rate_sp);
  r.collective_sp = fmt::to_i16(tm.setpoints.collective, fmt::row_per_unit::collective_sp);
  r.script = fmt::to_i16(tm.script, fmt::row_per_unit::script);
  r.script_axis = tm.script_axis;
  r.script_kind = tm.script_kind;
  r.roll_rad = fmt::to_i16(s.attitude.roll_rad, fmt::row_per_unit::roll_rad);
  r.pitch_rad = fmt::to_i16(s.attitude.pitch_rad, fmt::row_per_unit::pitch_rad);
  r.yaw_rad = fmt::to_i16(s.attitude.yaw_rad, fmt::row_per_unit::yaw_rad);
  r.p_rad_s = fmt::to_i16(s.attitude.roll_rate_rad_s, fmt::row_per_unit::p_rad_s);
  r.q_rad_s = fmt::to_i16(s.attitude.pitch_rate_rad_s, fmt::row_per_unit::q_rad_s);
  r.r_rad_s = fmt::to_i16(s.attitude.yaw_rate_rad_s, fmt::row_per_unit::r_rad_s);
  r.ax_m_s2 = fmt::to_i16(tm.accel_m_s2.x, fmt::row_per_unit::ax_m_s2);
  r.ay_m_s2 = fmt::to_i16(tm.accel_m_s2.y, fmt::row_per_unit::ay_m_s2);
  r.az_m_s2 = fmt::to_i16(tm.accel_m_s2.z, fmt::row_per_unit::az_m_s2);
  r.u1 = fmt::to_i16(tm.commands.collective, fmt::row_per_unit::u1);
  r.u2 = fmt::to_i16(tm.commands.roll, fmt::row_per_unit::u2);
  r.u3 = fmt::to_i16(tm.commands.pitch, fmt::row_per_unit::u3);
  r.u4 = fmt::to_i16(tm.commands.yaw, fmt::row_per_unit::u4);
  r.esc1_us = s.pulses.pulse_us[0];
  r.esc2_us = s.pulses.pulse_us[1];
  r.esc3_us = s.pulses.pulse_us[2];
  r.esc4_us = s.pulses.pulse_us[3];
  g_log.append(&r, sizeof r);
}

bool append_height(uint32_t t_us, const flight::Status& s, const flight::Telemetry& tm) {
  fmt::Height h;
  h.type = fmt::kRecordHeight;
  h.t_s = t_us;
  h.height_m = fmt::to_i16(s.height_m, fmt::height_per_unit::height_m);
  h.climb_m_s = fmt::to_i16(s.climb_rate_m_s, fmt::height_per_unit::climb_m_s);
  h.height_sp_m = fmt::to_i16(tm.setpoints.altitude_m, fmt::height_per_unit::height_sp_m);
  h.climb_sp_m_s = fmt::to_i16(tm.setpoints.climb_rate_m_s, fmt::height_per_unit::climb_sp_m_s);
  h.hover_u1 = fmt::to_i16(s.hover_collective, fmt::height_per_unit::hover_u1);
  h.u1 = fmt::to_i16(tm.commands.collective, fmt::height_per_unit::u1);
  h.vflags =
      (uint8_t)((s.height_valid ? fmt::kVflagHeightValid : 0) | (s.alt_hold ? fmt::kVflagAltHold : 0) |
                (s.landed ? fmt::kVflagLanded : 0) | ((uint8_t)tm.setpoints.vertical_mode << fmt::kVflagModeShift));
  return g_log.append_optional(&h, sizeof h);
}

void append_gps(uint32_t t_us, const flight::Telemetry& tm) {
  fmt::Gps g;
  g.type = fmt::kRecordGps;
  g.t_s = t_us;
  g.lat_deg = tm.lat_e7;
  g.lon_deg = tm.lon_e7;
  g.alt_m = tm.altitude_mm;
  g.speed_m_s = tm.speed_cm_s;
  g.course_deg = tm.course_cdeg;
  g.hdop = tm.hdop_e2;
  g.satellites = tm.satellites;
  g.fix_quality = tm.fix_quality;
  g_log.append(&g, sizeof g);
}

void append_status(uint32_t t_us) {
  g_stack_unused = hal::system::stack_unused_bytes();
  fmt::Status st;
  st.type = fmt::kRecordStatus;
  st.t_s = t_us;
  st.stack_free = g_stack_unused;
  st.rows_dropped = g_log.counters().rows_dropped;
  st.card_errors = g_log.card_counters().errors;
  uint32_t busy_ms = g_log.card_counters().max_busy_us / 1000;
  st.max_busy_ms = (uint16_t)(busy_ms > 0xFFFF ? 0xFFFF : busy_ms);
  st.ring_max = g_log.counters().ring_max;
  g_log.append(&st, sizeof st);
}
}  // namespace

void init() {
  const uint32_t seed = hal::clock::now_ticks() ^ ((uint32_t)hal::system::reset_cause() << 24);
  logger::LogState s = g_log.open(config::log_config(), now_us, seed);
  console::text_P(PSTR("log: "));
  if (s == logger::LogState::kLogging) {
    console::text_P(PSTR("LOG"));
    uint32_t n = g_log.file().number;
    for (uint32_t d = 10000; d; d /= 10) {
      char c[2] = {(char)('0' + (n / d) % 10), 0};
      console::text(c);
    }
    console::text_P(PSTR(".BIN "));
    console::u32(g_log.file().block_count / 2);
    console::text_P(PSTR(" KiB"));
  } else {
    console::text_P(logger::log_state_name(s));
    console::text_P(PSTR(" sd="));
    console::text_P(logger::sd_error_name(g_log.sd_error()));
    console::text_P(PSTR(" fat="));
    console::text_P(logger::fat_error_name(g_log.fat_error()));
  }
  console::text_P(PSTR(" open-ms="));
  console::u32(g_log.open_us() / 1000);
  g_stack_unused = hal::system::stack_unused_bytes();
  console::text_P(PSTR(" stack-unused="));
  console::u32(g_stack_unused);
  console::newline();
  console::drain();
  fmt::Event boot = logger::make_event(now_us(), fmt::kEventBoot, hal::system::reset_cause(), g_log.file().number);
  g_log.append(&boot, sizeof boot);
  g_last_fix_tod_ms = 0xFFFFFFFFUL;
  g_status_countdown = 0;
  g_height_countdown = 0;
  g_height_due = false;
  g_events = logger::EventTracker();
}

void run() {
  const uint32_t t_us = now_us();
  const flight::Status s = flight::status();
  const flight::Telemetry tm = flight::telemetry();
  append_row(t_us, s, tm);

  logger::EventInputs in;
  in.armed = s.state != safety::State::kDisarmed;
  in.failsafe = s.state == safety::State::kFailsafeHold || s.state == safety::State::kFailsafeDescend;
  in.state = (uint8_t)s.state;
  in.rc_link = s.rc_link;
  in.script_active = s.script_active;
  in.script_kind = tm.script_kind;
  in.script_axis = tm.script_axis;
  in.script_item = tm.script_item;
  in.sensors_healthy = s.imu_healthy;
  fmt::Event events[logger::EventTracker::kMaxEventsPerUpdate];
  uint8_t n = g_events.update(in, t_us, events);
  for (uint8_t i = 0; i < n; ++i) g_log.append(&events[i], sizeof events[i]);

  if (tm.gps_fix && tm.gps_fix_time_of_day_ms != g_last_fix_tod_ms) {
    g_last_fix_tod_ms = tm.gps_fix_time_of_day_ms;
    append_gps(t_us, tm);
  }
  if (g_height_countdown == 0) {
    g_height_countdown = config::kLogHz / config::kLogHeightHz;
    g_height_due = true;
  }
  --g_height_countdown;
  if (g_height_due && append_height(t_us, s, tm)) g_height_due = false;
  if (g_status_countdown == 0) {
    g_status_countdown = config::kLogHz / config::kLogStatusHz;
    append_status(t_us);
  }
  --g_status_countdown;
  g_log.step(now_us());
}

const logger::FlightLog& log() { return g_log; }
uint8_t* lend_block() { return g_log.lend_block(); }
void give_back() { g_log.give_back(); }
uint16_t stack_unused_bytes() { return g_stack_unused; }

}  // namespace log_task
