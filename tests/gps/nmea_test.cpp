// SPDX-License-Identifier: BSD-3-Clause
// Unit tests of gps::NmeaParser on hand-built sentences. Expected values come from the NMEA text
// by hand (degrees + minutes / 60, knots, ...), computed here in double, never from the parser.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "gps.h"
#include "nmea_support.h"

namespace {

using gps::NmeaParser;
using nmea_test::bad_sentence;
using nmea_test::feed;
using nmea_test::sentence;

// The classic example sentences (NMEA 0183 reference descriptions).
const char kGga[] = "GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,";
const char kRmc[] = "GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W";

int32_t e7(int degrees, double minutes, bool negative) {
  double v = (degrees + minutes / 60.0) * 1e7;
  int32_t r = (int32_t)std::llround(v);
  return negative ? -r : r;
}

TEST(NmeaParser, GgaValuesAreCommittedAfterTheChecksum) {
  NmeaParser p;
  EXPECT_EQ(feed(p, sentence(kGga), 1000), 1);
  EXPECT_TRUE(p.valid(gps::kLocation));
  EXPECT_EQ(p.location().lat_e7, e7(48, 7.038, false));
  EXPECT_EQ(p.location().lon_e7, e7(11, 31.000, false));
  EXPECT_EQ(p.altitude_mm(), 545400);
  EXPECT_NEAR(p.altitude_m(), 545.4, 1e-4);
  EXPECT_EQ(p.satellites(), 8);
  EXPECT_EQ(p.hdop_e2(), 90);
  EXPECT_EQ(p.fix_quality(), gps::kQualityGps);
  EXPECT_TRUE(p.has_fix());
  EXPECT_EQ(p.time().hour, 12);
  EXPECT_EQ(p.time().minute, 35);
  EXPECT_EQ(p.time().second, 19);
  EXPECT_EQ(p.time().millisecond, 0);
  EXPECT_EQ(p.location_time_of_day_ms(), ((12u * 60u + 35u) * 60u + 19u) * 1000u);
  EXPECT_EQ(p.last_sentence(), gps::Sentence::kGga);
  EXPECT_EQ(p.last_talker(), gps::Talker::kGP);
  EXPECT_FALSE(p.valid(gps::kSpeed));  // GGA carries none
  EXPECT_FALSE(p.valid(gps::kDate));
  const gps::Counters& c = p.counters();
  EXPECT_EQ(c.passed_checksum, 1u);
  EXPECT_EQ(c.with_fix, 1u);
  EXPECT_EQ(c.failed_checksum, 0u);
  EXPECT_EQ(c.chars, sentence(kGga).size());
}

TEST(NmeaParser, RmcValues) {
  NmeaParser p;
  EXPECT_EQ(feed(p, sentence(kRmc)), 1);
  EXPECT_EQ(p.location().lat_e7, e7(48, 7.038, false));
  EXPECT_EQ(p.speed_knots_e3(), 22400u);
  EXPECT_NEAR(p.speed_m_s(), 22.4 * 1852.0 / 3600.0, 1e-4);
  EXPECT_EQ(p.course_cdeg(), 8440);
  EXPECT_NEAR(p.course_deg(), 84.4, 1e-4);
  EXPECT_EQ(p.date().year, 1994);
  EXPECT_EQ(p.date().month, 3);
  EXPECT_EQ(p.date().day, 23);
  EXPECT_TRUE(p.has_fix());
  EXPECT_FALSE(p.valid(gps::kFixQuality));  // an NMEA 2.2 RMC says nothing about the quality
  EXPECT_FALSE(p.valid(gps::kAltitude));
}

TEST(NmeaParser, SouthAndWestAreNegative) {
  NmeaParser p;
  feed(p, sentence("GNGGA,000000.00,3351.1234,S,15112.5678,W,2,12,0.7,-12.5,M,20.0,M,1.0,0001"));
  EXPECT_EQ(p.location().lat_e7, e7(33, 51.1234, true));
  EXPECT_EQ(p.location().lon_e7, e7(151, 12.5678, true));
  EXPECT_EQ(p.altitude_mm(), -12500);  // below sea level (TinyGPS++ users lost this sign)
  EXPECT_EQ(p.fix_quality(), gps::kQualityDgps);
  EXPECT_EQ(p.last_talker(), gps::Talker::kGN);
}

TEST(NmeaParser, EightDecimalMinutesRoundToTheNearestE7) {
  NmeaParser p;
  // 41 deg 34.49821229 min = 41.574970204833 deg: 415749702.05 -> 415749702
  // 93 deg 45.03351845 min = 93.750558640833 deg: 937505586.41 -> 937505586
  feed(p, sentence("GPGGA,132820.60,4134.49821229,N,09345.03351845,W,4,09,1.0,278.020,M,-31.442,M,7.6,0133"));
  EXPECT_EQ(p.location().lat_e7, 415749702);
  EXPECT_EQ(p.location().lon_e7, -937505586);
  EXPECT_EQ(p.time().millisecond, 600);
  EXPECT_EQ(p.fix_quality(), gps::kQualityRtkFixed);
  EXPECT_EQ(p.altitude_mm(), 278020);
}

TEST(NmeaParser, ChecksumFailureCommitsNothing) {
  NmeaParser p;
  EXPECT_EQ(feed(p, bad_sentence(kGga)), 0);
  EXPECT_FALSE(p.valid(gps::kLocation));
  EXPECT_FALSE(p.valid(gps::kTime));
  EXPECT_FALSE(p.has_fix());
  EXPECT_EQ(p.counters().failed_checksum, 1u);
  EXPECT_EQ(p.counters().passed_checksum, 0u);
  EXPECT_EQ(p.counters().with_fix, 0u);
}

TEST(NmeaParser, ChecksumDigitsMayBeLowerCase) {
  NmeaParser p;
  std::string s = sentence(kRmc);  // ...*hh\r\n
  for (size_t i = s.size() - 4; i < s.size() - 2; ++i) s[i] = (char)tolower(s[i]);
  ASSERT_EQ(s.substr(s.size() - 5), "*6a\r\n");
  EXPECT_EQ(feed(p, s), 1);
}

TEST(NmeaParser, CompletesOnTheLineEndOnly) {
  NmeaParser p;
  std::string s = sentence(kGga);
  for (size_t i = 0; i + 2 < s.size(); ++i) EXPECT_FALSE(p.encode((uint8_t)s[i], 0)) << i;
  EXPECT_TRUE(p.encode('\r', 0));
  EXPECT_FALSE(p.encode('\n', 0));
  EXPECT_EQ(feed(p, sentence(kGga, "\n")), 1);  // LF alone ends a line too
}

TEST(NmeaParser, ASentenceWithoutChecksumIsNeverTrusted) {
  NmeaParser p;
  EXPECT_EQ(feed(p, std::string("$") + kGga + "\r\n"), 0);
  EXPECT_FALSE(p.valid(gps::kLocation));
  EXPECT_EQ(p.counters().torn, 1u);
}

TEST(NmeaParser, MalformedChecksumFieldsFail) {
  for (const char* tail : {"*4\r\n", "*4G\r\n", "**4\r\n", "*\r\n", "*4AB\r\n"}) {
    NmeaParser p;
    EXPECT_EQ(feed(p, std::string("$") + kGga + tail), 0) << tail;
    EXPECT_EQ(p.counters().failed_checksum, 1u) << tail;
    EXPECT_FALSE(p.valid(gps::kLocation)) << tail;
  }
}

TEST(NmeaParser, TornSentenceResynchronizesOnTheNextDollar) {
  NmeaParser p;
  std::string torn = sentence(kGga).substr(0, 30);  // a reconnect cut it here
  EXPECT_EQ(feed(p, torn + sentence(kRmc)), 1);
  EXPECT_EQ(p.counters().torn, 1u);
  EXPECT_EQ(p.counters().passed_checksum, 1u);
  EXPECT_EQ(p.last_sentence(), gps::Sentence::kRmc);
  EXPECT_FALSE(p.valid(gps::kAltitude));  // the torn GGA's altitude never arrived
}

TEST(NmeaParser, LineNoiseInsideASentenceDropsIt) {
  NmeaParser p;
  std::string s = sentence(kGga);
  s[20] = (char)0x80;
  EXPECT_EQ(feed(p, s + sentence(kRmc)), 1);
  EXPECT_EQ(p.counters().torn, 1u);
  std::string z = sentence(kGga);
  z[10] = '\0';
  EXPECT_EQ(feed(p, z), 0);
  EXPECT_EQ(p.counters().torn, 2u);
  EXPECT_FALSE(p.valid(gps::kAltitude));
}

TEST(NmeaParser, GarbageBetweenSentencesIsIgnored) {
  NmeaParser p;
  // All of it, NUL included (built from a char* it would end at the NUL).
  const char bytes[] = "\xff\x00\x13 hello *12\r\n,,,*\n";
  std::string garbage(bytes, sizeof bytes);  // and the terminating NUL as one more byte
  EXPECT_EQ(feed(p, garbage + sentence(kGga) + garbage + sentence(kRmc)), 2);
  EXPECT_EQ(p.counters().failed_checksum, 0u);
  EXPECT_EQ(p.counters().torn, 0u);
}

TEST(NmeaParser, OverlongSentenceIsDroppedAndTheNextOneParses) {
  std::string body = std::string(kGga) + ",";
  while (body.size() < NmeaParser::kMaxSentenceChars) body += "0";  // '$' + body + '*hh' > max
  for (const char* between : {"\r\n", ""}) {
    NmeaParser p;
    std::string s = sentence(body);
    s = s.substr(0, s.size() - 2) + between;  // the long line, then straight into the next one
    EXPECT_EQ(feed(p, s + sentence(kRmc)), 1) << between;
    EXPECT_EQ(p.counters().overlong, 1u);
    EXPECT_EQ(p.counters().passed_checksum, 1u);
    EXPECT_EQ(p.last_sentence(), gps::Sentence::kRmc);
  }
}

TEST(NmeaParser, LongestAllowedSentenceParses) {
  std::string body = std::string(kGga) + ",";
  while (body.size() + 4 < NmeaParser::kMaxSentenceChars) body += "0";  // '$' + body + '*hh' = max
  ASSERT_EQ(body.size() + 4, NmeaParser::kMaxSentenceChars);
  NmeaParser p;
  EXPECT_EQ(feed(p, sentence(body)), 1);
  EXPECT_EQ(p.counters().overlong, 0u);
  body += "0";
  EXPECT_EQ(feed(p, sentence(body)), 0);
  EXPECT_EQ(p.counters().overlong, 1u);
}

// TinyGPS++ keeps 15 characters of a field and Betaflight once wrote one past its 15-byte term
// buffer: here fields are read digit by digit, so length only changes what the digits say.
TEST(NmeaParser, LongFieldsNeitherOverflowNorTruncate) {
  const std::string lat15 = "4807.0380000000";  // 15 characters
  ASSERT_EQ(lat15.size(), 15u);
  for (const std::string& lat : {lat15, lat15 + "0", lat15 + "0000000000000000000000000"}) {
    NmeaParser p;
    std::string body = "GPGGA,123519," + lat + ",N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,";
    EXPECT_EQ(feed(p, sentence(body)), 1) << lat;
    EXPECT_EQ(p.location().lat_e7, e7(48, 7.038, false)) << lat;
  }
  // A 15-digit satellite count, and a digit that matters after 15 characters of zeros: both are
  // malformed (too many integer digits), not silently cut to something that parses.
  NmeaParser p;
  EXPECT_EQ(feed(p, sentence("GPGGA,123519,4807.038,N,01131.000,E,1,000000000000008,0.9,545.4,M,46.9,M,,")), 0);
  EXPECT_EQ(feed(p, sentence("GPGGA,123519,000000000000004807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,")), 0);
  EXPECT_EQ(p.counters().malformed, 2u);
  EXPECT_FALSE(p.valid(gps::kLocation));
}

// Each body has a correct checksum and one field that is not what NMEA allows there.
TEST(NmeaParser, FieldSyntaxIsCheckedEvenWhenTheChecksumPasses) {
  const char* bad[] = {
      "GPGGA,123519,48O7.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",       // letter O in a number
      "GPGGA,123519,4860.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",       // 60 minutes
      "GPGGA,123519,9100.000,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",       // latitude 91
      "GPGGA,123519,9000.001,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",       // just past the pole
      "GPGGA,123519,4807.038,N,18100.000,E,1,08,0.9,545.4,M,46.9,M,,",       // longitude 181
      "GPGGA,123519,807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",        // 3 integer digits
      "GPGGA,123519,4807.038,N,1131.000,E,1,08,0.9,545.4,M,46.9,M,,",        // 4 integer digits
      "GPGGA,123519,4807.038,X,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",       // hemisphere X
      "GPGGA,123519,4807.038,NN,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",      // two letters
      "GPGGA,123519,4807.038,N,01131.000,N,1,08,0.9,545.4,M,46.9,M,,",       // N for a longitude
      "GPGGA,123519,4807.038,N,01131.000,E,9,08,0.9,545.4,M,46.9,M,,",       // quality 9
      "GPGGA,123519,4807.038,N,01131.000,E,11,08,0.9,545.4,M,46.9,M,,",      // quality 11
      "GPGGA,123519,4807.038,N,01131.000,E,1,8.5,0.9,545.4,M,46.9,M,,",      // fractional satellites
      "GPGGA,123519,4807.038,N,01131.000,E,1,08,-0.9,545.4,M,46.9,M,,",      // negative HDOP
      "GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4.1,M,46.9,M,,",     // two points
      "GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,54-5.4,M,46.9,M,,",      // '-' inside
      "GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.,M,46.9,M,,",        // point, no digits
      "GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,F,46.9,M,,",       // feet
      "GPGGA,243519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",       // hour 24
      "GPGGA,126019,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",       // minute 60
      "GPGGA,12351,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",        // 5-digit time
      "GPGGA,123519,4807.038,,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",        // latitude, no hemisphere
      "GPGGA,123519,,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",               // hemisphere, no latitude
      "GPGGA,123519,,,,,1,08,0.9,545.4,M,46.9,M,,",                          // quality 1, no position
      "GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M",         // 13 fields
      "GPRMC,123519,X,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W",    // status X
      "GPRMC,123519,,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W",     // no status
      "GPRMC,123519,A,4807.038,N,01131.000,E,022.4,360.1,230394,003.1,W",    // course > 360
      "GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,320394,003.1,W",    // day 32
      "GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,231394,003.1,W",    // month 13
      "GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,2303945,003.1,W",   // 7-digit date
      "GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394.0,003.1,W",  // date with a point
      "GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W,Z",  // mode Z
      "GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1",      // 11 fields
      "GPVTG,054.7,X,034.4,M,005.5,N,010.2,K",                               // X for T
      "GPVTG,054.7,034.4,005.5,010.2",                                       // NMEA 1.x layout
      "GPGSA,A,4,04,05,,09,12,,,24,,,,,2.5,1.3,2.1",                         // fix mode 4
      "GPGSA,A,3,04,05,,09,12,,,24,,,,,2.5,1.3",                             // 17 fields
  };
  for (const char* body : bad) {
    NmeaParser p;
    EXPECT_EQ(feed(p, sentence(body)), 0) << body;
    EXPECT_EQ(p.counters().passed_checksum, 1u) << body;
    EXPECT_EQ(p.counters().malformed, 1u) << body;
    EXPECT_EQ(p.counters().with_fix, 0u) << body;
    EXPECT_FALSE(p.valid(gps::kLocation)) << body;
    EXPECT_FALSE(p.valid(gps::kTime)) << body;  // nothing of a malformed sentence is kept
    EXPECT_FALSE(p.valid(gps::kCourse)) << body;
    EXPECT_FALSE(p.valid(gps::kHdop)) << body;
  }
}

// Two characters swapped keep the XOR: the syntax check is what catches it.
TEST(NmeaParser, SwappedCharactersPassTheChecksumButNotTheSyntaxCheck) {
  std::string good = kGga;
  std::string swapped = "GPGGA,123519,4807.03,8N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,";
  ASSERT_EQ(nmea_test::xor_of(good), nmea_test::xor_of(swapped));
  NmeaParser p;
  EXPECT_EQ(feed(p, sentence(swapped)), 0);
  EXPECT_EQ(p.counters().passed_checksum, 1u);
  EXPECT_EQ(p.counters().malformed, 1u);
  EXPECT_FALSE(p.valid(gps::kLocation));
}

// The limit of any NMEA parser: two flips of the same bit keep the XOR, and if both land on
// digits the sentence is still well formed. '7'->'6' and '8'->'9' move the fix 1.8 km north-
// south. This is why the navigator's Kalman filter gates innovations (nav_test covers it).
TEST(NmeaParser, SameBitFlippedTwiceInDigitsIsUndetectableByAnyChecksumOrSyntaxRule) {
  std::string flipped = "GPGGA,123519,4806.039,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,";
  ASSERT_EQ(nmea_test::xor_of(kGga), nmea_test::xor_of(flipped));
  NmeaParser p;
  EXPECT_EQ(feed(p, sentence(flipped)), 1);
  EXPECT_EQ(p.location().lat_e7, e7(48, 6.039, false));
}

TEST(NmeaParser, EmptyFieldsMeanNoFix) {
  NmeaParser p;
  EXPECT_EQ(feed(p, sentence("GPGGA,,,,,,0,00,,,M,,M,,"), 10), 1);
  EXPECT_FALSE(p.valid(gps::kLocation));
  EXPECT_FALSE(p.valid(gps::kTime));
  EXPECT_FALSE(p.valid(gps::kAltitude));
  EXPECT_FALSE(p.has_fix());
  EXPECT_TRUE(p.valid(gps::kFixQuality));
  EXPECT_EQ(p.fix_quality(), 0);
  EXPECT_EQ(p.counters().with_fix, 0u);
  EXPECT_EQ(feed(p, sentence("GPRMC,,V,,,,,,,,,,N"), 20), 1);
  EXPECT_FALSE(p.valid(gps::kLocation));
  EXPECT_FALSE(p.has_fix());
  EXPECT_EQ(p.counters().malformed, 0u);
}

TEST(NmeaParser, NoFixSentencesKeepTheLastPositionButSayNoFix) {
  NmeaParser p;
  feed(p, sentence(kRmc), 1000);
  // Quality 0 with a (stale) position, as SiRF receivers send after losing the sky.
  EXPECT_EQ(feed(p, sentence("GPGGA,123520,4900.000,N,01131.000,E,0,00,50.0,545.4,M,46.9,M,,"), 2000), 1);
  EXPECT_FALSE(p.has_fix());
  EXPECT_EQ(p.location().lat_e7, e7(48, 7.038, false));  // not the no-fix position
  EXPECT_EQ(p.age_ms(gps::kLocation, 2500), 1500u);
  EXPECT_FALSE(p.valid(gps::kAltitude));
  EXPECT_EQ(p.hdop_e2(), 5000);  // HDOP and time are still the receiver's report
  EXPECT_EQ(p.time().second, 20);
  // RMC 'V': no location, no speed, quality 0; time and date still committed.
  EXPECT_EQ(feed(p, sentence("GPRMC,123521,V,4900.000,N,01131.000,E,5.0,10.0,240394,,,A"), 3000), 1);
  EXPECT_EQ(p.location().lat_e7, e7(48, 7.038, false));
  EXPECT_EQ(p.speed_knots_e3(), 22400u);
  EXPECT_EQ(p.fix_quality(), 0);
  EXPECT_EQ(p.date().day, 24);
  EXPECT_EQ(p.counters().with_fix, 1u);
}

// Estimated (E), manual (M) and simulated (S) positions are reported, but are no fix.
TEST(NmeaParser, RmcModeLetterGivesTheFixQuality) {
  struct Case {
    char mode;
    uint8_t quality;
    bool fix;
    bool location;
  } cases[] = {{'A', 1, true, true},  {'D', 2, true, true},  {'R', 4, true, true},  {'F', 5, true, true},
               {'E', 6, false, true}, {'M', 7, false, true}, {'S', 8, false, true}, {'N', 0, false, false}};
  for (const Case& c : cases) {
    NmeaParser p;
    std::string body = std::string(kRmc) + "," + c.mode;
    EXPECT_EQ(feed(p, sentence(body)), 1) << c.mode;
    EXPECT_EQ(p.fix_quality(), c.quality) << c.mode;
    EXPECT_EQ(p.has_fix(), c.fix) << c.mode;
    EXPECT_EQ(gps::is_measured_fix(p), c.fix) << c.mode;
    EXPECT_EQ(p.valid(gps::kLocation), c.location) << c.mode;
    EXPECT_EQ(p.counters().with_fix, c.fix ? 1u : 0u) << c.mode;
  }
  EXPECT_TRUE(gps::is_measured_fix(gps::kQualityRtkFloat));
  EXPECT_FALSE(gps::is_measured_fix(gps::kQualityEstimated));
  EXPECT_FALSE(gps::is_measured_fix(gps::kQualitySimulation));
  EXPECT_FALSE(gps::is_measured_fix(gps::kQualityInvalid));
}

TEST(NmeaParser, Nmea41RmcWithNavigationalStatus) {
  NmeaParser p;
  EXPECT_EQ(feed(p, sentence(std::string(kRmc) + ",D,S")), 1);
  EXPECT_EQ(feed(p, sentence(std::string(kRmc) + ",D,Q")), 0);
  EXPECT_EQ(p.counters().malformed, 1u);
}

TEST(NmeaParser, VtgAndGsa) {
  NmeaParser p;
  EXPECT_EQ(feed(p, sentence("GPVTG,054.7,T,034.4,M,005.5,N,010.2,K"), 5), 1);
  EXPECT_EQ(p.course_cdeg(), 5470);
  EXPECT_EQ(p.speed_knots_e3(), 5500u);
  EXPECT_EQ(p.last_sentence(), gps::Sentence::kVtg);
  EXPECT_EQ(feed(p, sentence("GPVTG,,T,,M,,N,,K,N"), 6), 1);  // "not valid": nothing changes
  EXPECT_EQ(p.course_cdeg(), 5470);
  EXPECT_EQ(p.age_ms(gps::kCourse, 6), 1u);
  EXPECT_EQ(feed(p, sentence("GPVTG,360.0,T,,M,0.13,N,0.2,K,A")), 1);  // 360 is north
  EXPECT_EQ(p.course_cdeg(), 0);
  EXPECT_EQ(p.speed_knots_e3(), 130u);
  EXPECT_EQ(feed(p, sentence("GPGSA,A,3,04,05,,09,12,,,24,,,,,2.5,1.3,2.1"), 7), 1);
  EXPECT_EQ(p.fix_mode(), 3);
  EXPECT_EQ(p.hdop_e2(), 130);
  EXPECT_EQ(p.last_sentence(), gps::Sentence::kGsa);
  EXPECT_EQ(feed(p, sentence("GNGSA,A,3,04,05,,09,12,,,24,,,,,2.5,1.4,2.1,1")), 1);  // NMEA 4.1
  EXPECT_EQ(p.hdop_e2(), 140);
  EXPECT_FALSE(p.valid(gps::kLocation));
}

TEST(NmeaParser, EveryGnssTalkerIsParsedOthersAreOnlyCounted) {
  struct Case {
    const char* id;
    gps::Talker talker;
  } cases[] = {{"GP", gps::Talker::kGP}, {"GN", gps::Talker::kGN}, {"GL", gps::Talker::kGL}, {"GA", gps::Talker::kGA},
               {"GB", gps::Talker::kGB}, {"BD", gps::Talker::kBD}, {"GQ", gps::Talker::kGQ}};
  for (const Case& c : cases) {
    NmeaParser p;
    std::string body = std::string(c.id) + (kGga + 2);
    EXPECT_EQ(feed(p, sentence(body)), 1) << c.id;
    EXPECT_EQ(p.last_talker(), c.talker) << c.id;
    EXPECT_TRUE(p.valid(gps::kLocation)) << c.id;
  }
  NmeaParser p;
  for (const char* body :
       {"XXGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,", "PGRME,15.0,M,45.0,M,25.0,M",
        "GPGSV,1,1,01,02,15,123,", "GPGGAX,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,", ""}) {
    EXPECT_EQ(feed(p, sentence(body)), 0) << body;
  }
  EXPECT_EQ(p.counters().passed_checksum, 5u);
  EXPECT_EQ(p.counters().malformed, 0u);
  EXPECT_FALSE(p.valid(gps::kLocation));
}

TEST(NmeaParser, TimeAndDateFields) {
  NmeaParser p;
  feed(p, sentence("GPRMC,235959.999,A,4807.038,N,01131.000,E,0.0,0.0,010180,,"));
  EXPECT_EQ(p.time().hour, 23);
  EXPECT_EQ(p.time().second, 59);
  EXPECT_EQ(p.time().millisecond, 999);
  EXPECT_EQ(p.date().year, 1980);
  feed(p, sentence("GPRMC,000060.5,A,4807.038,N,01131.000,E,0.0,0.0,311279,,"));  // leap second
  EXPECT_EQ(p.time().second, 60);
  EXPECT_EQ(p.time().millisecond, 500);
  EXPECT_EQ(p.date().year, 2079);
  EXPECT_EQ(p.counters().malformed, 0u);
}

TEST(NmeaParser, ValidUpdatedAndAge) {
  NmeaParser p;
  EXPECT_EQ(p.age_ms(gps::kLocation, 123), NmeaParser::kNever);
  EXPECT_FALSE(p.updated(gps::kLocation));
  feed(p, sentence(kGga), 1000);
  EXPECT_TRUE(p.updated(gps::kLocation));
  EXPECT_TRUE(p.updated(gps::kAltitude));
  p.clear_updated(gps::kLocation);
  EXPECT_FALSE(p.updated(gps::kLocation));
  EXPECT_TRUE(p.updated(gps::kAltitude));
  EXPECT_TRUE(p.valid(gps::kLocation));
  EXPECT_EQ(p.age_ms(gps::kLocation, 1750), 750u);
  feed(p, sentence(kRmc), 2000);
  EXPECT_TRUE(p.updated(gps::kLocation));
  EXPECT_EQ(p.age_ms(gps::kLocation, 2000), 0u);
  EXPECT_EQ(p.age_ms(gps::kAltitude, 2000), 1000u);  // RMC has no altitude
  p.clear_updated();
  EXPECT_FALSE(p.updated(gps::kSpeed));
  // The caller's millisecond clock wraps after 49.7 days; ages do not care.
  feed(p, sentence(kGga), 0xFFFFFF00u);
  EXPECT_EQ(p.age_ms(gps::kLocation, 0x100u), 0x200u);
  EXPECT_EQ(p.age_ms(gps::kItemCount, 0), NmeaParser::kNever);
}

TEST(NmeaParser, ResetForgetsEverything) {
  NmeaParser p;
  feed(p, sentence(kGga) + "$GPGGA,12");
  p.reset();
  EXPECT_FALSE(p.valid(gps::kLocation));
  EXPECT_EQ(p.counters().chars, 0u);
  EXPECT_EQ(feed(p, ",3*00\r\n"), 0);  // the partial sentence is gone too
  EXPECT_EQ(p.counters().failed_checksum + p.counters().torn, 0u);
}

}  // namespace

namespace {
// The Kalman filter's velocity update: speed over ground along the true course, north/east.
TEST(GroundVelocity, SpeedAlongTheCourseIntoNorthAndEast) {
  struct Case {
    const char* course;
    double north, east;
  } cases[] = {{"000.0", 1, 0}, {"090.0", 0, 1}, {"180.0", -1, 0}, {"270.0", 0, -1}, {"045.0", 0.70711, 0.70711}};
  for (const Case& c : cases) {
    gps::NmeaParser p;
    // 10 knots = 5.1444 m/s
    feed(p, sentence(std::string("GPRMC,123519,A,4807.038,N,01131.000,E,010.0,") + c.course + ",230394,003.1,W"));
    ASSERT_TRUE(p.updated(gps::kCourse)) << c.course;
    float n = 99, e = 99;
    gps::ground_velocity_ne_m_s(p, n, e);
    EXPECT_NEAR(n, 5.14444 * c.north, 1e-3) << c.course;
    EXPECT_NEAR(e, 5.14444 * c.east, 1e-3) << c.course;
  }
}
}  // namespace
