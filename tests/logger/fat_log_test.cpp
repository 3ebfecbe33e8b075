// SPDX-License-Identifier: BSD-3-Clause
// The whole writer (driver, FAT, ring, stream) against the card model on mkfs.vfat images; the
// result checked by fsck.vfat -n, taken out with mcopy and read back by quad-log's reader.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <random>

#include "card_image.h"
#include "fake_hal.h"
#include "fat_image.h"
#include "hal/clock.h"
#include "log_reader.h"
#include "logger.h"
#include "sd_card_model.h"

namespace {
using logger::LogState;
using logger::format::Row;
using test_support::Image;

uint64_t now_us() { return hal::fake::clock_total_ticks() / 2; }

struct Flight {
  Image image;
  std::unique_ptr<devices::SdCard> model;
  std::vector<uint8_t> ring;
  logger::FlightLog log;
  std::vector<Row> kept;
  long iteration = 0;
  uint64_t next_tick_us = 0;
  uint32_t max_step_bytes = 0;
  long height_every = 0;  // > 0: an HGT record every this many iterations, as the firmware writes
  long heights_kept = 0;
  bool height_due = false;

  explicit Flight(const Image& img, bool attach = true, uint8_t ring_blocks = 4,
                  const devices::SdCard::Config& card = devices::SdCard::Config())
      : image(img), ring((size_t)ring_blocks * 512), log(ring.data(), ring_blocks) {
    hal::fake::reset();
    hal::clock::init();
    model = std::make_unique<devices::SdCard>(img.path, card);
    if (attach) hal::fake::spi_attach(model.get());
  }
  ~Flight() { hal::fake::spi_attach(nullptr); }

