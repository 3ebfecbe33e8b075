// SPDX-License-Identifier: BSD-3-Clause
// The firmware's MAVLink link on USART1, end to end on the host HAL: the streams' rates, every
// byte inside a frame with a good CRC (checked with the tests' independent CRC), the armed flag,
// no torn frame when the ring fills, and the fall back to MAVLink 1 for a v1-only ground station.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "field.h"
#include "frame_builder.h"
#include "telemetry.h"
#include "telemetry_task.h"

namespace {

struct Seen {
  uint32_t id;
  int version;
  std::vector<uint8_t> payload;
};

// Splits the bytes into frames; every byte must belong to a frame whose CRC checks.
std::vector<Seen> frames_of(const std::string& wire, bool* all_good) {
  std::vector<Seen> out;
  *all_good = true;
  size_t i = 0;
  while (i < wire.size()) {
    const uint8_t stx = (uint8_t)wire[i];
    if ((stx != 0xFD && stx != 0xFE) || i + 1 >= wire.size()) {
      *all_good = false;
      break;
    }
    const bool v2 = stx == 0xFD;
    const size_t header = v2 ? 10 : 6;
    const size_t len = (uint8_t)wire[i + 1];
    if (i + header + len + 2 > wire.size()) {
      *all_good = false;
      break;
    }
    const uint8_t* f = (const uint8_t*)wire.data() + i;
    const uint32_t id = v2 ? (uint32_t)(f[7] | f[8] << 8 | f[9] << 16) : f[5];
    telemetry::MessageInfo info;
    if (!telemetry::message_info(id, &info)) {
      *all_good = false;
      break;
    }
    uint16_t crc = telemetry_test::reference_crc(f + 1, header - 1 + len);
    crc = telemetry_test::reference_crc(&info.crc_extra, 1, crc);
    if (f[header + len] != (uint8_t)crc || f[header + len + 1] != (uint8_t)(crc >> 8)) {
      *all_good = false;
      break;
    }
    out.push_back({id, v2 ? 2 : 1, std::vector<uint8_t>(f + header, f + header + len)});
    i += header + len + 2;
  }
  return out;
}

// base_mode and system_status of the last HEARTBEAT among the frames.
void last_heartbeat(const std::vector<Seen>& frames, uint8_t* base_mode, uint8_t* state) {
  for (const Seen& s : frames) {
    if (s.id == telemetry::msg::kHeartbeat) {
      *base_mode = s.payload[6];
      *state = s.payload[7];
    }
  }
}

struct Text {
  uint8_t severity;
  std::string text;
};
// The STATUSTEXTs in what USART1 sent since the last take; every byte must be in a good frame.
std::vector<Text> statustexts_sent() {
  bool good = false;
  const std::vector<Seen> frames = frames_of(hal::fake::uart_take_output(1), &good);
  EXPECT_TRUE(good);
  std::vector<Text> out;
  for (const Seen& s : frames) {
    if (s.id == telemetry::msg::kStatustext)
      out.push_back({s.payload[0], std::string(s.payload.begin() + 1, s.payload.end())});
  }
  return out;
}

std::map<uint32_t, int> count(const std::vector<Seen>& frames) {
  std::map<uint32_t, int> n;
  for (const Seen& s : frames) ++n[s.id];
  return n;
}

}  // namespace

TEST(FirmwareTelemetry, StreamsHeartbeatAttitudeAndSysStatusInWholeFrames) {
  field::Field f;
  f.power_up();
  hal::fake::uart_take_output(1);  // what start-up sent
  f.run_s(10.0);
  bool good = false;
  const std::vector<Seen> frames = frames_of(hal::fake::uart_take_output(1), &good);
  EXPECT_TRUE(good);
  std::map<uint32_t, int> n = count(frames);
  EXPECT_NEAR(n[telemetry::msg::kHeartbeat], 10, 1);
  EXPECT_NEAR(n[telemetry::msg::kAttitude], 100, 2);
  EXPECT_NEAR(n[telemetry::msg::kSysStatus], 20, 1);
  for (const Seen& s : frames) EXPECT_EQ(s.version, 2);
  const telemetry::ParserStats rx = telemetry_task::counters().rx;
  EXPECT_EQ(rx.frames, 0);
}

