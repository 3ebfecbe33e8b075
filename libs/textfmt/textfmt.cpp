// SPDX-License-Identifier: BSD-3-Clause
#include "textfmt.h"

namespace textfmt {
namespace {
// In RAM on the AVR (50 bytes): read on every digit, where a flash read would cost more.
const uint32_t kPow10[10] = {1000000000UL, 100000000UL, 10000000UL, 1000000UL, 100000UL,
                             10000UL,      1000UL,      100UL,      10UL,      1UL};

const uint16_t kPow10_16[5] = {10000, 1000, 100, 10, 1};

// Digits of value, at least `min_digits` of them (leading zeros), by subtracting powers of ten,
// starting at the first power that matters. Values that fit 16 bits (every int16 the logger
// writes) take a 16-bit path: 32-bit compares and subtractions cost twice as much on the AVR.
uint8_t digits(char* out, uint32_t value, uint8_t min_digits) {
  uint8_t n = 0;
  if (value <= 0xFFFFu && min_digits <= 5) {
    uint16_t v = (uint16_t)value;
    uint8_t i = 0;
    while (i < 4 && v < kPow10_16[i] && 5 - i > min_digits) ++i;
    for (; i < 5; ++i) {
      uint16_t p = kPow10_16[i];
      char d = '0';
      while (v >= p) {
        v = (uint16_t)(v - p);
        ++d;
      }
      out[n++] = d;
    }
    return n;
  }
  uint8_t i = 0;
  while (i < 9 && value < kPow10[i] && 10 - i > min_digits) ++i;
  for (; i < 10; ++i) {
    uint32_t p = kPow10[i];
    char d = '0';
    while (value >= p) {
      value -= p;
      ++d;
    }
    out[n++] = d;
  }
  return n;
}
}  // namespace

uint8_t format_u32(char* out, uint32_t value) { return digits(out, value, 1); }

uint8_t format_i32(char* out, int32_t value) {
  if (value < 0) {
    out[0] = '-';
    return (uint8_t)(1 + digits(out + 1, (uint32_t)0 - (uint32_t)value, 1));
  }
  return digits(out, (uint32_t)value, 1);
}

uint8_t format_fixed(char* out, int32_t value, uint8_t decimals) {
  if (decimals > 9) decimals = 9;
  uint8_t n = 0;
  uint32_t mag = value < 0 ? (uint32_t)0 - (uint32_t)value : (uint32_t)value;
  if (value < 0) out[n++] = '-';
  if (decimals == 0) return (uint8_t)(n + digits(out + n, mag, 1));
  uint32_t scale = kPow10[9 - decimals];  // 10^decimals
  uint32_t whole = mag / scale;
  uint32_t frac = mag - whole * scale;
  n = (uint8_t)(n + digits(out + n, whole, 1));
  out[n++] = '.';
  return (uint8_t)(n + digits(out + n, frac, decimals));
}

uint8_t format_hex8(char* out, uint8_t value) {
  uint8_t hi = (uint8_t)(value >> 4), lo = (uint8_t)(value & 15);
  out[0] = (char)(hi < 10 ? '0' + hi : 'a' + hi - 10);
  out[1] = (char)(lo < 10 ? '0' + lo : 'a' + lo - 10);
  return 2;
}

}  // namespace textfmt
