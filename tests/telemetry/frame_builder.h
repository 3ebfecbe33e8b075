// SPDX-License-Identifier: BSD-3-Clause
// frame_builder.h - MAVLink frames built independently of libs/telemetry's framing, for its tests:
// a bitwise CRC-16/MCRF4XX (reflected polynomial 0x8408) rather than the library's byte-wise one.
#pragma once

#include <stdint.h>

#include <vector>

namespace telemetry_test {

inline uint16_t reference_crc(const uint8_t* data, size_t n, uint16_t crc = 0xFFFF) {
  for (size_t i = 0; i < n; ++i) {
    crc ^= data[i];
    for (int b = 0; b < 8; ++b) crc = (crc & 1) ? (uint16_t)((crc >> 1) ^ 0x8408) : (uint16_t)(crc >> 1);
  }
  return crc;
}

struct FrameSpec {
  int version = 2;
  uint32_t id = 0;
  uint8_t crc_extra = 0;
  uint8_t seq = 7, sysid = 255, compid = 190;  // a ground station
  uint8_t incompat = 0;
  bool corrupt_crc = false;
};

inline std::vector<uint8_t> build_frame(const FrameSpec& s, const std::vector<uint8_t>& payload) {
  std::vector<uint8_t> f;
  if (s.version == 1) {
    f = {0xFE, (uint8_t)payload.size(), s.seq, s.sysid, s.compid, (uint8_t)s.id};
  } else {
    f = {0xFD,          (uint8_t)payload.size(), s.incompat,           0, s.seq, s.sysid, s.compid,
         (uint8_t)s.id, (uint8_t)(s.id >> 8),    (uint8_t)(s.id >> 16)};
  }
  f.insert(f.end(), payload.begin(), payload.end());
  uint16_t crc = reference_crc(f.data() + 1, f.size() - 1);
  crc = reference_crc(&s.crc_extra, 1, crc);
  if (s.corrupt_crc) crc ^= 0x0100;
  f.push_back((uint8_t)crc);
  f.push_back((uint8_t)(crc >> 8));
  if (s.incompat & 0x01) {
    for (int i = 0; i < 13; ++i) f.push_back((uint8_t)(0xFD - i));  // signature bytes look like STX
  }
  return f;
}

}  // namespace telemetry_test
