// SPDX-License-Identifier: BSD-3-Clause
// scheduler.h - the firmware's task table and its timing statistics (ArduPilot AP_Scheduler in
// miniature): each task has a rate that divides the loop rate and a time budget; the scheduler
// runs what is due on every loop tick, measures each run, and counts overruns.
//
// Pure: the clock comes in as a function pointer, so tests drive it with a fake.
#pragma once

#include <stdint.h>

namespace sched {

// Reads a free-running clock in 0.5 us ticks (hal::clock::now_ticks on the target).
typedef uint32_t (*TickClock)();

struct TaskSpec {
  void (*run)();
  uint16_t rate_hz;    // must divide the loop rate
  uint16_t budget_us;  // a run longer than this counts as an overrun
  const char* name;    // program memory on the AVR (PSTR)
};

struct TaskStats {
  uint32_t runs;
  uint16_t last_us;
  uint16_t max_us;
  uint16_t overruns;  // runs over budget (saturates)
};

// Per-iteration figures for the whole loop body (all tasks of one tick, plus the wiring code).
class LoopStats {
 public:
  explicit LoopStats(uint32_t period_cycles = 0) : period_cycles_(period_cycles) {}
  void set_period_cycles(uint32_t period_cycles) { period_cycles_ = period_cycles; }

  // busy_cycles: CPU cycles from the tick to the end of the iteration. ticks_seen: what
  // hal::clock::wait_tick() returned (1 normally; n > 1 means n - 1 ticks were missed).
  void record(uint32_t busy_cycles, uint16_t ticks_seen);

  uint32_t last_cycles() const { return last_; }
  uint32_t max_cycles() const { return max_; }  // since reset()
  uint32_t window_max_cycles() const { return window_max_; }
  uint32_t average_cycles() const;  // over the current window
  uint32_t iterations() const { return iterations_; }
  uint32_t overruns() const { return overruns_; }  // iterations longer than a period
  uint32_t missed_ticks() const { return missed_; }
  // Starts a new averaging window (the report task calls it after printing).
  void reset_window();
  void reset();

 private:
  uint32_t period_cycles_;
  uint32_t last_ = 0, max_ = 0, window_max_ = 0;
  uint32_t window_sum_ = 0;  // cycles / 16, so 100 Hz loops can run for hours between resets
  uint16_t window_count_ = 0;
  uint32_t iterations_ = 0, overruns_ = 0, missed_ = 0;
};

// Loop health, the safety supervisor's kLoopHealthy: healthy once `healthy_after` iterations (a
// second at the loop rate) have passed without a new overrun or missed tick. Starts healthy.
class LoopHealth {
 public:
  explicit LoopHealth(uint16_t healthy_after_iterations) : healthy_after_(healthy_after_iterations) {}
  // After every LoopStats::record(): returns healthy().
  bool update(const LoopStats& stats);
  bool healthy() const { return countdown_ == 0; }
  void reset() {
    trouble_seen_ = 0;
    countdown_ = 0;
  }

 private:
  uint16_t healthy_after_;
  uint32_t trouble_seen_ = 0;  // overruns + missed ticks at the last update
  uint16_t countdown_ = 0;
};

class Scheduler {
 public:
  enum class Error : uint8_t { kNone, kRateZero, kRateDoesNotDivide, kTooManyTasks };
  static constexpr uint8_t kMaxTasks = 16;

  // tasks and stats are owned by the caller and must outlive the scheduler. `tasks` is in
  // program memory on the AVR (PROGMEM: 8 bytes of SRAM a task otherwise), read with memcpy_P.
  Error init(const TaskSpec* tasks, TaskStats* stats, uint8_t count, uint16_t loop_hz);
  // Runs every task due at this tick, in table order, timing each with `clock`. With
  // slow_deadline_us > 0, a slow task (rate below the loop rate) whose worst measured run would
  // end more than slow_deadline_us after the tick began waits for the next tick instead (as
  // ArduPilot's scheduler runs a task only in the time left of a tick): a report line or the
  // navigator never lands on a tick the 100 Hz tasks have already filled. It waits at most
  // (loop rate / its rate - 1) ticks in a row, and its next run comes that much sooner, so it
  // keeps its rate and is never starved.
  void run_tick(TickClock clock, uint16_t slow_deadline_us = 0);
  uint32_t deferrals() const { return deferrals_; }

  uint32_t tick() const { return tick_; }
  uint8_t count() const { return count_; }
  TaskSpec task(uint8_t i) const;  // a copy out of program memory
  const TaskStats& stats(uint8_t i) const { return stats_[i]; }
  uint16_t total_overruns() const;

 private:
  const TaskSpec* tasks_ = nullptr;
  TaskStats* stats_ = nullptr;
  uint8_t count_ = 0;
  uint16_t divider_[kMaxTasks] = {};
  uint16_t countdown_[kMaxTasks] = {};
  uint16_t waited_[kMaxTasks] = {};  // ticks a due slow task has waited for room
  uint32_t tick_ = 0;
  uint32_t deferrals_ = 0;
};

}  // namespace sched
