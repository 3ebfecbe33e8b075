// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "scheduler.h"

namespace {

// A fake clock in 0.5 us ticks that each task advances by its own simulated cost.
uint32_t g_now = 0;
uint32_t fake_clock() { return g_now; }
std::vector<std::string> g_log;

void fast_task() {
  g_log.push_back("fast");
  g_now += 200;
}  // 100 us
void slow_task() {
  g_log.push_back("slow");
  g_now += 6000;
}  // 3000 us
void tenth_task() {
  g_log.push_back("tenth");
  g_now += 20;
}

class SchedulerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    g_now = 0;
    g_log.clear();
  }
};

TEST_F(SchedulerTest, RunsEachTaskAtItsRate) {
  const sched::TaskSpec tasks[] = {{fast_task, 100, 500, "fast"}, {tenth_task, 10, 100, "tenth"}};
  sched::TaskStats stats[2];
  sched::Scheduler s;
  ASSERT_EQ(s.init(tasks, stats, 2, 100), sched::Scheduler::Error::kNone);
  for (int i = 0; i < 100; ++i) s.run_tick(fake_clock);
  EXPECT_EQ(s.stats(0).runs, 100u);
  EXPECT_EQ(s.stats(1).runs, 10u);
  EXPECT_EQ(s.tick(), 100u);
}

TEST_F(SchedulerTest, SlowTasksAreStaggeredByTablePosition) {
  const sched::TaskSpec tasks[] = {{tenth_task, 10, 100, "a"}, {tenth_task, 10, 100, "b"}};
  sched::TaskStats stats[2];
  sched::Scheduler s;
  ASSERT_EQ(s.init(tasks, stats, 2, 100), sched::Scheduler::Error::kNone);
  s.run_tick(fake_clock);
  EXPECT_EQ(g_log.size(), 1u);  // only the first runs on tick 0, the second on tick 1
  s.run_tick(fake_clock);
  EXPECT_EQ(g_log.size(), 2u);
}

TEST_F(SchedulerTest, MeasuresTimeAndCountsBudgetOverruns) {
  const sched::TaskSpec tasks[] = {{fast_task, 100, 500, "fast"}, {slow_task, 50, 2000, "slow"}};
  sched::TaskStats stats[2];
  sched::Scheduler s;
  ASSERT_EQ(s.init(tasks, stats, 2, 100), sched::Scheduler::Error::kNone);
  for (int i = 0; i < 10; ++i) s.run_tick(fake_clock);
  EXPECT_EQ(s.stats(0).last_us, 100);
  EXPECT_EQ(s.stats(0).overruns, 0);
  EXPECT_EQ(s.stats(1).last_us, 3000);
  EXPECT_EQ(s.stats(1).max_us, 3000);
  EXPECT_EQ(s.stats(1).overruns, 5);
  EXPECT_EQ(s.total_overruns(), 5);
}

TEST_F(SchedulerTest, RejectsRatesThatDoNotDivideTheLoop) {
  const sched::TaskSpec bad[] = {{fast_task, 30, 100, "x"}};
  const sched::TaskSpec zero[] = {{fast_task, 0, 100, "x"}};
  const sched::TaskSpec faster[] = {{fast_task, 200, 100, "x"}};
  sched::TaskStats stats[1];
  sched::Scheduler s;
  EXPECT_EQ(s.init(bad, stats, 1, 100), sched::Scheduler::Error::kRateDoesNotDivide);
  EXPECT_EQ(s.init(zero, stats, 1, 100), sched::Scheduler::Error::kRateZero);
  EXPECT_EQ(s.init(faster, stats, 1, 100), sched::Scheduler::Error::kRateDoesNotDivide);
  s.run_tick(fake_clock);  // a failed init runs nothing
  EXPECT_TRUE(g_log.empty());
}

TEST(LoopStats, LastMaxAverageAndOverruns) {
  sched::LoopStats st(160000);
  st.record(10000, 1);
  st.record(30000, 1);
  st.record(200000, 3);  // over the period, and two ticks missed
  EXPECT_EQ(st.last_cycles(), 200000u);
  EXPECT_EQ(st.max_cycles(), 200000u);
  EXPECT_NEAR((double)st.average_cycles(), 80000.0, 16.0);  // kept in 16-cycle units
  EXPECT_EQ(st.overruns(), 1u);
  EXPECT_EQ(st.missed_ticks(), 2u);
  st.reset_window();
  st.record(20000, 1);
  EXPECT_EQ(st.average_cycles(), 20000u);
  EXPECT_EQ(st.window_max_cycles(), 20000u);
  EXPECT_EQ(st.max_cycles(), 200000u);  // the all-time maximum survives the window
  EXPECT_EQ(st.iterations(), 4u);
}

TEST(LoopStats, LongWindowsDoNotOverflow) {
  sched::LoopStats st(160000);
  for (int i = 0; i < 70000; ++i) st.record(150000, 1);  // 11.7 minutes at 100 Hz
  EXPECT_NEAR((double)st.average_cycles(), 150000.0, 16.0);
  EXPECT_EQ(st.overruns(), 0u);
}

}  // namespace

