// SPDX-License-Identifier: BSD-3-Clause
#include "nmea_out.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sitl {
// The buffers below hold a field or a whole sentence body; a sentence is at most 82 characters
// (NMEA 0183) and every buffer is larger than what it receives, so snprintf's length is not needed.
namespace {

std::string time_field(double utc_s) {
  long ms = std::lround(std::fmod(utc_s, 86400.0) * 1000.0);
  char b[48];
  (void)std::snprintf(b, sizeof b, "%02ld%02ld%02ld.%03ld", (ms / 3600000) % 24, (ms / 60000) % 60, (ms / 1000) % 60,
                      ms % 1000);
  return b;
}

// ddmm.mmmm,N / dddmm.mmmm,E
std::string angle_fields(double deg, bool latitude) {
  const char hemi = latitude ? (deg < 0 ? 'S' : 'N') : (deg < 0 ? 'W' : 'E');
  double a = std::fabs(deg);
  int d = (int)a;
  double m = (a - d) * 60.0;
  if (m >= 59.99995) {  // rounds up to a whole degree
    ++d;
    m = 0;
  }
  char b[32];
  (void)std::snprintf(b, sizeof b, latitude ? "%02d%07.4f,%c" : "%03d%07.4f,%c", d, m, hemi);
  return b;
}

}  // namespace

std::string nmea_sentence(const std::string& body) {
  uint8_t cs = 0;
  for (char c : body) cs ^= (uint8_t)c;
  char tail[8];
  (void)std::snprintf(tail, sizeof tail, "*%02X\r\n", cs);
  return "$" + body + tail;
}

std::string em406a_second(const GpsFix& fix, double utc_s, bool include_gsv) {
  const std::string t = time_field(utc_s);
  std::string out;
  char b[160];
  const int sats = fix.valid ? fix.satellites : 0;
  if (fix.valid) {
    (void)std::snprintf(b, sizeof b, "GPGGA,%s,%s,%s,1,%02d,%.1f,%.1f,M,0.0,M,,0000", t.c_str(),
                        angle_fields(fix.lat_deg, true).c_str(), angle_fields(fix.lon_deg, false).c_str(), sats,
                        fix.hdop, fix.alt_m);
  } else {
    (void)std::snprintf(b, sizeof b, "GPGGA,%s,,,,,0,00,,,M,0.0,M,,0000", t.c_str());
  }
  out += nmea_sentence(b);
  std::string gsa = fix.valid ? "GPGSA,A,3" : "GPGSA,A,1";
  for (int i = 0; i < 12; ++i) {
    if (i < sats) {
      (void)std::snprintf(b, sizeof b, ",%02d", 2 + 3 * i);
      gsa += b;
    } else {
      gsa += ",";
    }
  }
  if (fix.valid) {
    (void)std::snprintf(b, sizeof b, ",%.1f,%.1f,%.1f", fix.hdop * 1.8, fix.hdop, fix.hdop * 1.4);
    gsa += b;
  } else {
    gsa += ",,,";
  }
  out += nmea_sentence(gsa);
  if (include_gsv) {
    const int in_view = 10;
    const int n = (in_view + 3) / 4;
    for (int s = 0; s < n; ++s) {
      (void)std::snprintf(b, sizeof b, "GPGSV,%d,%d,%02d", n, s + 1, in_view);
      std::string gsv = b;
      for (int k = s * 4; k < std::min(in_view, s * 4 + 4); ++k) {
        const int snr = k < sats ? 30 + (k * 7) % 15 : 0;
        if (snr) {
          (void)std::snprintf(b, sizeof b, ",%02d,%02d,%03d,%02d", 2 + 3 * k, 15 + (k * 11) % 70, (k * 37) % 360, snr);
        } else {
          (void)std::snprintf(b, sizeof b, ",%02d,%02d,%03d,", 2 + 3 * k, 15 + (k * 11) % 70, (k * 37) % 360);
        }
        gsv += b;
      }
      out += nmea_sentence(gsv);
    }
  }
  if (fix.valid) {
    (void)std::snprintf(b, sizeof b, "GPRMC,%s,A,%s,%s,%.2f,%.2f,151226,,,A", t.c_str(),
                        angle_fields(fix.lat_deg, true).c_str(), angle_fields(fix.lon_deg, false).c_str(),
                        fix.ground_speed_m_s / 0.514444, fix.course_deg);
  } else {
    (void)std::snprintf(b, sizeof b, "GPRMC,%s,V,,,,,,,151226,,,N", t.c_str());
  }
  out += nmea_sentence(b);
  return out;
}

}  // namespace sitl
