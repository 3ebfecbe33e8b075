// SPDX-License-Identifier: BSD-3-Clause
// crc.h - the two CRCs of the SD card's SPI mode (SD Physical Layer Simplified Specification,
// 4.5): CRC7 (x^7 + x^3 + 1) over a command, CRC16-CCITT (x^16 + x^12 + x^5 + 1, init 0, the
// XMODEM variant) over a data block. The log blocks reuse the CRC16 so that the card's data CRC
// is two more bytes of the same computation.
#pragma once

#include <stdint.h>

namespace logger {

uint8_t crc7(const uint8_t* data, uint8_t length);
uint16_t crc16_update(uint16_t crc, const uint8_t* data, uint16_t length);
inline uint16_t crc16(const uint8_t* data, uint16_t length) { return crc16_update(0, data, length); }

}  // namespace logger
