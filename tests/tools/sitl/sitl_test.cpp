// SPDX-License-Identifier: BSD-3-Clause
// quad-sitl's host parts: the scenario parser and the EM-406a sentence generator (checked with
// the firmware's own NMEA parser, libs/gps).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "gps.h"
#include "nmea_out.h"
#include "scenario.h"

namespace {

TEST(Scenario, ParsesSettingsEventsAndAssertions) {
  sitl::Scenario s;
  std::string err;
  ASSERT_TRUE(
      sitl::parse_scenario("seed 9\nduration 12\norigin 10 20 30\nbattery 12.2\n"
                           "0 kill kill   # comment\n5 roll 1600\n4 throttle center\n"
                           "at 6 expect |roll| < 5\nby 8 expect state == armed\n"
                           "from 6 to 9 expect altitude >= 0.5\nend expect console contains \"reset=power-on\"\n",
                           "t", &s, &err))
      << err;
  EXPECT_EQ(s.seed, 9u);
  EXPECT_EQ(s.duration_s, 12);
  EXPECT_EQ(s.origin_lat_deg, 10);
  EXPECT_EQ(s.battery_v, 12.2);
  ASSERT_EQ(s.events.size(), 3u);
  EXPECT_EQ(s.events[1].words[0], "throttle");  // sorted by time
  EXPECT_EQ(s.events[2].t_s, 5);
  ASSERT_EQ(s.assertions.size(), 4u);
  EXPECT_TRUE(s.assertions[0].cond.absolute);
  EXPECT_EQ(s.assertions[0].cond.number, 5);
  EXPECT_EQ(s.assertions[1].kind, sitl::Assertion::Kind::kBy);
  EXPECT_EQ(s.assertions[1].t0_s, 4);  // from the last event written above it
  EXPECT_EQ(s.assertions[1].t1_s, 8);
  EXPECT_EQ(s.assertions[2].kind, sitl::Assertion::Kind::kDuring);
  EXPECT_EQ(s.assertions[3].cond.text, "reset=power-on");
  // Channel 7 (altitude hold) is a switch like channel 5, and a wire of its own.
  sitl::Scenario h;
  ASSERT_TRUE(sitl::parse_scenario("duration 5\n1 althold on\n2 wire 7 cut\n3 althold off\n", "t", &h, &err)) << err;
  ASSERT_EQ(h.events.size(), 3u);
  EXPECT_EQ(h.events[0].words[1], "on");
}

TEST(Scenario, PhasesAndWaypoints) {
  sitl::Scenario s;
  std::string err;
  ASSERT_TRUE(
      sitl::parse_scenario("duration 60\nwaypoint 20 -5 3\nwaypoint 0 0 2.5\n2 phase chirp roll\n"
                           "end expect waypoints_reached == 2\nat 3 expect distance < 5\n",
                           "t", &s, &err))
      << err;
  ASSERT_EQ(s.waypoints.size(), 2u);
  EXPECT_EQ(s.waypoints[0].north_m, 20);
  EXPECT_EQ(s.waypoints[0].east_m, -5);
  EXPECT_EQ(s.waypoints[1].radius_m, 2.5);
  ASSERT_EQ(s.events.size(), 1u);
  EXPECT_EQ(s.events[0].words, (std::vector<std::string>{"phase", "chirp", "roll"}));
  EXPECT_EQ(s.assertions.size(), 2u);
}

TEST(Scenario, TheBoardsEepromAndMounting) {
  sitl::Scenario s;
  std::string err;
  ASSERT_TRUE(sitl::parse_scenario("duration 5\n", "t", &s, &err)) << err;
  EXPECT_FALSE(s.blank_eeprom);  // calibrated on the bench by default
  ASSERT_TRUE(sitl::parse_scenario("duration 5\neeprom blank\nboard-tilt -2 3.5\n", "t", &s, &err)) << err;
  EXPECT_TRUE(s.blank_eeprom);
  EXPECT_DOUBLE_EQ(s.board_roll_deg, -2.0);
  EXPECT_DOUBLE_EQ(s.board_pitch_deg, 3.5);
}

TEST(Scenario, RejectsBadInputWithTheLine) {
  const char* bad[] = {"1 roll\n",
                       "1 fly 3\n",
                       "x roll 1500\n",
                       "at 2 expect rol < 3\n",
                       "at 2 expect roll ~ 3\n",
                       "at 2 expect state < armed\n",
                       "1 wire 8 cut\n",
                       "1 althold maybe\n",
                       "1 sensor lidar absent\n",
                       "duration -1\n",
                       "at 99 expect roll < 1\n",
                       "from 5 to 4 expect roll < 1\n",
                       "1 glitch 2 0\n",
                       "at 1 roll < 3\n",
                       "1 phase\n",
                       "waypoint 20 0\n",
                       "waypoint 20 0 0\n",
                       "waypoint x 0 3\n",
                       "at 2 expect waypoints < x\n",
                       "eeprom wiped\n",
                       "board-tilt 3\n",
                       "board-tilt 0 45\n"};
  for (const char* text : bad) {
    sitl::Scenario s;
    std::string err;
    EXPECT_FALSE(sitl::parse_scenario(std::string("duration 10\n") + text, "t", &s, &err)) << text;
    EXPECT_NE(err.find("t line 2: "), std::string::npos) << err;
  }
}

TEST(NmeaOut, Em406aSecondParsesBackToThePosition) {
  sitl::GpsFix fix;
  fix.lat_deg = 47.3977419;
  fix.lon_deg = -8.5455938;
  fix.alt_m = 488.4;
  fix.ground_speed_m_s = 2.0;
  fix.course_deg = 90;
  const std::string text = sitl::em406a_second(fix, 12 * 3600.0 + 5, true);
  for (const char* s : {"$GPGGA,120005.000,", "$GPGSA,A,3,", "$GPGSV,3,1,10", "$GPRMC,120005.000,A,"}) {
    EXPECT_NE(text.find(s), std::string::npos) << s;
  }
  gps::NmeaParser p;
  int sentences = 0;
  for (char c : text) sentences += p.encode((uint8_t)c, 1000) ? 1 : 0;
  EXPECT_EQ(sentences, 3);  // GGA, GSA, RMC pass both checks (GSV is counted, not committed)
  ASSERT_TRUE(p.has_fix());
  EXPECT_NEAR(p.location().lat_e7, 473977419, 20);  // ddmm.mmmm: 1.85e-7 deg resolution
  EXPECT_NEAR(p.location().lon_e7, -85455938, 20);
  EXPECT_NEAR(p.altitude_m(), 488.4, 0.01);
  EXPECT_NEAR(p.speed_m_s(), 2.0, 0.01);
  EXPECT_EQ(p.satellites(), 8);
  sitl::GpsFix none;
  none.valid = false;
  gps::NmeaParser q;
  for (char c : sitl::em406a_second(none, 100, false)) q.encode((uint8_t)c, 1000);
  EXPECT_FALSE(q.has_fix());
  EXPECT_EQ(sitl::nmea_sentence("GPGSA,A,1,,,,,,,,,,,,,,,"), "$GPGSA,A,1,,,,,,,,,,,,,,,*1E\r\n");
}

}  // namespace
