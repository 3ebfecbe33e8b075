// SPDX-License-Identifier: BSD-3-Clause
// nmea.cpp - the streaming NMEA 0183 parser (see gps.h for the rules it enforces).
#include "gps.h"

namespace gps {
namespace {

using Term = NmeaParser::Term;

constexpr uint8_t kTermNegative = 1u << 0;
constexpr uint8_t kTermDot = 1u << 1;
constexpr uint8_t kTermBad = 1u << 2;  // a character no number allows here

constexpr uint8_t kLatValue = 1u << 0;
constexpr uint8_t kLatHemisphere = 1u << 1;
constexpr uint8_t kLonValue = 1u << 2;
constexpr uint8_t kLonHemisphere = 1u << 3;
constexpr uint8_t kWholePosition = kLatValue | kLatHemisphere | kLonValue | kLonHemisphere;
constexpr uint8_t kPositionImpossible = 1u << 4;  // a latitude/longitude well formed but out of range

constexpr uint8_t kIntDigitsKept = 9;  // 999,999,999 fits a uint32 with room for one more digit
constexpr uint8_t kFracDigitsKept = 8;

// Fewest fields (the name included) a well-formed sentence has: GGA ends with the DGPS station
// id (field 14), RMC with field 11 (the magnetic variation's E/W; SiRF puts the mode letter
// there; NMEA 2.3 adds the mode, 4.1 the navigational status), VTG with 'K' (field 8), GSA with
// VDOP (field 17; 4.1 adds the system id), GLL with the status (field 6; 2.3 adds the mode), GNS
// with the DGPS station id (field 12; 4.1 adds the navigational status).
constexpr uint8_t kMinFieldsGga = 15;
constexpr uint8_t kMinFieldsRmc = 12;
constexpr uint8_t kMinFieldsVtg = 9;
constexpr uint8_t kMinFieldsGsa = 18;
constexpr uint8_t kMinFieldsGll = 7;
constexpr uint8_t kMinFieldsGns = 13;

uint32_t pow10(uint8_t n) {
  uint32_t p = 1;
  while (n--) p *= 10;
  return p;
}

void term_clear(Term& t) {
  t.int_value = 0;
  t.frac_value = 0;
  t.int_digits = 0;
  t.frac_digits = 0;
  t.length = 0;
  t.first = 0;
  t.flags = 0;
}

void term_add(Term& t, char c) {
  if (t.length == 0) t.first = c;
  if (t.length != 0xFF) ++t.length;
  if (c >= '0' && c <= '9') {
    uint8_t d = (uint8_t)(c - '0');
    if (!(t.flags & kTermDot)) {
      if (t.int_digits < kIntDigitsKept) t.int_value = t.int_value * 10u + d;
      if (t.int_digits != 0xFF) ++t.int_digits;
    } else {
      if (t.frac_digits < kFracDigitsKept) t.frac_value = t.frac_value * 10u + d;
      if (t.frac_digits != 0xFF) ++t.frac_digits;
    }
  } else if (c == '.' && !(t.flags & kTermDot)) {
    t.flags |= kTermDot;
  } else if (c == '-' && t.length == 1) {
    t.flags |= kTermNegative;
  } else {
    // Letters are rare (flags, GNS modes): keeping them costs nothing on the digits' path.
    if (t.length <= sizeof(t.letters)) t.letters[t.length - 1] = c;
    t.flags |= kTermBad;
  }
}

bool is_empty(const Term& t) { return t.length == 0; }
bool is_letter(const Term& t, char letter) { return t.length == 1 && t.first == letter; }
bool has_dot(const Term& t) { return (t.flags & kTermDot) != 0; }

// digits [. digits] with an optional leading '-', at most max_int_digits before the point.
bool is_number(const Term& t, uint8_t max_int_digits, bool allow_negative) {
  if (t.flags & kTermBad) return false;
  if (t.int_digits == 0 || t.int_digits > max_int_digits) return false;
  if (has_dot(t) && t.frac_digits == 0) return false;
  if ((t.flags & kTermNegative) && !allow_negative) return false;
  return true;
}
bool is_integer(const Term& t, uint8_t max_digits) { return is_number(t, max_digits, false) && !has_dot(t); }

uint32_t frac8(const Term& t) {
  uint32_t f = t.frac_value;
  for (uint8_t d = t.frac_digits; d < kFracDigitsKept; ++d) f *= 10u;
  return f;
}

// |value| * 10^decimals, rounded half up on the digits below. The caller bounds int_digits so
// that the result fits (int_digits + decimals <= 9).
uint32_t scaled(const Term& t, uint8_t decimals) {
  uint32_t f = frac8(t);
  uint32_t unit = pow10((uint8_t)(kFracDigitsKept - decimals));
  uint32_t v = t.int_value * pow10(decimals) + f / unit;
  if (f % unit >= unit / 2u) ++v;
  return v;
}

enum class Angle : uint8_t { kOk, kSyntax, kImpossible };

// NMEA ddmm.mmmm / dddmm.mmmm: exactly degree_digits + 2 integer digits (else kSyntax);
// minutes below 60 and at most max_degrees (else kImpossible: well formed, but no position).
Angle angle_e7(const Term& t, uint8_t degree_digits, uint32_t max_degrees, int32_t& out) {
  if (!is_number(t, (uint8_t)(degree_digits + 2), false) || t.int_digits != degree_digits + 2) return Angle::kSyntax;
  uint32_t degrees = t.int_value / 100u;
  uint32_t minutes = t.int_value % 100u;
  if (minutes >= 60u) return Angle::kImpossible;
  uint32_t f = frac8(t);
  // minutes in 1e-7 (at most 600,000,000); /60 turns them into 1e-7 degree, rounded.
  uint32_t minutes_e7 = minutes * 10000000UL + f / 10u + (f % 10u >= 5u ? 1u : 0u);
  uint32_t e7 = degrees * 10000000UL + (minutes_e7 + 30u) / 60u;
  if (e7 > max_degrees * 10000000UL) return Angle::kImpossible;
  out = (int32_t)e7;
  return Angle::kOk;
}

bool parse_time(const Term& t, UtcTime& out) {
  if (!is_number(t, 6, false) || t.int_digits != 6) return false;
  uint32_t v = t.int_value;
  uint8_t hour = (uint8_t)(v / 10000u);
  uint8_t minute = (uint8_t)((v / 100u) % 100u);
  uint8_t second = (uint8_t)(v % 100u);
  if (hour > 23 || minute > 59 || second > 60) return false;
  out.hour = hour;
  out.minute = minute;
  out.second = second;
  out.millisecond = (uint16_t)(frac8(t) / 100000UL);
  return true;
}

bool parse_date(const Term& t, UtcDate& out) {
  if (!is_integer(t, 6) || t.int_digits != 6) return false;
  uint32_t v = t.int_value;
  uint8_t day = (uint8_t)(v / 10000u);
  uint8_t month = (uint8_t)((v / 100u) % 100u);
  uint8_t yy = (uint8_t)(v % 100u);
  if (day < 1 || day > 31 || month < 1 || month > 12) return false;
  out.day = day;
  out.month = month;
  out.year = (uint16_t)(yy >= 80 ? 1900u + yy : 2000u + yy);
  return true;
}

// Course over ground 0..360 degrees in 0.01 degree; 360 (some receivers print it) is 0.
bool parse_course(const Term& t, uint16_t& out) {
  if (!is_number(t, 3, false)) return false;
  uint32_t cdeg = scaled(t, 2);
  if (cdeg > 36000u) return false;
  out = (uint16_t)(cdeg == 36000u ? 0u : cdeg);
  return true;
}

bool parse_speed(const Term& t, uint32_t& knots_e3) {
  if (!is_number(t, 4, false)) return false;  // below 10,000 knots
  knots_e3 = scaled(t, 3);
  return true;
}

bool parse_dop(const Term& t, uint16_t& out) {
  if (!is_number(t, 3, false)) return false;
  uint32_t v = scaled(t, 2);
  out = (uint16_t)(v > 0xFFFFu ? 0xFFFFu : v);
  return true;
}

// RMC/VTG/GLL/GNS mode letter (NMEA 2.3+) on the GGA quality scale; 0xFF if not a mode letter.
uint8_t quality_of_mode(char mode) {
  switch (mode) {
    case 'N': return kQualityInvalid;
    case 'A': return kQualityGps;
    case 'D': return kQualityDgps;
    case 'P': return kQualityPps;
    case 'R': return kQualityRtkFixed;
    case 'F': return kQualityRtkFloat;
    case 'E': return kQualityEstimated;
    case 'M': return kQualityManual;
    case 'S': return kQualitySimulation;
    default: return 0xFF;
  }
}

// How good a GNS constellation mode is, to pick the best of several: 0 for N, E/M/S below every
// measured mode, RTK fixed at the top.
uint8_t mode_rank(char mode) {
  switch (mode) {
    case 'R': return 8;
    case 'F': return 7;
    case 'P': return 6;
    case 'D': return 5;
    case 'A': return 4;
    case 'E': return 3;
    case 'M': return 2;
    case 'S': return 1;
    default: return 0;
  }
}

bool is_letter_mode(const Term& t, char& mode) {
  if (t.length != 1 || quality_of_mode(t.first) == 0xFF) return false;
  mode = t.first;
  return true;
}

Talker talker_of(char a, char b) {
  if (a == 'G') {
    switch (b) {
      case 'P': return Talker::kGP;
      case 'N': return Talker::kGN;
      case 'L': return Talker::kGL;
      case 'A': return Talker::kGA;
      case 'B': return Talker::kGB;
      case 'Q': return Talker::kGQ;
      default: return Talker::kOther;
    }
  }
  if (a == 'B' && b == 'D') return Talker::kBD;
  return Talker::kOther;
}

Sentence sentence_of(char a, char b, char c) {
  if (a == 'G' && b == 'G' && c == 'A') return Sentence::kGga;
  if (a == 'R' && b == 'M' && c == 'C') return Sentence::kRmc;
  if (a == 'V' && b == 'T' && c == 'G') return Sentence::kVtg;
  if (a == 'G' && b == 'S' && c == 'A') return Sentence::kGsa;
  if (a == 'G' && b == 'L' && c == 'L') return Sentence::kGll;
  if (a == 'G' && b == 'N' && c == 'S') return Sentence::kGns;
  return Sentence::kOther;
}

int hex_value(uint8_t c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

uint32_t time_of_day_ms(const UtcTime& t) {
  return (((uint32_t)t.hour * 60u + t.minute) * 60u + t.second) * 1000u + t.millisecond;
}

}  // namespace

constexpr uint8_t NmeaParser::kMaxSentenceChars;  // C++14: odr-used constants need a definition
constexpr uint32_t NmeaParser::kNever;

void NmeaParser::reset() {
  location_ = {0, 0};
  location_tod_ms_ = kNever;
  altitude_mm_ = 0;
  speed_knots_e3_ = 0;
  course_cdeg_ = 0;
  hdop_e2_ = 0;
  satellites_ = 0;
  fix_quality_ = 0;
  fix_mode_ = 0;
  date_ = {0, 0, 0};
  time_ = {0, 0, 0, 0};
  variation_cdeg_ = 0;
  modes_[0] = 0;
  has_fix_ = false;
  valid_ = 0;
  updated_ = 0;
  for (uint8_t i = 0; i < kItemCount; ++i) stamp_ms_[i] = 0;
  counters_ = Counters();
  last_sentence_ = Sentence::kNone;
  last_talker_ = Talker::kOther;
  state_ = kIdle;
  sentence_ = Sentence::kNone;
  talker_ = Talker::kOther;
  name_length_ = 0;
  field_index_ = 0;
  sentence_chars_ = 0;
  parity_ = 0;
  checksum_ = 0;
  field_error_ = false;
  term_clear(term_);
}

uint32_t NmeaParser::age_ms(Item item, uint32_t now_ms) const {
  if (item >= kItemCount || !valid(item)) return kNever;
  return now_ms - stamp_ms_[item];
}

void NmeaParser::start_sentence() {
  state_ = kBody;
  sentence_ = Sentence::kNone;
  talker_ = Talker::kOther;
  name_length_ = 0;
  field_index_ = 0;
  sentence_chars_ = 1;
  parity_ = 0;
  checksum_ = 0;
  field_error_ = false;
  staged_ = Staged();
  term_clear(term_);
}

bool NmeaParser::encode(uint8_t c, uint32_t now_ms) {
  ++counters_.chars;
  if (c == '$') {
    if (state_ != kIdle) ++counters_.torn;
    start_sentence();
    return false;
  }
  if (state_ == kIdle) return false;

  const bool line_end = (c == '\r' || c == '\n');
  if (!line_end) {
    if (c < 0x20 || c > 0x7E) {  // line noise: NMEA is printable ASCII
      ++counters_.torn;
      state_ = kIdle;
      return false;
    }
    if (++sentence_chars_ > kMaxSentenceChars) {
      ++counters_.overlong;
      state_ = kIdle;
      return false;
    }
  }

  switch (state_) {
    case kBody:
      if (line_end) {  // no checksum: never trusted
        ++counters_.torn;
        state_ = kIdle;
      } else if (c == '*') {
        end_term();
        state_ = kChecksumHi;
      } else {
        parity_ ^= c;
        if (c == ',') {
          end_term();
        } else if (field_index_ == 0) {
          if (name_length_ < sizeof(name_)) name_[name_length_] = (char)c;
          if (name_length_ != 0xFF) ++name_length_;
        } else if (sentence_ != Sentence::kOther) {
          term_add(term_, (char)c);
        }
      }
      return false;
    case kChecksumHi:
    case kChecksumLo: {
      int h = hex_value(c);
      if (h < 0) {
        ++counters_.failed_checksum;
        state_ = kIdle;
        return false;
      }
      checksum_ = (uint8_t)((checksum_ << 4) | (uint8_t)h);
      state_ = (state_ == kChecksumHi) ? kChecksumLo : kLineEnd;
      return false;
    }
    case kLineEnd:
      state_ = kIdle;
      if (!line_end || checksum_ != parity_) {
        ++counters_.failed_checksum;
        return false;
      }
      ++counters_.passed_checksum;
      return commit(now_ms);
    case kIdle: break;
  }
  return false;
}

void NmeaParser::end_term() {
  if (field_index_ == 0) {
    sentence_ = Sentence::kOther;
    if (name_length_ >= 2) talker_ = talker_of(name_[0], name_[1]);
    if (talker_ != Talker::kOther && name_length_ == 5) sentence_ = sentence_of(name_[2], name_[3], name_[4]);
  } else {
    switch (sentence_) {
      case Sentence::kGga: field_gga(field_index_); break;
      case Sentence::kRmc: field_rmc(field_index_); break;
      case Sentence::kVtg: field_vtg(field_index_); break;
      case Sentence::kGsa: field_gsa(field_index_); break;
      case Sentence::kGll: field_gll(field_index_); break;
      case Sentence::kGns: field_gns(field_index_); break;
      default: break;
    }
  }
  if (field_index_ != 0xFF) ++field_index_;
  term_clear(term_);
}

// The field handlers below stage what parses and flag what does not (field_error_); an empty
// field is "no value", never an error.
void NmeaParser::field_latitude(const Term& t) {
  Angle a = angle_e7(t, 2, 90, staged_.location.lat_e7);
  if (a == Angle::kSyntax) field_error_ = true;
  staged_.pair_flags |= (uint8_t)(a == Angle::kImpossible ? (kLatValue | kPositionImpossible) : kLatValue);
}

void NmeaParser::field_longitude(const Term& t) {
  Angle a = angle_e7(t, 3, 180, staged_.location.lon_e7);
  if (a == Angle::kSyntax) field_error_ = true;
  staged_.pair_flags |= (uint8_t)(a == Angle::kImpossible ? (kLonValue | kPositionImpossible) : kLonValue);
}

void NmeaParser::field_hemisphere(const Term& t, char positive, char negative, uint8_t flag, int32_t& value) {
  if (is_letter(t, positive)) {
    staged_.pair_flags |= flag;
  } else if (is_letter(t, negative)) {
    staged_.pair_flags |= flag;
    value = -value;
  } else {
    field_error_ = true;
  }
}

void NmeaParser::field_gga(uint8_t index) {
  const Term& t = term_;
  Staged& s = staged_;
  if (is_empty(t)) return;
  switch (index) {
    case 1:
      if (parse_time(t, s.time)) s.present |= bit(kTime);
      else field_error_ = true;
      break;
    case 2: field_latitude(t); break;
    case 3: field_hemisphere(t, 'N', 'S', kLatHemisphere, s.location.lat_e7); break;
    case 4: field_longitude(t); break;
    case 5: field_hemisphere(t, 'E', 'W', kLonHemisphere, s.location.lon_e7); break;
    case 6:
      if (is_integer(t, 1) && t.int_value <= kQualitySimulation) {
        s.fix_quality = (uint8_t)t.int_value;
        s.present |= bit(kFixQuality);
      } else {
        field_error_ = true;
      }
      break;
    case 7:
      if (is_integer(t, 2)) {
        s.satellites = (uint8_t)t.int_value;
        s.present |= bit(kSatellites);
      } else {
        field_error_ = true;
      }
      break;
    case 8:
      if (parse_dop(t, s.hdop_e2)) s.present |= bit(kHdop);
      else field_error_ = true;
      break;
    case 9:
      if (is_number(t, 5, true)) {  // -99999.999 .. 99999.999 m
        int32_t mm = (int32_t)scaled(t, 3);
        s.altitude_mm = (t.flags & kTermNegative) ? -mm : mm;
        s.present |= bit(kAltitude);
      } else {
        field_error_ = true;
      }
      break;
    case 10:
    case 12:
      if (!is_letter(t, 'M')) field_error_ = true;
      break;
    case 11:  // geoid separation: checked, not kept
      if (!is_number(t, 5, true)) field_error_ = true;
      break;
    case 13:  // age of the DGPS correction, s
      if (!is_number(t, 4, false)) field_error_ = true;
      break;
    case 14:  // DGPS station id 0000..1023
      if (!is_integer(t, 4)) field_error_ = true;
      break;
    default: break;  // later NMEA versions may append fields
  }
}

void NmeaParser::field_rmc(uint8_t index) {
  const Term& t = term_;
  Staged& s = staged_;
  if (is_empty(t)) return;
  switch (index) {
    case 1:
      if (parse_time(t, s.time)) s.present |= bit(kTime);
      else field_error_ = true;
      break;
    case 2:
      if (is_letter(t, 'A') || is_letter(t, 'V')) s.status = t.first;
      else field_error_ = true;
      break;
    case 3:
    case 4:
    case 5:
    case 6:
      field_gga((uint8_t)(index - 1));  // same latitude/longitude fields, one position later
      break;
    case 7:
      if (parse_speed(t, s.speed_knots_e3)) s.present |= bit(kSpeed);
      else field_error_ = true;
      break;
    case 8:
      if (parse_course(t, s.course_cdeg)) s.present |= bit(kCourse);
      else field_error_ = true;
      break;
    case 9:
      if (parse_date(t, s.date)) s.present |= bit(kDate);
      else field_error_ = true;
      break;
    case 10:  // magnetic variation 0..180: a number beyond (999.9 = unknown) is no variation
      if (is_number(t, 3, false)) {
        s.variation_given = true;
        uint32_t cdeg = scaled(t, 2);
        if (cdeg <= 18000u) {
          s.variation_cdeg = (uint16_t)cdeg;
          s.present |= bit(kVariation);
        }
      } else {
        field_error_ = true;
      }
      break;
    case 11: {  // E/W, or the mode letter of a SiRF receiver (which leaves the E/W out): commit() decides
      char mode;
      if (is_letter(t, 'W') || is_letter_mode(t, mode)) s.rmc_letter11 = t.first;
      else field_error_ = true;
      break;
    }
    case 12:
      if (!is_letter_mode(t, s.mode)) field_error_ = true;
      break;
    case 13:  // NMEA 4.1 navigational status: safe, caution, unsafe, not valid
      if (!is_letter(t, 'S') && !is_letter(t, 'C') && !is_letter(t, 'U') && !is_letter(t, 'V')) field_error_ = true;
      break;
    default: break;
  }
}

void NmeaParser::field_vtg(uint8_t index) {
  const Term& t = term_;
  Staged& s = staged_;
  if (is_empty(t)) return;
  switch (index) {
    case 1:
      if (parse_course(t, s.course_cdeg)) s.present |= bit(kCourse);
      else field_error_ = true;
      break;
    case 2:
      if (!is_letter(t, 'T')) field_error_ = true;
      break;
    case 3: {  // course, magnetic
      uint16_t magnetic_cdeg;
      if (!parse_course(t, magnetic_cdeg)) field_error_ = true;
      break;
    }
    case 4:
      if (!is_letter(t, 'M')) field_error_ = true;
      break;
    case 5:
      if (parse_speed(t, s.speed_knots_e3)) s.present |= bit(kSpeed);
      else field_error_ = true;
      break;
    case 6:
      if (!is_letter(t, 'N')) field_error_ = true;
      break;
    case 7:  // km/h: checked, not kept (the knots are exact, this is a rounded copy)
      if (!is_number(t, 5, false)) field_error_ = true;
      break;
    case 8:
      if (!is_letter(t, 'K')) field_error_ = true;
      break;
    case 9:
      if (!is_letter_mode(t, s.mode)) field_error_ = true;
      break;
    default: break;
  }
}

void NmeaParser::field_gsa(uint8_t index) {
  const Term& t = term_;
  Staged& s = staged_;
  if (is_empty(t)) return;
  if (index == 1) {
    if (!is_letter(t, 'A') && !is_letter(t, 'M')) field_error_ = true;
  } else if (index == 2) {
    if (is_integer(t, 1) && t.int_value >= 1 && t.int_value <= 3) {
      s.fix_mode = (uint8_t)t.int_value;
      s.present |= bit(kFixMode);
    } else {
      field_error_ = true;
    }
  } else if (index <= 14) {  // satellite ids used in the solution
    if (!is_integer(t, 3)) field_error_ = true;
  } else if (index == 15 || index == 17) {  // PDOP, VDOP: checked, not kept
    uint16_t dop;
    if (!parse_dop(t, dop)) field_error_ = true;
  } else if (index == 16) {
    if (parse_dop(t, s.hdop_e2)) s.present |= bit(kHdop);
    else field_error_ = true;
  } else if (index == 18) {  // NMEA 4.1 GNSS system id
    if (!is_integer(t, 2)) field_error_ = true;
  }
}

void NmeaParser::field_gll(uint8_t index) {
  if (is_empty(term_)) return;
  if (index <= 4) {
    field_gga((uint8_t)(index + 1));  // latitude and longitude: GGA's fields, one place earlier
  } else if (index == 5) {
    field_gga(1);  // time
  } else if (index == 6) {
    field_rmc(2);  // status A/V
  } else if (index == 7) {
    field_vtg(9);  // mode letter
  }
}

void NmeaParser::field_gns(uint8_t index) {
  const Term& t = term_;
  Staged& s = staged_;
  if (is_empty(t)) return;
  switch (index) {
    case 6: {  // one mode letter per constellation; the best one is the sentence's mode
      if (t.int_digits != 0 || (t.flags & (kTermDot | kTermNegative)) || t.length > kMaxConstellations) {
        field_error_ = true;
        break;
      }
      uint8_t best = 0;
      for (uint8_t i = 0; i < t.length; ++i) {
        char m = t.letters[i];
        if (quality_of_mode(m) == 0xFF) {
          field_error_ = true;
          return;
        }
        s.modes[i] = m;
        if (mode_rank(m) >= best) {
          best = mode_rank(m);
          s.mode = m;
        }
      }
      s.modes[t.length] = 0;
      break;
    }
    case 7:
    case 8:
    case 9:
    case 11:
    case 12:
      field_gga(index);  // satellites, HDOP, altitude, DGPS age and station: as in GGA
      break;
    case 10:  // geoid separation, without GGA's unit field
      field_gga(11);
      break;
    case 13:  // NMEA 4.1 navigational status, as in RMC
      field_rmc(13);
      break;
    default:
      if (index <= 5) field_gga(index);  // time, latitude, longitude as in GGA
      break;
  }
}

// Runs only for a sentence whose checksum matched. Either the whole sentence is consistent and
// everything it carries is committed, or nothing is.
bool NmeaParser::commit(uint32_t now_ms) {
  Staged& s = staged_;
  uint8_t min_fields = 0;
  switch (sentence_) {
    case Sentence::kGga: min_fields = kMinFieldsGga; break;
    case Sentence::kRmc: min_fields = kMinFieldsRmc; break;
    case Sentence::kVtg: min_fields = kMinFieldsVtg; break;
    case Sentence::kGsa: min_fields = kMinFieldsGsa; break;
    case Sentence::kGll: min_fields = kMinFieldsGll; break;
    case Sentence::kGns: min_fields = kMinFieldsGns; break;
    default:  // checked and counted, not parsed
      if (talker_ == Talker::kOther) {
        ++counters_.unsupported_talker;
      } else {
        ++counters_.unsupported_type;
      }
      return false;
  }
  const uint8_t pair = (uint8_t)(s.pair_flags & kWholePosition);
  const bool whole_position = pair == kWholePosition;
  bool ok = !field_error_ && field_index_ >= min_fields && (pair == 0 || whole_position);

  int16_t variation_cdeg = 0;
  if (sentence_ == Sentence::kRmc) {
    // Field 11 is the variation's E/W when field 12 follows it or a variation was given; in an
    // RMC that ends there without a variation (SiRF: "...,ddmmyy,,A*hh") it is the mode letter.
    const char letter = s.rmc_letter11;
    const bool direction = letter == 'W' || (letter == 'E' && (field_index_ > kMinFieldsRmc || s.variation_given));
    if (letter != 0 && !direction) {
      if (field_index_ > kMinFieldsRmc) ok = false;  // a mode letter where the E/W must be
      s.mode = letter;
    }
    // A variation without its direction has no sign: unknown.
    if (direction) {
      variation_cdeg = (int16_t)(letter == 'W' ? -(int16_t)s.variation_cdeg : (int16_t)s.variation_cdeg);
    } else {
      s.present = (uint16_t)(s.present & ~bit(kVariation));
    }
  }

  // claims: the sentence reports a position; real: a satellite fix to navigate on.
  bool claims = false, real = false;
  switch (sentence_) {
    case Sentence::kGga:
      claims = (s.present & bit(kFixQuality)) && s.fix_quality >= kQualityGps;
      real = claims && is_measured_fix(s.fix_quality) && (s.present & bit(kSatellites)) && s.satellites > 0;
      break;
    case Sentence::kRmc:
    case Sentence::kGll:
      ok = ok && s.status != 0;
      claims = s.status == 'A' && s.mode != 'N';
      // Without a mode letter (NMEA 2.2 and older) 'A' is all there is to go by.
      real = claims && (s.mode == 0 || is_measured_fix(quality_of_mode(s.mode)));
      break;
    case Sentence::kGns:
      claims = s.mode != 0 && s.mode != 'N';
      real = claims && is_measured_fix(quality_of_mode(s.mode)) && (s.present & bit(kSatellites)) && s.satellites > 0;
      break;
    default: break;
  }
  // A position claimed must be whole and possible; an impossible one in a no-fix sentence is
  // what some receivers print while they search: no position, not a broken sentence.
  if (claims && (!whole_position || (s.pair_flags & kPositionImpossible))) ok = false;
  if (!ok) {
    ++counters_.malformed;
    return false;
  }
  if (s.pair_flags & kPositionImpossible) ++counters_.impossible_no_fix;

  uint16_t carried = s.present;
  if (sentence_ == Sentence::kVtg || sentence_ == Sentence::kGsa) {
    if (s.mode == 'N') carried = 0;  // VTG "data not valid"
  } else {
    if (claims) {
      carried |= bit(kLocation);
    } else {
      carried &= (uint16_t) ~(bit(kAltitude) | bit(kSpeed) | bit(kCourse));
    }
    has_fix_ = real;
    if (real) ++counters_.with_fix;
  }

  if (carried & bit(kLocation)) {
    location_ = s.location;
    location_tod_ms_ = (carried & bit(kTime)) ? time_of_day_ms(s.time) : kNever;
  }
  if (carried & bit(kAltitude)) altitude_mm_ = s.altitude_mm;
  if (carried & bit(kSpeed)) speed_knots_e3_ = s.speed_knots_e3;
  if (carried & bit(kCourse)) course_cdeg_ = s.course_cdeg;
  if (carried & bit(kHdop)) hdop_e2_ = s.hdop_e2;
  if (carried & bit(kSatellites)) satellites_ = s.satellites;
  if (carried & bit(kFixMode)) fix_mode_ = s.fix_mode;
  if (carried & bit(kDate)) date_ = s.date;
  if (carried & bit(kTime)) time_ = s.time;
  if (carried & bit(kVariation)) variation_cdeg_ = variation_cdeg;
  if (sentence_ == Sentence::kGga) {
    if (carried & bit(kFixQuality)) fix_quality_ = s.fix_quality;
  } else if (sentence_ != Sentence::kVtg && sentence_ != Sentence::kGsa) {
    // RMC/GLL 'V' is "receiver warning": no usable fix whatever the mode says. Without a mode
    // letter (NMEA 2.2 and older) an 'A' says nothing about the fix quality.
    if (s.status == 'V') {
      fix_quality_ = kQualityInvalid;
      carried |= bit(kFixQuality);
    } else if (s.mode != 0) {
      fix_quality_ = quality_of_mode(s.mode);
      carried |= bit(kFixQuality);
    }
    if (sentence_ == Sentence::kGns && s.mode != 0) {
      for (uint8_t i = 0; i <= kMaxConstellations; ++i) modes_[i] = s.modes[i];
    }
  }
  valid_ = (uint16_t)(valid_ | carried);
  updated_ = (uint16_t)(updated_ | carried);
  // A walking mask, not bit(i): a variable shift is a loop on the AVR.
  uint16_t mask = 1;
  for (uint8_t i = 0; i < kItemCount; ++i, mask = (uint16_t)(mask << 1)) {
    if (carried & mask) stamp_ms_[i] = now_ms;
  }
  last_sentence_ = sentence_;
  last_talker_ = talker_;
  return true;
}

}  // namespace gps