  LogState open(const logger::LogConfig& config = logger::LogConfig()) {
    LogState s = log.open(config, hal::clock::now_us, 0xC0FFEEu);
    next_tick_us = now_us() + 10000;
    return s;
  }
  static Row row_for(long i, uint32_t t_us) {
    Row r = {};
    r.type = logger::format::kRecordRow;
    r.t_s = t_us;
    r.loop_cycles = (uint16_t)(i * 3);
    r.overruns = (uint16_t)i;
    r.roll_rad = logger::format::to_i16(0.3f * std::sin(0.05f * (float)i), logger::format::row_per_unit::roll_rad);
    r.esc1_us = (uint16_t)(1000 + i % 1000);
    return r;
  }
  // n control iterations at 100 Hz: one row appended, one step of the logger each.
  void fly(long n) {
    for (long k = 0; k < n; ++k, ++iteration) {
      if (now_us() < next_tick_us) hal::fake::clock_advance_us(next_tick_us - now_us());
      next_tick_us += 10000;
      Row r = row_for(iteration, (uint32_t)now_us());
      if (log.append(&r, sizeof r)) kept.push_back(r);
      if (height_every > 0 && iteration % height_every == 0) height_due = true;
      if (height_due) {
        logger::format::Height h = {};
        h.type = logger::format::kRecordHeight;
        h.t_s = r.t_s;
        h.height_m = (int16_t)iteration;
        if (log.append_optional(&h, sizeof h)) {
          ++heights_kept;
          height_due = false;  // as firmware/log_task.cpp: offered again until taken
        }
      }
      uint32_t b0 = hal::fake::spi_bytes();
      log.step(hal::clock::now_us());
      max_step_bytes = std::max(max_step_bytes, hal::fake::spi_bytes() - b0);
    }
  }
  // Disarmed: no more rows, the last blocks go out and the stream is stopped.
  void land() {
    log.close();
    for (int i = 0; i < 2000 && log.state() == LogState::kClosing; ++i) {
      hal::fake::clock_advance_us(10000);
      log.step(hal::clock::now_us());
    }
  }
};

// Every row the writer kept, back from the bytes, in order.
void expect_rows(const quadlog::Log& log, const std::vector<Row>& kept, size_t expect_count) {
  auto rows = log.of_type(logger::format::kRecordRow);
  ASSERT_EQ(rows.size(), expect_count);
  ASSERT_LE(expect_count, kept.size());
  const quadlog::RecordType& t = log.types.at(logger::format::kRecordRow);
  const int t_col = t.column("t_s"), cyc = t.column("loop_cycles"), roll = t.column("roll_rad"),
            esc = t.column("esc1_us");
  ASSERT_GE(t_col, 0);
  ASSERT_GE(roll, 0);
  for (size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ((uint32_t)std::llround(rows[i]->values[t_col] * 1e6), kept[i].t_s) << i;
    ASSERT_EQ((uint32_t)std::llround(rows[i]->values[cyc] / 16.0), kept[i].loop_cycles) << i;
    ASSERT_NEAR(rows[i]->values[roll], kept[i].roll_rad * 1e-4, 1e-7) << i;
    ASSERT_EQ((uint32_t)rows[i]->values[esc], kept[i].esc1_us) << i;
  }
}

std::string log_name(uint32_t n) {
  char b[16];
  std::snprintf(b, sizeof b, "LOG%05u.BIN", (unsigned)n);
  return b;
}

void fly_land_check(const Image& img, const char* what) {
  std::vector<Row> kept;
  {
    Flight f(img);
    ASSERT_EQ(f.open(), LogState::kLogging) << what << " " << logger::log_state_name(f.log.state());
    std::cout << what << ": the log file opened in " << f.log.open_us() / 1000 << " ms of host time\n";
    EXPECT_EQ(f.log.file().number, 0u);
    f.fly(1000);
    f.land();
    EXPECT_EQ(f.log.state(), LogState::kClosed);
    EXPECT_EQ(f.log.counters().rows_dropped, 0u);
    kept = f.kept;
  }
  std::string report;
  EXPECT_TRUE(test_support::fsck_clean(img, &report)) << what << "\n" << report;
  std::vector<uint8_t> file = test_support::mcopy_out(img, "LOG00000.BIN");
  ASSERT_FALSE(file.empty()) << what;
  EXPECT_EQ(file.size(), 65536u * 512u) << what;  // the whole pre-allocated run
  quadlog::Log log = quadlog::read_log(file);
  expect_rows(log, kept, 1000);
  EXPECT_EQ(log.blocks_dropped, 0u);
  // quad-log's own FAT reader finds the same bytes.
  quadlog::FatImage fat(quadlog::read_file(img.path));
  ASSERT_EQ(fat.root_files().size(), 1u);
  EXPECT_EQ(fat.read(fat.root_files()[0]), file);
  // The next power-up makes the next file.
  {
    Flight f(img);
    ASSERT_EQ(f.open(), LogState::kLogging);
    EXPECT_EQ(f.log.file().number, 1u);
    f.fly(10);
    f.land();
  }
  EXPECT_TRUE(test_support::fsck_clean(img, &report)) << what << "\n" << report;
  EXPECT_FALSE(test_support::mcopy_out(img, "LOG00001.BIN").empty());
}

TEST(FlightLog, Fat16SuperfloppyLogsRowForRowAndStaysClean) {
  fly_land_check(test_support::make_image("fat16", 16, 64, 4), "FAT16");
}

TEST(FlightLog, Fat32SuperfloppyLogsRowForRowAndStaysClean) {
  fly_land_check(test_support::make_image("fat32", 32, 64, 1), "FAT32");
}

TEST(FlightLog, Fat32WithAPartitionTable) {
  fly_land_check(test_support::make_image("fat32mbr", 32, 80, 1, true), "FAT32+MBR");
}

TEST(FlightLog, Fat16WithAPartitionTable) {
  fly_land_check(test_support::make_image("fat16mbr", 16, 48, 2, true), "FAT16+MBR");
}

TEST(FlightLog, FragmentedFreeSpaceGetsAContiguousRun) {
  // 200 files of 32 KiB, the rest of the card filled, then every other file deleted: the free
  // space is 100 holes of 32 KiB, none longer.
  Image img = test_support::make_image("frag", 16, 8, 2);  // 1 KiB clusters
  test_support::mcopy_in_many(img, "F", 200, 32 * 1024);
  test_support::mcopy_in(img, "REST.DAT", test_support::free_bytes(img));
  ASSERT_EQ(test_support::free_bytes(img), 0u);
  std::string names;
  for (int i = 0; i < 200; i += 2) names += " F" + std::to_string(i) + ".DAT";
  test_support::mdel(img, names);
  ASSERT_EQ(test_support::free_bytes(img), 100u * 32 * 1024);
  std::vector<Row> kept;
  uint32_t number = 0, blocks = 0;
  {
    Flight f(img);
    logger::LogConfig config;
    config.min_file_blocks = 32;  // 16 KiB
    ASSERT_EQ(f.open(config), LogState::kLogging) << logger::fat_error_name(f.log.fat_error());
    number = f.log.file().number;
    blocks = f.log.file().block_count;
    EXPECT_EQ(blocks, 64u);  // one whole 32 KiB hole
    f.fly(600);
    EXPECT_EQ(f.log.state(), LogState::kFull);
    kept = f.kept;
  }
  std::string report;
  EXPECT_TRUE(test_support::fsck_clean(img, &report)) << report;
  quadlog::FatImage fat(quadlog::read_file(img.path));
  const quadlog::FatFile* lf = nullptr;
  for (const auto& ff : fat.root_files()) {
    if (ff.name == log_name(number)) lf = &ff;
  }
  ASSERT_TRUE(lf);
  EXPECT_EQ(lf->size, blocks * 512);
  std::vector<uint8_t> file = test_support::mcopy_out(img, log_name(number));
  quadlog::Log log = quadlog::read_log(file);
  expect_rows(log, kept, kept.size());
  EXPECT_EQ(log.blocks_valid, blocks);
}

TEST(FlightLog, NearlyFullCardTakesWhatIsLeftAndStopsCleanly) {
  Image img = test_support::make_image("nearfull", 16, 16, 4);
  try {
    for (int i = 0; i < 100; ++i) test_support::mcopy_in(img, "BIG" + std::to_string(i) + ".DAT", 1024 * 1024);
  } catch (const std::exception&) {
  }
  try {
    for (int i = 0; i < 100; ++i) test_support::mcopy_in(img, "MID" + std::to_string(i) + ".DAT", 96 * 1024);
  } catch (const std::exception&) {
  }
  std::vector<Row> kept;
  uint32_t number;
  {
    Flight f(img);
    logger::LogConfig config;
    config.min_file_blocks = 8;
    ASSERT_EQ(f.open(config), LogState::kLogging) << logger::fat_error_name(f.log.fat_error());
    number = f.log.file().number;
    EXPECT_LT(f.log.file().block_count, 200u);
    f.fly(2000);
    EXPECT_EQ(f.log.state(), LogState::kFull);
    EXPECT_EQ(f.log.counters().rows_dropped + f.kept.size(), 2000u);
    kept = f.kept;
  }
  std::string report;
  EXPECT_TRUE(test_support::fsck_clean(img, &report)) << report;
  quadlog::Log log = quadlog::read_log(test_support::mcopy_out(img, log_name(number)));
  expect_rows(log, kept, kept.size());
  // A card with less than the minimum free is refused with a reason.
  {
    Flight f(img);
    logger::LogConfig config;
    config.min_file_blocks = 4096;
    EXPECT_EQ(f.open(config), LogState::kNoVolume);
    EXPECT_EQ(f.log.fat_error(), logger::FatError::kNoSpace);
  }
}

TEST(FlightLog, FullMidFlightStopsCleanlyAndTheLoopGoesOn) {
  Image img = test_support::make_image("fullmid", 16, 16, 4);
  std::vector<Row> kept;
  uint32_t dropped = 0;
  {
    Flight f(img);
    logger::LogConfig config;
    config.file_blocks = 20;
    ASSERT_EQ(f.open(config), LogState::kLogging);
    f.fly(400);
    EXPECT_EQ(f.log.state(), LogState::kFull);
    EXPECT_FALSE(f.model->commands(25) == 0);
    EXPECT_LE(f.max_step_bytes, 2u * 160u + 24u);
    dropped = f.log.counters().rows_dropped;
    kept = f.kept;
  }
  EXPECT_EQ(dropped + kept.size(), 400u);
  EXPECT_GT(dropped, 200u);
  std::string report;
  EXPECT_TRUE(test_support::fsck_clean(img, &report)) << report;
  quadlog::Log log = quadlog::read_log(test_support::mcopy_out(img, "LOG00000.BIN"));
  expect_rows(log, kept, kept.size());
  EXPECT_EQ(log.blocks_valid, 20u);
}

TEST(FlightLog, NoCardCountsEveryRowAndNeverStallsTheLoop) {
  Image img = test_support::make_image("nocard", 16, 16, 4);
  Flight f(img, false);
  EXPECT_EQ(f.open(), LogState::kCardError);
  EXPECT_EQ(f.log.sd_error(), logger::SdError::kNoCard);
  uint64_t t0 = now_us();
  f.fly(100);
  EXPECT_LE(now_us() - t0, 100u * 10000u + 10u);
  EXPECT_EQ(f.log.counters().rows_dropped, 100u);
  EXPECT_EQ(f.max_step_bytes, 0u);
}

TEST(FlightLog, ExfatIsRefusedWithAReason) {
  Image img = test_support::make_image("exfat", 16, 16, 4);
  {
    std::fstream io(img.path, std::ios::binary | std::ios::in | std::ios::out);
    io.seekp(3);
    io.write("EXFAT   ", 8);
  }
  Flight f(img);
  EXPECT_EQ(f.open(), LogState::kNoVolume);
  EXPECT_EQ(f.log.fat_error(), logger::FatError::kExfat);
}

std::vector<uint8_t> image_bytes(const Image& img) {
  std::ifstream in(img.path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(FlightLog, OpenPastItsBudgetInTheFatScanLeavesTheCardUntouched) {
  // 64 MiB in 512-byte clusters: the scan alone reads 512 FAT sectors, far more than 100 ms.
  Image img = test_support::make_image("budgetscan", 32, 64, 1);
  const std::vector<uint8_t> before = image_bytes(img);
  {
    Flight f(img);
    logger::LogConfig config;
    config.open_budget_ms = 100;
    EXPECT_EQ(f.open(config), LogState::kCardError);
    EXPECT_EQ(f.log.fat_error(), logger::FatError::kTooSlow);
    EXPECT_EQ(f.log.sd_error(), logger::SdError::kNone);
    EXPECT_GT(f.log.open_us(), 100000u);
    EXPECT_LE(f.log.open_us(), 100000u + 2000u);  // stops at the next FAT sector
    f.fly(10);                                    // the loop goes on, rows counted as dropped
    EXPECT_EQ(f.log.counters().rows_dropped, 10u);
    EXPECT_EQ(f.max_step_bytes, 0u);
  }
  EXPECT_TRUE(image_bytes(img) == before);
}

TEST(FlightLog, ASlowCardEndsTheOpenAtItsBudgetAndLeavesNoFile) {
  // Every block write busy 20 ms: the chain's 1,024 FAT writes would take 20 s.
  Image img = test_support::make_image("budgetchain", 32, 64, 1);
  devices::SdCard::Config slow;
  slow.write_busy_us = 20000;
  {
    Flight f(img, true, 4, slow);
    logger::LogConfig config;  // the 5 s default
    EXPECT_EQ(f.open(config), LogState::kCardError);
    EXPECT_EQ(f.log.fat_error(), logger::FatError::kTooSlow);
    const uint32_t budget_us = (uint32_t)config.open_budget_ms * 1000u;
    EXPECT_GT(f.log.open_us(), budget_us);
    EXPECT_LE(f.log.open_us(), budget_us + 100000u);  // one FAT sector more at most (3 blocks)
  }
  // No directory entry points at the chain written so far: no file, only lost clusters.
  quadlog::FatImage fat(quadlog::read_file(img.path));
  EXPECT_TRUE(fat.root_files().empty());
  std::string report;
  EXPECT_FALSE(test_support::fsck_clean(img, &report));
  EXPECT_EQ(report.find("LOG"), std::string::npos) << report;
  // A good card next time still gets its log (after the lost chain).
  {
    Flight f(img);
    ASSERT_EQ(f.open(), LogState::kLogging) << logger::fat_error_name(f.log.fat_error());
    EXPECT_EQ(f.log.file().number, 0u);
    f.fly(20);
    f.land();
    EXPECT_EQ(f.log.state(), LogState::kClosed);
  }
  EXPECT_FALSE(test_support::mcopy_out(img, "LOG00000.BIN").empty());
  std::cout << "fsck after a chain cut by the deadline:\n" << report;
}

TEST(FlightLog, Fat32WithMirroringOffWritesOnlyTheActiveFat) {
  Image img = test_support::make_image("activefat", 32, 64, 1);
  {
    std::fstream io(img.path, std::ios::binary | std::ios::in | std::ios::out);
    io.seekp(40);
    io.put((char)0x81);  // BPB_ExtFlags: mirroring off, FAT #1 active (fatgen103)
  }
  const std::vector<uint8_t> before = image_bytes(img);
  const uint32_t reserved = before[14] | (before[15] << 8);
  const uint32_t fat_blocks = before[36] | (before[37] << 8) | (before[38] << 16) | ((uint32_t)before[39] << 24);
  {
    Flight f(img);
    ASSERT_EQ(f.open(), LogState::kLogging) << logger::fat_error_name(f.log.fat_error());
  }
  const std::vector<uint8_t> after = image_bytes(img);
  auto fat_copy = [&](const std::vector<uint8_t>& b, uint32_t copy) {
    const size_t first = (reserved + copy * fat_blocks) * 512;
    return std::vector<uint8_t>(b.begin() + first, b.begin() + first + fat_blocks * 512);
  };
  EXPECT_TRUE(fat_copy(after, 0) == fat_copy(before, 0));  // the inactive copy untouched
  const std::vector<uint8_t> active = fat_copy(after, 1);
  // The chain in the active copy: cluster 3 (after the root's cluster 2) points at 4.
  EXPECT_EQ(active[12] | (active[13] << 8) | (active[14] << 16), 4);
}

// A card write stall of stall_ms at iteration 100; returns rows lost.
uint32_t stall_case(const std::string& name, uint32_t stall_ms, long height_every = 0) {
  Image img = test_support::make_image(name, 32, 64, 1);
  std::vector<Row> kept;
  uint32_t lost;
  {
    Flight f(img);
    f.height_every = height_every;
    if (f.open() != LogState::kLogging) return 0xFFFFFFFF;
    f.fly(100);
    f.model->stall_next_writes(stall_ms * 1000);
    f.fly(400);
    f.land();
    EXPECT_EQ(f.log.state(), LogState::kClosed) << logger::log_state_name(f.log.state());
    EXPECT_GE(f.log.card_counters().max_busy_us, stall_ms * 1000 - 10000);
    lost = f.log.counters().rows_dropped;
    EXPECT_EQ(lost + f.kept.size(), 500u);
    if (height_every > 0) {
      // Offered again until taken, the HGT records are all there but those the stall swallowed.
      EXPECT_LE(f.heights_kept, 500 / height_every);
      EXPECT_GE(f.heights_kept, 500 / height_every - (long)(stall_ms / (10 * height_every)) - 1);
    }
    kept = f.kept;
  }
  std::string report;
  EXPECT_TRUE(test_support::fsck_clean(img, &report)) << report;
  quadlog::Log log = quadlog::read_log(test_support::mcopy_out(img, "LOG00000.BIN"));
  expect_rows(log, kept, kept.size());
  EXPECT_EQ(log.rows_dropped, lost);
  return lost;
}

// The last block lent out and given back over and over, at every phase of the ring (blocks
// sealed, queued, part-way to the card): the borrower scribbles over its block, the log keeps
// every row in order with three blocks and gets the fourth back.
TEST(FlightLog, LendingTheLastBlockLosesNoRow) {
  Image img = test_support::make_image("lend", 32, 64, 1);
  std::vector<Row> kept;
  long lends = 0;
  {
    Flight f(img);
    ASSERT_EQ(f.open(), LogState::kLogging);
    for (long n = 0; n < 1200; ++n) {
      // Lent for 1..23 iterations, back for 1..7: every offset of the ring comes round.
      const long phase = n % 31;
      if (phase == 7 && !f.log.lent()) {
        uint8_t* b = f.log.lend_block();
        ASSERT_NE(b, nullptr) << n;
        EXPECT_EQ(b, f.ring.data() + 3 * 512);
        EXPECT_TRUE(f.log.lent());
        EXPECT_EQ(f.log.lend_block(), nullptr) << "one block, once";
        ++lends;
      }
      if (f.log.lent()) std::memset(f.ring.data() + 3 * 512, (int)(n & 0xFF), 512);  // the borrower at work
      if (phase == 7 + (n / 31) % 23 + 1 && f.log.lent()) f.log.give_back();
      f.fly(1);
    }
    f.log.give_back();
    f.fly(50);
    f.land();
    EXPECT_EQ(f.log.state(), LogState::kClosed);
    EXPECT_EQ(f.log.counters().rows_dropped, 0u);
    kept = f.kept;
  }
  EXPECT_GT(lends, 30);
  quadlog::Log log = quadlog::read_log(test_support::mcopy_out(img, "LOG00000.BIN"));
  expect_rows(log, kept, kept.size());
  EXPECT_EQ(log.blocks_dropped, 0u);
}

TEST(FlightLog, NoBlockIsLentWhileEveryBlockHoldsRecordsOrWithoutACard) {
  {
    Image img = test_support::make_image("lendfull", 32, 64, 1);
    Flight f(img);
    ASSERT_EQ(f.open(), LogState::kLogging);
    f.fly(20);
    f.model->stall_next_writes(400 * 1000);  // the card stops taking blocks: the ring fills
    f.fly(40);
    ASSERT_EQ(f.log.queued_blocks(), 4);
    EXPECT_EQ(f.log.lend_block(), nullptr);
  }
  Image img = test_support::make_image("lendnocard", 16, 16, 4);
  Flight f(img, false);
  ASSERT_NE(f.open(), LogState::kLogging);
  EXPECT_NE(f.log.lend_block(), nullptr) << "no card: the ring is idle";
  f.open();  // a fresh start takes the block back
  EXPECT_FALSE(f.log.lent());
  EXPECT_NE(f.log.lend_block(), nullptr);
  f.log.give_back();
  EXPECT_FALSE(f.log.lent());
}

TEST(FlightLog, A200msCardStallLosesNoRow) {
  uint32_t lost = stall_case("stall200", 200);
  std::cout << "rows lost in a 200 ms stall at 100 Hz: " << lost << "\n";
  EXPECT_EQ(lost, 0u);
}

TEST(FlightLog, A200msCardStallLosesNoRowWithTheHeightRecordsToo) {
  // The firmware's mix: a ROW every iteration, an HGT every tenth (config::kLogHeightHz), the HGT
  // through append_optional(): it yields while the card is behind. (Appended like a ROW, it would
  // cost 2 rows in this stall.)
  uint32_t lost = stall_case("stall200h", 200, 10);
  std::cout << "rows lost in a 200 ms stall with HGT at 10 Hz: " << lost << "\n";
  EXPECT_EQ(lost, 0u);
}

TEST(FlightLog, A500msCardStallDropsAndCountsRowsAndRecovers) {
  uint32_t lost = stall_case("stall500", 500);
  std::cout << "rows lost in a 500 ms stall at 100 Hz: " << lost << "\n";
  EXPECT_GT(lost, 0u);
  EXPECT_LT(lost, 40u);  // 50 rows arrive during the stall; the ring holds 4 blocks of 7
}

TEST(FlightLog, ACardPulledMidWriteFailsTheLogNotTheLoop) {
  Image img = test_support::make_image("pulled", 16, 16, 4);
  std::vector<Row> kept;
  uint32_t committed_rows_max;
  {
    Flight f(img);
    ASSERT_EQ(f.open(), LogState::kLogging);
    f.fly(200);
    f.fly(1);  // part of a block on the wire
    f.model->remove();
    uint64_t t0 = now_us();
    f.fly(100);
    EXPECT_LE(now_us() - t0, 100u * 10000u + 10u);
    EXPECT_EQ(f.log.state(), LogState::kFailed);
    EXPECT_EQ(f.log.sd_error(), logger::SdError::kWriteNoResponse);
    EXPECT_GT(f.log.counters().rows_dropped, 90u);
    committed_rows_max = (uint32_t)f.kept.size();
    kept = f.kept;
    f.model->insert();
  }
  std::string report;
  EXPECT_TRUE(test_support::fsck_clean(img, &report)) << report;
  quadlog::Log log = quadlog::read_log(test_support::mcopy_out(img, "LOG00000.BIN"));
  auto rows = log.of_type(logger::format::kRecordRow);
  EXPECT_GE(rows.size() + 4 * 7 + 7, (size_t)committed_rows_max);  // at most the ring's worth lost
  expect_rows(log, kept, rows.size());
}

TEST(FlightLog, PowerCutAtRandomBlocksKeepsEveryCommittedBlock) {
  std::mt19937 rng(20261215);
  for (int trial = 0; trial < 6; ++trial) {
    Image img = test_support::make_image("cut" + std::to_string(trial), trial % 2 ? 32 : 16, trial % 2 ? 64 : 16,
                                         trial % 2 ? 1 : 4);
    std::vector<Row> kept;
    uint32_t first_block, committed;
    {
      Flight f(img);
      ASSERT_EQ(f.open(), LogState::kLogging);
      first_block = f.log.file().first_block;
      f.fly(std::uniform_int_distribution<long>(20, 700)(rng));
      // The cut lands somewhere inside an iteration's SPI traffic.
      f.model->set_time_us(now_us());
      f.model->power_cut();
      committed = f.model->last_committed_block() - first_block + 1;
      kept = f.kept;
    }
    std::string report;
    EXPECT_TRUE(test_support::fsck_clean(img, &report)) << report;
    quadlog::Log log = quadlog::read_log(test_support::mcopy_out(img, "LOG00000.BIN"));
    EXPECT_EQ(log.blocks_valid, committed) << trial;  // every committed block back, nothing else
    EXPECT_EQ(log.blocks_dropped, 0u);
    auto rows = log.of_type(logger::format::kRecordRow);
    expect_rows(log, kept, rows.size());
    EXPECT_GE(rows.size() + 5 * 7, kept.size());
  }
}

TEST(FlightLog, PreEraseAndCrcModeWork) {
  Image img = test_support::make_image("erase", 16, 16, 4);
  std::vector<Row> kept;
  {
    Flight f(img);
    logger::LogConfig config;
    config.pre_erase = true;
    config.sd.crc = true;
    config.file_blocks = 1024;
    ASSERT_EQ(f.open(config), LogState::kLogging);
    EXPECT_EQ(f.model->commands(38), 1u);
    EXPECT_TRUE(f.model->crc_mode());
    f.fly(300);
    f.land();
    EXPECT_EQ(f.model->crc_errors(), 0u);
    kept = f.kept;
  }
  std::string report;
  EXPECT_TRUE(test_support::fsck_clean(img, &report)) << report;
  quadlog::Log log = quadlog::read_log(test_support::mcopy_out(img, "LOG00000.BIN"));
  expect_rows(log, kept, 300);
}

TEST(LogReader, StaleBlocksOfAnOlderFileAndTornBlocksAreDroppedAndReported) {
  Image img = test_support::make_image("stale", 16, 16, 4);
  std::vector<Row> kept;
  {
    Flight f(img);
    ASSERT_EQ(f.open(), LogState::kLogging);
    f.fly(300);
    f.land();
    kept = f.kept;
  }
  std::vector<uint8_t> file = test_support::mcopy_out(img, "LOG00000.BIN");
  quadlog::Log whole = quadlog::read_log(file);
  const uint32_t n = whole.blocks_valid;
  ASSERT_GT(n, 10u);
  // Blocks of another session after the prefix (as an older file in the same clusters leaves).
  std::vector<uint8_t> stale = file;
  for (uint32_t b = n; b < n + 5; ++b) {
    std::copy(file.begin() + 512 * (b - n + 4), file.begin() + 512 * (b - n + 5), stale.begin() + 512 * b);
    stale[512 * b + 8] ^= 0x55;  // session
  }
  quadlog::Log s = quadlog::read_log(stale);
  EXPECT_EQ(s.blocks_valid, n);
  EXPECT_EQ(s.blocks_dropped, 5u);
  // A torn last block: the CRC fails, the prefix ends before it.
  std::vector<uint8_t> torn = file;
  torn[512 * (n - 1) + 100] ^= 0xFF;
  quadlog::Log t = quadlog::read_log(torn);
  EXPECT_EQ(t.blocks_valid, n - 1);
  EXPECT_EQ(t.blocks_dropped, 1u);
  EXPECT_NE(t.end_reason.find("torn"), std::string::npos);
  EXPECT_THROW(quadlog::read_log(std::vector<uint8_t>(4096, 0)), std::runtime_error);
}

}  // namespace
