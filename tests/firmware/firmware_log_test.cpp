// SPDX-License-Identifier: BSD-3-Clause
// The research loop end to end on the host: the firmware (app::setup/run_iteration on the host
// HAL) flies the 6-DOF model (tools/model) through the GY-80 chip models, runs the channel-5
// chirp, and logs to the bus-level SD card model on a mkfs.vfat image. Then, as after a real
// flight: fsck.vfat, mcopy the log off the card, quad-log csv, quad-sysid fit on the roll axis.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "app.h"
#include "calibration.h"
#include "card_image.h"
#include "config.h"
#include "fake_hal.h"
#include "flight.h"
#include "gy80_board.h"
#include "hal/esc_pwm.h"
#include "log_task.h"
#include "model.h"
#include "receiver_frame.h"
#include "sd_card_model.h"
#include "storage.h"

namespace {

constexpr uint16_t kLow = 1100, kHigh = 1900, kStickMin = 1024, kStickCenter = 1536;

class ClosedLoop {
 public:
  devices::Gy80Board board;
  model::Quadcopter craft;
  std::unique_ptr<devices::SdCard> card;
  uint16_t rc[6] = {kStickMin, kStickCenter, kStickCenter, kStickCenter, kLow, kLow};
  std::string console;
  long iteration = 0;

  explicit ClosedLoop(const std::string& image_path,
                      const devices::SdCard::Config& card_config = devices::SdCard::Config()) {
    hal::fake::reset();
    // The chip models are ideal: the board as calibrated on the bench (docs/calibration.md).
    const calibration::Calibration cal =
        calibration::ideal_board(config::stick_config(), config::kEscCalibrationMin_us, config::kEscCalibrationMax_us);
    storage::encode(calibration::kRecord, &cal, hal::fake::eeprom_cells() + calibration::kRecord.address);
    // A charged 4S pack on A0 through the divider (arming is refused below 3.5 V a cell).
    const double counts = 16.4 / config::kBatteryDividerRatio / config::kAdcReference_V * 1024.0;
    hal::fake::adc_set_counts(config::kBatteryAdcChannel, (uint16_t)std::min(1023.0, counts + 0.5));
    card = std::make_unique<devices::SdCard>(image_path, card_config);
    hal::fake::spi_attach(card.get());
    craft.reset_on_ground();
    sense();
    board.set_field_gauss({0.22f, 0.0f, 0.42f});
    board.set_pressure_pa(101325.0);
    board.set_temperature_c(20.0);
    for (uint8_t a : devices::Gy80Board::kAddresses) hal::fake::i2c_attach(a, board.device(a));
    app::setup();
    console += hal::fake::uart_take_output(0);
  }
  ~ClosedLoop() { hal::fake::spi_attach(nullptr); }

  void sense() {
    model::Output o = craft.output();
    board.set_specific_force_m_s2({(float)o.specific_force_body_m_s2.x(), (float)o.specific_force_body_m_s2.y(),
                                   (float)o.specific_force_body_m_s2.z()});
    board.set_rates_rad_s({(float)o.x[model::kP], (float)o.x[model::kQ], (float)o.x[model::kR]});
  }
  void step() {
    board.set_time_us(hal::fake::clock_total_ticks() / 2);
    sense();
    if (iteration % 2 == 0) test_support::receiver_frame(rc);
    app::run_iteration();
    model::Pulses p;
    for (uint8_t m = 0; m < 4; ++m) p[m] = hal::esc::pulse_ticks(m) / 2.0;
    craft.set_pulses_us(p);
    craft.step(0.01);
    console += hal::fake::uart_take_output(0);
    ++iteration;
  }
  void run_s(double s) {
    for (long n = (long)(s * 100); n > 0; --n) step();
  }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) out.push_back(f);
  return out;
}

TEST(FirmwareLog, ACardTooSlowToOpenTheLogBootsWithTheLogOffAndFlies) {
  // 20 ms a block write: the FAT chain of a 32 MiB file in 512-byte clusters would take 20 s.
  test_support::Image img = test_support::make_image("slowcard", 32, 64, 1);
  devices::SdCard::Config slow;
  slow.write_busy_us = 20000;
  ClosedLoop f(img.path, slow);
  EXPECT_NE(f.console.find("log: card-error sd=ok fat=too-slow open-ms=5"), std::string::npos) << f.console;
  EXPECT_EQ(log_task::log().fat_error(), logger::FatError::kTooSlow);
  EXPECT_LE(log_task::log().open_us(), (uint32_t)config::log_config().open_budget_ms * 1000u + 100000u);
  f.run_s(5.0);
  f.rc[5] = kHigh;  // arm: the loop runs, the log is simply off
  f.run_s(0.3);
  EXPECT_EQ(flight::status().state, safety::State::kArmed) << f.console;
  EXPECT_EQ(app::loop_stats().overruns(), 0u);
  EXPECT_GT(log_task::log().counters().rows_dropped, 500u);
}

