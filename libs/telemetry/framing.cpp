// SPDX-License-Identifier: BSD-3-Clause
// framing.cpp - CRC, the message table, frame assembly, the receive parser and the version policy.
#include <string.h>

#include "hal/progmem.h"
#include "telemetry.h"
#include "wire.h"

namespace telemetry {

uint16_t crc_accumulate(uint8_t byte, uint16_t crc) {
  uint8_t t = (uint8_t)(byte ^ (uint8_t)(crc & 0xFF));
  t = (uint8_t)(t ^ (uint8_t)(t << 4));
  return (uint16_t)((crc >> 8) ^ ((uint16_t)t << 8) ^ ((uint16_t)t << 3) ^ (t >> 4));
}

namespace {

// id, MAVLink 1 length, MAVLink 2 length, CRC_EXTRA, received. Sorted by id. Values from
// common.xml via mavlink-mappings; tests/telemetry checks each against the package.
const MessageInfo kMessages[] PROGMEM = {
    {msg::kHeartbeat, 9, 9, 50, 1},
    {msg::kSysStatus, 31, 43, 124, 0},
    {msg::kParamRequestRead, 20, 20, 214, 1},
    {msg::kParamRequestList, 2, 2, 159, 1},
    {msg::kParamValue, 25, 25, 220, 0},
    {msg::kParamSet, 23, 23, 168, 1},
    {msg::kGpsRawInt, 30, 52, 24, 0},
    {msg::kAttitude, 28, 28, 39, 0},
    {msg::kGlobalPositionInt, 28, 28, 104, 0},
    {msg::kServoOutputRaw, 21, 37, 222, 0},
    {msg::kMissionCurrent, 2, 18, 28, 0},
    {msg::kMissionRequestList, 2, 3, 132, 1},
    {msg::kMissionCount, 4, 9, 221, 1},
    {msg::kMissionClearAll, 2, 3, 232, 1},
    {msg::kMissionItemReached, 2, 2, 11, 0},
    {msg::kMissionAck, 3, 8, 153, 1},
    {msg::kMissionRequestInt, 4, 5, 196, 1},
    {msg::kRcChannels, 42, 42, 118, 0},
    {msg::kMissionItemInt, 37, 38, 38, 1},
    {msg::kCommandLong, 33, 33, 152, 1},
    {msg::kCommandAck, 3, 10, 143, 0},
    {msg::kStatustext, 51, 54, 83, 0},
};
constexpr uint8_t kMessageCount = sizeof(kMessages) / sizeof(kMessages[0]);

}  // namespace

bool message_info(uint32_t id, MessageInfo* info) {
  if (id > 0xFF) return false;
  for (uint8_t i = 0; i < kMessageCount; ++i) {
    if (pgm_read_byte(&kMessages[i].id) == (uint8_t)id) {
      memcpy_P(info, &kMessages[i], sizeof(MessageInfo));
      return true;
    }
  }
  return false;
}

namespace wire {

uint8_t finish(Sender& s, uint8_t id, uint8_t* frame) {
  MessageInfo info = {};
  message_info(id, &info);  // every caller passes an id of the table
  uint8_t length;
  uint8_t header;
  if (s.version == Version::kV1) {
    // The payload was written at the MAVLink 2 offset; MAVLink 1 has a 4-byte shorter header and
    // no extension fields.
    length = info.base_length;
    header = kHeaderBytesV1;
    memmove(frame + kHeaderBytesV1, frame + kHeaderBytesV2, length);
    frame[0] = kStxV1;
    frame[1] = length;
    frame[2] = s.sequence;
    frame[3] = s.system_id;
    frame[4] = s.component_id;
    frame[5] = id;
  } else {
    length = info.full_length;
    // Zero truncation (MAVLink 2): trailing zero bytes are not sent; the first byte always is.
    while (length > 1 && frame[kHeaderBytesV2 + length - 1] == 0) --length;
    header = kHeaderBytesV2;
    frame[0] = kStxV2;
    frame[1] = length;
    frame[2] = 0;  // incompat_flags: not signed
    frame[3] = 0;  // compat_flags
    frame[4] = s.sequence;
    frame[5] = s.system_id;
    frame[6] = s.component_id;
    frame[7] = id;
    frame[8] = 0;
    frame[9] = 0;
  }
  uint16_t crc = kCrcSeed;
  const uint8_t end = (uint8_t)(header + length);
  for (uint8_t i = 1; i < end; ++i) crc = crc_accumulate(frame[i], crc);
  crc = crc_accumulate(info.crc_extra, crc);
  frame[end] = (uint8_t)(crc & 0xFF);
  frame[end + 1] = (uint8_t)(crc >> 8);
  ++s.sequence;
  return (uint8_t)(end + kChecksumBytes);
}

}  // namespace wire

// ---- Parser -------------------------------------------------------------------------------------

void Parser::reset() {
  memset(&frame_, 0, sizeof(frame_));
  memset(&stats_, 0, sizeof(stats_));
  state_ = State::kIdle;
  incompat_ = 0;
  received_ = 0;
  crc_extra_ = 0;
  full_length_ = 0;
  crc_ = kCrcSeed;
  skip_ = 0;
}

// Counts the frame under `counter` and consumes what is left of it (payload, CRC and signature)
// without looking at it.
void Parser::skip_rest(uint16_t* counter) {
  ++*counter;
  skip_ = (uint16_t)(frame_.length + kChecksumBytes);
  if (incompat_ & kIncompatSigned) skip_ = (uint16_t)(skip_ + kSignatureBytes);
  state_ = State::kSkip;
}

// A header that no sender writes (unknown incompatibility flags, a length the message cannot
// have) is more likely a false STX in noise or a torn frame than a frame: the parser hunts for
// the next STX from the following byte instead of trusting its length byte, as the MAVLink C
// library does. Unknown ids and signed frames are real frames and are consumed by their length.
void Parser::header_done() {
  MessageInfo info;
  if (frame_.version == Version::kV2 && (incompat_ & (uint8_t)~kIncompatSigned) != 0) {
    ++stats_.bad_flags;
    state_ = State::kIdle;
    return;
  }
  if (frame_.version == Version::kV2 && (incompat_ & kIncompatSigned) != 0) {
    skip_rest(&stats_.signed_frames);
    return;
  }
  if (!message_info(frame_.message_id, &info) || !info.received) {
    skip_rest(&stats_.unknown_id);
    return;
  }
  // MAVLink 1 is never truncated: at least the base fields (the spec's sender stops there; some,
  // node-mavlink among them, append the extensions). MAVLink 2 keeps at least the first byte.
  // Neither may be longer than the message with all extensions this library knows of.
  const uint8_t shortest = frame_.version == Version::kV1 ? info.base_length : 1;
  const bool length_ok = frame_.length >= shortest && frame_.length <= info.full_length;
  if (!length_ok) {
    ++stats_.bad_length;
    state_ = State::kIdle;
    return;
  }
  crc_extra_ = info.crc_extra;
  full_length_ = info.full_length;
  received_ = 0;
  state_ = State::kPayload;  // length_ok: at least one byte
}

bool Parser::feed(uint8_t byte) {
  switch (state_) {
    case State::kIdle:
      if (byte == kStxV2 || byte == kStxV1) {
        frame_.version = byte == kStxV2 ? Version::kV2 : Version::kV1;
        crc_ = kCrcSeed;
        incompat_ = 0;
        state_ = State::kLength;
      } else {
        ++stats_.noise_bytes;
      }
      return false;
    case State::kSkip:
      if (--skip_ == 0) state_ = State::kIdle;
      return false;
    case State::kCrcLow:
      state_ = (uint8_t)(crc_ & 0xFF) == byte ? State::kCrcHigh : State::kIdle;
      if (state_ == State::kIdle) ++stats_.bad_crc;
      return false;
    case State::kCrcHigh:
      state_ = State::kIdle;
      if ((uint8_t)(crc_ >> 8) != byte) {
        ++stats_.bad_crc;
        return false;
      }
      // Only now is the frame trusted: fill what truncation cut (and, for MAVLink 1, the
      // extension fields it cannot carry) with zeros.
      memset(frame_.payload + frame_.length, 0, (size_t)(full_length_ - frame_.length));
      ++stats_.frames;
      return true;
    default: break;
  }
  crc_ = crc_accumulate(byte, crc_);
  switch (state_) {
    case State::kLength:
      frame_.length = byte;
      state_ = frame_.version == Version::kV2 ? State::kIncompat : State::kSequence;
      break;
    case State::kIncompat:
      incompat_ = byte;
      state_ = State::kCompat;
      break;
    case State::kCompat: state_ = State::kSequence; break;
    case State::kSequence:
      frame_.sequence = byte;
      state_ = State::kSystem;
      break;
    case State::kSystem:
      frame_.system_id = byte;
      state_ = State::kComponent;
      break;
    case State::kComponent:
      frame_.component_id = byte;
      state_ = State::kId0;
      break;
    case State::kId0:
      frame_.message_id = byte;
      if (frame_.version == Version::kV1) {
        header_done();
      } else {
        state_ = State::kId1;
      }
      break;
    case State::kId1:
      frame_.message_id |= (uint32_t)byte << 8;
      state_ = State::kId2;
      break;
    case State::kId2:
      frame_.message_id |= (uint32_t)byte << 16;
      header_done();
      break;
    case State::kPayload:
      frame_.payload[received_++] = byte;
      if (received_ == frame_.length) {
        crc_ = crc_accumulate(crc_extra_, crc_);
        state_ = State::kCrcLow;
      }
      break;
    default: state_ = State::kIdle; break;
  }
  return false;
}

// ---- VersionPolicy ------------------------------------------------------------------------------

void VersionPolicy::on_frame(Version received) {
  if (received == Version::kV2) {
    version_ = Version::kV2;
    v1_in_a_row_ = 0;
    return;
  }
  if (v1_in_a_row_ < kV1FramesToFallBack) ++v1_in_a_row_;
  if (v1_in_a_row_ >= kV1FramesToFallBack) version_ = Version::kV1;
}

}  // namespace telemetry
