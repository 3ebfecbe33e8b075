// SPDX-License-Identifier: BSD-3-Clause
// gps.h - NMEA 0183 parsing (TinyGPS++-style, hardened) and spherical geodesy for the GPS
// receiver on USART2 (the paper's GlobalSat EM-406a, SiRF III, 4800 baud).
//
// NmeaParser eats one byte at a time and never buffers a sentence: each field is accumulated
// digit by digit into a fixed-size term record, so a field of any length cannot overflow
// anything (TinyGPS++ truncates at 15 characters; Betaflight once wrote one byte past a
// 15-character term buffer). A sentence's values are staged and committed only when
//   1. its checksum (XOR of the bytes between '$' and '*') matches the two hex digits after '*'
//      and a CR or LF follows them, and
//   2. every field it uses passes a syntax check (fixed digit counts for time, date, latitude
//      and longitude, minutes < 60, single-letter flags from their allowed set, numeric
//      ranges), because the XOR checksum passes about one corrupted sentence in 256 (it cannot
//      see two flipped copies of the same bit, or swapped characters; TinyGPS++ issue #87).
// A '$' always starts a new sentence (a torn sentence after a reconnect is counted and
// dropped), and a sentence longer than kMaxSentenceChars is dropped and the parser waits for
// the next '$', so one runaway line does not poison the next.
//
// Positions stay integers (1e-7 degree, about 1.1 cm) from the receiver's text to the local
// tangent-plane offsets: on the AVR a float (double is float there) has a 24-bit mantissa, so
// a longitude near 100 degrees held in a float is quantized to 7.6e-6 degree (0.85 m).
//
// Time comes in as an argument (now_ms at encode() and age_ms()); the library never reads a clock.
#pragma once

#include <stdint.h>

namespace gps {

// ---- values ------------------------------------------------------------------------------------
constexpr int32_t kE7PerDegree = 10000000;

struct Location {
  int32_t lat_e7;  // latitude, 1e-7 degree, north positive
  int32_t lon_e7;  // longitude, 1e-7 degree, east positive
};

struct UtcTime {
  uint8_t hour;
  uint8_t minute;
  uint8_t second;        // 0..60 (60 only in a leap second)
  uint16_t millisecond;  // from the fraction of the seconds field (0 when it has none)
};

struct UtcDate {
  uint16_t year;  // 2-digit NMEA year: 80..99 -> 1980..1999, 00..79 -> 2000..2079
  uint8_t month;  // 1..12
  uint8_t day;    // 1..31
};

// Which values a sentence can carry; each has valid / updated / age.
enum Item : uint8_t {
  kLocation = 0,  // GGA/GNS (quality >= 1), RMC/GLL (status A, mode not N): a position the
                  // receiver reports, which may be estimated or simulated (see has_fix())
  kAltitude,      // GGA, GNS: metres above mean sea level (with a position)
  kSpeed,         // RMC, VTG: speed over ground
  kCourse,        // RMC, VTG: course over ground, true
  kHdop,          // GGA, GNS, GSA
  kSatellites,    // GGA, GNS: satellites used
  kFixQuality,    // GGA quality digit, or the RMC/GLL/GNS mode letter mapped onto it
  kFixMode,       // GSA: 1 = no fix, 2 = 2D, 3 = 3D
  kDate,          // RMC
  kTime,          // GGA, RMC, GLL, GNS: UTC time of day
  kVariation,     // RMC: magnetic variation with its direction (an out-of-range value, such as
                  // the 999.9 some receivers send for "unknown", leaves it unknown)
  kItemCount
};

// GGA fix-quality values (NMEA 0183 4.x). The RMC mode letters map onto the same scale.
enum FixQuality : uint8_t {
  kQualityInvalid = 0,
  kQualityGps = 1,
  kQualityDgps = 2,
  kQualityPps = 3,
  kQualityRtkFixed = 4,
  kQualityRtkFloat = 5,
  kQualityEstimated = 6,  // dead reckoning
  kQualityManual = 7,
  kQualitySimulation = 8,
};
// A quality a navigator may steer by: measured (1..5), not estimated (6), typed in (7) or
// simulated (8). NmeaParser::has_fix() adds the satellites; is_measured_fix(parser) is both.
inline bool is_measured_fix(uint8_t quality) { return quality >= kQualityGps && quality <= kQualityRtkFloat; }

enum class Talker : uint8_t { kOther, kGP, kGN, kGL, kGA, kGB, kBD, kGQ };
enum class Sentence : uint8_t { kNone, kGga, kRmc, kVtg, kGsa, kGll, kGns, kOther };

// GNS carries one mode letter per constellation (GPS, GLONASS, Galileo, BeiDou, QZSS, NavIC).
constexpr uint8_t kMaxConstellations = 6;

// Every sentence that starts with '$' ends up in exactly one of: passed_checksum,
// failed_checksum, overlong, torn; every passed one in at most one of malformed,
// unsupported_talker, unsupported_type (the rest were parsed).
struct Counters {
  uint32_t chars;               // every byte handed to encode()
  uint32_t passed_checksum;     // sentences (any type) whose checksum matched
  uint32_t failed_checksum;     // a '*hh' that did not match, or was not two hex digits + CR/LF
  uint32_t with_fix;            // GGA/RMC/GLL/GNS that passed, were well-formed and reported a
                                // real satellite fix (has_fix())
  uint32_t malformed;           // checksum matched but a field failed its syntax check: nothing committed
  uint32_t impossible_no_fix;   // a well-formed sentence that reports no fix and carries a position
                                // no receiver could measure (60 minutes, latitude 91): the position
                                // is dropped, the rest committed; not counted as malformed
  uint32_t unsupported_talker;  // checksum matched, but not a GNSS talker (proprietary $P...,
                                // another instrument): checked and counted only
  uint32_t unsupported_type;    // GNSS talker, sentence type not parsed here (GSV, ZDA, ...)
  uint32_t overlong;            // longer than kMaxSentenceChars: dropped
  uint32_t torn;                // broken off before the checksum: a new '$', a line end without
                                // '*hh', or a byte that is not printable ASCII
};

// ---- the parser --------------------------------------------------------------------------------
class NmeaParser {
 public:
  // From '$' to the last checksum digit. NMEA 0183 allows 82 including CR LF, but survey
  // receivers (the Trimble capture in the tests, 91 characters) exceed it.
  static constexpr uint8_t kMaxSentenceChars = 120;
  static constexpr uint32_t kNever = 0xFFFFFFFFUL;  // age of a value never received

