// SPDX-License-Identifier: BSD-3-Clause
// libs/telemetry streams: periods from the byte budget, and the scheduler over a simulated link
// whose transmit ring drains at the baud rate.
#include <gtest/gtest.h>

#include <string.h>

#include "telemetry.h"

using namespace telemetry;

namespace {

// HEARTBEAT, ATTITUDE, SYS_STATUS, GPS_RAW_INT at their longest MAVLink 2 frames.
const StreamSpec kSpecs[] = {
    {21, 1, true},
    {40, 10, false},
    {55, 1, false},
    {64, 2, false},
};
constexpr uint8_t kCount = sizeof(kSpecs) / sizeof(kSpecs[0]);

struct Link {
  uint32_t baud;
  uint32_t queued = 0;        // bytes in a 128-byte ring
  uint32_t drain_credit = 0;  // bits worth of time not yet spent
  void step_ms() {
    drain_credit += baud;  // bits in 1 ms, times 1000
    const uint32_t bytes = drain_credit / 10000;
    drain_credit %= 10000;
    queued = bytes > queued ? 0 : queued - bytes;
  }
  uint8_t space() const { return (uint8_t)(128 - queued); }
};

// Runs `seconds` of 100 Hz iterations; returns frames per stream.
std::vector<int> fly(StreamScheduler& s, Link& link, uint32_t start_ms, int seconds, uint32_t* bytes) {
  std::vector<int> sent(kCount, 0);
  *bytes = 0;
  for (uint32_t t = 0; t < (uint32_t)seconds * 1000; ++t) {
    link.step_ms();
    if (t % 10 != 0) continue;
    const uint8_t i = s.next(start_ms + t, link.space());
    if (i == StreamScheduler::kNone) continue;
    ++sent[i];
    link.queued += kSpecs[i].frame_bytes;
    *bytes += kSpecs[i].frame_bytes;
    EXPECT_LE(link.queued, 128u);
  }
  return sent;
}

}  // namespace

TEST(TelemetryStreams, FastLinkGetsTheWantedRates) {
  StreamScheduler s;
  ASSERT_TRUE(s.plan(57600, kSpecs, kCount, 0));
  EXPECT_EQ(s.budget_bytes_per_s(), 4608u);
  EXPECT_EQ(s.period_ms(0), 1000);
  EXPECT_EQ(s.period_ms(1), 100);
  EXPECT_EQ(s.period_ms(2), 1000);
  EXPECT_EQ(s.period_ms(3), 500);
}

TEST(TelemetryStreams, SlowLinkSlowsTheRestButNotTheHeartbeat) {
  StreamScheduler s;
  ASSERT_TRUE(s.plan(4800, kSpecs, kCount, 0));  // 384 bytes/s for streams; 583 wanted
  EXPECT_EQ(s.budget_bytes_per_s(), 384u);
  EXPECT_EQ(s.period_ms(0), 1000);
  EXPECT_GT(s.period_ms(1), 100);
  EXPECT_LE(s.planned_bytes_per_s(), s.budget_bytes_per_s());
  // One factor for all: ATTITUDE and GPS_RAW_INT keep their 5:1 ratio of rates.
  EXPECT_NEAR((double)s.period_ms(3) / s.period_ms(1), 5.0, 0.05);
}

TEST(TelemetryStreams, EssentialStreamsThatDoNotFitAreRefused) {
  StreamScheduler s;
  EXPECT_FALSE(s.plan(150, kSpecs, kCount, 0));  // 12 bytes/s < HEARTBEAT's 21
  const StreamSpec zero[] = {{21, 0, true}};
  EXPECT_FALSE(s.plan(57600, zero, 1, 0));
  EXPECT_EQ(s.next(0, 255), StreamScheduler::kNone);  // a failed plan sends nothing
}

TEST(TelemetryStreams, SimulatedLinksCarryThePlannedRatesWithoutOverflow) {
  for (uint32_t baud : {9600UL, 57600UL}) {
    for (uint32_t start : {0UL, 0xFFFFF000UL}) {  // and across the millisecond clock's wrap
      StreamScheduler s;
      ASSERT_TRUE(s.plan(baud, kSpecs, kCount, start));
      Link link{baud};
      uint32_t bytes = 0;
      const std::vector<int> sent = fly(s, link, start, 20, &bytes);
      for (uint8_t i = 0; i < kCount; ++i) {
        const double want = 20000.0 / s.period_ms(i);
        EXPECT_NEAR(sent[i], want, want * 0.1 + 1) << baud << " stream " << (int)i;
      }
      EXPECT_LE(bytes / 20, baud / 10) << baud;
    }
  }
}

