// SPDX-License-Identifier: BSD-3-Clause
#include "scheduler.h"

#include <string.h>

#include "hal/progmem.h"

namespace sched {

void LoopStats::record(uint32_t busy_cycles, uint16_t ticks_seen) {
  last_ = busy_cycles;
  if (busy_cycles > max_) max_ = busy_cycles;
  if (busy_cycles > window_max_) window_max_ = busy_cycles;
  if (window_count_ == 0xFFFF) reset_window();
  window_sum_ += busy_cycles >> 4;
  ++window_count_;
  ++iterations_;
  if (period_cycles_ && busy_cycles > period_cycles_) ++overruns_;
  if (ticks_seen > 1) missed_ += (uint32_t)(ticks_seen - 1);
}

uint32_t LoopStats::average_cycles() const { return window_count_ ? (window_sum_ / window_count_) << 4 : 0; }

void LoopStats::reset_window() {
  window_sum_ = 0;
  window_count_ = 0;
  window_max_ = 0;
}

void LoopStats::reset() {
  uint32_t period = period_cycles_;
  *this = LoopStats(period);
}

Scheduler::Error Scheduler::init(const TaskSpec* tasks, TaskStats* stats, uint8_t count, uint16_t loop_hz) {
  count_ = 0;
  if (count > kMaxTasks) return Error::kTooManyTasks;
  if (loop_hz == 0) return Error::kRateZero;
  for (uint8_t i = 0; i < count; ++i) {
    TaskSpec spec;
    memcpy_P(&spec, &tasks[i], sizeof spec);
    uint16_t rate = spec.rate_hz;
    if (rate == 0) return Error::kRateZero;
    if (rate > loop_hz || loop_hz % rate != 0) return Error::kRateDoesNotDivide;
    divider_[i] = (uint16_t)(loop_hz / rate);
    // Stagger slow tasks by their table position so they do not all land on the same tick.
    countdown_[i] = (uint16_t)(i % divider_[i]);
    stats[i] = TaskStats();
  }
  tasks_ = tasks;
  stats_ = stats;
  count_ = count;
  tick_ = 0;
  return Error::kNone;
}

void Scheduler::run_tick(TickClock clock, uint16_t slow_deadline_us) {
  const uint32_t tick_start = clock();
  for (uint8_t i = 0; i < count_; ++i) {
    if (countdown_[i]) {
      --countdown_[i];
      continue;
    }
    TaskStats& s = stats_[i];
    if (slow_deadline_us != 0 && divider_[i] > 1 && waited_[i] + 1u < divider_[i]) {
      const uint32_t elapsed_us = (clock() - tick_start) >> 1;
      if (elapsed_us + s.max_us > slow_deadline_us) {
        ++waited_[i];  // still due: tried again on the next tick
        ++deferrals_;
        continue;
      }
    }
    countdown_[i] = (uint16_t)(divider_[i] - 1 - waited_[i]);
    waited_[i] = 0;
    // Two words out of program memory (a whole TaskSpec copy would cost ~40 cycles a task).
    void (*run)() = (void (*)())pgm_read_ptr(&tasks_[i].run);
    const uint16_t budget_us = pgm_read_word(&tasks_[i].budget_us);
    uint32_t t0 = clock();
    run();
    uint32_t us = (clock() - t0) >> 1;
    s.last_us = us > 0xFFFF ? 0xFFFF : (uint16_t)us;
    if (s.last_us > s.max_us) s.max_us = s.last_us;
    if (us > budget_us && s.overruns != 0xFFFF) ++s.overruns;
    ++s.runs;
  }
  ++tick_;
}

TaskSpec Scheduler::task(uint8_t i) const {
  TaskSpec spec;
  memcpy_P(&spec, &tasks_[i], sizeof spec);
  return spec;
}

uint16_t Scheduler::total_overruns() const {
  uint32_t n = 0;
  for (uint8_t i = 0; i < count_; ++i) n += stats_[i].overruns;
  return n > 0xFFFF ? 0xFFFF : (uint16_t)n;
}

bool LoopHealth::update(const LoopStats& stats) {
  const uint32_t trouble = stats.overruns() + stats.missed_ticks();
  if (trouble != trouble_seen_) {
    trouble_seen_ = trouble;
    countdown_ = healthy_after_;
  } else if (countdown_) {
    --countdown_;
  }
  return healthy();
}

}  // namespace sched
