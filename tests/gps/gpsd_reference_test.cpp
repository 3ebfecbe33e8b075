// SPDX-License-Identifier: BSD-3-Clause
// The parser against gpsd on real receiver captures (tests/gps/testdata, see its README).
//
// Each .log.chk lists the input sentences with gpsd's JSON reports after each. The sentences are
// fed to gps::NmeaParser one by one and, after each, every value gpsd reports is compared with
// the parser's current value: positions to 1e-6 degree, speed, track, altitude, HDOP, satellites
// and time to the precision gpsd prints. gpsd merges sentences into one state the same way the
// parser keeps the last committed value of each item, so "current value" is the right thing to
// compare. The raw .log is fed separately to check the counters.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "gps.h"
#include "nmea_support.h"

#ifndef QUAD_GPS_TESTDATA
#error "QUAD_GPS_TESTDATA must name tests/gps/testdata"
#endif

namespace {

using nmea_test::feed;

std::string path_of(const std::string& name) { return std::string(QUAD_GPS_TESTDATA) + "/" + name; }

std::string type_of(const std::string& line) {  // "$GPRMC,..." -> "RMC"
  return line.size() >= 6 ? line.substr(3, 3) : std::string();
}

std::string iso_time(const gps::NmeaParser& p) {
  char buf[40];
  const int length = snprintf(buf, sizeof(buf), "%04u-%02u-%02uT%02u:%02u:%02u.%03uZ", p.date().year, p.date().month,
                              p.date().day, p.time().hour, p.time().minute, p.time().second, p.time().millisecond);
  EXPECT_TRUE(length > 0 && length < (int)sizeof(buf));
  return buf;
}

struct Tally {
  int positions = 0;
  int no_fix = 0;
  int speeds = 0;
  int tracks = 0;
  int altitudes = 0;
  int hdops = 0;
  int satellites = 0;
  int times = 0;
};

Tally compare_with_gpsd(const std::string& name) {
  Tally n;
  std::istringstream chk(nmea_test::read_file(path_of(name + ".chk")));
  EXPECT_TRUE(chk.good() && chk.rdbuf()->in_avail() > 0) << "cannot read " << name << ".chk";
  gps::NmeaParser p;
  std::string line, last;
  bool altitude_from_gga = false;  // Garmin's PGRMZ (feet) also feeds gpsd's altMSL
  int line_no = 0;
  while (std::getline(chk, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (line[0] == '$') {
      last = line;
      feed(p, line + "\r\n");
      if (type_of(line) == "GGA") altitude_from_gga = p.has_fix();
      if (line.compare(0, 6, "$PGRMZ") == 0) altitude_from_gga = false;
      continue;
    }
    if (line[0] != '{') continue;
    std::string where = name;
    where += ".chk:";
    where += std::to_string(line_no);
    where += " after ";
    where += last;
    nlohmann::json j = nlohmann::json::parse(line);
    const std::string type = type_of(last);
    if (j["class"] == "TPV") {
      if (j.contains("lat")) {
        EXPECT_TRUE(p.valid(gps::kLocation)) << where;
        EXPECT_NEAR(p.location().lat_e7 * 1e-7, j["lat"].get<double>(), 1e-6) << where;
        EXPECT_NEAR(p.location().lon_e7 * 1e-7, j["lon"].get<double>(), 1e-6) << where;
        ++n.positions;
      } else if (type == "RMC") {
        // (gpsd's mode after a GGA lags: it comes from the GSA, so only RMC is compared here.)
        EXPECT_FALSE(p.has_fix()) << where;  // gpsd saw no fix in this sentence either
        ++n.no_fix;
      }
      // After other sentences gpsd reports a speed of its own, from successive positions.
      const bool velocity_sentence = type == "RMC" || type == "VTG";
      if (j.contains("speed") && velocity_sentence) {
        EXPECT_TRUE(p.valid(gps::kSpeed)) << where;
        EXPECT_NEAR(p.speed_m_s(), j["speed"].get<double>(), 1e-3) << where;
        ++n.speeds;
      }
      if (j.contains("track") && velocity_sentence) {
        EXPECT_TRUE(p.valid(gps::kCourse)) << where;
        EXPECT_NEAR(p.course_deg(), j["track"].get<double>(), 0.006) << where;
        ++n.tracks;
      }
      if (j.contains("altMSL") && altitude_from_gga) {
        EXPECT_NEAR(p.altitude_m(), j["altMSL"].get<double>(), 1e-3) << where;
        ++n.altitudes;
      }
      if (j.contains("time") && p.valid(gps::kTime) && p.valid(gps::kDate)) {
        EXPECT_EQ(iso_time(p), j["time"].get<std::string>()) << where;
        ++n.times;
      }
    } else if (j["class"] == "SKY") {
      if (j.contains("hdop") && p.valid(gps::kHdop)) {
        EXPECT_NEAR(p.hdop(), j["hdop"].get<double>(), 0.006) << where;
        ++n.hdops;
      }
      if (j.contains("uSat") && type == "GGA") {
        EXPECT_EQ(p.satellites(), j["uSat"].get<int>()) << where;
        ++n.satellites;
      }
    }
  }
  return n;
}

// Counts in the raw log, by plain string handling (independent of the parser).
struct LogCount {
  uint32_t sentences = 0;
  uint32_t with_fix = 0;
};
LogCount count_log(const std::string& text) {
  LogCount c;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] != '$') continue;
    ++c.sentences;
    std::vector<std::string> f;
    std::string field;
    for (char ch : line.substr(0, line.find('*'))) {
      if (ch == ',') {
        f.push_back(field);
        field.clear();
      } else {
        field.push_back(ch);
      }
    }
    f.push_back(field);
    // A real satellite fix: GGA quality 1..5 with satellites, RMC/GLL status A with a measured
    // mode letter or none (NMEA 2.2).
    const std::string type = type_of(line);
    auto measured_mode = [](const std::string& m) {
      return m.empty() || std::string("ADPRF").find(m) != std::string::npos;
    };
    if (type == "GGA" && f.size() > 7 && f[6].size() == 1 && f[6] >= "1" && f[6] <= "5" && !f[7].empty() &&
        std::stoi(f[7]) > 0) {
      ++c.with_fix;
    }
    if (type == "RMC" && f.size() > 2 && f[2] == "A" && measured_mode(f.size() > 12 ? f[12] : "")) ++c.with_fix;
    if (type == "GLL" && f.size() > 6 && f[6] == "A" && measured_mode(f.size() > 7 ? f[7] : "")) ++c.with_fix;
  }
  return c;
}

