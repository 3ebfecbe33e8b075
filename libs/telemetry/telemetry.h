// SPDX-License-Identifier: BSD-3-Clause
// telemetry.h - MAVLink 2 (and 1) framing for the telemetry link on USART1 (the XBee), so
// QGroundControl, MAVProxy and Mission Planner talk to this craft (docs/telemetry.md).
//
// What comes from the official message definitions (common.xml, via the npm package
// mavlink-mappings that the cross-check tests use): message ids, the wire order of fields
// (sorted by type size, largest first, extension fields appended in declaration order), payload
// lengths and each message's CRC_EXTRA. The tests check every encoded message field by field and
// CRC by CRC against node-mavlink, and every decoded one the other way round.
//
// Receive: Parser eats one byte at a time into its own fixed buffer and hands a frame out only
// after its CRC-16/MCRF4XX (with the message's CRC_EXTRA) passed. Dropped and counted: unknown
// message ids (no CRC_EXTRA to check them with) and signed frames (this firmware holds no key, so
// it cannot check a signature and will not act on an unchecked one), both consumed whole by
// their length byte; headers no sender writes (unknown incompatibility flags, a length the
// message cannot have), after which the parser hunts for the next STX at once; bad CRCs. After
// any torn or corrupted frame it is back in step within one maximum frame (280 bytes). A payload shorter than the message (MAVLink 2 zero truncation, or MAVLink 1
// without extension fields) is filled up with zeros.
//
// Transmit: encode() writes a whole frame into a caller buffer of kMaxFrameBytes; MAVLink 2
// frames have the trailing zero bytes of their payload cut (the first byte always stays), a
// MAVLink 1 frame carries the message without its extension fields. The library never touches
// the UART: the caller queues the frame only if it fits whole (a torn frame would cost the
// receiver the next one too).
#pragma once

#include <stdint.h>

