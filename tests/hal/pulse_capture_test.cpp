// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include "edge_ring.h"
#include "fake_hal.h"
#include "hal/clock.h"
#include "hal/pulse_capture.h"
#include "pulse_decoder.h"

namespace {

class PulseCaptureTest : public ::testing::Test {
 protected:
  void SetUp() override {
    hal::fake::reset();
    hal::clock::init();
    hal::pulse_capture::init();
    hal::fake::pulse_capture_set_levels(0x00);  // receiver connected: lines idle low
  }
  hal::pulse_capture::Snapshot snap() {
    hal::pulse_capture::Snapshot s;
    hal::pulse_capture::read(s);
    return s;
  }
};

TEST_F(PulseCaptureTest, MeasuresHighTimeInHalfMicroseconds) {
  hal::fake::clock_advance_us(100);
  hal::fake::pulse_capture_set_levels(0x01);
  hal::fake::clock_advance_ticks(3001);  // 1500.5 us
  hal::fake::pulse_capture_set_levels(0x00);
  auto s = snap();
  EXPECT_EQ(s.width_ticks[0], 3001);
  EXPECT_EQ(s.pulse_count[0], 1);
  EXPECT_EQ(s.fall_ticks[0], hal::clock::now_ticks());
  EXPECT_EQ(s.pulse_count[1], 0);
}

TEST_F(PulseCaptureTest, SimultaneousEdgesOnSeveralChannels) {
  // Some receivers raise all channels at once and drop them one by one.
  hal::fake::pulse_capture_set_levels(0x3F);
  const uint16_t widths_us[6] = {1100, 1200, 1300, 1400, 1500, 1600};
  uint8_t levels = 0x3F;
  uint32_t t = 0;
  for (int ch = 0; ch < 6; ++ch) {
    hal::fake::clock_advance_us(widths_us[ch] - t);
    t = widths_us[ch];
    levels &= (uint8_t) ~(1u << ch);
    hal::fake::pulse_capture_set_levels(levels);
  }
  auto s = snap();
  for (int ch = 0; ch < 6; ++ch) EXPECT_EQ(s.width_ticks[ch], widths_us[ch] * 2) << "channel " << ch;
  EXPECT_EQ(s.pin_levels, 0);
}

TEST_F(PulseCaptureTest, PulseAcrossTheClockWrapIsMeasuredCorrectly) {
  hal::fake::clock_set_ticks(0xFFFFFF00ull);
  hal::fake::pulse_capture_set_levels(0x04);
  hal::fake::clock_advance_ticks(3000);  // crosses 2^32 ticks
  hal::fake::pulse_capture_set_levels(0x00);
  EXPECT_EQ(snap().width_ticks[2], 3000);
}

TEST_F(PulseCaptureTest, VeryLongHighTimeSaturates) {
  hal::fake::pulse_capture_set_levels(0x02);
  hal::fake::clock_advance_us(100000);
  hal::fake::pulse_capture_set_levels(0x00);
  EXPECT_EQ(snap().width_ticks[1], 0xFFFF);
}

TEST_F(PulseCaptureTest, CountWrapsSoReadersCompareForChange) {
  for (int i = 0; i < 300; ++i) {
    hal::fake::pulse_capture_set_levels(0x01);
    hal::fake::clock_advance_us(1500);
    hal::fake::pulse_capture_set_levels(0x00);
    hal::fake::clock_advance_us(18500);
    if (i % 4 == 3) snap();  // the loop reads at least every 80 ms
  }
  EXPECT_EQ(snap().pulse_count[0], (uint8_t)300);
}

TEST_F(PulseCaptureTest, EdgesAreTimedWhenTheyHappenNotWhenTheyAreRead) {
  hal::fake::pulse_capture_set_levels(0x08);
  hal::fake::clock_advance_ticks(2400);
  hal::fake::pulse_capture_set_levels(0x00);
  const uint32_t fall = hal::clock::now_ticks();
  hal::fake::clock_advance_us(5000000);  // read 5 s later: 152 Timer5 overflows
  auto s = snap();
  EXPECT_EQ(s.width_ticks[3], 2400);
  EXPECT_EQ(s.fall_ticks[3], fall);
}

TEST_F(PulseCaptureTest, AFullRingLosesEdgesButNeverMakesAWrongPulse) {
  // No read for 40 frames (a blocking start-up): the ring keeps the first edges, drops the rest
  // until it is read, then the decoder starts again from the pins as they are.
  for (int i = 0; i < 40; ++i) {
    hal::fake::pulse_capture_set_levels(0x01);
    hal::fake::clock_advance_us(1000 + 10 * i);
    hal::fake::pulse_capture_set_levels(0x00);
    hal::fake::clock_advance_us(19000);
  }
  hal::fake::pulse_capture_set_levels(0x01);  // the ring is full: this rise is lost
  auto s = snap();
  const uint8_t kept = (hal::detail::EdgeRing::kSlots - 1) / 2;  // whole pulses the ring held
  EXPECT_EQ(s.pulse_count[0], kept);
  EXPECT_EQ(s.width_ticks[0], 2 * (1000 + 10 * (kept - 1)));
  hal::fake::clock_advance_us(1700);
  hal::fake::pulse_capture_set_levels(0x00);  // its fall: no rise seen since the loss
  EXPECT_EQ(snap().pulse_count[0], kept);
  hal::fake::clock_advance_us(18300);
  hal::fake::pulse_capture_set_levels(0x01);
  hal::fake::clock_advance_us(1234);
  hal::fake::pulse_capture_set_levels(0x00);
  s = snap();
  EXPECT_EQ(s.pulse_count[0], kept + 1);
  EXPECT_EQ(s.width_ticks[0], 2 * 1234);
}

TEST(EdgeRing, TimeComesFromTheOverflowCountAtTheEdge) {
  // An edge stored with overflow count 0x1FFFF (low half 0xFFFF), read after 3 more overflows.
  hal::detail::Edge e = {0x1234, 0xFFFF, 0x01};
  EXPECT_EQ(hal::detail::edge_ticks(e, 0x20002u), (0x1FFFFu << 16) | 0x1234u);
  // TOV pending with a small count: the overflow had happened, its ISR had not run yet.
  e = {0x0003, 0x0005, (uint8_t)(0x01 | hal::detail::EdgeRing::kTovPending)};
  EXPECT_EQ(hal::detail::edge_ticks(e, 6), (6u << 16) | 3u);
  // TOV pending with a count near the top: it overflowed after TCNT was read.
  e = {0xFFFE, 0x0005, (uint8_t)(0x01 | hal::detail::EdgeRing::kTovPending)};
  EXPECT_EQ(hal::detail::edge_ticks(e, 6), (5u << 16) | 0xFFFEu);
}

TEST(EdgeRing, KeepsAnUnbrokenRunAndReportsTheLossAfterIt) {
  hal::detail::EdgeRing r;
  for (uint16_t i = 0; i < 20; ++i) r.push(i, 0, 0);
  hal::detail::Edge e;
  bool lost = true;
  ASSERT_TRUE(r.pop(e, lost));
  EXPECT_FALSE(lost);
  r.push(100, 0, 0);  // still refused: the loss is not reported yet
  uint16_t n = 1;
  while (r.pop(e, lost)) EXPECT_EQ(e.tcnt, n++);
  EXPECT_EQ(n, hal::detail::EdgeRing::kSlots - 1);
  EXPECT_TRUE(lost);
  r.push(200, 0, 0);  // stored again after the reader saw the loss
  ASSERT_TRUE(r.pop(e, lost));
  EXPECT_EQ(e.tcnt, 200);
  EXPECT_FALSE(r.pop(e, lost));
  EXPECT_FALSE(lost);
}

TEST(PulseDecoder, PinsOutsideTheSixChannelsAreIgnored) {
  hal::detail::PulseDecoder d;
  d.reset(0);
  d.on_edge(0xC0, 10);
  d.on_edge(0x00, 20);
  for (int ch = 0; ch < 6; ++ch) EXPECT_EQ(d.snapshot().pulse_count[ch], 0);
}

}  // namespace

namespace {
TEST(PulseDecoder, FallWithoutASeenRiseIsNotAPulse) {
  hal::detail::PulseDecoder d;
  d.reset(0x3F);  // lines high when capture starts (mid-pulse, or pull-ups)
  d.on_edge(0x00, 5000);
  for (int ch = 0; ch < 6; ++ch) EXPECT_EQ(d.snapshot().pulse_count[ch], 0) << ch;
  d.on_edge(0x01, 6000);
  d.on_edge(0x00, 9000);
  EXPECT_EQ(d.snapshot().pulse_count[0], 1);
  EXPECT_EQ(d.snapshot().width_ticks[0], 3000);
}
}  // namespace