  NmeaParser() { reset(); }
  // Forgets all values, counters and any partial sentence.
  void reset();

  // Feeds one received byte. now_ms is the caller's millisecond clock (keep a counter that the
  // loop advances; hal::clock::now_us() / 1000 jumps when now_us() wraps every 71.6 minutes);
  // it stamps the values this byte commits. Returns true when this byte completed a GGA, RMC,
  // VTG, GSA, GLL or GNS sentence that passed both checks; its values are then committed (other
  // sentence types are checked and counted).
  bool encode(uint8_t c, uint32_t now_ms);

  bool valid(Item item) const { return (valid_ & bit(item)) != 0; }
  // Set by each commit of the item; cleared only by clear_updated().
  bool updated(Item item) const { return (updated_ & bit(item)) != 0; }
  void clear_updated(Item item) { updated_ = (uint16_t)(updated_ & ~bit(item)); }
  void clear_updated() { updated_ = 0; }
  // Milliseconds since the item was last committed (wrap-safe), kNever if never.
  uint32_t age_ms(Item item, uint32_t now_ms) const;

  Location location() const { return location_; }
  // UTC time of day of the sentence that last committed the location, in ms since midnight
  // (kNever if it carried no time): GGA and RMC of one epoch report the same position, and a
  // filter must take it once.
  uint32_t location_time_of_day_ms() const { return location_tod_ms_; }
  int32_t altitude_mm() const { return altitude_mm_; }
  float altitude_m() const { return (float)altitude_mm_ * 0.001f; }
  uint32_t speed_knots_e3() const { return speed_knots_e3_; }
  float speed_m_s() const { return (float)speed_knots_e3_ * (1852.0f / 3600.0f / 1000.0f); }
  uint16_t course_cdeg() const { return course_cdeg_; }  // 0..35999
  float course_deg() const { return (float)course_cdeg_ * 0.01f; }
  uint16_t hdop_e2() const { return hdop_e2_; }  // saturates at 655.35
  float hdop() const { return (float)hdop_e2_ * 0.01f; }
  uint8_t satellites() const { return satellites_; }
  uint8_t fix_quality() const { return fix_quality_; }
  uint8_t fix_mode() const { return fix_mode_; }
  UtcDate date() const { return date_; }
  UtcTime time() const { return time_; }
  // Magnetic variation, 0.01 degree, east positive (true = magnetic + variation).
  int16_t variation_cdeg() const { return variation_cdeg_; }
  // The GNS mode letters, one per constellation, NUL-terminated ("" before the first GNS).
  const char* constellation_modes() const { return modes_; }
  // What the last well-formed GGA, RMC, GLL or GNS said: a real satellite fix, i.e. a position
  // from satellites (quality 1..5 or mode A/D/P/R/F; GGA and GNS also need satellites > 0). An
  // estimated (6/E), manual (7/M) or simulated (8/S) position is reported (location(),
  // fix_quality()) but is no fix.
  bool has_fix() const { return has_fix_; }