namespace telemetry {

// ---- protocol constants (mavlink.io, serialization) ---------------------------------------------
constexpr uint8_t kStxV1 = 0xFE;
constexpr uint8_t kStxV2 = 0xFD;
constexpr uint8_t kHeaderBytesV1 = 6;   // STX len seq sysid compid msgid
constexpr uint8_t kHeaderBytesV2 = 10;  // STX len incompat compat seq sysid compid msgid[3]
constexpr uint8_t kChecksumBytes = 2;
constexpr uint8_t kSignatureBytes = 13;
constexpr uint8_t kIncompatSigned = 0x01;  // MAVLINK_IFLAG_SIGNED

enum class Version : uint8_t { kV1 = 1, kV2 = 2 };

// CRC-16/MCRF4XX (the "X.25" accumulate of the MAVLink libraries), seed 0xFFFF.
constexpr uint16_t kCrcSeed = 0xFFFF;
uint16_t crc_accumulate(uint8_t byte, uint16_t crc);

// ---- messages (ids, lengths and CRC_EXTRA: common.xml through mavlink-mappings) -----------------
namespace msg {
constexpr uint8_t kHeartbeat = 0;
constexpr uint8_t kSysStatus = 1;
constexpr uint8_t kParamRequestRead = 20;
constexpr uint8_t kParamRequestList = 21;
constexpr uint8_t kParamValue = 22;
constexpr uint8_t kParamSet = 23;
constexpr uint8_t kGpsRawInt = 24;
constexpr uint8_t kAttitude = 30;
constexpr uint8_t kGlobalPositionInt = 33;
constexpr uint8_t kServoOutputRaw = 36;
constexpr uint8_t kMissionCurrent = 42;
constexpr uint8_t kMissionRequestList = 43;
constexpr uint8_t kMissionCount = 44;
constexpr uint8_t kMissionClearAll = 45;
constexpr uint8_t kMissionItemReached = 46;
constexpr uint8_t kMissionAck = 47;
constexpr uint8_t kMissionRequestInt = 51;
constexpr uint8_t kRcChannels = 65;
constexpr uint8_t kMissionItemInt = 73;
constexpr uint8_t kCommandLong = 76;
constexpr uint8_t kCommandAck = 77;
constexpr uint8_t kStatustext = 253;
}  // namespace msg

// What the framing needs to know of one message. base_length is the MAVLink 1 payload (no
// extension fields), full_length the MAVLink 2 one; crc_extra covers the base fields only.
struct MessageInfo {
  uint8_t id;
  uint8_t base_length;
  uint8_t full_length;
  uint8_t crc_extra;
  uint8_t received;  // 1 if Parser accepts it (what a ground station sends us)
};
// The entry for `id`, copied out of flash; false if the id is not one this library knows.
bool message_info(uint32_t id, MessageInfo* info);

constexpr uint8_t kMaxPayloadBytes = 54;  // STATUSTEXT, the longest message sent
constexpr uint8_t kMaxFrameBytes = kHeaderBytesV2 + kMaxPayloadBytes + kChecksumBytes;  // 66
constexpr uint8_t kMaxReceivedPayloadBytes = 38;  // MISSION_ITEM_INT, the longest one received

// MAV_* enumeration values used here (common.xml).
constexpr uint8_t kMavTypeQuadrotor = 2;           // MAV_TYPE_QUADROTOR
constexpr uint8_t kMavTypeGcs = 6;                 // MAV_TYPE_GCS
constexpr uint8_t kMavAutopilotGeneric = 0;        // MAV_AUTOPILOT_GENERIC
constexpr uint8_t kModeFlagCustomModeEnabled = 1;  // MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
constexpr uint8_t kModeFlagStabilizeEnabled = 16;  // MAV_MODE_FLAG_STABILIZE_ENABLED
constexpr uint8_t kModeFlagManualInputEnabled = 64;
constexpr uint8_t kModeFlagSafetyArmed = 128;  // MAV_MODE_FLAG_SAFETY_ARMED
enum class MavState : uint8_t {                // MAV_STATE
  kBoot = 1,
  kCalibrating = 2,
  kStandby = 3,
  kActive = 4,
  kCritical = 5,
  kEmergency = 6,
};
constexpr uint8_t kMavlinkVersion = 3;  // HEARTBEAT.mavlink_version, fixed by the spec
enum class Severity : uint8_t {         // MAV_SEVERITY
  kEmergency = 0,
  kAlert = 1,
  kCritical = 2,
  kError = 3,
  kWarning = 4,
  kNotice = 5,
  kInfo = 6,
  kDebug = 7,
};
constexpr uint8_t kParamTypeReal32 = 9;  // MAV_PARAM_TYPE_REAL32
constexpr uint8_t kParamIdChars = 16;
constexpr uint8_t kStatustextChars = 50;

// Sent messages. Field names are MAVLink's; units as the message definition gives them.
struct Heartbeat {
  uint32_t custom_mode;
  uint8_t type;           // MAV_TYPE
  uint8_t autopilot;      // MAV_AUTOPILOT
  uint8_t base_mode;      // MAV_MODE_FLAG bits
  uint8_t system_status;  // MAV_STATE
};
// This craft's HEARTBEAT: a quadrotor, MAV_MODE_FLAG_SAFETY_ARMED while armed, custom_mode the
// flight mode number.
Heartbeat quadrotor_heartbeat(bool armed, uint32_t custom_mode, MavState state);

struct SysStatus {
  uint32_t sensors_present;  // MAV_SYS_STATUS_SENSOR bits
  uint32_t sensors_enabled;
  uint32_t sensors_health;
  uint16_t load_permille;  // main loop load, 0..1000
  uint16_t voltage_battery_mv;
  int16_t current_battery_ca;  // 10 mA units, -1: not measured
  uint16_t drop_rate_comm_centipercent;
  uint16_t errors_comm;
  uint16_t errors_count[4];
  int8_t battery_remaining_pct;  // -1: not estimated
};

struct Attitude {
  uint32_t time_boot_ms;
  float roll_rad, pitch_rad, yaw_rad;
  float rollspeed_rad_s, pitchspeed_rad_s, yawspeed_rad_s;
};

struct GpsRawInt {
  uint64_t time_usec;
  int32_t lat_e7, lon_e7;      // 1e-7 degree
  int32_t alt_mm;              // above mean sea level
  uint16_t eph, epv;           // HDOP, VDOP x100 (UINT16_MAX: unknown)
  uint16_t vel_cm_s;           // ground speed (UINT16_MAX: unknown)
  uint16_t cog_cdeg;           // course over ground, 0.01 degree (UINT16_MAX: unknown)
  uint8_t fix_type;            // GPS_FIX_TYPE
  uint8_t satellites_visible;  // 255: unknown
  // extensions
  int32_t alt_ellipsoid_mm;
  uint32_t h_acc_mm, v_acc_mm, vel_acc_mm_s, hdg_acc_degE5;
  uint16_t yaw_cdeg;  // 0: not available
};

struct GlobalPositionInt {
  uint32_t time_boot_ms;
  int32_t lat_e7, lon_e7;
  int32_t alt_mm;                     // above mean sea level
  int32_t relative_alt_mm;            // above home
  int16_t vx_cm_s, vy_cm_s, vz_cm_s;  // north, east, down
  uint16_t hdg_cdeg;                  // UINT16_MAX: unknown
};

constexpr uint8_t kRcChannelCount = 18;
struct RcChannels {
  uint32_t time_boot_ms;
  uint16_t chan_raw_us[kRcChannelCount];  // UINT16_MAX: unused
  uint8_t chancount;
  uint8_t rssi;  // 0..254, 255: unknown
};

constexpr uint8_t kServoCount = 16;
struct ServoOutputRaw {
  uint32_t time_usec;                  // wraps (uint32 in the message)
  uint16_t servo_raw_us[kServoCount];  // 9..16 are extension fields
  uint8_t port;
};

struct Statustext {
  Severity severity;
  const char* text;    // NUL-terminated, up to kStatustextChars used (longer is cut)
  bool text_in_flash;  // text is a PSTR (program memory on the AVR)
  uint16_t id;         // extension: chunk group (0: single chunk)
  uint8_t chunk_seq;   // extension
};

struct ParamValue {
  const char* param_id;  // NUL-terminated, up to kParamIdChars used
  float param_value;
  uint8_t param_type;  // MAV_PARAM_TYPE
  uint16_t param_count;
  uint16_t param_index;
};

struct CommandAck {
  uint16_t command;  // MAV_CMD
  uint8_t result;    // MAV_RESULT
  uint8_t progress;  // extensions
  int32_t result_param2;
  uint8_t target_system;
  uint8_t target_component;
};

// The sending side of a link: ids this craft speaks with, the running sequence number and the
// protocol version in use (VersionPolicy decides it).
struct Sender {
  uint8_t system_id = 1;
  uint8_t component_id = 1;  // MAV_COMP_ID_AUTOPILOT1
  uint8_t sequence = 0;
  Version version = Version::kV2;
};

// Each writes one whole frame into `frame`, advances the sequence number and returns the frame's
// length in bytes (never 0, never more than kMaxFrameBytes).
uint8_t encode(Sender& s, const Heartbeat& m, uint8_t* frame);
uint8_t encode(Sender& s, const SysStatus& m, uint8_t* frame);
uint8_t encode(Sender& s, const Attitude& m, uint8_t* frame);
uint8_t encode(Sender& s, const GpsRawInt& m, uint8_t* frame);
uint8_t encode(Sender& s, const GlobalPositionInt& m, uint8_t* frame);
uint8_t encode(Sender& s, const RcChannels& m, uint8_t* frame);
uint8_t encode(Sender& s, const ServoOutputRaw& m, uint8_t* frame);
uint8_t encode(Sender& s, const Statustext& m, uint8_t* frame);
uint8_t encode(Sender& s, const ParamValue& m, uint8_t* frame);
uint8_t encode(Sender& s, const CommandAck& m, uint8_t* frame);

// ---- receive ------------------------------------------------------------------------------------
struct Frame {
  uint32_t message_id;
  uint8_t system_id;
  uint8_t component_id;
  uint8_t sequence;
  Version version;
  uint8_t length;                             // payload bytes on the wire (before zero filling)
  uint8_t payload[kMaxReceivedPayloadBytes];  // zero-filled up to the message's full length
};

struct ParserStats {
  uint16_t frames;  // passed the CRC and handed out
  uint16_t bad_crc;
  uint16_t unknown_id;     // not a message this craft receives
  uint16_t bad_length;     // a length the message cannot have: header dropped, STX hunted
  uint16_t signed_frames;  // signed: consumed and dropped (no key to check them)
  uint16_t bad_flags;      // unknown incompatibility flags: header dropped, STX hunted
  uint16_t noise_bytes;    // bytes outside any frame
};

class Parser {
 public:
  Parser() { reset(); }
  void reset();
  // Feeds one received byte; true when it completed a frame that passed its CRC. frame() then
  // holds it until the next feed().
  bool feed(uint8_t byte);
  const Frame& frame() const { return frame_; }
  const ParserStats& stats() const { return stats_; }