namespace {

TEST(LoopHealth, HealthyOnlyAfterASecondWithoutOverrunOrMissedTick) {
  sched::LoopStats st(160000);
  sched::LoopHealth health(100);  // 100 iterations: a second at 100 Hz
  st.record(10000, 1);
  EXPECT_TRUE(health.update(st));  // nothing happened yet: healthy from the start
  st.record(200000, 1);            // an overrun
  EXPECT_FALSE(health.update(st));
  for (int i = 0; i < 99; ++i) {
    st.record(10000, 1);
    ASSERT_FALSE(health.update(st)) << i;
  }
  st.record(10000, 1);
  EXPECT_TRUE(health.update(st));  // the 100th clean iteration
  st.record(10000, 2);             // a missed tick restarts the second
  EXPECT_FALSE(health.update(st));
  for (int i = 0; i < 50; ++i) {
    st.record(10000, 1);
    health.update(st);
  }
  st.record(200000, 1);  // trouble again half-way: the full second again
  health.update(st);
  for (int i = 0; i < 99; ++i) {
    st.record(10000, 1);
    ASSERT_FALSE(health.update(st)) << i;
  }
  st.record(10000, 1);
  EXPECT_TRUE(health.update(st));
  health.reset();
  st.reset();
  st.record(10000, 1);
  EXPECT_TRUE(health.update(st));
}

}  // namespace

namespace {
// A 100 Hz task whose cost the test sets per tick, and a 10 Hz report of 2 ms.
uint32_t g_heavy_cost_ticks = 0;
void heavy_task() {
  g_log.push_back("heavy");
  g_now += g_heavy_cost_ticks;
}
void report_task() {
  g_log.push_back("report");
  g_now += 4000;  // 2,000 us
}
}  // namespace

TEST_F(SchedulerTest, ASlowTaskWaitsForATickWithRoomAndKeepsItsRate) {
  const sched::TaskSpec tasks[] = {{heavy_task, 100, 9000, "heavy"}, {report_task, 10, 4000, "report"}};
  sched::TaskStats stats[2];
  sched::Scheduler s;
  ASSERT_EQ(s.init(tasks, stats, 2, 100), sched::Scheduler::Error::kNone);
  const uint16_t deadline_us = 8500;
  uint32_t late_ends = 0;
  for (int tick = 0; tick < 1000; ++tick) {
    // Every 7th tick the 100 Hz work takes 7 ms: a 2 ms report after it would end at 9 ms.
    g_heavy_cost_ticks = (tick % 7 == 0) ? 14000 : 8000;
    const uint32_t start = g_now;
    s.run_tick(fake_clock, deadline_us);
    if ((g_now - start) / 2 > deadline_us) ++late_ends;
    g_now = start + 20000;  // the next 10 ms tick
  }
  EXPECT_EQ(late_ends, 0u);          // (the report measured once, at its first run)
  EXPECT_GT(s.deferrals(), 0u);      // some reports did wait
  EXPECT_EQ(s.stats(1).runs, 100u);  // and the report still ran at 10 Hz
  EXPECT_EQ(s.stats(0).runs, 1000u);
}

TEST_F(SchedulerTest, ASlowTaskIsNeverStarvedEvenWhenNoTickHasRoom) {
  const sched::TaskSpec tasks[] = {{heavy_task, 100, 9000, "heavy"}, {report_task, 10, 4000, "report"}};
  sched::TaskStats stats[2];
  sched::Scheduler s;
  ASSERT_EQ(s.init(tasks, stats, 2, 100), sched::Scheduler::Error::kNone);
  g_heavy_cost_ticks = 14000;  // 7 ms every tick: the report never fits in 8.5 ms
  for (int tick = 0; tick < 100; ++tick) {
    const uint32_t start = g_now;
    s.run_tick(fake_clock, 8500);
    g_now = start + 20000;
  }
  // It waits at most 9 ticks, then runs anyway: once per 10 ticks, as its rate says.
  EXPECT_GE(s.stats(1).runs, 9u);
  EXPECT_LE(s.stats(1).runs, 10u);
}

TEST_F(SchedulerTest, WithoutADeadlineNothingWaits) {
  const sched::TaskSpec tasks[] = {{heavy_task, 100, 9000, "heavy"}, {report_task, 10, 4000, "report"}};
  sched::TaskStats stats[2];
  sched::Scheduler s;
  ASSERT_EQ(s.init(tasks, stats, 2, 100), sched::Scheduler::Error::kNone);
  g_heavy_cost_ticks = 18000;
  for (int tick = 0; tick < 100; ++tick) s.run_tick(fake_clock);
  EXPECT_EQ(s.deferrals(), 0u);
  EXPECT_EQ(s.stats(1).runs, 10u);
}