  const Counters& counters() const { return counters_; }
  // The last sentence encode() returned true for.
  Sentence last_sentence() const { return last_sentence_; }
  Talker last_talker() const { return last_talker_; }

  // One field being read, digit by digit (no text buffer). Internal: public only so that the
  // parser's helper functions in nmea.cpp can take it.
  struct Term {
    uint32_t int_value;   // integer digits (first 9 only: longer fields fail every check)
    uint32_t frac_value;  // the first 8 fraction digits
    uint8_t int_digits;   // saturating counts
    uint8_t frac_digits;
    uint8_t length;
    char first;                        // first character (the letter of a flag field)
    uint8_t flags;                     // kTermNegative | kTermDot | kTermBad
    char letters[kMaxConstellations];  // non-digit characters at positions 0..5 (GNS modes)
  };

 private:
  enum State : uint8_t { kIdle, kBody, kChecksumHi, kChecksumLo, kLineEnd };
  static uint16_t bit(Item item) { return (uint16_t)(1u << item); }

  void start_sentence();
  void end_term();
  void field_gga(uint8_t index);
  void field_rmc(uint8_t index);
  void field_vtg(uint8_t index);
  void field_gsa(uint8_t index);
  void field_gll(uint8_t index);
  void field_gns(uint8_t index);
  void field_latitude(const Term& t);
  void field_longitude(const Term& t);
  void field_hemisphere(const Term& t, char positive, char negative, uint8_t flag, int32_t& value);
  bool commit(uint32_t now_ms);

  // committed
  Location location_;
  uint32_t location_tod_ms_;
  int32_t altitude_mm_;
  uint32_t speed_knots_e3_;
  uint16_t course_cdeg_;
  uint16_t hdop_e2_;
  uint8_t satellites_;
  uint8_t fix_quality_;
  uint8_t fix_mode_;
  UtcDate date_;
  UtcTime time_;
  int16_t variation_cdeg_;
  char modes_[kMaxConstellations + 1];
  bool has_fix_;
  uint16_t valid_;
  uint16_t updated_;
  uint32_t stamp_ms_[kItemCount];
  Counters counters_;
  Sentence last_sentence_;
  Talker last_talker_;

  // staged by the sentence being read
  struct Staged {
    Location location;
    int32_t altitude_mm;
    uint32_t speed_knots_e3;
    uint16_t course_cdeg;
    uint16_t hdop_e2;
    uint8_t satellites;
    uint8_t fix_quality;
    uint8_t fix_mode;
    char status;              // RMC/GLL status A/V, 0 if empty
    char mode;                // RMC/VTG/GLL mode letter, GNS best mode letter; 0 if absent or empty
    char rmc_letter11;        // RMC field 11: the variation's E/W, or (SiRF) the mode letter
    bool variation_given;     // RMC field 10 was not empty
    uint16_t variation_cdeg;  // its magnitude, valid if present has bit(kVariation)
    UtcDate date;
    UtcTime time;
    uint16_t present;                    // bit(Item) of the values the sentence carried
    uint8_t pair_flags;                  // latitude/hemisphere and longitude/hemisphere seen, impossible value
    char modes[kMaxConstellations + 1];  // GNS
  } staged_;

