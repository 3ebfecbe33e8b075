// SPDX-License-Identifier: BSD-3-Clause
// log_format.h - the binary flight log: 512-byte blocks of self-describing records
// (docs/logging.md is the reader's description; this header is the writer's).
//
// Block (format version 1), little-endian:
//   0  u32 magic 'Q','L','O','G'      4 u8 version   5 u8 flags (kBlockSchema: schema records)
//   6  u16 used payload bytes         8 u32 session (the same in every block of one file)
//   12 u32 sequence (0, 1, 2, ... within the file)   16 u32 rows dropped before this block
//   20 .. 20+used  records            510 u16 CRC16-CCITT over bytes 0..509, high byte first
// A reader keeps blocks while magic, version, session, the next sequence number and the CRC
// hold: that is the valid prefix; whatever follows (a torn block, stale blocks of an older file
// in the same clusters, erased blocks) is dropped and reported.
//
// Records start with their type byte; the length of each type is given by its FMT record, so a
// reader skips types it does not know. The schema (FMT + COL records, ArduPilot FMT / PX4 ULog
// style) is the first blocks of every file: each column has a name (unit in the name, as in the
// code), a storage type ('B' u8, 'H' u16, 'I' u32, 'b' i8, 'h' i16, 'i' i32, 'f' float), a scale
// (value = raw * scale) and a unit. Adding a column is adding a line to a list below; a reader
// built for version 1 reads it without change.
#pragma once

#include <stddef.h>
#include <stdint.h>

