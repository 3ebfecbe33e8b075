// SPDX-License-Identifier: BSD-3-Clause
// cases_gps.cpp - the NMEA parser (average per byte over a real capture, and the byte that
// commits a sentence), geodesy, the GPS Kalman filter and the navigator.
#include <stdint.h>

#include "bench.h"
#include "gps.h"
#include "nav.h"
#include "nmea_stream.h"

namespace {
gps::NmeaParser g_parser;
gps::LocalFrame g_frame;
nav::GpsKalman g_kalman;
nav::Mission g_mission;
nav::Navigator g_navigator;

// Feeds one sentence of a stream but its final '\n' (the byte that commits), returns the
// index of that byte.
uint16_t feed_until_commit(uint16_t from, const char* stream = kStream) {
  uint16_t i = from;
  for (; pgm_read_byte(&stream[i]) != '\n'; ++i) g_parser.encode(pgm_read_byte(&stream[i]), i);
  return i;
}
}  // namespace

void bench_gps_cases() {
  const uint16_t n = sizeof(kStream) - 1;
  BENCH_CASE("gps.encode_per_byte", n, { bench::keep(g_parser.encode(pgm_read_byte(&kStream[bench_i]), bench_i)); });
  uint16_t last = feed_until_commit(0);  // a GGA sentence
  BENCH_CASE("gps.encode_gga_commit_byte", 1, { bench::keep(g_parser.encode('\n', last)); });
  uint16_t i = (uint16_t)(last + 1);
  while (pgm_read_byte(&kStream[i + 3]) != 'R') i = (uint16_t)(feed_until_commit(i) + 1);
  last = feed_until_commit(i);  // the RMC sentence
  BENCH_CASE("gps.encode_rmc_commit_byte", 1, { bench::keep(g_parser.encode('\n', last)); });
  // The capture's first GGA alone (parsed in full, as GNS and GLL are): the fair comparison.
  const uint16_t n_gga = (uint16_t)(feed_until_commit(0) + 1);
  BENCH_CASE("gps.encode_per_byte_gga", n_gga,
             { bench::keep(g_parser.encode(pgm_read_byte(&kStream[bench_i]), bench_i)); });
  const uint16_t n_gnss = sizeof(kGnssStream) - 1;
  BENCH_CASE("gps.encode_per_byte_gns_gll", n_gnss,
             { bench::keep(g_parser.encode(pgm_read_byte(&kGnssStream[bench_i]), bench_i)); });
  last = feed_until_commit(0, kGnssStream);
  BENCH_CASE("gps.encode_gns_commit_byte", 1, { bench::keep(g_parser.encode('\n', last)); });
  last = feed_until_commit((uint16_t)(last + 1), kGnssStream);
  BENCH_CASE("gps.encode_gll_commit_byte", 1, { bench::keep(g_parser.encode('\n', last)); });
  last = feed_until_commit(0);  // back to the capture's first GGA for the geodesy cases below
  g_parser.encode('\n', last);

  const gps::Location here = g_parser.location();
  const gps::Location there = {here.lat_e7 + 1234, here.lon_e7 - 5678};
  BENCH_CASE("gps.distance_between_m", 10, { bench::keep(gps::distance_between_m(here, there)); });
  BENCH_CASE("gps.course_to_deg", 10, { bench::keep(gps::course_to_deg(here, there)); });
  g_frame.set_origin(here);
  float north = 0, east = 0;
  BENCH_CASE("gps.local_frame_to_ne_m", 10, {
    g_frame.to_ne_m(there, north, east);
    bench::keep(north);
  });
  g_kalman.update_position(north, east);  // initialises
  BENCH_CASE("nav.kalman_predict", 10, { g_kalman.predict(0.1f, 0.1f, -0.2f); });
  BENCH_CASE("nav.kalman_update_position", 10,
             { bench::keep(g_kalman.update_position(north + 1.0f, east - 1.0f, 0.16f)); });
  BENCH_CASE("nav.kalman_update_fix_velocity", 10, { bench::keep(g_kalman.update_fix_velocity(0.5f, -0.4f)); });
  nav::Waypoint w = {there, 10.0f, 2.0f};
  g_mission.add(w);
  g_navigator.start_mission(g_mission, g_frame);
  nav::NavInput in = {0.5f, -0.3f, 0.2f, 0.1f, 0.3f, true};
  BENCH_CASE("nav.navigator_update", 10, { bench::keep(g_navigator.update(in, 0.1f)); });
}
