// SPDX-License-Identifier: BSD-3-Clause
// The script events carry the programme item (kind, axis, index), so a reader can name each
// segment of a flight without the ROW columns.
#include <gtest/gtest.h>

#include <cmath>

#include "events.h"

namespace {
namespace fmt = logger::format;

logger::EventInputs flying() {
  logger::EventInputs in = {};
  in.armed = true;
  in.rc_link = true;
  in.sensors_healthy = 0x0F;
  return in;
}

TEST(Events, ScriptStartAndStopNameTheItem) {
  logger::EventTracker tracker;
  fmt::Event out[logger::EventTracker::kMaxEventsPerUpdate];
  logger::EventInputs in = flying();
  ASSERT_EQ(tracker.update(in, 0, out), 0);
  in.script_active = true;
  in.script_kind = 2;  // doublet
  in.script_axis = 1;  // pitch
  in.script_item = 4;
  ASSERT_EQ(tracker.update(in, 10, out), 1);
  EXPECT_EQ(out[0].event, fmt::kEventScriptStart);
  EXPECT_EQ(out[0].a, 2);
  EXPECT_EQ(out[0].b, 1u | 4u << 8);
  EXPECT_EQ(tracker.update(in, 20, out), 0);
  // Once stopped the row says kind 0; the stop still names the item that ran.
  in.script_active = false;
  in.script_kind = 0;
  in.script_axis = 0;
  ASSERT_EQ(tracker.update(in, 30, out), 1);
  EXPECT_EQ(out[0].event, fmt::kEventScriptStop);
  EXPECT_EQ(out[0].a, 2);
  EXPECT_EQ(out[0].b, 1u | 4u << 8);
}

}  // namespace

namespace {
// rc5_us is stored in a byte of 8 us: the switch positions stay apart, out-of-range saturates.
TEST(LogFormat, ByteColumnsRoundAndSaturate) {
  const float per = logger::format::row_per_unit::rc5_us;
  EXPECT_EQ(logger::format::to_u8(1024.0f, per), 128);
  EXPECT_EQ(logger::format::to_u8(2000.0f, per), 250);
  EXPECT_EQ(logger::format::to_u8(1403.0f, per), 175);  // 1400 us, to the nearest 8
  EXPECT_EQ(logger::format::to_u8(2100.0f, per), 255);  // saturated, not wrapped
  EXPECT_EQ(logger::format::to_u8(-5.0f, per), 0);
  EXPECT_EQ(logger::format::to_u8(NAN, per), 0);
}
}  // namespace