 private:
  enum class State : uint8_t {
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
    kCrcLow,
    kCrcHigh,
    kSkip,
  };
  void header_done();
  void skip_rest(uint16_t* counter);

  Frame frame_;
  ParserStats stats_;
  State state_;
  uint8_t incompat_;
  uint8_t received_;  // payload bytes so far
  uint8_t crc_extra_;
  uint8_t full_length_;
  uint16_t crc_;
  uint16_t skip_;  // bytes left of a frame being consumed unread
};

// Received messages: each decode() returns false (and leaves `m` alone) if the frame holds
// another message. Text fields come out NUL-terminated.
struct ParamRequestList {
  uint8_t target_system, target_component;
};
struct ParamRequestRead {
  uint8_t target_system, target_component;
  char param_id[kParamIdChars + 1];
  int16_t param_index;  // -1: look up by param_id
};
struct ParamSet {
  uint8_t target_system, target_component;
  char param_id[kParamIdChars + 1];
  float param_value;
  uint8_t param_type;
};
struct CommandLong {
  uint8_t target_system, target_component;
  uint16_t command;  // MAV_CMD
  uint8_t confirmation;
  float param[7];  // param1..param7
};
struct GcsHeartbeat {
  uint8_t type, autopilot, base_mode, system_status, mavlink_version;
  uint32_t custom_mode;
};
// The mission protocol (mavlink.io, mission microservice): MISSION_ITEM_INT, MISSION_COUNT,
// MISSION_REQUEST_INT and MISSION_ACK go both ways (upload and download), the list and clear
// requests come from the ground, MISSION_CURRENT and MISSION_ITEM_REACHED go to it.
struct MissionCount {
  uint8_t target_system, target_component;
  uint16_t count;
  uint8_t mission_type;  // MAV_MISSION_TYPE (0: mission)
  uint32_t opaque_id;
};
struct MissionItemInt {
  uint8_t target_system, target_component;
  uint16_t seq;
  uint8_t frame;     // MAV_FRAME
  uint16_t command;  // MAV_CMD (16: NAV_WAYPOINT)
  uint8_t current, autocontinue;
  float param[4];  // param1..param4
  int32_t x, y;    // latitude, longitude in 1e-7 degree (global frames)
  float z;         // altitude, m
  uint8_t mission_type;
};
struct MissionRequestInt {
  uint8_t target_system, target_component;
  uint16_t seq;
  uint8_t mission_type;
};
struct MissionAck {
  uint8_t target_system, target_component;
  uint8_t type;  // MAV_MISSION_RESULT
  uint8_t mission_type;
  uint32_t opaque_id;
};
struct MissionRequestList {
  uint8_t target_system, target_component, mission_type;
};
struct MissionClearAll {
  uint8_t target_system, target_component, mission_type;
};
struct MissionCurrent {
  uint16_t seq;
  uint16_t total;  // extensions
  uint8_t mission_state, mission_mode;
  uint32_t mission_id, fence_id, rally_points_id;
};
struct MissionItemReached {
  uint16_t seq;
};

uint8_t encode(Sender& s, const MissionCount& m, uint8_t* frame);
uint8_t encode(Sender& s, const MissionItemInt& m, uint8_t* frame);
uint8_t encode(Sender& s, const MissionRequestInt& m, uint8_t* frame);
uint8_t encode(Sender& s, const MissionAck& m, uint8_t* frame);
uint8_t encode(Sender& s, const MissionCurrent& m, uint8_t* frame);
uint8_t encode(Sender& s, const MissionItemReached& m, uint8_t* frame);
bool decode(const Frame& f, MissionCount& m);
bool decode(const Frame& f, MissionItemInt& m);
bool decode(const Frame& f, MissionRequestInt& m);
bool decode(const Frame& f, MissionAck& m);
bool decode(const Frame& f, MissionRequestList& m);
bool decode(const Frame& f, MissionClearAll& m);

bool decode(const Frame& f, ParamRequestList& m);
bool decode(const Frame& f, ParamRequestRead& m);
bool decode(const Frame& f, ParamSet& m);
bool decode(const Frame& f, CommandLong& m);
bool decode(const Frame& f, GcsHeartbeat& m);

// Which version to send: MAVLink 2 unless the peer speaks only 1. A ground station that starts in
// MAVLink 1 (QGroundControl does) moves to 2 once it hears 2, so the craft falls back to 1 only
// after kV1FramesToFallBack good MAVLink 1 frames in a row with no MAVLink 2 frame among them
// (about 5 s of 1 Hz heartbeats); any good MAVLink 2 frame switches it back.
class VersionPolicy {
 public:
  static constexpr uint8_t kV1FramesToFallBack = 5;
  void on_frame(Version received);
  Version version() const { return version_; }

