// SPDX-License-Identifier: BSD-3-Clause
// libs/telemetry: CRC, encoder layout (MAVLink 2 and 1, truncation), the receive parser against
// good and bad streams, payload decoders and the version policy. Frames fed to the parser are
// built by frame_builder.h (an independent CRC); node-mavlink checks the rest (crosscheck).
#include <gtest/gtest.h>
#include <string.h>

#include <string>
#include <vector>

#include "frame_builder.h"
#include "telemetry.h"

using namespace telemetry;
using telemetry_test::build_frame;
using telemetry_test::FrameSpec;
using telemetry_test::reference_crc;

namespace {

using Bytes = std::vector<uint8_t>;

template <typename T>
void put(Bytes& b, T v) {
  const uint8_t* p = (const uint8_t*)&v;
  b.insert(b.end(), p, p + sizeof(v));
}
void put_text(Bytes& b, const char* s, size_t n) {
  for (size_t i = 0; i < n; ++i) b.push_back(i < strlen(s) ? (uint8_t)s[i] : 0);
}

Bytes param_set_payload(const char* id, float value) {
  Bytes b;
  put(b, value);
  put<uint8_t>(b, 1);  // target_system
  put<uint8_t>(b, 1);  // target_component
  put_text(b, id, 16);
  put<uint8_t>(b, kParamTypeReal32);
  return b;
}

Bytes command_long_payload(uint16_t command, float p1) {
  Bytes b;
  put(b, p1);
  for (int i = 1; i < 7; ++i) put(b, (float)(i * 10));
  put(b, command);
  put<uint8_t>(b, 1);
  put<uint8_t>(b, 1);
  put<uint8_t>(b, 0);
  return b;
}

FrameSpec spec_for(uint8_t id, int version = 2) {
  FrameSpec s;
  MessageInfo info;
  EXPECT_TRUE(message_info(id, &info));
  s.id = id;
  s.crc_extra = info.crc_extra;
  s.version = version;
  return s;
}

// Feeds the bytes; returns how many frames the parser handed out and keeps the last one.
int feed_all(Parser& p, const Bytes& bytes, Frame* last = nullptr) {
  int n = 0;
  for (uint8_t c : bytes) {
    if (p.feed(c)) {
      ++n;
      if (last) *last = p.frame();
    }
  }
  return n;
}

Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const Bytes& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

}  // namespace

TEST(TelemetryCrc, McrF4xxCheckValue) {
  // The catalogue check value of CRC-16/MCRF4XX over "123456789".
  const char* s = "123456789";
  uint16_t crc = kCrcSeed;
  for (const char* p = s; *p; ++p) crc = crc_accumulate((uint8_t)*p, crc);
  EXPECT_EQ(crc, 0x6F91);
  EXPECT_EQ(reference_crc((const uint8_t*)s, 9), 0x6F91);
}

TEST(TelemetryMessageTable, KnowsEveryIdAndRejectsOthers) {
  MessageInfo info;
  ASSERT_TRUE(message_info(msg::kStatustext, &info));
  EXPECT_EQ(info.full_length, kMaxPayloadBytes);
  EXPECT_EQ(info.crc_extra, 83);
  EXPECT_FALSE(message_info(2, &info));        // SYSTEM_TIME: not in the table
  EXPECT_FALSE(message_info(0x10000, &info));  // 24-bit ids above 255
  // The receive buffer holds every received message whole, and the frame buffer every sent one.
  for (uint32_t id = 0; id < 256; ++id) {
    if (!message_info(id, &info)) continue;
    EXPECT_LE(info.base_length, info.full_length);
    if (info.received) {
      EXPECT_LE(info.full_length, kMaxReceivedPayloadBytes) << id;
    } else {
      EXPECT_LE(info.full_length, kMaxPayloadBytes) << id;
    }
  }
}

TEST(TelemetryEncoder, HeartbeatV2Layout) {
  Sender s;
  s.system_id = 42;
  s.component_id = 1;
  s.sequence = 200;
  uint8_t f[kMaxFrameBytes];
  const uint8_t n = encode(s, quadrotor_heartbeat(true, 0x01020304, MavState::kActive), f);
  ASSERT_EQ(n, 10 + 9 + 2);
  const Bytes header(f, f + 10);
  EXPECT_EQ(header, (Bytes{0xFD, 9, 0, 0, 200, 42, 1, 0, 0, 0}));
  const Bytes payload(f + 10, f + 19);
  EXPECT_EQ(payload, (Bytes{4, 3, 2, 1, kMavTypeQuadrotor, kMavAutopilotGeneric, (uint8_t)(1 | 16 | 64 | 128), 4, 3}));
  uint16_t crc = reference_crc(f + 1, 18);
  const uint8_t extra = 50;
  crc = reference_crc(&extra, 1, crc);
  EXPECT_EQ(f[19], (uint8_t)crc);
  EXPECT_EQ(f[20], (uint8_t)(crc >> 8));
  EXPECT_EQ(s.sequence, 201);
  encode(s, quadrotor_heartbeat(false, 0, MavState::kStandby), f);
  EXPECT_EQ(f[4], 201);
  EXPECT_EQ(f[16] & kModeFlagSafetyArmed, 0);
}

