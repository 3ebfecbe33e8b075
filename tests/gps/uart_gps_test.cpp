// SPDX-License-Identifier: BSD-3-Clause
// The receiver's path in the firmware, on the host fakes: bytes arrive at 4800 baud (480 bytes/s)
// into the USART2 RX ring, and a 100 Hz loop drains the ring into the parser. A full ring drops
// and counts new bytes; the parser then sees a sentence with bytes missing, which fails its
// checksum (or is torn) and is dropped whole.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>
#include <utility>

#include "fake_hal.h"
#include "gps.h"
#include "hal/ring_buffer.h"
#include "hal/uart.h"
#include "nmea_support.h"

namespace {

using hal::uart::Port;

constexpr double kBytesPerSecond = 4800.0 / 10.0;  // 8N1: ten bits a byte
constexpr uint32_t kLoopPeriodMs = 10;

struct Receiver {
  uint8_t rx_storage[64];
  uint8_t tx_storage[2];
  hal::ByteRing rx{rx_storage, sizeof(rx_storage)};
  hal::ByteRing tx{tx_storage, sizeof(tx_storage)};
  gps::NmeaParser parser;
  uint8_t max_fill = 0;
  std::set<std::pair<int32_t, int32_t>> fixes;

  // One loop iteration: what the firmware calls, bounded so a flood cannot starve the loop.
  void drain(uint32_t now_ms) {
    max_fill = std::max(max_fill, hal::uart::available(Port::kUsart2));
    for (uint8_t budget = 64; budget != 0; --budget) {
      int16_t c = hal::uart::read(Port::kUsart2);
      if (c < 0) break;
      if (parser.encode((uint8_t)c, now_ms) && parser.updated(gps::kLocation)) {
        fixes.insert({parser.location().lat_e7, parser.location().lon_e7});
        parser.clear_updated(gps::kLocation);
      }
    }
  }
};

// Streams `text` at the line rate; the loop runs every 10 ms except during [stall_from, stall_to).
void stream(Receiver& r, const std::string& text, uint32_t stall_from_ms = 0, uint32_t stall_to_ms = 0) {
  size_t sent = 0;
  for (uint32_t now = 0; sent < text.size() || r.rx.size() > 0; now += kLoopPeriodMs) {
    const size_t due = std::min(text.size(), (size_t)((now + kLoopPeriodMs) * kBytesPerSecond / 1000.0));
    if (due > sent) {
      hal::fake::uart_receive(2, text.substr(sent, due - sent));
      sent = due;
    }
    if (now < stall_from_ms || now >= stall_to_ms) r.drain(now);
    ASSERT_LT(now, 10u * 60u * 1000u) << "stream never drained";
  }
}

class UartGps : public ::testing::Test {
 protected:
  void SetUp() override {
    hal::fake::reset();
    ASSERT_TRUE(hal::uart::open(Port::kUsart2, 4800, &r.rx, &r.tx));
  }
  Receiver r;
};

TEST_F(UartGps, A64ByteRingDrainedAt100HzLosesNothing) {
  const std::string text = nmea_test::read_file(std::string(QUAD_GPS_TESTDATA) + "/haicom-305N.log");
  ASSERT_FALSE(text.empty());
  stream(r, text);
  EXPECT_EQ(hal::uart::stats(Port::kUsart2).rx_dropped, 0);
  EXPECT_EQ(r.parser.counters().passed_checksum, 325u);
  EXPECT_EQ(r.parser.counters().failed_checksum + r.parser.counters().torn, 0u);
  printf("at 480 bytes/s and 100 Hz the ring held at most %u bytes\n", r.max_fill);
  EXPECT_LE(r.max_fill, 6);  // 4.8 bytes arrive per 10 ms
}

TEST_F(UartGps, ALoopStallOverflowsTheRingCountedAndNoCorruptFixIsCommitted) {
  const std::string text = nmea_test::read_file(std::string(QUAD_GPS_TESTDATA) + "/haicom-305N.log");
  // The positions a clean run commits.
  gps::NmeaParser clean;
  std::set<std::pair<int32_t, int32_t>> truth;
  for (char c : text) {
    if (clean.encode((uint8_t)c, 0) && clean.updated(gps::kLocation)) {
      truth.insert({clean.location().lat_e7, clean.location().lon_e7});
      clean.clear_updated(gps::kLocation);
    }
  }
  // 400 ms without draining (an SD card write blocking the loop): 192 bytes for a 64-byte ring.
  stream(r, text, 10000, 10400);
  const uint16_t dropped = hal::uart::stats(Port::kUsart2).rx_dropped;
  const gps::Counters& c = r.parser.counters();
  printf("400 ms stall: %u bytes dropped by the ring; parser: %u failed checksum, %u torn, %u passed\n", dropped,
         c.failed_checksum, c.torn, c.passed_checksum);
  EXPECT_NEAR(dropped, 192 - 64, 6);
  EXPECT_GE(c.failed_checksum + c.torn + c.overlong, 1u);
  EXPECT_LT(c.passed_checksum, 325u);
  EXPECT_GT(c.passed_checksum, 300u);  // only the sentences that lost bytes are gone
  for (const auto& fix : r.fixes) EXPECT_TRUE(truth.count(fix)) << fix.first << "," << fix.second;
}

}  // namespace