 private:
  Version version_ = Version::kV2;
  uint8_t v1_in_a_row_ = 0;
};

// ---- the craft in MAVLink's words ----------------------------------------------------------------
// MAV_SYS_STATUS_SENSOR bits (common.xml).
constexpr uint32_t kSensor3dGyro = 1UL << 0;
constexpr uint32_t kSensor3dAccel = 1UL << 1;
constexpr uint32_t kSensor3dMag = 1UL << 2;
constexpr uint32_t kSensorAbsolutePressure = 1UL << 3;
constexpr uint32_t kSensorGps = 1UL << 5;
constexpr uint32_t kSensorMotorOutputs = 1UL << 15;
constexpr uint32_t kSensorRcReceiver = 1UL << 16;
constexpr uint32_t kSensorAhrs = 1UL << 21;
constexpr uint32_t kSensorBattery = 1UL << 25;

struct CraftStatus {
  bool armed;
  bool failsafe;         // a failsafe flies the craft (hold or descend)
  bool gyro_calibrated;  // false: still calibrating at start-up
  bool rc_link;
  uint8_t sensors_present;  // quad::SensorBit: found at start-up
  uint8_t sensors_healthy;  // quad::SensorBit: answering now
  uint16_t load_permille;   // main loop busy time / period
  float battery_v;
  int8_t battery_remaining_pct;  // -1: not estimated
  uint16_t errors_comm;          // receive frames dropped on this link
};
// BOOT while the gyro calibrates, CRITICAL in a failsafe, ACTIVE armed, STANDBY otherwise.
MavState mav_state(const CraftStatus& c);
SysStatus sys_status(const CraftStatus& c);

// ---- STATUSTEXT notices ---------------------------------------------------------------------------
// A STATUSTEXT's text put together from pieces (names of refusal reasons in program memory on
// the AVR), cut at kStatustextChars.
class TextBuilder {
 public:
  TextBuilder() { text_[0] = '\0'; }
  void add(const char* s, bool in_flash);
  const char* text() const { return text_; }
  uint8_t length() const { return length_; }