TEST(FirmwareTelemetry, HeartbeatCarriesTheArmedFlag) {
  field::Field f;
  f.power_up();
  f.run_s(5.0);
  hal::fake::uart_take_output(1);
  f.run_s(1.5);
  bool good = false;
  std::vector<Seen> frames = frames_of(hal::fake::uart_take_output(1), &good);
  ASSERT_TRUE(good);
  uint8_t base_mode = 0, state = 0;
  last_heartbeat(frames, &base_mode, &state);
  EXPECT_EQ(base_mode & telemetry::kModeFlagSafetyArmed, 0);
  EXPECT_EQ(state, (uint8_t)telemetry::MavState::kStandby);
  f.arm();
  ASSERT_EQ(f.state(), safety::State::kArmed);
  hal::fake::uart_take_output(1);
  f.run_s(1.5);
  frames = frames_of(hal::fake::uart_take_output(1), &good);
  ASSERT_TRUE(good);
  last_heartbeat(frames, &base_mode, &state);
  EXPECT_NE(base_mode & telemetry::kModeFlagSafetyArmed, 0);
  EXPECT_EQ(state, (uint8_t)telemetry::MavState::kActive);
}

TEST(FirmwareTelemetry, AStalledWireNeverTearsAFrameOrTheLoop) {
  field::Field f;
  f.power_up();
  hal::fake::uart_take_output(1);
  hal::fake::uart_pause_tx(1, true);
  f.run_s(3.0);
  hal::fake::uart_pause_tx(1, false);
  f.run_s(1.0);
  bool good = false;
  const std::vector<Seen> frames = frames_of(hal::fake::uart_take_output(1), &good);
  EXPECT_TRUE(good);
  EXPECT_GT(frames.size(), 10u);
  EXPECT_GT(telemetry_task::counters().deferred, 0);
  EXPECT_EQ(hal::uart::stats(hal::uart::Port::kUsart1).tx_dropped, 0);
  EXPECT_EQ(app::loop_stats().overruns(), 0u);
}

TEST(FirmwareTelemetry, FollowsAGroundStationThatSpeaksOnlyMavlink1) {
  field::Field f;
  f.power_up();
  telemetry_test::FrameSpec hb;
  hb.version = 1;
  hb.id = telemetry::msg::kHeartbeat;
  hb.crc_extra = 50;
  const std::vector<uint8_t> gcs = telemetry_test::build_frame(hb, {0, 0, 0, 0, 6, 8, 0, 0, 3});
  for (int s = 0; s < 6; ++s) {
    hal::fake::uart_receive(1, std::string(gcs.begin(), gcs.end()));
    f.run_s(1.0);
  }
  EXPECT_EQ(telemetry_task::counters().rx.frames, 6);
  hal::fake::uart_take_output(1);
  f.run_s(1.0);
  bool good = false;
  const std::vector<Seen> frames = frames_of(hal::fake::uart_take_output(1), &good);
  EXPECT_TRUE(good);
  ASSERT_FALSE(frames.empty());
  for (const Seen& s : frames) EXPECT_EQ(s.version, 1);
}

TEST(FirmwareTelemetry, ArmingRefusalIsToldInAStatustext) {
  field::Field f;
  f.power_up();
  f.run_s(5.0);
  hal::fake::uart_take_output(1);
  f.rc[0] = 1600;  // throttle up
  f.arm();
  f.run_s(1.1);
  ASSERT_EQ(f.state(), safety::State::kDisarmed);
  const std::vector<Text> texts = statustexts_sent();
  ASSERT_EQ(texts.size(), 1u);
  EXPECT_EQ(texts[0].severity, (uint8_t)telemetry::Severity::kWarning);
  EXPECT_NE(texts[0].text.find("PREARM:"), std::string::npos) << texts[0].text;
  EXPECT_NE(texts[0].text.find("throttle-not-low"), std::string::npos) << texts[0].text;
}

TEST(FirmwareTelemetry, FailsafeIsToldInAStatustext) {
  field::Field f;
  f.boot_and_arm();
  f.rc[0] = 1700;
  f.run_s(1.0);
  hal::fake::uart_take_output(1);
  f.transmitter_on = false;
  f.run_s(0.5);
  ASSERT_EQ(f.state(), safety::State::kFailsafeHold);
  const std::vector<Text> texts = statustexts_sent();
  ASSERT_EQ(texts.size(), 1u);
  EXPECT_EQ(texts[0].severity, (uint8_t)telemetry::Severity::kCritical);
  EXPECT_EQ(texts[0].text.find("FAILSAFE: rc-link-lost"), 0u) << texts[0].text;
}
