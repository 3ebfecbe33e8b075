// SPDX-License-Identifier: BSD-3-Clause
#include "crc.h"

#include "hal/progmem.h"

namespace logger {
namespace {
constexpr uint16_t entry(uint16_t i) {
  uint16_t v = (uint16_t)(i << 8);
  for (uint8_t b = 0; b < 8; ++b) v = (uint16_t)((v << 1) ^ ((v & 0x8000) ? 0x1021 : 0));
  return v;
}
#define E4(i) entry(i), entry((i) + 1), entry((i) + 2), entry((i) + 3)
#define E16(i) E4(i), E4((i) + 4), E4((i) + 8), E4((i) + 12)
// Table-driven: 512 bytes of flash, about 12 cycles a byte on the AVR instead of ~60 bitwise.
const uint16_t kCrc16Table[256] PROGMEM = {
    E16(0),   E16(16),  E16(32),  E16(48),  E16(64),  E16(80),  E16(96),  E16(112),
    E16(128), E16(144), E16(160), E16(176), E16(192), E16(208), E16(224), E16(240),
};
#undef E4
#undef E16
}  // namespace

uint8_t crc7(const uint8_t* data, uint8_t length) {
  uint8_t crc = 0;
  for (uint8_t i = 0; i < length; ++i) {
    uint8_t d = data[i];
    for (uint8_t b = 0; b < 8; ++b) {
      crc = (uint8_t)(crc << 1);
      if ((d ^ crc) & 0x80) crc ^= 0x09;
      d = (uint8_t)(d << 1);
    }
  }
  return (uint8_t)((crc << 1) | 1);  // the command's last byte: CRC7 and the end bit
}

uint16_t crc16_update(uint16_t crc, const uint8_t* data, uint16_t length) {
  for (uint16_t i = 0; i < length; ++i) {
    crc = (uint16_t)((crc << 8) ^ pgm_read_word(&kCrc16Table[(uint8_t)((crc >> 8) ^ data[i])]));
  }
  return crc;
}

}  // namespace logger