TEST(TelemetryEncoder, V1CarriesBaseFieldsOnly) {
  Sender s;
  s.version = Version::kV1;
  SysStatus m = {};
  m.voltage_battery_mv = 11100;
  m.battery_remaining_pct = -1;
  uint8_t f[kMaxFrameBytes];
  const uint8_t n = encode(s, m, f);
  ASSERT_EQ(n, 6 + 31 + 2);
  EXPECT_EQ(f[0], 0xFE);
  EXPECT_EQ(f[1], 31);
  EXPECT_EQ(f[5], msg::kSysStatus);
  EXPECT_EQ(f[6 + 14] | (f[6 + 15] << 8), 11100);
  EXPECT_EQ(f[6 + 30], 0xFF);
  uint16_t crc = reference_crc(f + 1, 5 + 31);
  const uint8_t extra = 124;
  crc = reference_crc(&extra, 1, crc);
  EXPECT_EQ(f[37] | (f[38] << 8), crc);
}

TEST(TelemetryEncoder, V2TruncatesTrailingZerosButKeepsOneByte) {
  Sender s;
  uint8_t f[kMaxFrameBytes];
  SysStatus st = {};
  st.sensors_present = 0x21;
  st.battery_remaining_pct = 0;  // every byte after the first is zero
  EXPECT_EQ(encode(s, st, f), 10 + 1 + 2);
  EXPECT_EQ(f[1], 1);
  EXPECT_EQ(f[10], 0x21);

  Attitude zero = {};
  EXPECT_EQ(encode(s, zero, f), 10 + 1 + 2);
  EXPECT_EQ(f[1], 1);
  EXPECT_EQ(f[10], 0);

  Attitude a = {};
  a.yawspeed_rad_s = -1.0f;  // the last field: nothing to cut
  EXPECT_EQ(encode(s, a, f), 10 + 28 + 2);
}

TEST(TelemetryEncoder, StatustextCutsAtFiftyCharsAndPadsWithNul) {
  Sender s;
  uint8_t f[kMaxFrameBytes];
  Statustext t = {};
  t.severity = Severity::kWarning;
  const std::string longer(60, 'x');
  t.text = longer.c_str();
  ASSERT_EQ(encode(s, t, f), kMaxFrameBytes - 3);  // id and chunk_seq are zero: cut
  EXPECT_EQ(f[10], 4);
  EXPECT_EQ(std::string((const char*)f + 11, 50), std::string(50, 'x'));

  t.text = "PREARM: gyro";
  const uint8_t n = encode(s, t, f);
  EXPECT_EQ(f[1], 1 + 12);
  EXPECT_EQ(n, 10 + 13 + 2);
  EXPECT_EQ(std::string((const char*)f + 11, 12), "PREARM: gyro");
}

TEST(TelemetryEncoder, ParamValueIdOfSixteenCharsHasNoTerminator) {
  Sender s;
  uint8_t f[kMaxFrameBytes];
  ParamValue p = {"RATE_ROLL_P_XYZW", 0.125f, kParamTypeReal32, 30, 7};
  ASSERT_EQ(encode(s, p, f), 10 + 25 + 2);
  EXPECT_EQ(std::string((const char*)f + 10 + 8, 16), "RATE_ROLL_P_XYZW");
  EXPECT_EQ(f[10 + 24], kParamTypeReal32);
  float v;
  memcpy(&v, f + 10, 4);
  EXPECT_EQ(v, 0.125f);
}

TEST(TelemetryParser, DecodesParamSetV2) {
  Parser p;
  Frame fr;
  ASSERT_EQ(feed_all(p, build_frame(spec_for(msg::kParamSet), param_set_payload("RATE_P", 0.5f)), &fr), 1);
  EXPECT_EQ(fr.version, Version::kV2);
  EXPECT_EQ(fr.system_id, 255);
  EXPECT_EQ(fr.component_id, 190);
  EXPECT_EQ(fr.sequence, 7);
  ParamSet m;
  ASSERT_TRUE(decode(fr, m));
  EXPECT_STREQ(m.param_id, "RATE_P");
  EXPECT_EQ(m.param_value, 0.5f);
  EXPECT_EQ(m.param_type, kParamTypeReal32);
  CommandLong other;
  EXPECT_FALSE(decode(fr, other));
  EXPECT_EQ(p.stats().frames, 1);
}

