#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Writes first_firmware_v1.bin: a small flight log as the first firmware that logged (commit
# 2eaeca1, "the SD log task") wrote it, with that commit's own log_format.cpp and crc.cpp (taken
# from git) and its FlightLog's packing: the schema blocks, then records packed into 512-byte
# blocks. Its schema is older than today's (ROW without script_kind, rc5_us as u16 us, no HGT
# record), in format version 1. The file is committed; this script only says how it was made:
#   tests/logger/testdata/make_first_firmware_log.sh tests/logger/testdata/first_firmware_v1.bin
set -euo pipefail
out=$(realpath -m "$1")
cd "$(dirname "$0")/../../.."
commit=2eaeca1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/hal"
for f in log_format.h log_format.cpp crc.h crc.cpp; do git show "$commit:libs/logger/$f" >"$work/$f"; done
git show "$commit:hal/include/hal/progmem.h" >"$work/hal/progmem.h"
cat >"$work/main.cpp" <<'CPP'
#include <stdio.h>
#include <string.h>
#include <vector>
#include "log_format.h"
namespace f = logger::format;
std::vector<uint8_t> file;
uint8_t block[f::kBlockBytes];
uint16_t used = 0;
uint8_t flags = f::kBlockSchema;
uint32_t sequence = 0;
const uint32_t kSession = 0x5EED0001;
void seal() {  // FlightLog::seal()
  f::seal_block(block, flags, used, kSession, sequence++, 0);
  file.insert(file.end(), block, block + f::kBlockBytes);
  used = 0;
}
void append(const void* record, uint8_t length) {  // FlightLog::append()
  if (used + length > f::kPayloadBytes) seal();
  memcpy(block + f::kHeaderBytes + used, record, length);
  used = (uint16_t)(used + length);
}
int main(int, char** argv) {
  for (uint8_t r = 0; r < f::kRecordCount; ++r) {  // FlightLog::open(): the schema
    const f::RecordSpec& spec = f::kRecords[r];
    f::FmtRecord fmt;
    fmt.type = f::kRecordFmt;
    fmt.record_type = spec.record_type;
    fmt.length = spec.length;
    fmt.columns = spec.column_count;
    memcpy(fmt.name, spec.name, sizeof fmt.name);
    append(&fmt, sizeof fmt);
    for (uint8_t c = 0; c < spec.column_count; ++c) {
      f::ColRecord col;
      col.type = f::kRecordCol;
      col.record_type = spec.record_type;
      col.index = c;
      col.storage = spec.columns[c].storage;
      col.scale = spec.columns[c].scale;
      memcpy(col.name, spec.columns[c].name, sizeof col.name);
      memcpy(col.unit, spec.columns[c].unit, sizeof col.unit);
      append(&col, sizeof col);
    }
  }
  seal();
  flags = 0;
  f::Event boot = {f::kRecordEvent, 1000000, f::kEventBoot, 1, 7};  // power-on, LOG00007.BIN
  append(&boot, sizeof boot);
  for (int i = 0; i < 20; ++i) {  // 20 rows at 100 Hz
    f::Row row;
    memset(&row, 0, sizeof row);
    row.type = f::kRecordRow;
    row.t_s = 1000000 + 10000u * (uint32_t)i;
    row.loop_cycles = 5000;  // x16 = 80,000 cycles
    row.state = i >= 10 ? 1 : 0;
    row.rc5_us = (uint16_t)(1500 + i);
    row.roll_rad = f::to_i16(0.01f * (float)i, f::row_per_unit::roll_rad);
    row.esc1_us = (uint16_t)(1100 + 10 * i);
    append(&row, sizeof row);
    if (i == 10) {
      f::Event armed = {f::kRecordEvent, row.t_s, f::kEventArmed, 0, 0};
      append(&armed, sizeof armed);
    }
  }
  f::Status status = {f::kRecordStatus, 1190000, 1234, 0, 0, 3, 1};
  append(&status, sizeof status);
  seal();
  FILE* out = fopen(argv[1], "wb");
  if (!out || fwrite(file.data(), 1, file.size(), out) != file.size() || fclose(out) != 0) return 1;
  printf("%s: %zu blocks\n", argv[1], file.size() / f::kBlockBytes);
  return 0;
}
CPP
g++ -std=gnu++14 -I"$work" -o "$work/make" "$work/main.cpp" "$work/log_format.cpp" "$work/crc.cpp"
"$work/make" "$out"
