// SPDX-License-Identifier: BSD-3-Clause
// quad-log end to end: a card image logged by the real writer, then every subcommand, and bad
// input (one line on stderr, the documented exit status, no partial output left behind).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>

#include "card_image.h"
#include "fake_hal.h"
#include "hal/clock.h"
#include "logger.h"
#include "sd_card_model.h"

namespace {
namespace fs = std::filesystem;
using test_support::run;

std::string quad_log() { return QUAD_LOG_BIN; }

// A card image with LOG00000.BIN holding `rows` rows and one event.
test_support::Image logged_card(const std::string& name, int rows) {
  test_support::Image img = test_support::make_image(name, 16, 16, 4);
  hal::fake::reset();
  hal::clock::init();
  devices::SdCard card(img.path);
  hal::fake::spi_attach(&card);
  std::vector<uint8_t> ring(4 * 512);
  logger::FlightLog log(ring.data(), 4);
  logger::LogConfig config;
  config.file_blocks = 2048;
  EXPECT_EQ(log.open(config, hal::clock::now_us, 7), logger::LogState::kLogging);
  logger::format::Event e = logger::make_event(hal::clock::now_us(), logger::format::kEventArmed, 1, 0);
  log.append(&e, sizeof e);
  for (int i = 0; i < rows; ++i) {
    hal::fake::clock_advance_us(10000);
    logger::format::Row r = {};
    r.type = logger::format::kRecordRow;
    r.t_s = hal::clock::now_us();
    r.roll_rad = (int16_t)(i * 10);
    log.append(&r, sizeof r);
    log.step(hal::clock::now_us());
  }
  log.close();
  for (int i = 0; i < 500 && log.state() == logger::LogState::kClosing; ++i) {
    hal::fake::clock_advance_us(10000);
    log.step(hal::clock::now_us());
  }
  EXPECT_EQ(log.state(), logger::LogState::kClosed);
  hal::fake::spi_attach(nullptr);
  return img;
}

int lines(const std::string& s) { return (int)std::count(s.begin(), s.end(), '\n'); }

TEST(QuadLog, ExtractInfoCsvPlot) {
  test_support::Image img = logged_card("cli", 300);
  const std::string dir = test_support::temp_dir() + "/cli_out";
  std::string out;
  ASSERT_EQ(run(quad_log() + " extract " + img.path + " -o " + dir, &out), 0) << out;
  EXPECT_NE(out.find("LOG00000.BIN"), std::string::npos) << out;
  EXPECT_NE(out.find("300 rows"), std::string::npos) << out;
  const std::string bin = dir + "/LOG00000.BIN";
  ASSERT_TRUE(fs::exists(bin));
  EXPECT_EQ(fs::file_size(bin) % 512, 0u);
  EXPECT_LT(fs::file_size(bin), 2048u * 512u);  // only the valid prefix

  ASSERT_EQ(run(quad_log() + " info " + bin, &out), 0) << out;
  EXPECT_NE(out.find("rows: 300 kept, 0 dropped"), std::string::npos) << out;
  EXPECT_NE(out.find("armed"), std::string::npos) << out;
  // 10 ms steps plus the SPI time of the step before (up to 0.2 ms here).
  EXPECT_TRUE(out.find("rate 99.") != std::string::npos || out.find("rate 100.0") != std::string::npos) << out;
  EXPECT_NE(out.find("0 gaps"), std::string::npos) << out;

  const std::string csv = dir + "/roll.csv";
  ASSERT_EQ(run(quad_log() + " csv " + bin + " -o " + csv + " --columns t_s,roll_rad", &out), 0) << out;
  std::ifstream in(csv);
  std::string comment, units, header, first;
  std::getline(in, comment);
  std::getline(in, units);
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(comment[0], '#');
  EXPECT_EQ(units, "# units,s,rad");
  EXPECT_EQ(header, "t_s,roll_rad");
  EXPECT_NE(first.find(",0"), std::string::npos) << first;
  ASSERT_EQ(run(quad_log() + " csv " + bin + " --columns roll_rad", &out), 0);
  EXPECT_EQ(lines(out), 303);                           // 2 comment lines, the header, 300 rows
  EXPECT_NE(out.find("\n0.299\n"), std::string::npos);  // row 299: 2990 x 1e-4 rad
  ASSERT_EQ(run(quad_log() + " csv " + bin + " --type EVENT", &out), 0);
  EXPECT_NE(out.find("t_s,event,a,b"), std::string::npos) << out;

  const std::string png = dir + "/roll.png";
  ASSERT_EQ(run(quad_log() + " plot " + bin + " --columns roll_rad,esc1_us -o " + png, &out), 0) << out;
  EXPECT_GT(fs::file_size(png), 1000u);
}

// A log of the first firmware that logged (commit 2eaeca1), committed as it wrote it
// (testdata/make_first_firmware_log.sh): format version 1 with an older schema than today's (ROW
// without script_kind, rc5_us a u16 of us where it is now a byte of 8 us, no HGT record).
// quad-log reads every log by the schema the log carries, so an old log reads as it did.
TEST(QuadLog, ReadsALogOfTheFirstLoggingFirmware) {
  const std::string bin = std::string(QUAD_LOGGER_TESTDATA) + "/first_firmware_v1.bin";
  std::string out;
  ASSERT_EQ(run(quad_log() + " info " + bin, &out), 0) << out;
  EXPECT_NE(out.find("format version 1, session 0x5eed0001"), std::string::npos) << out;
  EXPECT_NE(out.find("blocks: 8 valid of 8"), std::string::npos) << out;
  EXPECT_NE(out.find("rows: 20 kept, 0 dropped"), std::string::npos) << out;
  EXPECT_NE(out.find("rate 100.00 Hz"), std::string::npos) << out;
  EXPECT_NE(out.find("stack: 1234 bytes never used"), std::string::npos) << out;
  EXPECT_NE(out.find("boot"), std::string::npos) << out;
  EXPECT_NE(out.find("armed"), std::string::npos) << out;

  ASSERT_EQ(run(quad_log() + " csv " + bin + " --columns t_s,rc5_us,roll_rad,esc1_us", &out), 0) << out;
  EXPECT_NE(out.find("# units,s,us,rad,us\nt_s,rc5_us,roll_rad,esc1_us\n1.000000,1500,0,1100\n"), std::string::npos)
      << out;
  EXPECT_NE(out.find("\n1.190000,1519,0.19,1290\n"), std::string::npos) << out;  // the last row
  EXPECT_EQ(lines(out), 23);                                                     // 2 comments, header, 20 rows
  // What the old firmware did not log is a clear error, not a column of zeros.
  EXPECT_EQ(run(quad_log() + " csv " + bin + " --columns script_kind", &out), 1);
  EXPECT_NE(out.find("no column 'script_kind'"), std::string::npos) << out;
  EXPECT_EQ(run(quad_log() + " csv " + bin + " --type HGT", &out), 1);
  EXPECT_EQ(lines(out), 1) << out;
}

TEST(QuadLog, BadInputIsOneLineAndADocumentedExitStatus) {
  test_support::Image img = logged_card("clibad", 20);
  const std::string dir = test_support::temp_dir() + "/bad";
  fs::create_directories(dir);
  std::string out;
  EXPECT_EQ(run(quad_log() + " --help", &out), 0);
  EXPECT_EQ(run(quad_log(), &out), 2);
  EXPECT_EQ(lines(out), 1) << out;
  EXPECT_EQ(run(quad_log() + " csv", &out), 2);
  EXPECT_EQ(run(quad_log() + " info a b c --bogus", &out), 2);
  EXPECT_EQ(lines(out), 1) << out;
  EXPECT_EQ(run(quad_log() + " info " + dir + "/missing.bin", &out), 1);
  EXPECT_EQ(lines(out), 1) << out;
  EXPECT_EQ(out.rfind("quad-log: ", 0), 0u) << out;
  // Not a log: nothing written.
  const std::string junk = dir + "/junk.bin";
  {
    std::ofstream f(junk, std::ios::binary);
    f << std::string(4096, 'j');
  }
  EXPECT_EQ(run(quad_log() + " csv " + junk + " -o " + dir + "/junk.csv", &out), 1);
  EXPECT_EQ(lines(out), 1) << out;
  EXPECT_FALSE(fs::exists(dir + "/junk.csv"));
  EXPECT_FALSE(fs::exists(dir + "/junk.csv.part"));
  // A column that does not exist: the reason names it, no CSV left.
  ASSERT_EQ(run(quad_log() + " extract " + img.path + " -o " + dir, &out), 0) << out;
  EXPECT_EQ(run(quad_log() + " csv " + dir + "/LOG00000.BIN -o " + dir + "/x.csv --columns nope", &out), 1);
  EXPECT_NE(out.find("no column 'nope'"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir + "/x.csv"));
  // Not a card image.
  EXPECT_EQ(run(quad_log() + " extract " + junk + " -o " + dir + "/e", &out), 1);
  EXPECT_EQ(lines(out), 1) << out;
  // A card without logs.
  test_support::Image empty = test_support::make_image("cliempty", 16, 16, 4);
  EXPECT_EQ(run(quad_log() + " extract " + empty.path + " -o " + dir + "/e", &out), 1);
  EXPECT_NE(out.find("no LOGnnnnn.BIN"), std::string::npos) << out;
}

}  // namespace