TEST(TelemetryParser, DecodesCommandLongV1) {
  Parser p;
  Frame fr;
  ASSERT_EQ(feed_all(p, build_frame(spec_for(msg::kCommandLong, 1), command_long_payload(400, 1.0f)), &fr), 1);
  EXPECT_EQ(fr.version, Version::kV1);
  CommandLong c;
  ASSERT_TRUE(decode(fr, c));
  EXPECT_EQ(c.command, 400);
  EXPECT_EQ(c.param[0], 1.0f);
  EXPECT_EQ(c.param[6], 60.0f);
}

TEST(TelemetryParser, FillsTruncatedPayloadWithZeros) {
  Parser p;
  Frame fr;
  // A previous frame leaves non-zero bytes in the buffer, which the fill must clear.
  ASSERT_EQ(feed_all(p, build_frame(spec_for(msg::kParamSet), param_set_payload("ABCDEFGHIJKLMNOP", 2.0f))), 1);
  Bytes cut = param_set_payload("AB", 3.0f);
  while (cut.back() == 0) cut.pop_back();  // param_type 9 stays: drop it too by hand
  cut.pop_back();
  while (cut.back() == 0) cut.pop_back();
  ASSERT_EQ(cut.size(), 8u);
  ASSERT_EQ(feed_all(p, build_frame(spec_for(msg::kParamSet), cut), &fr), 1);
  EXPECT_EQ(fr.length, 8);
  ParamSet m;
  ASSERT_TRUE(decode(fr, m));
  EXPECT_STREQ(m.param_id, "AB");
  EXPECT_EQ(m.param_type, 0);
  EXPECT_EQ(m.param_value, 3.0f);
}

TEST(TelemetryParser, GarbageBadCrcUnknownAndWrongLengthAreCountedAndSkipped) {
  Parser p;
  const Bytes good = build_frame(spec_for(msg::kParamSet), param_set_payload("YAW_P", 1.5f));
  FrameSpec bad_crc = spec_for(msg::kParamSet);
  bad_crc.corrupt_crc = true;
  FrameSpec unknown;  // SYSTEM_TIME (2): sent by ground stations, unknown here
  unknown.id = 2;
  FrameSpec too_long = spec_for(msg::kParamRequestList);
  FrameSpec v1_short = spec_for(msg::kParamSet, 1);
  Bytes long_payload(3, 1);  // PARAM_REQUEST_LIST has 2 bytes
  const Bytes stream = cat({
      Bytes{0x00, 0x11, 0x22, 0x33},  // noise
      build_frame(bad_crc, param_set_payload("YAW_P", 9.f)),
      good,
      build_frame(unknown, Bytes(12, 0xFD)),  // payload full of STX bytes
      good,
      build_frame(too_long, long_payload),
      good,
      build_frame(v1_short, Bytes(10, 0x55)),  // MAVLink 1 is never truncated
      good,
  });
  Frame fr;
  EXPECT_EQ(feed_all(p, stream, &fr), 4);
  ParamSet m;
  ASSERT_TRUE(decode(fr, m));
  EXPECT_STREQ(m.param_id, "YAW_P");
  EXPECT_EQ(m.param_value, 1.5f);
  const ParserStats& st = p.stats();
  EXPECT_EQ(st.frames, 4);
  EXPECT_EQ(st.bad_crc, 1);
  EXPECT_EQ(st.unknown_id, 1);
  EXPECT_EQ(st.bad_length, 2);
  EXPECT_GE(st.noise_bytes, 4);
}

TEST(TelemetryParser, SignedFramesAreConsumedWholeUnknownFlagsHuntForStx) {
  Parser p;
  const Bytes good = build_frame(spec_for(msg::kParamRequestList), Bytes{1, 1});
  FrameSpec sig = spec_for(msg::kParamSet);
  sig.incompat = kIncompatSigned;
  FrameSpec flag = spec_for(msg::kParamSet);
  flag.incompat = 0x02;
  EXPECT_EQ(feed_all(p, cat({build_frame(sig, param_set_payload("X", 1.f)), good})), 1);
  EXPECT_EQ(p.stats().signed_frames, 1);
  EXPECT_EQ(p.stats().noise_bytes, 0);  // the 13 signature bytes were part of the frame
  EXPECT_EQ(feed_all(p, cat({build_frame(flag, param_set_payload("X", 1.f)), good})), 1);
  EXPECT_EQ(p.stats().bad_flags, 1);
}

