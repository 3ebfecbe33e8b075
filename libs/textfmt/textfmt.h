// SPDX-License-Identifier: BSD-3-Clause
// textfmt.h - number to text without printf, for the console and the CSV logger.
//
// Digits come from subtracting powers of ten: on the ATmega2560 that is about 5x cheaper than
// the `% 10` / `/ 10` loop and 4x cheaper than avr-libc's itoa (../shared/notes/avr-costs.md:
// 30 int16 in 433 us against 2050 and 1590 us). Every function writes no terminator and returns
// the number of characters written; buffers need at most the widths given.
#pragma once

#include <stdint.h>

namespace textfmt {

constexpr uint8_t kMaxU32Chars = 10;
constexpr uint8_t kMaxI32Chars = 11;

uint8_t format_u32(char* out, uint32_t value);
uint8_t format_i32(char* out, int32_t value);
// Fixed point: value / 10^decimals with exactly `decimals` digits after the point (0..9);
// e.g. format_fixed(out, -1234, 3) writes "-1.234". At most 12 characters.
uint8_t format_fixed(char* out, int32_t value, uint8_t decimals);
// Two lowercase hex digits.
uint8_t format_hex8(char* out, uint8_t value);

}  // namespace textfmt
