// SPDX-License-Identifier: BSD-3-Clause
// ground.h - the ground station's side of the link (part of telemetry.h's API; host tools such
// as quad-link use it, the firmware does not): encoders for what a ground station sends
// (PARAM_REQUEST_LIST, PARAM_REQUEST_READ, PARAM_SET, COMMAND_LONG), a parser for everything the
// craft sends (payloads up to MAVLink's 255 bytes, any message id), and decoders for the craft's
// messages. docs/telemetry.md, "quad-link".
#pragma once

#include <stdint.h>

namespace telemetry {

// ---- encoders for a ground station ----------------------------------------------------------------
uint8_t encode(Sender& s, const ParamRequestList& m, uint8_t* frame);
uint8_t encode(Sender& s, const ParamRequestRead& m, uint8_t* frame);
uint8_t encode(Sender& s, const ParamSet& m, uint8_t* frame);
uint8_t encode(Sender& s, const CommandLong& m, uint8_t* frame);
uint8_t encode(Sender& s, const MissionClearAll& m, uint8_t* frame);

// ---- the ground's message table -------------------------------------------------------------------
// message_info() and, besides, messages a ground station or a bridge sees that this craft neither
// sends nor receives (MISSION_REQUEST, COMMAND_INT, SYSTEM_TIME, ...: QGroundControl sends some),
// so the bridge can check their CRC too. `received` is not meaningful here.
bool ground_message_info(uint32_t id, MessageInfo* info);
namespace msg {
constexpr uint8_t kMissionRequest = 40;  // the float variant, deprecated; some craft still send it
}

// ---- receive ---------------------------------------------------------------------------------------
constexpr uint16_t kMaxAnyPayloadBytes = 255;
struct GroundFrame {
  uint32_t message_id;
  uint8_t system_id;
  uint8_t component_id;
  uint8_t sequence;
  Version version;
  bool checked;                          // false: an id without a known CRC_EXTRA, so its CRC could not be checked
  uint8_t length;                        // payload bytes on the wire
  uint8_t payload[kMaxAnyPayloadBytes];  // zero-filled up to the message's full length
};

struct GroundParserStats {
  uint32_t frames;     // good CRC
  uint32_t unchecked;  // whole frames of ids without a known CRC_EXTRA (handed out, checked=false)
  uint32_t bad_crc;
  uint32_t bad_length;  // a length the (known) message cannot have
  uint32_t signed_frames;
  uint32_t noise_bytes;
};

// Like Parser, but for any message and payload length: a frame with a known id is handed out
// only after its CRC passed; one with an unknown id is handed out whole with checked = false
// (a bridge passes bytes on regardless; a client ignores such frames).
class GroundParser {
 public:
  GroundParser() { reset(); }
  void reset();
  bool feed(uint8_t byte);
  const GroundFrame& frame() const { return frame_; }
  const GroundParserStats& stats() const { return stats_; }

 private:
  void header_done();
  GroundFrame frame_;
  GroundParserStats stats_;
  uint8_t state_;
  uint8_t incompat_;
  uint16_t received_;
  uint16_t tail_;  // CRC (+ signature) bytes still to come
  uint8_t crc_extra_;
  uint8_t full_length_;
  uint16_t crc_;
  uint16_t wire_crc_;
};

// ---- the craft's messages, decoded -------------------------------------------------------------
struct ParamValueIn {
  char param_id[kParamIdChars + 1];
  float param_value;
  uint8_t param_type;
  uint16_t param_count;
  uint16_t param_index;
};
struct StatustextIn {
  uint8_t severity;  // MAV_SEVERITY
  char text[kStatustextChars + 1];
  uint16_t id;
  uint8_t chunk_seq;
};

bool decode(const GroundFrame& f, GcsHeartbeat& m);  // any HEARTBEAT (the craft's too)
bool decode(const GroundFrame& f, SysStatus& m);
bool decode(const GroundFrame& f, Attitude& m);
bool decode(const GroundFrame& f, GpsRawInt& m);
bool decode(const GroundFrame& f, GlobalPositionInt& m);
bool decode(const GroundFrame& f, ParamValueIn& m);
bool decode(const GroundFrame& f, CommandAck& m);
bool decode(const GroundFrame& f, StatustextIn& m);
bool decode(const GroundFrame& f, MissionCurrent& m);
bool decode(const GroundFrame& f, MissionItemReached& m);
// MISSION_REQUEST_INT, or the deprecated MISSION_REQUEST (same fields): either asks for an item.
bool decode(const GroundFrame& f, MissionRequestInt& m);
bool decode(const GroundFrame& f, MissionAck& m);

}  // namespace telemetry
