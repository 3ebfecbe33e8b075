// SPDX-License-Identifier: BSD-3-Clause
// FreeRunSearch, the FAT scan of create_contiguous, on FAT sectors built in memory: cluster
// numbers past 65,535 (where a 16-bit index or count on the AVR would wrap), FAT32's reserved
// top bits, runs across sector boundaries, the first run that fits against a longer later one.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "fat_volume.h"

namespace {
using logger::FreeRunSearch;

constexpr uint16_t kFat32PerSector = 128, kFat16PerSector = 256;

// A FAT as bytes: every entry `used` unless listed free.
struct Fat {
  bool fat32;
  std::vector<uint8_t> bytes;
  Fat(bool is_fat32, uint32_t sectors, uint32_t used) : fat32(is_fat32), bytes(sectors * 512) {
    for (uint32_t c = 0; c < entries(); ++c) set(c, used);
  }
  uint32_t per_sector() const { return fat32 ? kFat32PerSector : kFat16PerSector; }
  uint32_t entries() const { return (uint32_t)bytes.size() / (fat32 ? 4 : 2); }
  void set(uint32_t c, uint32_t v) {
    ASSERT_LT(c, entries());
    uint8_t* p = bytes.data() + c * (fat32 ? 4 : 2);
    for (int i = 0; i < (fat32 ? 4 : 2); ++i) p[i] = (uint8_t)(v >> (8 * i));
  }
  void free_range(uint32_t first, uint32_t count) {
    for (uint32_t c = first; c < first + count; ++c) set(c, 0);
  }
  // As create_contiguous feeds it: sector by sector, clusters 0 and 1 skipped, stop when done.
  FreeRunSearch search(uint32_t want, uint32_t clusters_end) const {
    FreeRunSearch s(want);
    for (uint32_t base = 0; base < clusters_end && !s.done(); base += per_sector()) {
      const uint32_t left = clusters_end - base;
      s.feed(bytes.data() + base * (fat32 ? 4 : 2), fat32, base, base ? 0 : 2,
             (uint16_t)(left < per_sector() ? left : per_sector()));
    }
    return s;
  }
};

TEST(FatFreeRun, Fat32RunPastCluster65535AcrossSectors) {
  Fat fat(true, 600, 0x0FFFFFFF);  // 76,800 entries
  fat.free_range(70000, 700);      // sectors 546..552
  FreeRunSearch s = fat.search(100000, fat.entries());
  EXPECT_FALSE(s.done());
  EXPECT_EQ(s.best_start, 70000u);
  EXPECT_EQ(s.best_length, 700u);
}

TEST(FatFreeRun, Fat32StopsAtTheFirstRunLongEnough) {
  Fat fat(true, 600, 0x0FFFFFFF);
  fat.free_range(66000, 300);
  fat.free_range(72000, 4000);
  FreeRunSearch s = fat.search(250, fat.entries());
  EXPECT_TRUE(s.done());
  EXPECT_EQ(s.best_start, 66000u);
  EXPECT_GE(s.best_length, 250u);
  FreeRunSearch longest = fat.search(3500, fat.entries());
  EXPECT_TRUE(longest.done());
  EXPECT_EQ(longest.best_start, 72000u);
  FreeRunSearch none = fat.search(6000, fat.entries());
  EXPECT_FALSE(none.done());
  EXPECT_EQ(none.best_start, 72000u);  // the longest when none is long enough
  EXPECT_EQ(none.best_length, 4000u);
}

TEST(FatFreeRun, Fat32ReservedBitsDoNotMakeAnEntryUsedButBit16Does) {
  Fat fat(true, 4, 0x0FFFFFFF);
  fat.free_range(10, 100);
  fat.set(20, 0xF0000000);  // free: only the reserved top 4 bits set
  fat.set(60, 0x00010000);  // used: points at cluster 65,536 (zero in its low 16 bits)
  FreeRunSearch s = fat.search(1000, fat.entries());
  EXPECT_EQ(s.best_start, 10u);
  EXPECT_EQ(s.best_length, 50u);  // 10..59
}

TEST(FatFreeRun, Fat16RunAcrossASectorAndClustersZeroAndOneSkipped) {
  Fat fat(false, 8, 0xFFFF);
  fat.free_range(0, 2);  // entries 0 and 1 are not clusters
  fat.free_range(2, 3);
  fat.free_range(250, 20);  // sector 0's tail, sector 1's head
  fat.set(600, 0);
  FreeRunSearch s = fat.search(1000, fat.entries());
  EXPECT_EQ(s.best_start, 250u);
  EXPECT_EQ(s.best_length, 20u);
  FreeRunSearch first = fat.search(3, fat.entries());
  EXPECT_EQ(first.best_start, 2u);
  EXPECT_TRUE(first.done());
}

TEST(FatFreeRun, TheEndOfTheClustersEndsTheSearch) {
  Fat fat(true, 4, 0);  // all free, but only clusters 2..299 exist
  FreeRunSearch s = fat.search(1000, 300);
  EXPECT_EQ(s.best_start, 2u);
  EXPECT_EQ(s.best_length, 298u);
}

}  // namespace