TEST(TelemetryParser, ZeroLengthV2IsWrongAndLongerV1WithinExtensionsIsAccepted) {
  Parser p;
  EXPECT_EQ(feed_all(p, build_frame(spec_for(msg::kParamRequestList), Bytes{})), 0);
  EXPECT_EQ(p.stats().bad_length, 1);
  // MISSION_COUNT: 4 base bytes + mission_type + opaque_id; node-mavlink sends all 9 in v1.
  Bytes mc;
  put<uint16_t>(mc, 3);
  put<uint8_t>(mc, 1);
  put<uint8_t>(mc, 1);
  put<uint8_t>(mc, 0);
  put<uint32_t>(mc, 0);
  Frame fr;
  EXPECT_EQ(feed_all(p, build_frame(spec_for(msg::kMissionCount, 1), mc), &fr), 1);
  EXPECT_EQ(fr.length, 9);
}

TEST(TelemetryParser, EveryTruncatedOrCorruptedCopyOfAFrameYieldsNothingWrong) {
  // Each prefix of a frame, followed by a good frame: the parser never hands out the torn one,
  // and after the worst case (it ate the good frame's STX as payload) it resynchronises.
  const Bytes a = build_frame(spec_for(msg::kCommandLong), command_long_payload(400, 1.f));
  const Bytes b = build_frame(spec_for(msg::kParamRequestList), Bytes{9, 9});
  for (size_t cut = 1; cut < a.size(); ++cut) {
    Parser p;
    Frame fr;
    Bytes stream(a.begin(), a.begin() + cut);
    const size_t torn_end = stream.size();
    while (stream.size() < torn_end + 280 + 2 * b.size()) stream = cat({stream, b});
    int n = 0;
    size_t last_good = 0;
    for (size_t i = 0; i < stream.size(); ++i) {
      if (p.feed(stream[i])) {
        ++n;
        fr = p.frame();
        EXPECT_EQ(fr.message_id, msg::kParamRequestList) << cut;
        last_good = i;
      }
    }
    EXPECT_GE(n, 2) << cut;
    EXPECT_EQ(last_good, stream.size() - 1) << cut;  // in step again: the last frame came out
  }
  // Every single-bit flip in the frame is caught (CRC or header checks), none decodes.
  for (size_t i = 0; i < a.size() * 8; ++i) {
    Bytes bad = a;
    bad[i / 8] ^= (uint8_t)(1u << (i % 8));
    Parser p;
    Frame fr = {};
    feed_all(p, cat({bad, b}), &fr);
    EXPECT_NE(fr.message_id, msg::kCommandLong) << i;
  }
}

TEST(TelemetryParser, HeartbeatFromOurEncoderRoundTrips) {
  Sender s;
  s.system_id = 3;
  uint8_t f[kMaxFrameBytes];
  const uint8_t n = encode(s, quadrotor_heartbeat(true, 77, MavState::kActive), f);
  Parser p;
  Frame fr;
  ASSERT_EQ(feed_all(p, Bytes(f, f + n), &fr), 1);
  GcsHeartbeat h;
  ASSERT_TRUE(decode(fr, h));
  EXPECT_EQ(h.custom_mode, 77u);
  EXPECT_EQ(h.type, kMavTypeQuadrotor);
  EXPECT_EQ(h.mavlink_version, kMavlinkVersion);
  EXPECT_NE(h.base_mode & kModeFlagSafetyArmed, 0);
}

TEST(TelemetryVersionPolicy, FallsBackToV1OnlyAfterAStreakOfV1) {
  VersionPolicy v;
  EXPECT_EQ(v.version(), Version::kV2);
  for (int i = 0; i < VersionPolicy::kV1FramesToFallBack - 1; ++i) v.on_frame(Version::kV1);
  EXPECT_EQ(v.version(), Version::kV2);  // QGroundControl starts in v1, then switches
  v.on_frame(Version::kV2);
  for (int i = 0; i < VersionPolicy::kV1FramesToFallBack - 1; ++i) v.on_frame(Version::kV1);
  EXPECT_EQ(v.version(), Version::kV2);  // the streak restarted
  v.on_frame(Version::kV1);
  EXPECT_EQ(v.version(), Version::kV1);
  v.on_frame(Version::kV1);
  EXPECT_EQ(v.version(), Version::kV1);
  v.on_frame(Version::kV2);
  EXPECT_EQ(v.version(), Version::kV2);
}
