// SPDX-License-Identifier: BSD-3-Clause
// field.h - the field as the end-to-end tests see it: the whole firmware (app::setup and
// app::run_iteration) on the host HAL with the four GY-80 chip models on the emulated TWI bus,
// receiver frames as pin edges on PK0..PK5, NMEA bytes on USART2, simulated time.
#pragma once

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "app.h"
#include "calibration.h"
#include "config.h"
#include "fake_hal.h"
#include "flight.h"
#include "gy80_board.h"
#include "hal/clock.h"
#include "hal/eeprom.h"
#include "hal/esc_pwm.h"
#include "storage.h"

namespace field {

constexpr uint16_t kLow = 1100, kHigh = 1900;  // two-position switches
constexpr uint16_t kStickMin = 1024, kStickCenter = 1536;

class Field {
 public:
  devices::Gy80Board board;
  // Receiver channels 1..6: throttle, roll, pitch, yaw, script (ch5), kill (ch6; high = run).
  uint16_t rc[6] = {kStickMin, kStickCenter, kStickCenter, kStickCenter, kLow, kLow};
  bool transmitter_on = true;
  // A receiver wire per channel: unplugged, that channel's pin stays low (no pulses at all).
  bool wire[6] = {true, true, true, true, true, true};
  std::string console;
  std::string gps_wire;  // bytes still to arrive from the GPS, at 4800 baud
  long iteration = 0;

  // The pack on A0 through the 10 k / 3.3 k divider (config.h), as the ADC would read it.
  void set_battery_v(double pack_v) {
    double counts = pack_v / config::kBatteryDividerRatio / config::kAdcReference_V * 1024.0;
    hal::fake::adc_set_counts(config::kBatteryAdcChannel, (uint16_t)std::min(1023.0, counts + 0.5));
  }
  double battery_v = 16.4;  // a charged 4S pack, set at every power-up

  // The chips' own time runs on across resets of the MCU (whose clock restarts at 0).
  uint64_t board_offset_us = 0;

  // What the EEPROM holds at the next power_up(): a board calibrated on the bench (level and ESC
  // range done, identity corrections: the chip models are ideal unless a test gives them
  // errors), an erased chip, or whatever the last run left (a power cycle).
  enum class Eeprom { kCalibrated, kBlank, kKeep };
  Eeprom eeprom = Eeprom::kCalibrated;
  static calibration::Calibration bench_calibration() {
    return calibration::ideal_board(config::stick_config(), config::kEscCalibrationMin_us,
                                    config::kEscCalibrationMax_us);
  }
  // The record as the firmware would find it (status kBlank when there is none).
  storage::Status stored(calibration::Calibration& out) const { return storage::load(calibration::kRecord, &out); }

  void power_up(bool with_imu = true) {
    board_offset_us += hal::fake::clock_total_ticks() / 2;
    std::vector<uint8_t> cells(hal::fake::eeprom_cells(), hal::fake::eeprom_cells() + hal::eeprom::kSizeBytes);
    hal::fake::reset();
    if (eeprom == Eeprom::kKeep) std::memcpy(hal::fake::eeprom_cells(), cells.data(), cells.size());
    if (eeprom == Eeprom::kCalibrated) {
      const calibration::Calibration c = bench_calibration();
      storage::encode(calibration::kRecord, &c, hal::fake::eeprom_cells() + calibration::kRecord.address);
    }
    set_battery_v(battery_v);
    board.set_specific_force_m_s2({0.0f, 0.0f, -9.80665f});  // level and still
    board.set_rates_rad_s({0.0f, 0.0f, 0.0f});
    board.set_field_gauss({0.22f, 0.0f, 0.42f});
    board.set_pressure_pa(101325.0);
    board.set_temperature_c(20.0);
    if (with_imu) attach_imu();
    app::setup();
    console += hal::fake::uart_take_output(0);
  }
  // The MCU resets with its RAM kept (watchdog, brown-out, reset button); the sensors, the
  // receiver and the pack carry on. mcusr: what the application reads (0 through the Mega's
  // bootloader, which clears it).
  void warm_restart(uint8_t mcusr = 0) {
    board_offset_us += hal::fake::clock_total_ticks() / 2;
    hal::fake::warm_reset(mcusr);
    set_battery_v(battery_v);
    attach_imu();
    app::setup();
    console += hal::fake::uart_take_output(0);
  }
  void attach_imu() {
    for (uint8_t a : devices::Gy80Board::kAddresses) hal::fake::i2c_attach(a, board.device(a));
  }
  void detach_imu_chip(uint8_t address) { hal::fake::i2c_detach(address); }

  // One receiver frame every other iteration (the AR6255's ~22 ms): every channel rises at
  // once and falls after its own pulse width, as edges on PK0..PK5.
  void frame() {
    uint8_t levels = 0;
    for (uint8_t ch = 0; ch < 6; ++ch) {
      if (wire[ch]) levels |= (uint8_t)(1u << ch);
    }
    hal::fake::pulse_capture_set_levels(levels);
    uint8_t order[6] = {0, 1, 2, 3, 4, 5};
    std::sort(order, order + 6, [this](uint8_t a, uint8_t b) { return rc[a] < rc[b]; });
    uint32_t t = 0;
    for (uint8_t ch : order) {
      hal::fake::clock_advance_us(rc[ch] - t);
      t = rc[ch];
      levels &= (uint8_t) ~(1u << ch);
      hal::fake::pulse_capture_set_levels(levels);
    }
  }

  void step() {
    board.set_time_us(board_offset_us + hal::fake::clock_total_ticks() / 2);
    if (transmitter_on && iteration % 2 == 0) frame();
    if (!gps_wire.empty()) {  // 480 bytes/s: 4.8 per 10 ms iteration
      size_t n = std::min<size_t>(gps_wire.size(), iteration % 5 == 0 ? 4 : 5);
      hal::fake::uart_receive(2, gps_wire.substr(0, n));
      gps_wire.erase(0, n);
    }
    app::run_iteration();
    console += hal::fake::uart_take_output(0);
    ++iteration;
  }
  // Steps until the next receiver frame has been sent and read.
  void next_frame() {
    long first = iteration;
    while (iteration == first || iteration % 2 != 1) step();
  }
  // A line typed on the console (USART0).
  void type(const std::string& line) { hal::fake::uart_receive(0, line + "\r\n"); }
  // Runs until the calibration record is written (at most `seconds`).
  bool run_until_saved(double seconds = 5.0) {
    for (long n = (long)(seconds * 100); n > 0; --n) {
      step();
      if (!flight::status().calibration_saving && !flight::status().calibrating) return true;
    }
    return false;
  }
  void run_s(double seconds) {
    for (long n = (long)(seconds * 100); n > 0; --n) step();
  }

  uint16_t pulse_us(uint8_t motor) const { return (uint16_t)(hal::esc::pulse_ticks(motor) / 2); }
  bool all_pulses(uint16_t us) const {
    for (uint8_t m = 0; m < 4; ++m) {
      if (pulse_us(m) != us) return false;
    }
    return true;
  }
  safety::State state() const { return flight::status().state; }

  // The pilot's arming sequence: kill switch seen in "kill", then flipped to "run".
  void arm() {
    rc[5] = kLow;
    run_s(0.2);
    rc[5] = kHigh;
    run_s(0.1);
  }
  void boot_and_arm() {
    power_up();
    run_s(5.0);  // gyro calibration (2 s) and the 4 s boot grace
    arm();
  }
};

}  // namespace field
