// SPDX-License-Identifier: BSD-3-Clause
// nmea_out.h - what a GlobalSat EM-406a (SiRF III) sends at 4800 baud in its default set: GGA,
// GSA and RMC every second, GSV every five, from a position; with no fix the position fields are
// empty, the fix flags say so.
#pragma once

#include <stdint.h>

#include <string>

namespace sitl {

struct GpsFix {
  double lat_deg = 0, lon_deg = 0, alt_m = 0;
  double ground_speed_m_s = 0, course_deg = 0;
  bool valid = true;
  int satellites = 8;
  double hdop = 1.0;
};

// "$...*hh\r\n" around a body (no '$', no '*').
std::string nmea_sentence(const std::string& body);
// One second's sentences at UTC seconds-of-day `utc_s` (with GSV when include_gsv).
std::string em406a_second(const GpsFix& fix, double utc_s, bool include_gsv);

}  // namespace sitl
