// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include "clock_compose.h"
#include "fake_hal.h"
#include "hal/clock.h"

namespace {

class ClockTest : public ::testing::Test {
 protected:
  void SetUp() override {
    hal::fake::reset();
    hal::clock::init();
  }
};

TEST(ClockCompose, OverflowPendingBeforeCounterReadIsCounted) {
  // TCNT read just after wrapping (small), TOV set, ISR not run yet: one more overflow.
  EXPECT_EQ(hal::detail::compose_ticks(5, 0x0003, true), (6u << 16) | 3u);
}

TEST(ClockCompose, OverflowBetweenReadsIsNotCounted) {
  // TCNT read just before wrapping (large), overflow happened before the TOV read.
  EXPECT_EQ(hal::detail::compose_ticks(5, 0xFFFE, true), (5u << 16) | 0xFFFEu);
}

TEST(ClockCompose, MicrosecondsUseTheThirtyThirdTickBit) {
  // 2^32 ticks = 2^31 us; us must keep counting past it, not wrap with the ticks.
  uint32_t ovf = 1u << 16;  // 2^32 ticks so far
  EXPECT_EQ(hal::detail::compose_us(ovf, 0, false), 1u << 31);
  EXPECT_EQ(hal::detail::compose_us(ovf * 2 - 1, 0xFFFF, false), 0xFFFFFFFFu);
  EXPECT_EQ(hal::detail::compose_us(ovf * 2, 0, false), 0u);
}

TEST_F(ClockTest, CountsHalfMicroseconds) {
  hal::fake::clock_advance_us(1000);
  EXPECT_EQ(hal::clock::now_ticks(), 2000u);
  EXPECT_EQ(hal::clock::now_us(), 1000u);
}

TEST_F(ClockTest, HeldOverflowIsComposedCorrectly) {
  hal::fake::clock_set_ticks(0xFFFF0);
  hal::fake::clock_hold_overflow_isr(true);
  hal::fake::clock_advance_ticks(0x20);  // crosses 0x100000 with the ISR held back
  EXPECT_EQ(hal::clock::now_ticks(), 0x100010u);
  hal::fake::clock_hold_overflow_isr(false);
  EXPECT_EQ(hal::clock::now_ticks(), 0x100010u);
}

TEST_F(ClockTest, TicksWrapAtTwoToTheThirtyTwo) {
  hal::fake::clock_set_ticks(0xFFFFFFF0ull);
  uint32_t before = hal::clock::now_ticks();
  hal::fake::clock_advance_ticks(0x20);
  uint32_t after = hal::clock::now_ticks();
  EXPECT_LT(after, before);                        // the raw value wrapped
  EXPECT_EQ(hal::time_diff(after, before), 0x20);  // the difference did not
  EXPECT_TRUE(hal::time_reached(after, before + 0x10));
  EXPECT_FALSE(hal::time_reached(before, after));
}

TEST_F(ClockTest, MicrosecondsWrapAtTwoToTheThirtyTwo) {
  hal::fake::clock_set_ticks(2ull * 0xFFFFFFF0ull);  // 16 us before the us wrap
  uint32_t before = hal::clock::now_us();
  EXPECT_EQ(before, 0xFFFFFFF0u);
  hal::fake::clock_advance_us(32);
  uint32_t after = hal::clock::now_us();
  EXPECT_EQ(after, 16u);
  EXPECT_EQ(hal::time_diff(after, before), 32);
}

TEST_F(ClockTest, TickFiresAtThePeriodAndCountsMissedTicks) {
  ASSERT_TRUE(hal::clock::start_tick(20000));  // 100 Hz
  EXPECT_EQ(hal::clock::take_ticks(), 0u);
  EXPECT_EQ(hal::clock::wait_tick(), 1u);  // sleeps to the first tick
  EXPECT_EQ(hal::clock::now_ticks(), 20000u);
  hal::fake::clock_advance_us(25000);  // an iteration that ran 2.5 periods
  EXPECT_EQ(hal::clock::wait_tick(), 2u);
  EXPECT_EQ(hal::clock::wait_tick(), 1u);
  EXPECT_EQ(hal::clock::now_ticks(), 80000u);
}

TEST_F(ClockTest, TickRejectsTooShortPeriods) {
  EXPECT_FALSE(hal::clock::start_tick(50));
  EXPECT_EQ(hal::clock::take_ticks(), 0u);
}

TEST_F(ClockTest, DelayAdvancesSimulatedTime) {
  hal::clock::delay_us(123);
  EXPECT_EQ(hal::clock::now_us(), 123u);
}

}  // namespace
