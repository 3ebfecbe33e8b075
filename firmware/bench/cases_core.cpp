// SPDX-License-Identifier: BSD-3-Clause
// cases_core.cpp - the foundation's libraries: text formatting, clock, rings, scheduler, chirp,
// receiver, safety.
#include "battery.h"
#include "bench.h"
#include "chirp.h"
#include "hal/clock.h"
#include "hal/progmem.h"
#include "hal/pulse_capture.h"
#include "hal/ring_buffer.h"
#include "receiver.h"
#include "safety.h"
#include "scheduler.h"
#include "textfmt.h"

namespace {
volatile int16_t g_values[30];
volatile float g_dt = 0.01f;
volatile uint8_t g_byte = 0x42;
uint8_t g_ring_storage[64];
hal::ByteRing g_ring(g_ring_storage, sizeof g_ring_storage);

void nop_task() {}
const char kNop[] PROGMEM = "nop";
const sched::TaskSpec kTasks[] = {{nop_task, 100, 50, kNop}, {nop_task, 10, 50, kNop}};
sched::TaskStats g_task_stats[2];
}  // namespace

void bench_core_cases() {
  for (uint8_t i = 0; i < 30; ++i) g_values[i] = (int16_t)((int32_t)i * 1237 - 17000);  // int is 16 bits here

  // The logger's worst case: 30 int16 fields to a CSV row (compare ../shared/notes/avr-costs.md).
  BENCH_CASE("textfmt.csv_row_30_int16", 10, {
    char row[30 * 7];
    uint8_t n = 0;
    for (uint8_t k = 0; k < 30; ++k) {
      n = (uint8_t)(n + textfmt::format_i32(row + n, g_values[k]));
      row[n++] = ',';
    }
    bench::keep(row);
  });
  BENCH_CASE("textfmt.format_fixed_3dp", 100, {
    char b[16];
    bench::keep(textfmt::format_fixed(b, g_values[bench_i % 30] * 7, 3));
  });

  BENCH_CASE("hal.clock_now_ticks", 100, { bench::keep(hal::clock::now_ticks()); });
  BENCH_CASE("hal.byte_ring_push_pop", 100, {
    uint8_t b;
    g_ring.push(g_byte);
    g_ring.pop(b);
    bench::keep(b);
  });

  sched::Scheduler scheduler;
  scheduler.init(kTasks, g_task_stats, 2, 100);
  BENCH_CASE("scheduler.run_tick_2_tasks", 100, { scheduler.run_tick(hal::clock::now_ticks); });
  sched::LoopStats stats(160000);
  BENCH_CASE("scheduler.loop_stats_record", 100, { stats.record(12345, 1); });

  chirp::SweepConfig sweep_config;
  sweep_config.trim_hold_s = 0;
  chirp::Sweep sweep(sweep_config);
  sweep.start();
  BENCH_CASE("chirp.sweep_update", 100, { bench::keep(sweep.update(g_dt)); });
  chirp::Doublet doublet;
  doublet.start();
  BENCH_CASE("chirp.doublet_update", 100, { bench::keep(doublet.update(g_dt)); });

  hal::pulse_capture::Snapshot snap = {};
  for (uint8_t ch = 0; ch < 6; ++ch) snap.width_ticks[ch] = (uint16_t)(3000 + ch * 100);
  receiver::Receiver rx;
  uint32_t now = 100000;
  BENCH_CASE("receiver.update_6_new_pulses", 100, {
    for (uint8_t ch = 0; ch < 6; ++ch) {
      ++snap.pulse_count[ch];
      snap.fall_ticks[ch] = now;
    }
    now += 20000;
    rx.update(snap, now);
  });
  safety::Supervisor supervisor;
  BENCH_CASE("safety.supervisor_update", 100, { bench::keep(supervisor.update(safety::kArmingConditions, 0.5f, 10)); });
  // Armed and flying: the table walks past the kill, tumble, landing and failsafe rows.
  supervisor.update(safety::kArmingConditions | safety::kArmRequest, 0.0f, 10);
  BENCH_CASE("safety.supervisor_update_armed", 100,
             { bench::keep(supervisor.update(safety::kArmingConditions & ~safety::kThrottleLow, 0.5f, 10)); });
  // The per-iteration inputs: conditions from values (one tilt: two cosf).
  safety::Observations obs = {true, true,  false, false, 0.5f, true,  0.1f, -0.05f, 0x0F,
                              true, 10000, true,  true,  true, false, true, true,   false};
  const safety::Limits limits = safety::make_limits(0.05f, 0.436f, 1.047f, 4000);
  BENCH_CASE("safety.conditions", 100, {
    obs.roll_rad = g_dt * 10.0f;
    bench::keep(safety::conditions(obs, limits));
  });
  receiver::KillSwitch kill;
  BENCH_CASE("receiver.kill_switch_update", 100, { bench::keep(kill.update(1900, true, true, true).kill); });
  // The reset record: sealed (CRC-16 over 24 bytes) and copied to retained RAM every iteration.
  safety::ResetRecord record = {};
  BENCH_CASE("safety.reset_record_seal", 100, {
    ++record.sequence;
    safety::seal(record);
    bench::keep(record.crc);
  });
  battery::Monitor monitor;
  BENCH_CASE("battery.monitor_update", 100, { monitor.update((uint16_t)(800 + (g_byte & 3)), 0.1f); });
}