  // the sentence being read
  Term term_;
  State state_;
  Sentence sentence_;
  Talker talker_;
  char name_[5];
  uint8_t name_length_;
  uint8_t field_index_;
  uint8_t sentence_chars_;
  uint8_t parity_;
  uint8_t checksum_;
  bool field_error_;
};

// A position the navigator and the Kalman filter may use: the last fix sentence was a real
// satellite fix (has_fix()) and the quality the receiver last reported, if it ever reported one,
// is a measured one (an NMEA 2.2 RMC without a mode letter says "A" even while the GGA of the
// epoch says 6; a GLL+VTG receiver of NMEA 2.2 reports no quality at all).
inline bool is_measured_fix(const NmeaParser& parser) {
  return parser.has_fix() && (!parser.valid(kFixQuality) || is_measured_fix(parser.fix_quality()));
}

// The ground velocity (speed over ground along the true course) as north/east m/s, for the
// Kalman filter's velocity update: the fix's position alone leaves the velocity a second late.
void ground_velocity_ne_m_s(const NmeaParser& parser, float& north_m_s, float& east_m_s);

// ---- is the fix good enough to start a mission? ------------------------------------------------
// What a mission start asks of the receiver; the numbers live in firmware/config.h.
struct FixRequirement {
  uint8_t min_satellites;  // satellites used in the solution
  uint16_t max_hdop_e2;    // HDOP * 100
  uint32_t max_age_ms;     // every value checked must be younger than this
};

// Why a fix is not good enough: a bitmask of these (0 = good enough).
enum FixRefusal : uint8_t {
  kRefuseNoFix = 1u << 0,          // no real satellite fix with a measured quality
  kRefuseStale = 1u << 1,          // the position is older than max_age_ms
  kRefuseNot3d = 1u << 2,          // GSA says 2D or no fix; without GSA: no fresh altitude
  kRefuseFewSatellites = 1u << 3,  // fewer than min_satellites, or no count received
  kRefuseHighHdop = 1u << 4,       // HDOP above max_hdop_e2, or none received
};

// The refusals for starting a mission now (a pure function of the parser's state and now_ms).
uint8_t mission_fix_refusals(const NmeaParser& parser, const FixRequirement& need, uint32_t now_ms);

// ---- geodesy on a sphere of radius kEarthRadiusM (TinyGPS++'s, the IUGG mean radius) ---------
constexpr float kEarthRadiusM = 6371009.0f;

// Great-circle distance in metres: haversine on the integer differences, so a 1 m step is
// resolved to a millimetre anywhere on Earth (TinyGPS++'s float-degree form returns 0 for 1 m
// east at longitude 180); long legs have about 1e-7 relative error in float (0.4 m over 4000 km,
// 16 m at 19,900 km, near the antipode where haversine is weakest).
float distance_between_m(const Location& from, const Location& to);
// Initial great-circle course from `from` to `to`, degrees clockwise from true north, [0, 360).
float course_to_deg(const Location& from, const Location& to);
// 16-point compass name ("N", "NNE", ... "NNW") of a course, written NUL-terminated into out.
uint8_t cardinal_index(float course_deg);  // 0 = N, 1 = NNE, ... 15 = NNW
void cardinal(float course_deg, char out[4]);

// Longitude difference b - a in 1e-7 degree, wrapped into [-180, 180) degrees.
int32_t wrap_lon_diff_e7(int32_t a_e7, int32_t b_e7);

// A local tangent plane (north, east, metres) about an origin, for navigation: the offsets come
// from exact integer differences and the east scale at the middle latitude (one cos and sin at
// set_origin(), none per conversion). Against the great circle the flat distance is off by
// 0.2 mm over 1 km and 4 mm over 10 km; the flat bearing is the mid-leg course (tests print both).
class LocalFrame {
 public:
  // The origin must be a valid position (|lat| <= 90, |lon| <= 180 degrees).
  void set_origin(const Location& origin);
  bool has_origin() const { return has_origin_; }
  const Location& origin() const { return origin_; }
  void to_ne_m(const Location& p, float& north_m, float& east_m) const;
  Location from_ne_m(float north_m, float east_m) const;

 private:
  Location origin_ = {0, 0};
  float m_per_e7_east_ = 0;      // metres per 1e-7 degree of longitude at the origin's latitude
  float east_slope_per_e7_ = 0;  // relative change of that scale per 1e-7 degree of latitude / 2
  bool has_origin_ = false;
};

}  // namespace gps
