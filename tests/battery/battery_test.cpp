// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include "battery.h"

namespace {
using battery::Level;
using battery::Monitor;

constexpr float kDt = 0.1f;  // the 10 Hz battery task

// Counts the ADC would read for a pack voltage with the default divider (4.03) and 5 V AVcc.
uint16_t counts(float pack_v) { return (uint16_t)(pack_v / 4.03f / 5.0f * 1024.0f + 0.5f); }

void feed(Monitor& m, float pack_v, float seconds) {
  for (int i = 0; i < (int)(seconds / kDt + 0.5f); ++i) m.update(counts(pack_v), kDt);
}

TEST(Battery, ConvertsCountsThroughTheDivider) {
  Monitor m;
  // 4S full, 16.8 V, is 4.17 V at the pin: 854 counts of 1024 at 5 V.
  EXPECT_EQ(counts(16.8f), 854);
  EXPECT_NEAR(m.counts_to_pack_v(854), 16.8f, 0.02f);
  EXPECT_NEAR(m.counts_to_pack_v(1023), 20.13f, 0.02f);  // the most the divider can show
}

TEST(Battery, UnknownUntilMeasuredThenTheFirstSampleSetsTheFilter) {
  Monitor m;
  EXPECT_EQ(m.level(), Level::kUnknown);
  EXPECT_FALSE(m.ok_to_arm());
  m.update(counts(16.0f), kDt);
  EXPECT_NEAR(m.pack_v(), 16.0f, 0.03f);
  EXPECT_NEAR(m.cell_v(), 4.0f, 0.01f);
  EXPECT_EQ(m.level(), Level::kOk);
  EXPECT_TRUE(m.ok_to_arm());
}

TEST(Battery, FiltersASpike) {
  Monitor m;
  feed(m, 16.0f, 1.0f);
  m.update(counts(12.0f), kDt);  // one bad conversion
  EXPECT_GT(m.pack_v(), 15.0f);
  feed(m, 14.0f, 3.0f);  // a real change gets through within a few time constants
  EXPECT_NEAR(m.pack_v(), 14.0f, 0.05f);
}

TEST(Battery, WarnsBelowThreePointFiveVoltsPerCell) {
  Monitor m;
  feed(m, 14.1f, 3.0f);  // 3.525 V/cell
  EXPECT_EQ(m.level(), Level::kOk);
  feed(m, 13.9f, 3.0f);  // 3.475 V/cell
  EXPECT_EQ(m.level(), Level::kLow);
  EXPECT_FALSE(m.ok_to_arm());
}

TEST(Battery, CriticalOnlyWhenSustainedAndThenLatched) {
  Monitor m;
  feed(m, 15.0f, 1.0f);
  feed(m, 13.0f, 9.0f);  // 3.25 V/cell, 9 s (plus the filter's lag): not yet
  EXPECT_EQ(m.level(), Level::kLow);
  feed(m, 15.0f, 2.0f);  // recovers: the timer starts over
  feed(m, 13.0f, 9.0f);
  EXPECT_FALSE(m.critical());
  feed(m, 13.0f, 3.0f);  // past 10 s below 3.3 V/cell (the filter crosses it ~1.2 s in)
  EXPECT_TRUE(m.critical());
  EXPECT_EQ(m.level(), Level::kCritical);
  feed(m, 15.5f, 5.0f);  // less load, higher voltage: still critical
  EXPECT_EQ(m.level(), Level::kCritical);
}

TEST(Battery, CellCountAndDividerAreConfigurable) {
  battery::Config c;
  c.cells = 3;
  c.divider_ratio = 3.0f;
  Monitor m(c);
  m.update(820, kDt);  // 4.0 V at the pin -> 12.0 V -> 4.0 V/cell
  EXPECT_NEAR(m.pack_v(), 12.01f, 0.02f);
  EXPECT_EQ(m.level(), Level::kOk);
  EXPECT_STREQ(battery::level_name(Level::kCritical), "critical");
}

}  // namespace
