// SPDX-License-Identifier: BSD-3-Clause
// simulation.h - the exact firmware image (build/avr/firmware/quadfc.elf) on a simulated
// ATmega2560 (libsimavr through tools/avrsim) flying tools/model's 6-DOF quadcopter, every
// peripheral at its bus: the GY-80 chips on a TWI unit with real bus timing, the receiver's six
// 50 Hz pulse trains on PK0-PK5, the ESC outputs decoded from Timer3/Timer4, the EM-406a's NMEA
// on USART2 at 4800 baud, the battery divider on ADC0, the console on USART0, USART1 bridged to
// UDP, an SPI unit with real timing for an SD card. A scenario (scenario.h) drives pilot and
// faults and checks assertions; the run measures the firmware's timing at no cost to it.
#pragma once

#include <stdint.h>

#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scenario.h"
#include "spi_unit.h"

namespace sitl {

struct Options {
  std::string elf;
  Scenario scenario;
  double physics_hz = 1000;      // model steps per simulated second, lockstep with the CPU
  std::FILE* console = nullptr;  // USART0 text goes here too (not owned); null: kept only
  int udp_port = 0;              // USART1 <-> UDP on 127.0.0.1 (0: off)
  std::string vcd_path;          // pin and bus trace
  bool gdb = false;              // wait for avr-gdb on port 1234
  bool progress = false;         // progress lines on stderr: the phase and the simulated time
  double trace_hz = 100;         // samples kept for plots and the flight metrics
  // The EEPROM: false, a board calibrated on the bench (calibration::ideal_board(): the chip
  // models are ideal); true, a new board (erased: arming refused until calibrated).
  bool blank_eeprom = false;
};

// One sample of the flight, for plots.
struct TraceRow {
  double t_s, roll_deg, pitch_deg, yaw_deg, alt_m, fw_roll_deg, fw_pitch_deg;
  // Position about the scenario's origin (m): the model's truth, what the simulated GPS last
  // reported (truth plus its wandering error), the firmware's estimate from its status line
  // (1 Hz; NaN while it has no valid position).
  double north_m, east_m, gps_north_m, gps_east_m, fw_north_m, fw_east_m;
  double esc_us[4];
  double stick_us[7];  // channels 1..7
};

class Simulation {
 public:
  static std::unique_ptr<Simulation> create(const Options& options, std::string* error);
  ~Simulation();

  // The SD card model (or any SPI slave) on the SPI bus, chip select PB0 (pin 53). Not owned;
  // call before run(). E.g. avrsim::SpiSlaveRef<devices::SdCard> ref(card); sim.attach_spi(&ref).
  void attach_spi(avrsim::SpiSlave* slave);

  // Runs the scenario to its end. False with *error on a simulator failure (the image crashed);
  // assertion results are in summary().
  bool run(std::string* error);

  int failed_assertions() const;
  nlohmann::json summary() const;  // deterministic: same seed, same bytes
  const std::string& console_text() const;
  const std::vector<TraceRow>& trace() const;
  double wall_seconds() const;  // of the last run()
  double cpu_seconds() const;   // process CPU time of the last run() (the machine may be shared)
  double simulated_seconds() const;

 private:
  Simulation();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sitl
