// SPDX-License-Identifier: BSD-3-Clause
#include "log_format.h"

#include <string.h>

#include "crc.h"
#include "hal/progmem.h"

namespace logger {
namespace format {
namespace {
#define QUAD_LOG_SPEC(name, ctype, storage, scale, unit) {#name, unit, storage, scale},
const ColumnSpec kRowColumns[] PROGMEM = {QUAD_LOG_ROW_COLUMNS(QUAD_LOG_SPEC)};
const ColumnSpec kGpsColumns[] PROGMEM = {QUAD_LOG_GPS_COLUMNS(QUAD_LOG_SPEC)};
const ColumnSpec kEventColumns[] PROGMEM = {QUAD_LOG_EVENT_COLUMNS(QUAD_LOG_SPEC)};
const ColumnSpec kStatusColumns[] PROGMEM = {QUAD_LOG_STATUS_COLUMNS(QUAD_LOG_SPEC)};
const ColumnSpec kHeightColumns[] PROGMEM = {QUAD_LOG_HEIGHT_COLUMNS(QUAD_LOG_SPEC)};
#undef QUAD_LOG_SPEC
template <typename T, size_t N>
constexpr uint8_t count(const T (&)[N]) {
  return (uint8_t)N;
}
}  // namespace

const RecordSpec kRecords[] PROGMEM = {
    {kRecordRow, sizeof(Row), "ROW", kRowColumns, count(kRowColumns)},
    {kRecordGps, sizeof(Gps), "GPS", kGpsColumns, count(kGpsColumns)},
    {kRecordEvent, sizeof(Event), "EVENT", kEventColumns, count(kEventColumns)},
    {kRecordStatus, sizeof(Status), "STATUS", kStatusColumns, count(kStatusColumns)},
    {kRecordHeight, sizeof(Height), "HGT", kHeightColumns, count(kHeightColumns)},
};
const uint8_t kRecordCount = sizeof(kRecords) / sizeof(kRecords[0]);

namespace {
// |r| rounded to the nearest integer (halves away from zero), exactly, from the float's bits:
// on the AVR a float compare costs ~50 cycles and an add ~150, and this replaces four compares,
// an add and a float-to-integer call per column (a row's 18 columns: ~11,300 -> ~5,000 cycles).
// Magnitudes of 2^17 and more (and infinities) come back as kLarge; NaN as kNaN.
constexpr uint32_t kLarge = 0x20000UL, kNaN = 0xFFFFFFFFUL;
uint32_t rounded_magnitude(float r, bool* negative) {
  uint32_t bits;
  memcpy(&bits, &r, sizeof bits);
  *negative = (bits & 0x80000000UL) != 0;
  const uint8_t e = (uint8_t)(bits >> 23);  // the biased exponent: the sign bit shifted out
  if (e == 0xFF) return (bits & 0x7FFFFFUL) ? kNaN : kLarge;
  if (e < 126) return 0;                          // |r| < 0.5
  if (e >= 127 + 17) return kLarge;               // |r| >= 2^17
  uint32_t m = (bits & 0x7FFFFFUL) | 0x800000UL;  // 1.f x 2^23
  // m >> (150 - e) is the integer part; shifting one less keeps the half's bit, and
  // (v + 1) >> 1 rounds on it. Whole bytes first: the AVR shifts one bit per instruction.
  uint8_t shift = (uint8_t)(149 - e);  // 6..23
  if (shift >= 16) {
    m >>= 16;
    shift -= 16;
  } else if (shift >= 8) {
    m >>= 8;
    shift -= 8;
  }
  while (shift--) m >>= 1;
  return (m + 1) >> 1;
}
}  // namespace

int16_t to_i16(float value, float per_unit) {
  bool negative;
  const uint32_t m = rounded_magnitude(value * per_unit, &negative);
  if (m == kNaN) return 0;
  if (negative) return m >= 32768UL ? (int16_t)-32768 : (int16_t)(-(int32_t)m);
  return m >= 32767UL ? (int16_t)32767 : (int16_t)m;
}

uint16_t to_u16(float value, float per_unit) {
  bool negative;
  const uint32_t m = rounded_magnitude(value * per_unit, &negative);
  if (negative || m == kNaN) return 0;
  return m >= 65535UL ? (uint16_t)65535 : (uint16_t)m;
}

uint8_t to_u8(float value, float per_unit) {
  bool negative;
  const uint32_t m = rounded_magnitude(value * per_unit, &negative);
  if (negative || m == kNaN) return 0;
  return m >= 255UL ? (uint8_t)255 : (uint8_t)m;
}

void put_u16(uint8_t* p, uint16_t v) {
  p[0] = (uint8_t)v;
  p[1] = (uint8_t)(v >> 8);
}
void put_u32(uint8_t* p, uint32_t v) {
  put_u16(p, (uint16_t)v);
  put_u16(p + 2, (uint16_t)(v >> 16));
}
uint16_t get_u16(const uint8_t* p) { return (uint16_t)(p[0] | (p[1] << 8)); }
uint32_t get_u32(const uint8_t* p) { return (uint32_t)get_u16(p) | ((uint32_t)get_u16(p + 2) << 16); }

void seal_block(uint8_t* block, uint8_t flags, uint16_t used, uint32_t session, uint32_t sequence,
                uint32_t rows_dropped) {
  put_u32(block, kMagic);
  block[4] = kVersion;
  block[5] = flags;
  put_u16(block + 6, used);
  put_u32(block + 8, session);
  put_u32(block + 12, sequence);
  put_u32(block + 16, rows_dropped);
  memset(block + kHeaderBytes + used, 0, kPayloadBytes - used);
  uint16_t crc = crc16(block, kCrcOffset);
  block[kCrcOffset] = (uint8_t)(crc >> 8);
  block[kCrcOffset + 1] = (uint8_t)crc;
}

bool block_intact(const uint8_t* block) {
  if (get_u32(block) != kMagic || block[4] != kVersion || get_u16(block + 6) > kPayloadBytes) return false;
  uint16_t crc = crc16(block, kCrcOffset);
  return block[kCrcOffset] == (uint8_t)(crc >> 8) && block[kCrcOffset + 1] == (uint8_t)crc;
}

}  // namespace format
}  // namespace logger
