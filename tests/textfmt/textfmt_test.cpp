// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <stdint.h>
#include <stdio.h>

#include <random>
#include <string>

#include "textfmt.h"

namespace {

std::string u32(uint32_t v) {
  char b[textfmt::kMaxU32Chars];
  return std::string(b, textfmt::format_u32(b, v));
}
std::string i32(int32_t v) {
  char b[textfmt::kMaxI32Chars];
  return std::string(b, textfmt::format_i32(b, v));
}
std::string fixed(int32_t v, uint8_t d) {
  char b[16];
  return std::string(b, textfmt::format_fixed(b, v, d));
}

TEST(Textfmt, Edges) {
  EXPECT_EQ(u32(0), "0");
  EXPECT_EQ(u32(4294967295u), "4294967295");
  EXPECT_EQ(i32(-2147483647 - 1), "-2147483648");
  EXPECT_EQ(i32(-7), "-7");
  EXPECT_EQ(fixed(-1234, 3), "-1.234");
  EXPECT_EQ(fixed(5, 3), "0.005");
  EXPECT_EQ(fixed(-5, 1), "-0.5");
  EXPECT_EQ(fixed(42, 0), "42");
  char h[2];
  textfmt::format_hex8(h, 0xA7);
  EXPECT_EQ(std::string(h, 2), "a7");
}

TEST(Textfmt, MatchesPrintfOnRandomValues) {
  std::mt19937 rng(1234);
  char ref[32];
  for (int i = 0; i < 20000; ++i) {
    int32_t v = (int32_t)rng();
    snprintf(ref, sizeof ref, "%ld", (long)v);
    ASSERT_EQ(i32(v), ref);
    uint8_t d = (uint8_t)(rng() % 7);
    long long p = 1;
    for (int k = 0; k < d; ++k) p *= 10;
    long long mag = v < 0 ? -(long long)v : v;
    if (d == 0) {
      snprintf(ref, sizeof ref, "%ld", (long)v);
    } else {
      snprintf(ref, sizeof ref, "%s%lld.%0*lld", v < 0 ? "-" : "", mag / p, (int)d, mag % p);
    }
    ASSERT_EQ(fixed(v, d), ref) << v << " " << (int)d;
  }
}

}  // namespace
