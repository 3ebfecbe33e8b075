// SPDX-License-Identifier: BSD-3-Clause
#include "report.h"

#include "battery.h"
#include "console.h"
#include "flight.h"
#include "hal/progmem.h"
#include "imu.h"
#include "log_task.h"
#include "safety.h"

namespace report {
namespace {

const char* state_name(safety::State s) {
  switch (s) {
    case safety::State::kDisarmed: return PSTR("disarmed");
    case safety::State::kArmed: return PSTR("armed");
    case safety::State::kFailsafeHold: return PSTR("failsafe-hold");
    case safety::State::kFailsafeDescend: return PSTR("failsafe-descend");
    default: return PSTR("?");
  }
}

const char kAccel[] PROGMEM = "accel";
const char kGyro[] PROGMEM = "gyro";
const char kCompass[] PROGMEM = "compass";
const char kBaro[] PROGMEM = "baro";
const char* const kSensorNames[imu::kSensorCount] PROGMEM = {kAccel, kGyro, kCompass, kBaro};  // imu::SensorIndex

// Angle in tenths of a degree ("-12.3").
void degrees(float rad) { console::fixed((int32_t)(rad * 572.957795f), 1); }

uint16_t g_last_overruns[sched::Scheduler::kMaxTasks] = {};

}  // namespace

void flight_line() {
  const flight::Status s = flight::status();
  console::text_P(state_name(s.state));
  console::text_P(s.rc_link ? PSTR(" rx=ok") : PSTR(" rx=lost"));
  console::text_P(PSTR(" imu=0x"));
  console::hex8(s.imu_healthy);
  console::text_P(s.gyro_calibrated ? PSTR(" cal=ok") : PSTR(" cal=wait"));
  console::text_P(PSTR(" rpy="));
  degrees(s.attitude.roll_rad);
  console::text_P(PSTR(","));
  degrees(s.attitude.pitch_rad);
  console::text_P(PSTR(","));
  degrees(s.attitude.yaw_rad);
  console::text_P(PSTR(" esc="));
  for (uint8_t i = 0; i < quad::kMotorCount; ++i) {
    if (i) console::text_P(PSTR(","));
    console::u32(s.pulses.pulse_us[i]);
  }
  console::text_P(s.gps_fix ? PSTR(" gps=fix/") : PSTR(" gps=none/"));
  console::u32(s.gps_satellites);
  if (s.position_valid) {
    console::text_P(PSTR(" ne="));
    console::fixed((int32_t)(s.north_m * 10.0f), 1);
    console::text_P(PSTR(","));
    console::fixed((int32_t)(s.east_m * 10.0f), 1);
  }
  if (s.script_active) console::text_P(PSTR(" script"));
  console::newline();
}

void safety_line() {
  const flight::Status s = flight::status();
  console::text_P(PSTR("safety bat="));
  console::fixed((int32_t)(s.battery_v * 10.0f + 0.5f), 1);
  console::text_P(PSTR("V"));
  if (s.battery_level != battery::Level::kOk) {
    console::text_P(PSTR(" "));
    console::text_P(battery::level_name(s.battery_level));
  }
  console::text_P(s.kill_channel_ok ? PSTR(" ch6=ok") : PSTR(" ch6=lost"));
  if (s.rc_throttle_failsafe) console::text_P(PSTR(" rx-failsafe"));
  for (uint8_t i = 0; i < imu::kSensorCount; ++i) {
    if (!(s.sensors_lost & (1u << i))) continue;
    console::text_P(PSTR(" "));
    console::text_P((const char*)pgm_read_ptr(&kSensorNames[i]));
    console::text_P(PSTR("-lost"));
  }
  if (s.failsafe_reason != safety::Reason::kNone) {
    console::text_P(PSTR(" why="));
    console::text_P(safety::reason_name(s.failsafe_reason));
  } else if (s.state == safety::State::kDisarmed && s.last_reason != safety::Reason::kNone) {
    console::text_P(PSTR(" by="));
    console::text_P(safety::reason_name(s.last_reason));
  }
  if (s.watchdog_recoveries) {
    console::text_P(PSTR(" wdt-recoveries="));
    console::u32(s.watchdog_recoveries);
  }
  // Height (libs/altitude): h=<m> vz=<m/s> to 0.1 while the estimate is valid, h=invalid
  // otherwise (the learnt hover collective and finer figures are in the log's HGT record: every
  // number formatted here costs ~2,500 cycles in the iteration that prints it).
  if (s.height_valid) {
    console::text_P(PSTR(" h="));
    console::fixed((int32_t)(s.height_m * 10.0f), 1);
    console::text_P(PSTR(" vz="));
    console::fixed((int32_t)(s.climb_rate_m_s * 10.0f), 1);
  } else {
    console::text_P(PSTR(" h=invalid"));
  }
  if (s.alt_hold) console::text_P(PSTR(" alt-hold"));
  if (s.landed) console::text_P(PSTR(" landed"));
  console::newline();
}

void loop_line(sched::LoopStats& loop, const sched::Scheduler& scheduler) {
  const flight::Status s = flight::status();
  console::text_P(PSTR("loop avg="));
  console::u32(loop.average_cycles());
  console::text_P(PSTR(" max="));
  console::u32(loop.window_max_cycles());
  console::text_P(PSTR(" overruns="));
  console::u32(loop.overruns());
  console::text_P(PSTR(" missed="));
  console::u32(loop.missed_ticks());
  console::text_P(PSTR(" i2c-recoveries="));
  console::u32(s.imu_recoveries);
  console::text_P(PSTR(" failsafes="));
  console::u32(s.failsafes);
  console::newline();
  loop.reset_window();

  if (s.last_refusal) {
    console::text_P(PSTR("arming refused:"));
    for (uint32_t bit = 1; bit; bit <<= 1) {
      if (!(s.last_refusal & bit)) continue;
      console::text_P(PSTR(" "));
      console::text_P(safety::refusal_name(bit));
    }
    console::newline();
  }
  for (uint8_t i = 0; i < scheduler.count(); ++i) {  // count() <= kMaxTasks
    const sched::TaskStats& t = scheduler.stats(i);
    if (t.overruns == g_last_overruns[i]) continue;
    g_last_overruns[i] = t.overruns;
    console::text_P(PSTR("over budget: "));
    console::text_P(scheduler.task(i).name);
    console::text_P(PSTR(" max_us="));
    console::u32(t.max_us);
    console::text_P(PSTR(" budget_us="));
    console::u32(scheduler.task(i).budget_us);
    console::newline();
  }
}

void log_line() {
  const logger::FlightLog& log = log_task::log();
  console::text_P(PSTR("log="));
  console::text_P(logger::log_state_name(log.state()));
  console::text_P(PSTR(" rows="));
  console::u32(log.counters().records);
  console::text_P(PSTR(" dropped="));
  console::u32(log.counters().rows_dropped);
  console::text_P(PSTR(" blocks="));
  console::u32(log.counters().blocks_written);
  console::text_P(PSTR(" busy-max-ms="));
  console::u32(log.card_counters().max_busy_us / 1000);
  console::text_P(PSTR(" stack-unused="));
  console::u32(log_task::stack_unused_bytes());
  console::newline();
}

}  // namespace report
