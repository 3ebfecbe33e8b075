// SPDX-License-Identifier: BSD-3-Clause
// The SD driver (libs/logger/sd_spi_card) against the bus-level card model.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>

#include <fstream>
#include <memory>

#include "card_image.h"
#include "crc.h"
#include "fake_hal.h"
#include "hal/clock.h"
#include "hal/spi.h"
#include "sd_card_model.h"
#include "sd_spi_card.h"

namespace {
using logger::SdError;
using logger::SdSpiCard;

std::string blank_image(const std::string& name, uint32_t blocks) {
  std::string path = test_support::temp_dir() + "/" + name;
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  std::vector<char> zero(512, 0);
  for (uint32_t i = 0; i < blocks; ++i) f.write(zero.data(), 512);
  return path;
}

uint64_t now_us() { return hal::fake::clock_total_ticks() / 2; }

struct Rig {
  std::unique_ptr<devices::SdCard> model;
  SdSpiCard card;
  explicit Rig(const devices::SdCard::Config& config = devices::SdCard::Config(), bool attach = true) {
    hal::fake::reset();
    hal::clock::init();
    model = std::make_unique<devices::SdCard>(blank_image("sd.img", 4096), config);
    if (attach) hal::fake::spi_attach(model.get());
  }
};

TEST(Crc, CommandCrcsOfTheSpecification) {
  // CMD0 and CMD8(0x1AA) are sent with these CRC bytes by every SPI host (spec 7.2.2).
  const uint8_t cmd0[5] = {0x40, 0, 0, 0, 0};
  const uint8_t cmd8[5] = {0x48, 0, 0, 0x01, 0xAA};
  EXPECT_EQ(logger::crc7(cmd0, 5), 0x95);
  EXPECT_EQ(logger::crc7(cmd8, 5), 0x87);
  // CRC-16/XMODEM check value, and 512 bytes of 0xFF as in the spec's example (7.2.3).
  const uint8_t check[9] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(logger::crc16(check, 9), 0x31C3);
  std::vector<uint8_t> ff(512, 0xFF);
  EXPECT_EQ(logger::crc16(ff.data(), 512), 0x7FA1);
}

TEST(SdSpiCard, InitialisesSdhcAndSwitchesToTheRunClock) {
  Rig rig;
  ASSERT_EQ(rig.card.init(logger::SdConfig(), hal::clock::now_us), SdError::kNone);
  EXPECT_TRUE(rig.card.high_capacity());
  EXPECT_TRUE(rig.model->initialised());
  EXPECT_EQ(hal::spi::clock_hz(), 8000000u);
  EXPECT_GE(rig.model->commands(41), 2u);  // idle for 50 ms first
  EXPECT_EQ(rig.model->commands(58), 1u);
}

TEST(SdSpiCard, SdscUsesByteAddressesAndVersion1CardsSkipCmd8) {
  for (bool v1 : {false, true}) {
    devices::SdCard::Config c;
    c.high_capacity = false;
    c.version1 = v1;
    Rig rig(c);
    ASSERT_EQ(rig.card.init(logger::SdConfig(), hal::clock::now_us), SdError::kNone) << v1;
    EXPECT_FALSE(rig.card.high_capacity());
    EXPECT_EQ(rig.model->commands(16), 1u);
    std::vector<uint8_t> out(512), in(512);
    for (int i = 0; i < 512; ++i) out[i] = (uint8_t)(i * 7 + 3);
    ASSERT_EQ(rig.card.write_block(100, out.data()), SdError::kNone);
    ASSERT_EQ(rig.card.read_block(100, in.data()), SdError::kNone);
    EXPECT_EQ(in, out);
    EXPECT_EQ(std::vector<uint8_t>(rig.model->block(100), rig.model->block(100) + 512), out);
  }
}

TEST(SdSpiCard, CrcModeIsTurnedOnAndChecked) {
  Rig rig;
  logger::SdConfig config;
  config.crc = true;
  ASSERT_EQ(rig.card.init(config, hal::clock::now_us), SdError::kNone);
  EXPECT_TRUE(rig.model->crc_mode());
  std::vector<uint8_t> out(512, 0x5A), in(512);
  ASSERT_EQ(rig.card.write_block(7, out.data()), SdError::kNone);
  ASSERT_EQ(rig.card.read_block(7, in.data()), SdError::kNone);
  EXPECT_EQ(in, out);
  EXPECT_EQ(rig.model->crc_errors(), 0u);
}

TEST(SdSpiCard, NoCardIsAnErrorQuickly) {
  Rig rig(devices::SdCard::Config(), false);
  uint64_t t0 = now_us();
  EXPECT_EQ(rig.card.init(logger::SdConfig(), hal::clock::now_us), SdError::kNoCard);
  EXPECT_LT(now_us() - t0, 100000u);
  EXPECT_EQ(rig.card.counters().errors, 1u);
  uint8_t buf[512];
  EXPECT_EQ(rig.card.read_block(0, buf), SdError::kNotReady);
}

TEST(SdSpiCard, ACardThatNeverLeavesIdleTimesOutAfterOneSecond) {
  Rig rig;
  rig.model->set_never_ready(true);
  uint64_t t0 = now_us();
  EXPECT_EQ(rig.card.init(logger::SdConfig(), hal::clock::now_us), SdError::kInitTimeout);
  EXPECT_GE(now_us() - t0, 1000000u);
  EXPECT_LT(now_us() - t0, 1100000u);
}

TEST(SdSpiCard, StreamSendsABlockInSlicesAndPollsTheBusyWithoutWaiting) {
  Rig rig;
  ASSERT_EQ(rig.card.init(logger::SdConfig(), hal::clock::now_us), SdError::kNone);
  ASSERT_EQ(rig.card.stream_begin(10), SdError::kNone);
  std::vector<uint8_t> data(512, 0xA5);
  rig.model->stall_next_writes(200000);
  int calls = 0;
  SdSpiCard::Step r;
  do {
    r = rig.card.stream_step(data.data(), 0, hal::clock::now_us(), 128);
    ++calls;
  } while (r == SdSpiCard::Step::kSending);
  EXPECT_EQ(r, SdSpiCard::Step::kAccepted);
  EXPECT_EQ(calls, 5);  // 1 token + 512 bytes in 128-byte slices
  // Busy for 200 ms: every poll returns at once.
  int polls = 0;
  while ((r = rig.card.stream_step(nullptr, 0, hal::clock::now_us(), 8)) == SdSpiCard::Step::kBusy) {
    uint64_t before = now_us();
    hal::fake::clock_advance_us(10000);
    EXPECT_LT(now_us() - before, 10100u);
    ++polls;
  }
  EXPECT_EQ(r, SdSpiCard::Step::kReady);
  EXPECT_NEAR(polls, 20, 1);
  EXPECT_EQ(rig.model->blocks_committed(), 1u);
  EXPECT_EQ(rig.model->last_committed_block(), 10u);
  rig.card.stream_stop();
  while ((r = rig.card.stream_step(nullptr, 0, hal::clock::now_us(), 8)) == SdSpiCard::Step::kBusy) {
    hal::fake::clock_advance_us(100);
  }
  EXPECT_EQ(r, SdSpiCard::Step::kStopped);
  uint8_t back[512];
  ASSERT_EQ(rig.card.read_block(10, back), SdError::kNone);
  EXPECT_EQ(std::vector<uint8_t>(back, back + 512), data);
}

TEST(SdSpiCard, BusyPastTheDeadlineIsAnError) {
  Rig rig;
  ASSERT_EQ(rig.card.init(logger::SdConfig(), hal::clock::now_us), SdError::kNone);
  ASSERT_EQ(rig.card.stream_begin(0), SdError::kNone);
  std::vector<uint8_t> data(512, 1);
  rig.model->stall_next_writes(5000000);
  SdSpiCard::Step r;
  while ((r = rig.card.stream_step(data.data(), 0, hal::clock::now_us(), 600)) == SdSpiCard::Step::kSending) {
  }
  ASSERT_EQ(r, SdSpiCard::Step::kAccepted);
  int polls = 0;
  while ((r = rig.card.stream_step(nullptr, 0, hal::clock::now_us(), 8)) == SdSpiCard::Step::kBusy) {
    hal::fake::clock_advance_us(10000);
    ++polls;
  }
  EXPECT_EQ(r, SdSpiCard::Step::kError);
  EXPECT_EQ(rig.card.last_error(), SdError::kBusyTimeout);
  EXPECT_NEAR(polls, 61, 2);  // the 600 ms deadline
  EXPECT_EQ(rig.card.counters().busy_timeouts, 1u);
}

TEST(SdSpiCard, APulledCardIsSeenAtTheNextBlock) {
  Rig rig;
  ASSERT_EQ(rig.card.init(logger::SdConfig(), hal::clock::now_us), SdError::kNone);
  ASSERT_EQ(rig.card.stream_begin(0), SdError::kNone);
  std::vector<uint8_t> data(512, 1);
  SdSpiCard::Step r;
  while ((r = rig.card.stream_step(data.data(), 0, hal::clock::now_us(), 200)) == SdSpiCard::Step::kSending) {
  }
  rig.model->remove();
  for (int i = 0; i < 10 && r != SdSpiCard::Step::kError; ++i) {
    r = rig.card.stream_step(data.data(), 0, hal::clock::now_us(), 600);
  }
  EXPECT_EQ(r, SdSpiCard::Step::kError);
  EXPECT_EQ(rig.card.last_error(), SdError::kWriteNoResponse);
  EXPECT_EQ(rig.model->blocks_committed(), 0u);  // pulled while programming: that block is lost
}

TEST(SdSpiCard, WriteErrorsAreReported) {
  Rig rig;
  ASSERT_EQ(rig.card.init(logger::SdConfig(), hal::clock::now_us), SdError::kNone);
  rig.model->set_write_errors(true);
  std::vector<uint8_t> data(512, 1);
  EXPECT_EQ(rig.card.write_block(3, data.data()), SdError::kWriteRejected);
  EXPECT_EQ(rig.card.counters().write_rejects, 1u);
}

// The image file on the host refuses a block (a full disk, here a file-size limit below the
// block's offset, EFBIG): the card model says which block and why instead of dropping it.
TEST(SdCardModel, ABlockTheImageFileCannotTakeIsReported) {
  Rig rig;
  ASSERT_EQ(rig.card.init(logger::SdConfig(), hal::clock::now_us), SdError::kNone);
  std::vector<uint8_t> data(512, 0xA5);
  ASSERT_EQ(rig.card.write_block(2, data.data()), SdError::kNone);
  EXPECT_EQ(rig.model->image_error(), "");

  rlimit saved{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &saved), 0);
  rlimit small = saved;
  small.rlim_cur = 8 * 512;                               // blocks 0..7 only
  void (*saved_handler)(int) = signal(SIGXFSZ, SIG_IGN);  // EFBIG instead of the signal
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  const SdError on_card = rig.card.write_block(100, data.data());
  const SdError after = rig.card.write_block(101, data.data());
  setrlimit(RLIMIT_FSIZE, &saved);
  signal(SIGXFSZ, saved_handler);

  // The card accepted both (its own storage took them); the image file did not.
  EXPECT_EQ(on_card, SdError::kNone);
  EXPECT_EQ(after, SdError::kNone);
  EXPECT_EQ(std::vector<uint8_t>(rig.model->block(100), rig.model->block(100) + 512), data);
  const std::string& error = rig.model->image_error();
  EXPECT_NE(error.find("cannot write block 100 of "), std::string::npos) << error;  // the first one
  EXPECT_NE(error.find("sd.img: File too large"), std::string::npos) << error;
  std::ifstream image(test_support::temp_dir() + "/sd.img", std::ios::binary);
  image.seekg(100 * 512);
  std::vector<char> on_disk(512);
  image.read(on_disk.data(), 512);
  EXPECT_EQ(on_disk, std::vector<char>(512, 0));

  // Below the limit again, writes reach the file; the loss stays reported.
  ASSERT_EQ(rig.card.write_block(3, data.data()), SdError::kNone);
  image.seekg(3 * 512);
  image.read(on_disk.data(), 512);
  EXPECT_EQ(on_disk, std::vector<char>(512, (char)0xA5));
  EXPECT_NE(rig.model->image_error().find("block 100"), std::string::npos);
}

}  // namespace
