// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include "hal/ring_buffer.h"

namespace {

TEST(ByteRing, StartsEmpty) {
  uint8_t storage[8];
  hal::ByteRing r(storage, 8);
  uint8_t b = 0;
  EXPECT_TRUE(r.empty());
  EXPECT_FALSE(r.full());
  EXPECT_EQ(r.size(), 0);
  EXPECT_EQ(r.capacity(), 8);
  EXPECT_FALSE(r.pop(b));
  EXPECT_FALSE(r.peek(b));
}

TEST(ByteRing, FifoOrder) {
  uint8_t storage[4];
  hal::ByteRing r(storage, 4);
  for (uint8_t i = 1; i <= 3; ++i) ASSERT_TRUE(r.push(i));
  uint8_t b;
  ASSERT_TRUE(r.peek(b));
  EXPECT_EQ(b, 1);
  for (uint8_t i = 1; i <= 3; ++i) {
    ASSERT_TRUE(r.pop(b));
    EXPECT_EQ(b, i);
  }
  EXPECT_TRUE(r.empty());
}

TEST(ByteRing, FullRingDropsNewBytesAndKeepsOldOnes) {
  uint8_t storage[4];
  hal::ByteRing r(storage, 4);
  for (uint8_t i = 0; i < 4; ++i) ASSERT_TRUE(r.push((uint8_t)(10 + i)));
  EXPECT_TRUE(r.full());
  EXPECT_EQ(r.free_space(), 0);
  EXPECT_FALSE(r.push(99));
  EXPECT_FALSE(r.push(98));
  EXPECT_EQ(r.dropped(), 2);
  uint8_t b;
  for (uint8_t i = 0; i < 4; ++i) {
    ASSERT_TRUE(r.pop(b));
    EXPECT_EQ(b, 10 + i);  // nothing was overwritten
  }
  EXPECT_FALSE(r.pop(b));
}

TEST(ByteRing, IndicesWrapThroughManyCycles) {
  uint8_t storage[128];
  hal::ByteRing r(storage, 128);
  uint32_t next_in = 0, next_out = 0;
  // 10,000 bytes in bursts of varying length: indices wrap their 8 bits many times.
  while (next_in < 10000) {
    for (uint32_t k = 0; k < (next_in % 97) + 1 && !r.full(); ++k) ASSERT_TRUE(r.push((uint8_t)next_in++));
    uint8_t b;
    for (uint32_t k = 0; k < (next_out % 89) + 1 && r.pop(b); ++k) EXPECT_EQ(b, (uint8_t)next_out++);
  }
  uint8_t b;
  while (r.pop(b)) EXPECT_EQ(b, (uint8_t)next_out++);
  EXPECT_EQ(next_out, next_in);
  EXPECT_EQ(r.dropped(), 0);
}

TEST(ByteRing, MaximumCapacityHoldsExactly128) {
  uint8_t storage[128];
  hal::ByteRing r(storage, 128);
  for (int i = 0; i < 128; ++i) ASSERT_TRUE(r.push((uint8_t)i));
  EXPECT_EQ(r.size(), 128);
  EXPECT_FALSE(r.push(0));
}

TEST(ByteRing, InvalidCapacityRejectsEverythingVisibly) {
  uint8_t storage[100];
  hal::ByteRing not_pow2(storage, 100);
  EXPECT_EQ(not_pow2.capacity(), 0);
  EXPECT_FALSE(not_pow2.push(1));
  EXPECT_EQ(not_pow2.dropped(), 1);
  EXPECT_FALSE(hal::ByteRing::valid_capacity(0));
  EXPECT_FALSE(hal::ByteRing::valid_capacity(1));
  EXPECT_FALSE(hal::ByteRing::valid_capacity(255));
  EXPECT_TRUE(hal::ByteRing::valid_capacity(2));
  EXPECT_TRUE(hal::ByteRing::valid_capacity(128));
}

TEST(ByteRing, ClearEmptiesWithoutCountingDrops) {
  uint8_t storage[8];
  hal::ByteRing r(storage, 8);
  r.push(1);
  r.push(2);
  r.clear();
  EXPECT_TRUE(r.empty());
  EXPECT_EQ(r.dropped(), 0);
  EXPECT_TRUE(r.push(3));
}

}  // namespace
