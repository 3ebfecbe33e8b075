// SPDX-License-Identifier: BSD-3-Clause
// ground.cpp - the ground station's side: encoders for what it sends, a parser for any frame, the
// decoders of the craft's messages. Fields in wire order (common.xml via mavlink-mappings;
// tests/telemetry/node/ground_crosscheck.js checks each against node-mavlink).
#include <string.h>

#include "hal/progmem.h"
#include "telemetry.h"
#include "wire.h"

namespace telemetry {

using wire::Reader;
using wire::Writer;

// ---- encoders ---------------------------------------------------------------------------------------

uint8_t encode(Sender& s, const ParamRequestList& m, uint8_t* frame) {
  Writer w(frame);
  w.put(m.target_system);
  w.put(m.target_component);
  return wire::finish(s, msg::kParamRequestList, frame);
}

uint8_t encode(Sender& s, const ParamRequestRead& m, uint8_t* frame) {
  Writer w(frame);
  w.put(m.param_index);
  w.put(m.target_system);
  w.put(m.target_component);
  w.text(m.param_id, kParamIdChars, false);
  return wire::finish(s, msg::kParamRequestRead, frame);
}

uint8_t encode(Sender& s, const ParamSet& m, uint8_t* frame) {
  Writer w(frame);
  w.put(m.param_value);
  w.put(m.target_system);
  w.put(m.target_component);
  w.text(m.param_id, kParamIdChars, false);
  w.put(m.param_type);
  return wire::finish(s, msg::kParamSet, frame);
}

uint8_t encode(Sender& s, const CommandLong& m, uint8_t* frame) {
  Writer w(frame);
  for (uint8_t i = 0; i < 7; ++i) w.put(m.param[i]);
  w.put(m.command);
  w.put(m.target_system);
  w.put(m.target_component);
  w.put(m.confirmation);
  return wire::finish(s, msg::kCommandLong, frame);
}

uint8_t encode(Sender& s, const MissionClearAll& m, uint8_t* frame) {
  Writer w(frame);
  w.put(m.target_system);
  w.put(m.target_component);
  w.put(m.mission_type);
  return wire::finish(s, msg::kMissionClearAll, frame);
}

// ---- the ground's table -------------------------------------------------------------------------------

namespace {

// Messages outside the craft's table that a bridge sees (QGroundControl and MAVProxy send some).
// id, MAVLink 1 length, MAVLink 2 length, CRC_EXTRA; checked against mavlink-mappings.
const MessageInfo kGroundOnly[] PROGMEM = {
    {2, 12, 12, 137, 0},                   // SYSTEM_TIME
    {4, 14, 14, 237, 0},                   // PING
    {msg::kMissionRequest, 4, 5, 230, 0},  // MISSION_REQUEST
    {66, 6, 6, 148, 0},                    // REQUEST_DATA_STREAM
    {69, 11, 30, 243, 0},                  // MANUAL_CONTROL
    {75, 35, 35, 158, 0},                  // COMMAND_INT
    {111, 16, 18, 34, 0},                  // TIMESYNC
    {242, 52, 60, 104, 0},                 // HOME_POSITION
};
constexpr uint8_t kGroundOnlyCount = sizeof(kGroundOnly) / sizeof(kGroundOnly[0]);

enum State : uint8_t {
  kIdle,
  kLength,
  kIncompat,
  kCompat,
  kSequence,
  kSystem,
  kComponent,
  kId0,
  kId1,
  kId2,
  kPayload,
  kTail,
};

}  // namespace

bool ground_message_info(uint32_t id, MessageInfo* info) {
  if (message_info(id, info)) return true;
  for (uint8_t i = 0; i < kGroundOnlyCount; ++i) {
    if ((uint32_t)pgm_read_byte(&kGroundOnly[i].id) == id) {
      memcpy_P(info, &kGroundOnly[i], sizeof(MessageInfo));
      return true;
    }
  }
  return false;
}

// ---- GroundParser -------------------------------------------------------------------------------------

void GroundParser::reset() {
  memset(&frame_, 0, sizeof(frame_));
  memset(&stats_, 0, sizeof(stats_));
  state_ = kIdle;
  incompat_ = 0;
  received_ = 0;
  tail_ = 0;
  crc_extra_ = 0;
  full_length_ = 0;
  crc_ = kCrcSeed;
  wire_crc_ = 0;
}

void GroundParser::header_done() {
  MessageInfo info;
  if (frame_.version == Version::kV2 && (incompat_ & (uint8_t)~kIncompatSigned) != 0) {
    state_ = kIdle;  // no sender writes these: a false STX, hunt for the next one
    return;
  }
  frame_.checked = ground_message_info(frame_.message_id, &info);
  if (frame_.checked) {
    const uint8_t shortest = frame_.version == Version::kV1 ? info.base_length : 1;
    if (frame_.length < shortest || frame_.length > info.full_length) {
      ++stats_.bad_length;
      state_ = kIdle;
      return;
    }
    crc_extra_ = info.crc_extra;
    full_length_ = info.full_length;
  } else {
    full_length_ = frame_.length;
  }
  received_ = 0;
  tail_ = (uint16_t)(kChecksumBytes + ((incompat_ & kIncompatSigned) ? kSignatureBytes : 0));
  wire_crc_ = 0;
  state_ = frame_.length == 0 ? kTail : kPayload;
  if (state_ == kTail) crc_ = crc_accumulate(crc_extra_, crc_);
}

bool GroundParser::feed(uint8_t byte) {
  if (state_ == kIdle) {
    if (byte == kStxV2 || byte == kStxV1) {
      frame_.version = byte == kStxV2 ? Version::kV2 : Version::kV1;
      crc_ = kCrcSeed;
      incompat_ = 0;
      state_ = kLength;
    } else {
      ++stats_.noise_bytes;
    }
    return false;
  }
  if (state_ == kTail) {
    const uint16_t done = (uint16_t)((kChecksumBytes + ((incompat_ & kIncompatSigned) ? kSignatureBytes : 0)) - tail_);
    if (done < kChecksumBytes) wire_crc_ = (uint16_t)(wire_crc_ | ((uint16_t)byte << (8 * done)));
    if (--tail_ != 0) return false;
    state_ = kIdle;
    if (!frame_.checked) {
      ++stats_.unchecked;
      return true;
    }
    if (wire_crc_ != crc_) {
      ++stats_.bad_crc;
      return false;
    }
    if (incompat_ & kIncompatSigned) ++stats_.signed_frames;
    memset(frame_.payload + frame_.length, 0, (size_t)(full_length_ - frame_.length));
    ++stats_.frames;
    return true;
  }
  crc_ = crc_accumulate(byte, crc_);
  switch (state_) {
    case kLength:
      frame_.length = byte;
      state_ = frame_.version == Version::kV2 ? kIncompat : kSequence;
      break;
    case kIncompat:
      incompat_ = byte;
      state_ = kCompat;
      break;
    case kCompat: state_ = kSequence; break;
    case kSequence:
      frame_.sequence = byte;
      state_ = kSystem;
      break;
    case kSystem:
      frame_.system_id = byte;
      state_ = kComponent;
      break;
    case kComponent:
      frame_.component_id = byte;
      state_ = kId0;
      break;
    case kId0:
      frame_.message_id = byte;
      if (frame_.version == Version::kV1) {
        header_done();
      } else {
        state_ = kId1;
      }
      break;
    case kId1:
      frame_.message_id |= (uint32_t)byte << 8;
      state_ = kId2;
      break;
    case kId2:
      frame_.message_id |= (uint32_t)byte << 16;
      header_done();
      break;
    case kPayload:
      frame_.payload[received_++] = byte;
      if (received_ == frame_.length) {
        crc_ = crc_accumulate(crc_extra_, crc_);
        state_ = kTail;
      }
      break;
    default: state_ = kIdle; break;
  }
  return false;
}

// ---- decoders -------------------------------------------------------------------------------------------

namespace {

// The short messages that both sides decode go through the firmware's decoders.
template <typename M>
bool via_frame(const GroundFrame& g, M& m) {
  Frame f;
  if (!g.checked || g.length > kMaxReceivedPayloadBytes) return false;
  f.message_id = g.message_id;
  f.system_id = g.system_id;
  f.component_id = g.component_id;
  f.sequence = g.sequence;
  f.version = g.version;
  f.length = g.length;
  memcpy(f.payload, g.payload, sizeof(f.payload));  // zero-filled beyond the length already
  return decode(f, m);
}

bool is(const GroundFrame& f, uint8_t id) { return f.checked && f.message_id == id; }

}  // namespace

bool decode(const GroundFrame& f, GcsHeartbeat& m) { return via_frame(f, m); }
bool decode(const GroundFrame& f, MissionAck& m) { return via_frame(f, m); }

bool decode(const GroundFrame& f, MissionRequestInt& m) {
  if (is(f, msg::kMissionRequest)) {
    GroundFrame g = f;  // the same fields in the same order
    g.message_id = msg::kMissionRequestInt;
    return via_frame(g, m);
  }
  return via_frame(f, m);
}

bool decode(const GroundFrame& f, SysStatus& m) {
  if (!is(f, msg::kSysStatus)) return false;
  Reader r(f.payload);
  m.sensors_present = r.get<uint32_t>();
  m.sensors_enabled = r.get<uint32_t>();
  m.sensors_health = r.get<uint32_t>();
  m.load_permille = r.get<uint16_t>();
  m.voltage_battery_mv = r.get<uint16_t>();
  m.current_battery_ca = r.get<int16_t>();
  m.drop_rate_comm_centipercent = r.get<uint16_t>();
  m.errors_comm = r.get<uint16_t>();
  for (uint8_t i = 0; i < 4; ++i) m.errors_count[i] = r.get<uint16_t>();
  m.battery_remaining_pct = r.get<int8_t>();
  return true;
}

bool decode(const GroundFrame& f, Attitude& m) {
  if (!is(f, msg::kAttitude)) return false;
  Reader r(f.payload);
  m.time_boot_ms = r.get<uint32_t>();
  m.roll_rad = r.get<float>();
  m.pitch_rad = r.get<float>();
  m.yaw_rad = r.get<float>();
  m.rollspeed_rad_s = r.get<float>();
  m.pitchspeed_rad_s = r.get<float>();
  m.yawspeed_rad_s = r.get<float>();
  return true;
}

bool decode(const GroundFrame& f, GpsRawInt& m) {
  if (!is(f, msg::kGpsRawInt)) return false;
  Reader r(f.payload);
  m.time_usec = r.get<uint64_t>();
  m.lat_e7 = r.get<int32_t>();
  m.lon_e7 = r.get<int32_t>();
  m.alt_mm = r.get<int32_t>();
  m.eph = r.get<uint16_t>();
  m.epv = r.get<uint16_t>();
  m.vel_cm_s = r.get<uint16_t>();
  m.cog_cdeg = r.get<uint16_t>();
  m.fix_type = r.get<uint8_t>();
  m.satellites_visible = r.get<uint8_t>();
  m.alt_ellipsoid_mm = r.get<int32_t>();
  m.h_acc_mm = r.get<uint32_t>();
  m.v_acc_mm = r.get<uint32_t>();
  m.vel_acc_mm_s = r.get<uint32_t>();
  m.hdg_acc_degE5 = r.get<uint32_t>();
  m.yaw_cdeg = r.get<uint16_t>();
  return true;
}

bool decode(const GroundFrame& f, GlobalPositionInt& m) {
  if (!is(f, msg::kGlobalPositionInt)) return false;
  Reader r(f.payload);
  m.time_boot_ms = r.get<uint32_t>();
  m.lat_e7 = r.get<int32_t>();
  m.lon_e7 = r.get<int32_t>();
  m.alt_mm = r.get<int32_t>();
  m.relative_alt_mm = r.get<int32_t>();
  m.vx_cm_s = r.get<int16_t>();
  m.vy_cm_s = r.get<int16_t>();
  m.vz_cm_s = r.get<int16_t>();
  m.hdg_cdeg = r.get<uint16_t>();
  return true;
}

bool decode(const GroundFrame& f, ParamValueIn& m) {
  if (!is(f, msg::kParamValue)) return false;
  Reader r(f.payload);
  m.param_value = r.get<float>();
  m.param_count = r.get<uint16_t>();
  m.param_index = r.get<uint16_t>();
  r.text(m.param_id, kParamIdChars);
  m.param_type = r.get<uint8_t>();
  return true;
}

bool decode(const GroundFrame& f, CommandAck& m) {
  if (!is(f, msg::kCommandAck)) return false;
  Reader r(f.payload);
  m.command = r.get<uint16_t>();
  m.result = r.get<uint8_t>();
  m.progress = r.get<uint8_t>();
  m.result_param2 = r.get<int32_t>();
  m.target_system = r.get<uint8_t>();
  m.target_component = r.get<uint8_t>();
  return true;
}

bool decode(const GroundFrame& f, StatustextIn& m) {
  if (!is(f, msg::kStatustext)) return false;
  Reader r(f.payload);
  m.severity = r.get<uint8_t>();
  r.text(m.text, kStatustextChars);
  m.id = r.get<uint16_t>();
  m.chunk_seq = r.get<uint8_t>();
  return true;
}

bool decode(const GroundFrame& f, MissionCurrent& m) {
  if (!is(f, msg::kMissionCurrent)) return false;
  Reader r(f.payload);
  m.seq = r.get<uint16_t>();
  m.total = r.get<uint16_t>();
  m.mission_state = r.get<uint8_t>();
  m.mission_mode = r.get<uint8_t>();
  m.mission_id = r.get<uint32_t>();
  m.fence_id = r.get<uint32_t>();
  m.rally_points_id = r.get<uint32_t>();
  return true;
}

bool decode(const GroundFrame& f, MissionItemReached& m) {
  if (!is(f, msg::kMissionItemReached)) return false;
  Reader r(f.payload);
  m.seq = r.get<uint16_t>();
  return true;
}

}  // namespace telemetry
