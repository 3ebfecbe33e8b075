// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer target for gps::NmeaParser (run by ctest as fuzz.nmea_fuzz, seeds in fuzz_corpus/).
//
// Besides the sanitizers (no crash, overflow, UB, hang), it checks the parser against an
// independent, deliberately plain model of what a trustworthy sentence is: the bytes from '$' to
// a CR or LF, at most kMaxSentenceChars of printable ASCII, whose text is "$" body "*" h h with
// XOR(body) == hh. At every byte:
//   - passed_checksum goes up exactly when the model says such a sentence just ended;
//   - encode() returns true only at such a byte (no value from a bad checksum, ever);
//   - committed values change only when encode() returns true, and always lie in range.
// Any violation calls abort(), which libFuzzer reports as a crash with the input saved.
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "gps.h"

namespace {

void check(bool ok) {
  if (!ok) abort();
}

struct Model {
  char line[256];
  size_t length = 0;
  bool active = false;
  bool dropped = false;  // too long, or a byte outside printable ASCII

  int hex(char c) const {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    return -1;
  }
  bool trustworthy() const {
    if (dropped || length < 4 || length > gps::NmeaParser::kMaxSentenceChars) return false;
    const char* star = (const char*)memchr(line, '*', length);
    if (!star || (size_t)(star - line) != length - 3) return false;
    int hi = hex(star[1]), lo = hex(star[2]);
    if (hi < 0 || lo < 0) return false;
    uint8_t x = 0;
    for (const char* p = line + 1; p < star; ++p) x ^= (uint8_t)*p;
    return x == (uint8_t)(hi * 16 + lo);
  }
  // Returns true if this byte ended a trustworthy sentence.
  bool feed(uint8_t c) {
    if (c == '$') {
      active = true;
      dropped = false;
      length = 0;
      line[length++] = '$';
      return false;
    }
    if (!active) return false;
    if (c == '\r' || c == '\n') {
      active = false;
      return trustworthy();
    }
    if (c < 0x20 || c > 0x7E) dropped = true;
    if (length < sizeof(line)) {
      line[length++] = (char)c;
    } else {
      dropped = true;
    }
    return false;
  }
};

struct Snapshot {
  gps::Location location;
  int32_t altitude_mm;
  uint32_t speed;
  uint16_t course, hdop;
  uint8_t sats, quality, mode;
  gps::UtcTime time;
  gps::UtcDate date;
  int16_t variation;
  char modes[gps::kMaxConstellations + 1];
  uint16_t valid_mask;
  bool has_fix;
};

Snapshot snap(const gps::NmeaParser& p) {
  Snapshot s;
  memset(&s, 0, sizeof(s));
  s.location = p.location();
  s.altitude_mm = p.altitude_mm();
  s.speed = p.speed_knots_e3();
  s.course = p.course_cdeg();
  s.hdop = p.hdop_e2();
  s.sats = p.satellites();
  s.quality = p.fix_quality();
  s.mode = p.fix_mode();
  s.time = p.time();
  s.date = p.date();
  s.variation = p.variation_cdeg();
  strncpy(s.modes, p.constellation_modes(), sizeof(s.modes) - 1);
  for (uint8_t i = 0; i < gps::kItemCount; ++i) {
    if (p.valid((gps::Item)i)) s.valid_mask = (uint16_t)(s.valid_mask | (1u << i));
  }
  s.has_fix = p.has_fix();
  return s;
}

bool same(const Snapshot& a, const Snapshot& b) {
  return a.location.lat_e7 == b.location.lat_e7 && a.location.lon_e7 == b.location.lon_e7 &&
         a.altitude_mm == b.altitude_mm && a.speed == b.speed && a.course == b.course && a.hdop == b.hdop &&
         a.sats == b.sats && a.quality == b.quality && a.mode == b.mode && a.time.hour == b.time.hour &&
         a.time.minute == b.time.minute && a.time.second == b.time.second && a.time.millisecond == b.time.millisecond &&
         a.date.year == b.date.year && a.date.month == b.date.month && a.date.day == b.date.day &&
         a.valid_mask == b.valid_mask && a.has_fix == b.has_fix && a.variation == b.variation &&
         strcmp(a.modes, b.modes) == 0;
}

void check_ranges(const gps::NmeaParser& p) {
  if (p.valid(gps::kLocation)) {
    check(p.location().lat_e7 >= -900000000 && p.location().lat_e7 <= 900000000);
    check(p.location().lon_e7 >= -1800000000 && p.location().lon_e7 <= 1800000000);
  }
  if (p.valid(gps::kTime)) {
    check(p.time().hour < 24 && p.time().minute < 60 && p.time().second <= 60 && p.time().millisecond < 1000);
  }
  if (p.valid(gps::kDate)) {
    check(p.date().month >= 1 && p.date().month <= 12 && p.date().day >= 1 && p.date().day <= 31);
    check(p.date().year >= 1980 && p.date().year <= 2079);
  }
  if (p.valid(gps::kCourse)) check(p.course_cdeg() < 36000);
  if (p.valid(gps::kFixQuality)) check(p.fix_quality() <= gps::kQualitySimulation);
  if (p.valid(gps::kFixMode)) check(p.fix_mode() >= 1 && p.fix_mode() <= 3);
  if (p.valid(gps::kSatellites)) check(p.satellites() <= 99);
  if (p.valid(gps::kAltitude)) check(p.altitude_mm() > -100000000 && p.altitude_mm() < 100000000);
  if (p.valid(gps::kVariation)) check(p.variation_cdeg() >= -18000 && p.variation_cdeg() <= 18000);
  const char* modes = p.constellation_modes();
  check(strlen(modes) <= gps::kMaxConstellations);
  for (const char* m = modes; *m; ++m) check(strchr("NADPRFEMS", *m) != nullptr);
  if (p.has_fix()) check(p.valid(gps::kLocation));
  const gps::Counters& c = p.counters();
  check(c.with_fix <= c.passed_checksum);
  check(c.malformed + c.unsupported_talker + c.unsupported_type <= c.passed_checksum);
  check(c.impossible_no_fix <= c.passed_checksum);
  // The mission check is a pure function of this state: any state gives a bitmask.
  const gps::FixRequirement need = {6, 200, 2000};
  const uint8_t refusals = gps::mission_fix_refusals(p, need, c.chars);
  check(refusals < (1u << 5));
  if (refusals == 0) check(p.has_fix() && p.satellites() >= 6 && p.hdop_e2() <= 200);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  gps::NmeaParser parser;
  Model model;
  uint32_t dollars = 0;
  Snapshot before = snap(parser);
  for (size_t i = 0; i < size; ++i) {
    const uint8_t c = data[i];
    if (c == '$') ++dollars;
    const uint32_t passed_before = parser.counters().passed_checksum;
    const bool completed = parser.encode(c, (uint32_t)i);
    const bool trusted = model.feed(c);
    const uint32_t passed_after = parser.counters().passed_checksum;
    check(passed_after == passed_before + (trusted ? 1u : 0u));
    if (completed) check(trusted);
    const Snapshot after = snap(parser);
    if (!completed) check(same(before, after));
    before = after;
    check_ranges(parser);
    const gps::Counters& k = parser.counters();
    check(k.chars == i + 1);
    check(k.passed_checksum + k.failed_checksum + k.overlong + k.torn <= dollars);
  }
  // Whatever position came out, the geodesy and the local frame take it without trouble.
  if (parser.valid(gps::kLocation)) {
    const gps::Location home = {415749702, -937505586};
    const float d = gps::distance_between_m(home, parser.location());
    const float course = gps::course_to_deg(home, parser.location());
    check(d >= 0.0f && d <= 2.1e7f);
    check(course >= 0.0f && course < 360.0f);
    char name[4];
    gps::cardinal(course, name);
    gps::LocalFrame frame;
    frame.set_origin(parser.location());
    float n = 0, e = 0;
    frame.to_ne_m(home, n, e);
    const gps::Location back = frame.from_ne_m(n, e);
    check(back.lat_e7 >= -900000000 && back.lat_e7 <= 900000000);
  }
  return 0;
}