TEST(TelemetryStreams, ADueStreamWaitsForRoomAndAStalledLinkGetsNoBurst) {
  StreamScheduler s;
  ASSERT_TRUE(s.plan(57600, kSpecs, kCount, 0));
  EXPECT_EQ(s.next(5, 10), StreamScheduler::kNone);  // all due, none fits in 10 bytes
  EXPECT_GE(s.deferred(), 1);
  // Ten seconds of a full ring, then room: each stream once, not ten seconds' worth.
  int sent = 0;
  for (uint32_t t = 10000; t < 10100; t += 10) sent += s.next(t, 255) != StreamScheduler::kNone;
  EXPECT_EQ(sent, kCount);
}

TEST(TelemetryStreams, AdmitFrameCountsSentAndDropped) {
  TxStats st = {};
  EXPECT_TRUE(admit_frame(st, 66, 66));
  EXPECT_FALSE(admit_frame(st, 66, 65));
  EXPECT_EQ(st.frames, 1);
  EXPECT_EQ(st.dropped, 1);
}

TEST(TelemetryCraft, StateAndSensorBits) {
  CraftStatus c = {};
  c.sensors_present = 0x0F;  // accel, gyro, mag, baro; no GPS
  c.sensors_healthy = 0x1D;  // gyro lost; GPS "healthy" but not present
  c.battery_v = 11.4321f;
  c.battery_remaining_pct = 63;
  c.load_permille = 1200;
  EXPECT_EQ(mav_state(c), MavState::kBoot);
  c.gyro_calibrated = true;
  EXPECT_EQ(mav_state(c), MavState::kStandby);
  c.armed = true;
  EXPECT_EQ(mav_state(c), MavState::kActive);
  c.failsafe = true;
  EXPECT_EQ(mav_state(c), MavState::kCritical);
  const SysStatus s = sys_status(c);
  EXPECT_EQ(s.sensors_present & 0x2F, kSensor3dAccel | kSensor3dGyro | kSensor3dMag | kSensorAbsolutePressure);
  EXPECT_EQ(s.sensors_health & kSensor3dGyro, 0u);
  EXPECT_EQ(s.sensors_health & kSensorGps, 0u);
  EXPECT_EQ(s.sensors_health & kSensorRcReceiver, 0u);  // no link
  EXPECT_NE(s.sensors_health & kSensorAhrs, 0u);
  EXPECT_EQ(s.voltage_battery_mv, 11432);
  EXPECT_EQ(s.load_permille, 1000);
  EXPECT_EQ(s.battery_remaining_pct, 63);
  EXPECT_EQ(s.current_battery_ca, -1);
}

TEST(TelemetryNotices, TextBuilderCutsAtFiftyCharacters) {
  TextBuilder t;
  t.add("PREARM:", false);
  t.add(" throttle-not-low", false);
  EXPECT_STREQ(t.text(), "PREARM: throttle-not-low");
  for (int i = 0; i < 10; ++i) t.add(" gyro-calibrating", false);
  EXPECT_EQ(t.length(), kStatustextChars);
  EXPECT_EQ(strlen(t.text()), (size_t)kStatustextChars);
}

TEST(TelemetryNotices, NewRefusalsAndFailsafesArePendingUntilSent) {
  Notices n;
  n.observe(0, 0);
  EXPECT_FALSE(n.refusal_pending());
  n.observe(0x8, 0);
  EXPECT_TRUE(n.refusal_pending());
  EXPECT_EQ(n.refusal_bits(), 0x8u);
  n.observe(0x8, 0);  // the same refusal, still pending until sent
  EXPECT_TRUE(n.refusal_pending());
  n.refusal_sent();
  n.observe(0x8, 0);
  EXPECT_FALSE(n.refusal_pending());
  n.observe(0x18, 0);  // another one
  EXPECT_TRUE(n.refusal_pending());
  n.observe(0, 0);  // cleared before it went out: nothing to say
  EXPECT_FALSE(n.refusal_pending());
  n.observe(0, 3);
  EXPECT_TRUE(n.failsafe_pending());
  EXPECT_EQ(n.failsafe_reason(), 3);
  n.failsafe_sent();
  n.observe(0, 3);
  EXPECT_FALSE(n.failsafe_pending());
  n.observe(0, 0);
  n.observe(0, 3);  // a second failsafe of the same kind is news
  EXPECT_TRUE(n.failsafe_pending());
}
