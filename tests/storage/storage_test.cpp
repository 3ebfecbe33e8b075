// SPDX-License-Identifier: BSD-3-Clause
// The EEPROM record store on the host HAL's EEPROM (a byte array the tests corrupt).
#include <gtest/gtest.h>

#include <string.h>

#include "fake_hal.h"
#include "hal/eeprom.h"
#include "storage.h"

namespace {

struct Data {
  float a;
  uint16_t b;
  uint8_t c[10];
};
constexpr storage::Record kRecord = {100, 7, 3, sizeof(Data)};
static_assert(storage::fits(kRecord, 4096), "");
static_assert(storage::disjoint(kRecord, storage::Record{100 + storage::footprint(kRecord), 8, 1, 4}), "");
static_assert(!storage::disjoint(kRecord, storage::Record{99, 8, 1, 2}), "");
static_assert(!storage::fits(storage::Record{4090, 1, 1, 8}, 4096), "");

Data sample() {
  Data d;
  memset(&d, 0, sizeof d);
  d.a = 1.25f;
  d.b = 0xBEEF;
  for (uint8_t i = 0; i < 10; ++i) d.c[i] = (uint8_t)(i * 17);
  return d;
}

class StorageTest : public ::testing::Test {
 protected:
  void SetUp() override { hal::fake::reset(); }
  Data defaults() {
    Data d;
    memset(&d, 0x5A, sizeof d);
    return d;
  }
  // Runs a writer the way the loop does: one step per 10 ms iteration.
  int run_writer(storage::Writer& w) {
    int iterations = 0;
    while (w.step()) {
      hal::fake::clock_advance_us(10000);
      ++iterations;
      if (iterations > 10000) break;
    }
    return iterations;
  }
};

TEST_F(StorageTest, ABlankChipGivesBlankAndLeavesTheDefaults) {
  Data d = defaults();
  EXPECT_EQ(storage::load(kRecord, &d), storage::Status::kBlank);
  Data want = defaults();
  EXPECT_EQ(0, memcmp(&d, &want, sizeof d));
}

TEST_F(StorageTest, RoundTripsThroughTheBlockingSave) {
  Data in = sample();
  ASSERT_TRUE(storage::save_blocking(kRecord, &in));
  Data out = defaults();
  ASSERT_EQ(storage::load(kRecord, &out), storage::Status::kOk);
  EXPECT_EQ(0, memcmp(&in, &out, sizeof in));
}

TEST_F(StorageTest, EveryFlippedBitOfTheRecordIsCaught) {
  Data in = sample();
  ASSERT_TRUE(storage::save_blocking(kRecord, &in));
  uint8_t* cells = hal::fake::eeprom_cells();
  for (uint16_t byte = 0; byte < storage::footprint(kRecord); ++byte) {
    for (uint8_t bit = 0; bit < 8; ++bit) {
      cells[kRecord.address + byte] ^= (uint8_t)(1u << bit);
      Data out = defaults();
      const storage::Status s = storage::load(kRecord, &out);
      EXPECT_NE(s, storage::Status::kOk) << "byte " << byte << " bit " << (int)bit;
      // A damaged header is another layout; damaged contents are a bad CRC.
      EXPECT_EQ(s, byte < storage::kHeaderBytes ? storage::Status::kNewLayout : storage::Status::kBadCrc);
      Data want = defaults();
      EXPECT_EQ(0, memcmp(&out, &want, sizeof out)) << "a damaged record must not reach the caller";
      cells[kRecord.address + byte] ^= (uint8_t)(1u << bit);
    }
  }
  Data out;
  EXPECT_EQ(storage::load(kRecord, &out), storage::Status::kOk);
}

TEST_F(StorageTest, ANewLayoutVersionOrSizeIsNotLoaded) {
  Data in = sample();
  ASSERT_TRUE(storage::save_blocking(kRecord, &in));
  Data out = defaults();
  storage::Record bumped = kRecord;
  bumped.version = 4;
  EXPECT_EQ(storage::load(bumped, &out), storage::Status::kNewLayout);
  storage::Record grown = kRecord;
  grown.size = sizeof(Data) - 2;
  EXPECT_EQ(storage::load(grown, &out), storage::Status::kNewLayout);
  storage::Record other = kRecord;
  other.id = 9;
  EXPECT_EQ(storage::load(other, &out), storage::Status::kNewLayout);
  Data want = defaults();
  EXPECT_EQ(0, memcmp(&out, &want, sizeof out));
}

TEST_F(StorageTest, AZeroedRecordDoesNotPass) {
  memset(hal::fake::eeprom_cells() + kRecord.address, 0, storage::footprint(kRecord));
  storage::Record zero_id = kRecord;
  zero_id.id = 0;
  zero_id.version = 0;
  Data out;
  EXPECT_NE(storage::load(kRecord, &out), storage::Status::kOk);
  EXPECT_FALSE(storage::fits(zero_id, 4096));
}

TEST_F(StorageTest, OutOfRangeRecordsAreRefused) {
  const storage::Record r = {4090, 1, 1, 8};
  Data d = sample();
  EXPECT_EQ(storage::load(r, &d), storage::Status::kOutOfRange);
  EXPECT_FALSE(storage::save_blocking(r, &d));
  storage::Writer w;
  EXPECT_FALSE(w.begin(r, &d));
  EXPECT_FALSE(w.busy());
}

TEST_F(StorageTest, TheWriterSpreadsTheRecordOverTheLoopWithoutBlocking) {
  Data in = sample();
  storage::Writer w;
  ASSERT_TRUE(w.begin(kRecord, &in));
  int iterations = 0;
  while (true) {
    const uint64_t t0 = hal::fake::clock_total_ticks();
    const bool busy = w.step();
    EXPECT_EQ(hal::fake::clock_total_ticks(), t0) << "a step must never wait for the EEPROM";
    if (!busy) break;
    hal::fake::clock_advance_us(10000);
    ASSERT_LT(++iterations, 1000);
  }
  // Every byte of an erased chip differs: one per iteration.
  EXPECT_EQ(w.cells_written(), storage::footprint(kRecord));
  EXPECT_EQ(iterations, storage::footprint(kRecord));
  Data out = defaults();
  ASSERT_EQ(storage::load(kRecord, &out), storage::Status::kOk);
  EXPECT_EQ(0, memcmp(&in, &out, sizeof in));
}

TEST_F(StorageTest, RewritingWritesOnlyTheChangedCells) {
  Data in = sample();
  ASSERT_TRUE(storage::save_blocking(kRecord, &in));
  const uint32_t before = hal::fake::eeprom_byte_writes();
  storage::Writer w;
  ASSERT_TRUE(w.begin(kRecord, &in));
  run_writer(w);
  EXPECT_EQ(hal::fake::eeprom_byte_writes(), before) << "same data: no cell written";
  in.c[4] ^= 0xFF;
  ASSERT_TRUE(w.begin(kRecord, &in));
  run_writer(w);
  // The changed byte and at most the two CRC bytes.
  EXPECT_GE(hal::fake::eeprom_byte_writes() - before, 1u);
  EXPECT_LE(hal::fake::eeprom_byte_writes() - before, 3u);
  Data out;
  ASSERT_EQ(storage::load(kRecord, &out), storage::Status::kOk);
  EXPECT_EQ(out.c[4], in.c[4]);
}

TEST_F(StorageTest, DataChangedDuringTheWriteIsWrittenAgain) {
  Data in = sample();
  storage::Writer w;
  ASSERT_TRUE(w.begin(kRecord, &in));
  for (int i = 0; i < 5; ++i) {
    w.step();
    hal::fake::clock_advance_us(10000);
  }
  in.a = -3.5f;  // the first bytes are already written with the old value
  run_writer(w);
  Data out;
  ASSERT_EQ(storage::load(kRecord, &out), storage::Status::kOk);
  EXPECT_EQ(out.a, -3.5f);
}

TEST_F(StorageTest, APowerLossMidWriteGivesBadCrcNotAMixedRecord) {
  Data old_data = sample();
  ASSERT_TRUE(storage::save_blocking(kRecord, &old_data));
  Data in = old_data;
  in.a = 9.0f;
  in.c[9] = 1;
  storage::Writer w;
  ASSERT_TRUE(w.begin(kRecord, &in));
  EXPECT_TRUE(w.step());  // the chip is still writing the last byte of the save: nothing yet
  EXPECT_EQ(w.cells_written(), 0u);
  hal::fake::clock_advance_us(hal::eeprom::kWriteTime_us);
  w.step();  // the first changed byte of `a`, then the power goes
  ASSERT_EQ(w.cells_written(), 1u);
  Data out = defaults();
  EXPECT_EQ(storage::load(kRecord, &out), storage::Status::kBadCrc);
}

TEST_F(StorageTest, AnEncodedImageLoads) {
  Data in = sample();
  uint8_t image[storage::footprint(kRecord)];
  storage::encode(kRecord, &in, image);
  memcpy(hal::fake::eeprom_cells() + kRecord.address, image, sizeof image);
  Data out = defaults();
  ASSERT_EQ(storage::load(kRecord, &out), storage::Status::kOk);
  EXPECT_EQ(0, memcmp(&in, &out, sizeof in));
}

TEST_F(StorageTest, StatusNamesAreDistinct) {
  EXPECT_STREQ(storage::status_name(storage::Status::kOk), "ok");
  EXPECT_STREQ(storage::status_name(storage::Status::kBlank), "blank");
  EXPECT_STREQ(storage::status_name(storage::Status::kNewLayout), "new-layout");
  EXPECT_STREQ(storage::status_name(storage::Status::kBadCrc), "bad-crc");
  EXPECT_STREQ(storage::status_name(storage::Status::kOutOfRange), "out-of-range");
}

}  // namespace