class GpsdReference : public ::testing::TestWithParam<const char*> {};

TEST_P(GpsdReference, RawLogParsesWithoutErrors) {
  const std::string name = GetParam();
  const std::string text = nmea_test::read_file(path_of(name));
  ASSERT_FALSE(text.empty()) << "cannot read " << name;
  gps::NmeaParser p;
  feed(p, text);
  const LogCount expect = count_log(text);
  const gps::Counters& c = p.counters();
  EXPECT_EQ(c.chars, text.size());
  EXPECT_EQ(c.passed_checksum, expect.sentences);
  EXPECT_EQ(c.failed_checksum, 0u);
  EXPECT_EQ(c.malformed, 0u);
  EXPECT_EQ(c.overlong, 0u);
  EXPECT_EQ(c.torn, 0u);
  EXPECT_EQ(c.with_fix, expect.with_fix);
  printf("%-22s %4u chars/100 %3u sentences %3u with fix\n", name.c_str(), c.chars / 100, c.passed_checksum,
         c.with_fix);
}

TEST_P(GpsdReference, ValuesMatchGpsd) {
  const std::string name = GetParam();
  Tally n = compare_with_gpsd(name);
  EXPECT_GT(n.positions, 0) << "no gpsd position to compare in " << name;
  printf(
      "%-22s compared: %d positions, %d no-fix, %d speeds, %d tracks, %d altitudes, %d HDOP, "
      "%d satellite counts, %d times\n",
      name.c_str(), n.positions, n.no_fix, n.speeds, n.tracks, n.altitudes, n.hdops, n.satellites, n.times);
}

INSTANTIATE_TEST_SUITE_P(Captures, GpsdReference,
                         ::testing::Values("gpslim236.log", "bu353s4.log", "GPSmap-76S.log", "bu353-glonass.log",
                                           "tn204.log", "haicom-305N.log", "nmea-fuzzy-cases.log"),
                         [](const ::testing::TestParamInfo<const char*>& param_info) {
                           std::string s;
                           for (const char* c = param_info.param; *c && *c != '.'; ++c) s += isalnum(*c) ? *c : '_';
                           return s;
                         });

// The Trimble capture is adversarial on purpose: 8-decimal minutes (14-character fields, one
// short of the 15 at which Betaflight overflowed), fractional seconds, RTK quality 4, and
// 91-character sentences, over NMEA's 82. "Zero checksum failures" there means more than
// failed_checksum == 0: every sentence must also be accepted whole (none dropped as overlong,
// none as malformed, no field truncated), so all 28 pass and all 28 carry a fix.
TEST(GpsdReferenceFuzzyCases, EverySentenceIsAcceptedWhole) {
  const std::string text = nmea_test::read_file(path_of("nmea-fuzzy-cases.log"));
  gps::NmeaParser p;
  int completed = feed(p, text);
  EXPECT_EQ(completed, 28);
  EXPECT_EQ(p.counters().passed_checksum, 28u);
  EXPECT_EQ(p.counters().with_fix, 28u);
  EXPECT_EQ(p.counters().overlong + p.counters().malformed + p.counters().failed_checksum, 0u);
  size_t longest = 0;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] == '$') longest = std::max(longest, line.size());
  }
  EXPECT_GT(longest, 82u);
  EXPECT_LE(longest, (size_t)gps::NmeaParser::kMaxSentenceChars);
}

}  // namespace
