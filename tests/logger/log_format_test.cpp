// SPDX-License-Identifier: BSD-3-Clause
// The row columns' float-to-integer conversion (bit-level on purpose: cheaper on the AVR) against
// the plain definition: value * per_unit rounded to the nearest, halves away from zero,
// saturated to the type's range, NaN as 0.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "log_format.h"

namespace {
namespace fmt = logger::format;

double reference(float r, double lo, double hi) {
  if (std::isnan(r)) return 0.0;
  double v = std::round((double)r);  // std::round: halves away from zero
  return v < lo ? lo : (v > hi ? hi : v);
}

float from_bits(uint32_t b) {
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}

// Every 997th bit pattern of all 2^32 (every exponent, both signs, NaN and infinities), then the
// halves and their neighbours around every integer the types hold.
TEST(LogFormat, ConversionsMatchTheDefinitionOverEveryExponent) {
  uint64_t checked = 0;
  for (uint64_t b = 0; b <= 0xFFFFFFFFULL; b += 997) {
    const float r = from_bits((uint32_t)b);
    ASSERT_EQ(fmt::to_i16(r, 1.0f), (int16_t)reference(r, -32768, 32767)) << r;
    ASSERT_EQ(fmt::to_u16(r, 1.0f), (uint16_t)reference(r, 0, 65535)) << r;
    ASSERT_EQ(fmt::to_u8(r, 1.0f), (uint8_t)reference(r, 0, 255)) << r;
    ++checked;
  }
  EXPECT_GT(checked, 4000000u);
  for (int32_t i = -40000; i <= 70000; ++i) {
    const float half = (float)i + 0.5f;
    for (float r : {half, std::nextafter(half, -1e9f), std::nextafter(half, 1e9f), (float)i}) {
      ASSERT_EQ(fmt::to_i16(r, 1.0f), (int16_t)reference(r, -32768, 32767)) << r;
      ASSERT_EQ(fmt::to_u16(r, 1.0f), (uint16_t)reference(r, 0, 65535)) << r;
      ASSERT_EQ(fmt::to_u8(r, 1.0f), (uint8_t)reference(r, 0, 255)) << r;
    }
  }
}

TEST(LogFormat, ConversionsSaturateAndStoreNanAsZero) {
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_EQ(fmt::to_i16(inf, 1.0f), 32767);
  EXPECT_EQ(fmt::to_i16(-inf, 1.0f), -32768);
  EXPECT_EQ(fmt::to_i16(NAN, 1.0f), 0);
  EXPECT_EQ(fmt::to_i16(-NAN, 1.0f), 0);
  EXPECT_EQ(fmt::to_i16(3.2767f, 1e4f), 32767);
  EXPECT_EQ(fmt::to_i16(-3.27685f, 1e4f), -32768);
  EXPECT_EQ(fmt::to_i16(-0.00005f, 1e4f), -1);  // -0.5 counts: away from zero
  EXPECT_EQ(fmt::to_i16(0.000049f, 1e4f), 0);
  EXPECT_EQ(fmt::to_u16(inf, 1.0f), 65535);
  EXPECT_EQ(fmt::to_u16(-inf, 1.0f), 0);
  EXPECT_EQ(fmt::to_u16(-0.0f, 1.0f), 0);
  EXPECT_EQ(fmt::to_u8(254.5f, 1.0f), 255);
  EXPECT_EQ(fmt::to_u8(254.49f, 1.0f), 254);
}

}  // namespace
