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

int16_t to_i16(float value, float per_unit) {
  float r = value * per_unit;
  if (!(r == r)) return 0;
  if (r >= 32767.0f) return 32767;
  if (r <= -32768.0f) return -32768;
  return (int16_t)(r < 0 ? r - 0.5f : r + 0.5f);
}

uint16_t to_u16(float value, float per_unit) {
  float r = value * per_unit;
  if (!(r > 0.0f)) return 0;
  if (r >= 65535.0f) return 65535;
  return (uint16_t)(r + 0.5f);
}

uint8_t to_u8(float value, float per_unit) {
  float r = value * per_unit;
  if (!(r > 0.0f)) return 0;
  if (r >= 255.0f) return 255;
  return (uint8_t)(r + 0.5f);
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