 private:
  char text_[kStatustextChars + 1];
  uint8_t length_ = 0;
};

// What the ground station should be told: an arming refusal when the refusal bits change to a
// new non-zero value, a failsafe when its reason changes to a new non-zero one. A notice stays
// pending until sent (a full ring delays it, never loses it); a newer one of the same kind
// replaces it.
class Notices {
 public:
  void observe(uint32_t refusal_bits, uint8_t failsafe_reason);
  bool refusal_pending() const { return refusal_pending_; }
  bool failsafe_pending() const { return failsafe_pending_; }
  uint32_t refusal_bits() const { return refusal_; }
  uint8_t failsafe_reason() const { return failsafe_; }
  void refusal_sent() { refusal_pending_ = false; }
  void failsafe_sent() { failsafe_pending_ = false; }

 private:
  uint32_t refusal_ = 0;
  uint8_t failsafe_ = 0;
  bool refusal_pending_ = false;
  bool failsafe_pending_ = false;
};

// ---- streams and the byte budget -----------------------------------------------------------------
// A serial link at `baud` (8N1) carries baud / 10 bytes a second. Streams get kStreamSharePct of
// that, the rest stays free for replies (PARAM_VALUE, COMMAND_ACK, STATUSTEXT). Essential streams
// (HEARTBEAT: ground stations drop a link after a few seconds without one) keep their rate; the
// others share what is left, all slowed by one factor when their wanted rates do not fit.
constexpr uint8_t kStreamSharePct = 80;
constexpr uint8_t kMaxStreams = 8;

struct StreamSpec {
  uint8_t frame_bytes;  // the longest frame the stream sends (MAVLink 2, untruncated)
  uint8_t wanted_hz;    // 1..100
  bool essential;
};

class StreamScheduler {
 public:
  static constexpr uint8_t kNone = 0xFF;
  // Plans the periods; false (nothing planned) if the essential streams alone exceed the budget,
  // a rate is 0 or there are more than kMaxStreams. `specs` must outlive the scheduler.
  bool plan(uint32_t baud, const StreamSpec* specs, uint8_t count, uint32_t now_ms);
  uint16_t period_ms(uint8_t stream) const { return period_ms_[stream]; }
  uint32_t budget_bytes_per_s() const { return budget_; }
  uint32_t planned_bytes_per_s() const;  // at the planned periods, frames at their longest
  // The most overdue stream whose frame fits in `tx_space` bytes, marked sent; kNone if none is
  // due or the due one does not fit yet (it waits, counted in deferred(): nothing is torn).
  uint8_t next(uint32_t now_ms, uint8_t tx_space);
  uint16_t deferred() const { return deferred_; }

 private:
  const StreamSpec* specs_ = nullptr;
  uint8_t count_ = 0;
  uint32_t budget_ = 0;
  uint16_t deferred_ = 0;
  uint16_t period_ms_[kMaxStreams] = {};
  uint32_t due_ms_[kMaxStreams] = {};
};

// Counts what the link sent and what it dropped: a frame goes out whole or not at all.
struct TxStats {
  uint16_t frames;
  uint16_t dropped;  // did not fit in the transmit ring
};
// True if a frame of `frame_bytes` fits in `tx_space` (then queue it); counts either way.
bool admit_frame(TxStats& stats, uint8_t frame_bytes, uint8_t tx_space);

}  // namespace telemetry

// The ground station's side (host tools): ground.h.
#include "ground.h"  // IWYU pragma: export
