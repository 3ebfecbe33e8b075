// SPDX-License-Identifier: BSD-3-Clause
// scenario.h - a quad-sitl scenario: a plain-text, time-stamped script of pilot inputs, faults
// and assertions (docs/simulator.md has the full format). One statement per line, '#' comments:
//
//   seed 7                       settings (any order, before or between events)
//   duration 8                   simulated seconds
//   origin 47.3977 8.5456 488    GPS origin: latitude, longitude (deg), altitude (m)
//   battery 16.0                 pack volts at the start (4S)
//   eeprom blank                 a new board: nothing calibrated (default `calibrated`: ideal)
//   board-tilt 0 3               the GY-80 mounted rolled / pitched (deg) on the frame
//   0.0 throttle 1024            stick (throttle roll pitch yaw) in us, or `center`
//   4.5 kill run                 channel 6: kill (low) or run (high); run also arms
//   5.0 althold on|off           channel 7: the altitude-hold switch
//   5.0 hold 1.0                 the pilot flies the throttle to hold 1.0 m (`hold off` ends it)
//   6.0 radio lost | radio ok    every receiver wire; `wire 3 cut|ok` one channel (1..7)
//   6.0 glitch 2 2600            the next pulse on channel 2 is 2600 us
//   6.0 sensor gyro absent|garbage|ok   (accel gyro mag baro)
//   6.0 gps outage|garbage|ok    6.0 sd pulled|stalled|ok    6.0 battery 10.2
//                                (the pack also drives the motors: thrust goes with (V / 16 V)^2)
//   6.0 stuck-loop               the Timer5 compare interrupt masked: wait_tick never returns
//   6.0 brownout                 the supply dips: the chip resets with BORF set
//   6.0 gust 80 0.5              a roll gust for 0.5 s: rotor thrust pushed as by 80 us more on
//                                the left pair, 80 us less on the right (negative: the other way)
//   6.0 phase chirp roll         names what the flight is doing from here (progress line, events)
//   waypoint 20 0 3              a point north/east of the origin (m) and its radius (m): the
//                                harness counts those the true position reaches, in order
//                                (quantity waypoints_reached)
//   at 7.5 expect |roll| < 5     assertions: `at T`, `by T` (true at some time between the last
//                                event written above it and T),
//   from 5 to 8 expect ...       (true throughout), `end expect ...` (at the end of the run)
//
// Conditions: <quantity> <op> <value>; |q| takes the absolute value; op < <= > >= == != or
// `contains` (console text). Quantities: docs/simulator.md.
#pragma once

#include <stdint.h>

#include <string>
#include <vector>

namespace sitl {

struct Condition {
  std::string quantity;  // roll, state, max_loop_cycles, console, ...
  bool absolute = false;
  std::string op;    // < <= > >= == != contains
  std::string text;  // the value as written (words for state, strings for console)
  double number = 0;
  bool numeric = false;
  std::string source;  // the condition as written, for reports
};

struct Assertion {
  enum class Kind { kAt, kBy, kDuring, kEnd } kind = Kind::kAt;
  double t0_s = 0, t1_s = 0;  // at: t0; by: [t0 = the last event above it, t1]; during: [t0, t1]
  Condition cond;
  int line = 0;
};

struct Event {
  double t_s = 0;
  std::vector<std::string> words;  // command and arguments, validated by the parser
  int line = 0;
};

struct Waypoint {
  double north_m = 0, east_m = 0, radius_m = 0;
  int line = 0;
};

struct Scenario {
  std::string name;
  uint32_t seed = 1;
  double duration_s = 10;
  double origin_lat_deg = 47.397742, origin_lon_deg = 8.545594, origin_alt_m = 488.0;
  double battery_v = 16.0;                         // the paper's 4S pack at 4.0 V a cell (firmware/config.h)
  bool blank_eeprom = false;                       // else the ideal board's calibration
  double board_roll_deg = 0, board_pitch_deg = 0;  // the sensor board's mounting on the frame
  std::vector<Event> events;                       // sorted by time (stable)
  std::vector<Assertion> assertions;
  std::vector<Waypoint> waypoints;  // in the order they must be reached
};

// Parses a scenario; false and "line N: reason" in *error on bad input.
bool parse_scenario(const std::string& text, const std::string& name, Scenario* out, std::string* error);
bool load_scenario(const std::string& path, Scenario* out, std::string* error);

// Quantities a condition may name (kept with the parser so a typo fails at load time).
bool known_quantity(const std::string& q);

}  // namespace sitl