TEST(FirmwareLog, ChirpFlightLogIdentifiesTheRollResponse) {
  test_support::Image img = test_support::make_image("flight", 32, 64, 1);
  size_t rows_logged = 0;
  {
    ClosedLoop f(img.path);
    EXPECT_NE(f.console.find("log: LOG00000.BIN"), std::string::npos) << f.console;
    f.run_s(5.0);     // gyro calibration and the boot grace
    f.rc[5] = kHigh;  // arm
    f.run_s(0.3);
    ASSERT_EQ(flight::status().state, safety::State::kArmed) << f.console;
    f.rc[0] = 1700;  // climb out, then the chirp (3 s hold, 75 s sweep, 3 s hold)
    f.run_s(2.0);
    f.rc[4] = kHigh;
    f.run_s(82.0);
    f.rc[4] = kLow;
    f.run_s(0.5);
    f.rc[0] = kStickMin;
    f.rc[5] = kLow;  // disarm
    f.run_s(1.0);
    const logger::FlightLog& log = log_task::log();
    EXPECT_EQ(log.state(), logger::LogState::kLogging);
    EXPECT_EQ(log.counters().rows_dropped, 0u);
    EXPECT_EQ(app::loop_stats().overruns(), 0u);
    rows_logged = log.counters().records;
    EXPECT_NE(f.console.find("log=logging"), std::string::npos);
    // Power off at the end of the flight: whatever the card had committed is the log.
    f.card->set_time_us(hal::fake::clock_total_ticks() / 2);
    f.card->power_cut();
  }
  std::string report;
  ASSERT_TRUE(test_support::fsck_clean(img, &report)) << report;
  const std::string dir = test_support::temp_dir();
  std::vector<uint8_t> bin = test_support::mcopy_out(img, "LOG00000.BIN");
  ASSERT_FALSE(bin.empty());
  {
    std::ofstream out(dir + "/LOG00000.BIN", std::ios::binary);
    out.write(reinterpret_cast<const char*>(bin.data()), (std::streamsize)bin.size());
  }
  std::string out;
  ASSERT_EQ(test_support::run(std::string(QUAD_LOG_BIN) + " info " + dir + "/LOG00000.BIN", &out), 0) << out;
  std::cout << out;
  EXPECT_NE(out.find("armed"), std::string::npos);
  EXPECT_NE(out.find("script-start"), std::string::npos);
  const std::string csv = dir + "/flight.csv";
  ASSERT_EQ(test_support::run(std::string(QUAD_LOG_BIN) + " csv " + dir + "/LOG00000.BIN -o " + csv +
                                  " --columns t_s,roll_sp_rad,roll_rad,script,u2",
                              &out),
            0)
      << out;
  // The chirp's window from the log itself: where the script signal is not zero.
  std::ifstream in(csv);
  std::string line, header;
  double t_first = -1, t_last = -1;
  size_t rows = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header.empty()) {
      header = line;
      continue;
    }
    auto v = split(line);
    ++rows;
    if (std::stod(v[3]) != 0.0) {
      if (t_first < 0) t_first = std::stod(v[0]);
      t_last = std::stod(v[0]);
    }
  }
  EXPECT_EQ(header, "t_s,roll_sp_rad,roll_rad,script,u2");
  EXPECT_GT(rows, 9000u);
  EXPECT_LE(rows, rows_logged);
  ASSERT_GT(t_last - t_first, 70.0);
  const std::string json = dir + "/roll.json";
  char window[96];
  ASSERT_LT(std::snprintf(window, sizeof window, " --t0 %.2f --t1 %.2f", t_first, t_last), (int)sizeof window);
  int rc = test_support::run(std::string(QUAD_SYSID_BIN) + " fit --csv " + csv +
                                 " --input roll_sp_rad --output roll_rad --time t_s" + window +
                                 " --num 0 --den 2 --delay --wmin 0.7 --wmax 12 --json " + json,
                             &out);
  ASSERT_EQ(rc, 0) << out;
  std::ifstream jf(json);
  nlohmann::json j = nlohmann::json::parse(jf);
  std::cout << "roll closed loop from the SD log: num " << j["num"] << " den " << j["den"] << " delay " << j["delay_s"]
            << " s, J " << j["cost_J"] << ", coherence " << j["coherence_mean"] << "\n";
  EXPECT_GT(j["coherence_mean"].get<double>(), 0.8);
  EXPECT_LT(j["cost_J"].get<double>(), 100.0);
  // Angle tracking: the measured closed loop follows the setpoint at the low end of the sweep
  // (gain near 0 dB, little phase lag at 1 rad/s) and rolls off above the inner loop's band.
  const auto &w = j["frequencies_rad_s"], &mag = j["magnitude_db"], &ph = j["phase_deg"];
  ASSERT_GT(w.size(), 10u);
  size_t low = 0, high = 0;
  for (size_t i = 0; i < w.size(); ++i) {
    if (std::fabs(std::log(w[i].get<double>() / 1.0)) < std::fabs(std::log(w[low].get<double>() / 1.0))) low = i;
    if (std::fabs(std::log(w[i].get<double>() / 10.0)) < std::fabs(std::log(w[high].get<double>() / 10.0))) high = i;
  }
  std::cout << "at " << w[low] << " rad/s: " << mag[low] << " dB, " << ph[low] << " deg; at " << w[high]
            << " rad/s: " << mag[high] << " dB, " << ph[high] << " deg\n";
  EXPECT_NEAR(
      mag[low].get<double>(), -1.0,
      3.5);  // measured -2.7 dB: the estimator pulls the angle towards the accelerometer's "level" (docs/sysid.md)
  EXPECT_GT(ph[low].get<double>(), -30.0);
  EXPECT_LT(ph[high].get<double>(), ph[low].get<double>() - 20.0);
}

}  // namespace