namespace logger {
namespace format {

constexpr uint16_t kBlockBytes = 512;
constexpr uint32_t kMagic = 0x474F4C51UL;  // "QLOG"
constexpr uint8_t kVersion = 1;
constexpr uint8_t kBlockSchema = 1u << 0;
constexpr uint16_t kHeaderBytes = 20;
constexpr uint16_t kCrcOffset = 510;
constexpr uint16_t kPayloadBytes = kCrcOffset - kHeaderBytes;  // 490: 7 rows of 70 bytes

// Record type bytes.
constexpr uint8_t kRecordRow = 0x01;     // every control iteration
constexpr uint8_t kRecordGps = 0x02;     // every new GPS fix
constexpr uint8_t kRecordEvent = 0x03;   // arming, failsafes, sensor faults, reset cause, log trouble
constexpr uint8_t kRecordStatus = 0x04;  // once a second: stack low-water, drops, card figures
constexpr uint8_t kRecordHeight = 0x05;  // 10 Hz: the vertical estimate and setpoints (HGT)
constexpr uint8_t kRecordFmt = 0xF0;     // schema: a record type
constexpr uint8_t kRecordCol = 0xF1;     // schema: one column of a record type

constexpr uint8_t kNameChars = 14, kUnitChars = 8, kFmtNameChars = 8;

#if defined(__GNUC__)
#define QUAD_LOG_PACKED __attribute__((packed))
#else
#define QUAD_LOG_PACKED
#endif

struct QUAD_LOG_PACKED FmtRecord {
  uint8_t type;         // kRecordFmt
  uint8_t record_type;  // which type it describes
  uint8_t length;       // record bytes including the type byte
  uint8_t columns;
  char name[kFmtNameChars];  // NUL-padded
};
struct QUAD_LOG_PACKED ColRecord {
  uint8_t type;  // kRecordCol
  uint8_t record_type;
  uint8_t index;
  char storage;  // 'B' 'H' 'I' 'b' 'h' 'i' 'f'
  float scale;
  char name[kNameChars];
  char unit[kUnitChars];
};

// X(field, C type, storage char, scale, unit). One list per record type: the struct and the
// schema written to the card both come from it, so they cannot disagree.
#define QUAD_LOG_ROW_COLUMNS(X)                  \
  X(t_s, uint32_t, 'I', 1e-6f, "s")              \
  X(loop_cycles, uint16_t, 'H', 16.0f, "cycles") \
  X(overruns, uint16_t, 'H', 1.0f, "")           \
  X(state, uint8_t, 'B', 1.0f, "")               \
  X(refusal, uint16_t, 'H', 1.0f, "bits")        \
  X(flags, uint8_t, 'B', 1.0f, "bits")           \
  X(rc1_us, uint16_t, 'H', 1.0f, "us")           \
  X(rc2_us, uint16_t, 'H', 1.0f, "us")           \
  X(rc3_us, uint16_t, 'H', 1.0f, "us")           \
  X(rc4_us, uint16_t, 'H', 1.0f, "us")           \
  X(rc5_us, uint8_t, 'B', 8.0f, "us")            \
  X(rc6_us, uint16_t, 'H', 1.0f, "us")           \
  X(roll_sp_rad, int16_t, 'h', 1e-4f, "rad")     \
  X(pitch_sp_rad, int16_t, 'h', 1e-4f, "rad")    \
  X(yaw_rate_sp, int16_t, 'h', 1e-3f, "rad/s")   \
  X(collective_sp, int16_t, 'h', 1e-4f, "")      \
  X(script, int16_t, 'h', 1e-4f, "")             \
  X(script_axis, uint8_t, 'B', 1.0f, "")         \
  X(script_kind, uint8_t, 'B', 1.0f, "")         \
  X(roll_rad, int16_t, 'h', 1e-4f, "rad")        \
  X(pitch_rad, int16_t, 'h', 1e-4f, "rad")       \
  X(yaw_rad, int16_t, 'h', 1e-4f, "rad")         \
  X(p_rad_s, int16_t, 'h', 1e-3f, "rad/s")       \
  X(q_rad_s, int16_t, 'h', 1e-3f, "rad/s")       \
  X(r_rad_s, int16_t, 'h', 1e-3f, "rad/s")       \
  X(ax_m_s2, int16_t, 'h', 2e-3f, "m/s2")        \
  X(ay_m_s2, int16_t, 'h', 2e-3f, "m/s2")        \
  X(az_m_s2, int16_t, 'h', 2e-3f, "m/s2")        \
  X(u1, int16_t, 'h', 1e-4f, "")                 \
  X(u2, int16_t, 'h', 1e-4f, "")                 \
  X(u3, int16_t, 'h', 1e-4f, "")                 \
  X(u4, int16_t, 'h', 1e-4f, "")                 \
  X(esc1_us, uint16_t, 'H', 1.0f, "us")          \
  X(esc2_us, uint16_t, 'H', 1.0f, "us")          \
  X(esc3_us, uint16_t, 'H', 1.0f, "us")          \
  X(esc4_us, uint16_t, 'H', 1.0f, "us")

// HGT: its own 10 Hz record rather than ROW columns, so ROW stays 70 bytes (7 a block) and the
// 4-block ring still rides out a 200 ms card stall (the height's own bandwidth is ~1 Hz).
#define QUAD_LOG_HEIGHT_COLUMNS(X)            \
  X(t_s, uint32_t, 'I', 1e-6f, "s")           \
  X(height_m, int16_t, 'h', 1e-2f, "m")       \
  X(climb_m_s, int16_t, 'h', 1e-3f, "m/s")    \
  X(height_sp_m, int16_t, 'h', 1e-2f, "m")    \
  X(climb_sp_m_s, int16_t, 'h', 1e-3f, "m/s") \
  X(hover_u1, int16_t, 'h', 1e-4f, "")        \
  X(u1, int16_t, 'h', 1e-4f, "")              \
  X(vflags, uint8_t, 'B', 1.0f, "bits")

// HGT vflags: bit 0 height estimate valid, 1 altitude hold flying, 2 landed (landing detector),
// bits 4-5 the setpoints' quad::VerticalMode (0 collective, 1 altitude, 2 climb rate).
constexpr uint8_t kVflagHeightValid = 1u << 0, kVflagAltHold = 1u << 1, kVflagLanded = 1u << 2;
constexpr uint8_t kVflagModeShift = 4;

#define QUAD_LOG_GPS_COLUMNS(X)              \
  X(t_s, uint32_t, 'I', 1e-6f, "s")          \
  X(lat_deg, int32_t, 'i', 1e-7f, "deg")     \
  X(lon_deg, int32_t, 'i', 1e-7f, "deg")     \
  X(alt_m, int32_t, 'i', 1e-3f, "m")         \
  X(speed_m_s, uint16_t, 'H', 0.01f, "m/s")  \
  X(course_deg, uint16_t, 'H', 0.01f, "deg") \
  X(hdop, uint16_t, 'H', 0.01f, "")          \
  X(satellites, uint8_t, 'B', 1.0f, "")      \
  X(fix_quality, uint8_t, 'B', 1.0f, "")

#define QUAD_LOG_EVENT_COLUMNS(X)   \
  X(t_s, uint32_t, 'I', 1e-6f, "s") \
  X(event, uint8_t, 'B', 1.0f, "")  \
  X(a, uint16_t, 'H', 1.0f, "")     \
  X(b, uint32_t, 'I', 1.0f, "")

#define QUAD_LOG_STATUS_COLUMNS(X)            \
  X(t_s, uint32_t, 'I', 1e-6f, "s")           \
  X(stack_free, uint16_t, 'H', 1.0f, "bytes") \
  X(rows_dropped, uint32_t, 'I', 1.0f, "")    \
  X(card_errors, uint16_t, 'H', 1.0f, "")     \
  X(max_busy_ms, uint16_t, 'H', 1.0f, "ms")   \
  X(ring_max, uint8_t, 'B', 1.0f, "blocks")

#define QUAD_LOG_FIELD(name, ctype, storage, scale, unit) ctype name;
struct QUAD_LOG_PACKED Row {
  uint8_t type;  // kRecordRow
  QUAD_LOG_ROW_COLUMNS(QUAD_LOG_FIELD)
};
struct QUAD_LOG_PACKED Gps {
  uint8_t type;  // kRecordGps
  QUAD_LOG_GPS_COLUMNS(QUAD_LOG_FIELD)
};
struct QUAD_LOG_PACKED Event {
  uint8_t type;  // kRecordEvent
  QUAD_LOG_EVENT_COLUMNS(QUAD_LOG_FIELD)
};
struct QUAD_LOG_PACKED Status {
  uint8_t type;  // kRecordStatus
  QUAD_LOG_STATUS_COLUMNS(QUAD_LOG_FIELD)
};
struct QUAD_LOG_PACKED Height {
  uint8_t type;  // kRecordHeight
  QUAD_LOG_HEIGHT_COLUMNS(QUAD_LOG_FIELD)
};
#undef QUAD_LOG_FIELD
// Stored units per column unit (1 / scale), for the writer: a multiplication, not a division.
// NOLINTNEXTLINE(bugprone-macro-parentheses): `name` is the identifier being declared.
#define QUAD_LOG_PER_UNIT(name, ctype, storage, scale, unit) constexpr float name = 1.0f / (scale);
namespace row_per_unit {
QUAD_LOG_ROW_COLUMNS(QUAD_LOG_PER_UNIT)
}
namespace height_per_unit {
QUAD_LOG_HEIGHT_COLUMNS(QUAD_LOG_PER_UNIT)
}
#undef QUAD_LOG_PER_UNIT
// rc5_us (the programme switch) is kept to 8 us in a byte to make room for script_kind: 7 rows
// of 70 bytes fill a block, and the ring's 28 rows ride out a 200 ms card stall.
static_assert(sizeof(Row) == 70, "7 rows fill a block's payload");
static_assert(sizeof(ColRecord) == 30, "schema record size is part of the format");
static_assert(sizeof(FmtRecord) == 12, "schema record size is part of the format");

// Event codes (Event::event); a and b as noted.
enum EventCode : uint8_t {
  kEventBoot = 1,  // a: reset cause (MCUSR bits), b: log file number
  kEventArmed = 2,
  kEventDisarmed = 3,
  kEventFailsafe = 4,         // a: safety state entered
  kEventFailsafeEnd = 5,      // a: safety state entered
  kEventSensorFault = 6,      // a: healthy mask now, b: mask before
  kEventSensorRecovered = 7,  // a: healthy mask now, b: mask before
  kEventRcLost = 8,
  kEventRcRegained = 9,
  kEventScriptStart = 10,  // a: programme::Kind (1 chirp, 2 doublet, 3 mission), b: axis | item << 8
  kEventScriptStop = 11,   // a, b: as the start
};

// The schema as data, for the writer (flash on the AVR) and for tests.
struct ColumnSpec {
  char name[kNameChars];
  char unit[kUnitChars];
  char storage;
  float scale;
};
struct RecordSpec {
  uint8_t record_type;
  uint8_t length;
  char name[kFmtNameChars];
  const ColumnSpec* columns;  // program memory on the AVR
  uint8_t column_count;
};
extern const RecordSpec kRecords[];  // program memory on the AVR
extern const uint8_t kRecordCount;

// Value to its stored integer (value * per_unit), rounded, saturated to the type's range (NaN
// stores 0).
int16_t to_i16(float value, float per_unit);
uint16_t to_u16(float value, float per_unit);
uint8_t to_u8(float value, float per_unit);

// Header helpers (little-endian on every target).
void put_u16(uint8_t* p, uint16_t v);
void put_u32(uint8_t* p, uint32_t v);
uint16_t get_u16(const uint8_t* p);
uint32_t get_u32(const uint8_t* p);

// Writes the header and the CRC of a block whose payload holds `used` bytes (the rest zeroed).
void seal_block(uint8_t* block, uint8_t flags, uint16_t used, uint32_t session, uint32_t sequence,
                uint32_t rows_dropped);
// Whether a block is intact (magic, version, CRC); the caller checks session and sequence.
bool block_intact(const uint8_t* block);

}  // namespace format
}  // namespace logger
