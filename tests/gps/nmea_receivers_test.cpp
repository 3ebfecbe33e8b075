// SPDX-License-Identifier: BSD-3-Clause
// gps::NmeaParser on the sentences real receivers send, as their manuals, the standard's
// examples or real captures show them (issue 16). Each sentence carries its source; where the
// source's own checksum does not match its text, the test says so and feeds the text with a
// computed checksum (nmea_test::sentence), so a reader can tell a quoted sentence from ours.
// Expected values are worked out by hand from the text (degrees + minutes / 60), never taken from
// the parser.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "gps.h"
#include "nmea_support.h"

namespace {

using gps::NmeaParser;
using nmea_test::feed;
using nmea_test::sentence;

int32_t e7(int degrees, double minutes, bool negative) {
  int32_t r = (int32_t)std::llround((degrees + minutes / 60.0) * 1e7);
  return negative ? -r : r;
}

// A sentence quoted with its own checksum, as a receiver sends it.
std::string line(const char* quoted) { return std::string(quoted) + "\r\n"; }

// ---- 1. RMC field layouts ----------------------------------------------------------------------

// USGlobalSat EM-406a User Manual v1.4.1, p. 8, Table B-9 (the paper's receiver, SiRF III):
// "$GPRMC,161229.487,A,3723.2475,N,12158.3416,W,0.13,309.62,120598,,*10". SiRF's layout is
// date, magnetic variation, mode: the E/W of the variation is left out (SiRF "does not support
// magnetic declination"); here both fields are empty.
// https://azmanual.top/manuals/365717/usglobalsat-em-406a.html?page=8
TEST(NmeaReceivers, SirfRmcWithoutVariationDirection) {
  NmeaParser p;
  EXPECT_EQ(feed(p, line("$GPRMC,161229.487,A,3723.2475,N,12158.3416,W,0.13,309.62,120598,,*10")), 1);
  EXPECT_EQ(p.location().lat_e7, e7(37, 23.2475, false));
  EXPECT_EQ(p.location().lon_e7, e7(121, 58.3416, true));
  EXPECT_EQ(p.speed_knots_e3(), 130u);
  EXPECT_EQ(p.course_cdeg(), 30962);
  EXPECT_EQ(p.date().year, 1998);
  EXPECT_EQ(p.date().month, 5);
  EXPECT_EQ(p.date().day, 12);
  EXPECT_EQ(p.time().millisecond, 487);
  EXPECT_TRUE(p.has_fix());
  EXPECT_FALSE(p.valid(gps::kFixQuality));  // no mode letter: 'A' is all it says
  EXPECT_FALSE(p.valid(gps::kVariation));
  EXPECT_EQ(p.counters().malformed, 0u);
}

// The same layout with the mode letter where the E/W would be: UniTraQ UD-731 User's Manual
// v1.3, p. 30: "$GPRMC,092204.999,A,4250.5589,S,14718.5084,E,0.00,89.68,211200,,A*25", fields
// "10 Magnetic variation, 11 ... direction, 12 Mode indicator" but only one field after the
// date's empty variation. The manual's *25 does not match its own text (the XOR is 0x64), so
// the text is fed with a computed checksum.
// http://38.142.81.21:8001/manual/unitraq/ud-731/user-s-manual-english/page-30.html
TEST(NmeaReceivers, SirfRmcModeLetterWhereTheDirectionWouldBe) {
  const std::string body = "GPRMC,092204.999,A,4250.5589,S,14718.5084,E,0.00,89.68,211200,,A";
  ASSERT_NE(nmea_test::xor_of(body), 0x25);
  NmeaParser p;
  EXPECT_EQ(feed(p, sentence(body)), 1);  // rejected as malformed before issue 16
  EXPECT_EQ(p.counters().malformed, 0u);
  EXPECT_EQ(p.location().lat_e7, e7(42, 50.5589, true));
  EXPECT_EQ(p.location().lon_e7, e7(147, 18.5084, false));
  EXPECT_EQ(p.course_cdeg(), 8968);
  EXPECT_EQ(p.date().year, 2000);
  EXPECT_EQ(p.date().month, 12);
  EXPECT_EQ(p.date().day, 21);
  EXPECT_TRUE(p.valid(gps::kFixQuality));  // the 'A' is read as the mode, not as "East"
  EXPECT_EQ(p.fix_quality(), gps::kQualityGps);
  EXPECT_TRUE(p.has_fix());
  EXPECT_FALSE(p.valid(gps::kVariation));
  // In that position a mode 'N' is "data not valid": no position.
  NmeaParser q;
  EXPECT_EQ(feed(q, sentence("GPRMC,092204.999,A,4250.5589,S,14718.5084,E,0.00,89.68,211200,,N")), 1);
  EXPECT_FALSE(q.valid(gps::kLocation));
  EXPECT_FALSE(q.has_fix());
  // Where a mode field follows, field 11 must be the E/W: a mode letter there is malformed.
  EXPECT_EQ(feed(q, sentence("GPRMC,092204.999,A,4250.5589,S,14718.5084,E,0.00,89.68,211200,,A,A")), 0);
  EXPECT_EQ(q.counters().malformed, 1u);
}

// NMEA 2.3 with variation, direction and mode: GlobalTop FGPMMOPA6H data sheet, Table-8:
// "$GPRMC,064951.000,A,2307.1256,N,12016.4438,E,0.03,165.48,260406,3.05,W,A*2C".
// http://38.142.81.21:8001/manual/freetronics/freetronics-gps-module/data-sheet-english/page-22.html
TEST(NmeaReceivers, Nmea23RmcWithVariationAndMode) {
  NmeaParser p;
  EXPECT_EQ(feed(p, line("$GPRMC,064951.000,A,2307.1256,N,12016.4438,E,0.03,165.48,260406,3.05,W,A*2C")), 1);
  EXPECT_EQ(p.location().lat_e7, e7(23, 7.1256, false));
  EXPECT_TRUE(p.valid(gps::kVariation));
  EXPECT_EQ(p.variation_cdeg(), -305);  // west is negative
  EXPECT_EQ(p.fix_quality(), gps::kQualityGps);
  EXPECT_TRUE(p.has_fix());
}

// NMEA 2.3 without a variation: Cypress CTM200 message 82 ("NMEA 0183 v3.0" example):
// "$GPRMC,222414.00,A,4915.3920,N,12259.8072,W,000.2,242.0,211210,,,A*49"; and its v2.0
// example without mode: "$GPRMC,001207.00,A,4911.2236,N,12254.4779,W,012.3,201.0,170109,,*2D".
// https://cypress.bc.ca/documents/Report_Messages/CTM200/msg_82_GPRMC.html
TEST(NmeaReceivers, RmcWithAndWithoutTheNmea23ModeField) {
  NmeaParser p;
  EXPECT_EQ(feed(p, line("$GPRMC,222414.00,A,4915.3920,N,12259.8072,W,000.2,242.0,211210,,,A*49")), 1);
  EXPECT_EQ(p.fix_quality(), gps::kQualityGps);
  EXPECT_EQ(p.speed_knots_e3(), 200u);
  EXPECT_FALSE(p.valid(gps::kVariation));
  EXPECT_EQ(feed(p, line("$GPRMC,001207.00,A,4911.2236,N,12254.4779,W,012.3,201.0,170109,,*2D")), 1);
  EXPECT_EQ(p.location().lat_e7, e7(49, 11.2236, false));
  EXPECT_EQ(p.speed_knots_e3(), 12300u);
  EXPECT_EQ(p.counters().malformed, 0u);
}

// NMEA 2.2 with the variation and its direction: the classic example
// "$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A" (Spectracom's NMEA RMC
// page, http://manuals.spectracom.com/NC/Content/NC_and_SS/Com/Topics/APPENDIX/NMEA_RMCmess.htm).
// Here the 'W' in field 11 is the direction; an 'E' after a given variation is "east".
TEST(NmeaReceivers, Nmea22RmcVariationDirection) {
  NmeaParser p;
  EXPECT_EQ(feed(p, line("$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A")), 1);
  EXPECT_EQ(p.variation_cdeg(), -310);
  EXPECT_FALSE(p.valid(gps::kFixQuality));
  EXPECT_EQ(feed(p, sentence("GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,E")), 1);
  EXPECT_EQ(p.variation_cdeg(), 310);
  EXPECT_FALSE(p.valid(gps::kFixQuality));  // "E" here is East, not "estimated"
  EXPECT_TRUE(p.has_fix());
}

// NMEA 4.1 navigational status: "$GNRMC,130420.80,A,1255.41032,N,07738.83880,E,0.279,,040923,,,A,V*1F"
// (a receiver's sentence quoted in a ROS message definition that refers to Trimble's RMC page,
// https://receiverhelp.trimble.com/alloy-gnss/en-us/NMEA-0183messages_RMC.html), and an
// ST Teseo no-fix "$GNRMC,,V,,,,,,,,,,N,V*37" (github.com/dakejahl/nmea_parser, nmea_format.hpp).
TEST(NmeaReceivers, Nmea41RmcNavigationalStatus) {
  NmeaParser p;
  EXPECT_EQ(feed(p, line("$GNRMC,130420.80,A,1255.41032,N,07738.83880,E,0.279,,040923,,,A,V*1F")), 1);
  EXPECT_EQ(p.location().lon_e7, e7(77, 38.83880, false));
  EXPECT_FALSE(p.valid(gps::kCourse));  // empty course: no value, not an error
  EXPECT_TRUE(p.has_fix());
  EXPECT_EQ(feed(p, line("$GNRMC,,V,,,,,,,,,,N,V*37")), 1);
  EXPECT_FALSE(p.has_fix());
  EXPECT_EQ(p.fix_quality(), gps::kQualityInvalid);
  EXPECT_EQ(p.counters().malformed, 0u);
}

// ---- 2. out-of-range magnetic variation ----------------------------------------------------------

// "999.9" for an unknown variation: "$GPRMC,230540.00,A,5312.1329616,N,15942.6950884,E,4.9,217.1,290421,999.9,E,D*3C",
// the example sentence in UCNL's NMEA parser (github.com/ucnl, UCNL_NMEA_Parse_RMC), from a
// receiver in Kamchatka. The variation is one field: unknown; the rest is kept.
TEST(NmeaReceivers, OutOfRangeVariationIsUnknownAndTheRestIsKept) {
  NmeaParser p;
  EXPECT_EQ(feed(p, line("$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A"), 0), 1);
  ASSERT_TRUE(p.valid(gps::kVariation));
  EXPECT_EQ(feed(p, line("$GPRMC,230540.00,A,5312.1329616,N,15942.6950884,E,4.9,217.1,290421,999.9,E,D*3C"), 100), 1);
  EXPECT_EQ(p.counters().malformed, 0u);            // malformed before issue 16
  EXPECT_EQ(p.age_ms(gps::kVariation, 100), 100u);  // not refreshed by the unknown one ...
  EXPECT_EQ(p.variation_cdeg(), -310);              // ... so the last known one stays
  EXPECT_EQ(p.age_ms(gps::kLocation, 100), 0u);
  EXPECT_EQ(p.location().lat_e7, e7(53, 12.1329616, false));
  EXPECT_EQ(p.location().lon_e7, e7(159, 42.6950884, false));
  EXPECT_EQ(p.speed_knots_e3(), 4900u);
  EXPECT_EQ(p.course_cdeg(), 21710);
  EXPECT_EQ(p.date().year, 2021);
  EXPECT_EQ(p.fix_quality(), gps::kQualityDgps);
  EXPECT_TRUE(p.has_fix());
  NmeaParser fresh;
  EXPECT_EQ(feed(fresh, line("$GPRMC,230540.00,A,5312.1329616,N,15942.6950884,E,4.9,217.1,290421,999.9,E,D*3C")), 1);
  EXPECT_FALSE(fresh.valid(gps::kVariation));
  // Still a syntax check: a variation that is not a number is malformed.
  EXPECT_EQ(feed(fresh, sentence("GPRMC,230540.00,A,5312.1329616,N,15942.6950884,E,4.9,217.1,290421,9O9.9,E,D")), 0);
  EXPECT_EQ(fresh.counters().malformed, 1u);
}

// ---- 3. GSA of NMEA 4.1 --------------------------------------------------------------------------

// "$GNGSA,A,3,05,07,10,11,,,,,,,,,1.1,0.5,1.0,4*33", the NMEA v4.1 GNSS example of the Leica
// receivers' GSA page (https://solutions.abtech.com/knowledge-base/a.8-gsa-gnss-dop-and-active-satellites;
// the page renders four more commas between the satellites and the PDOP, which the checksum
// cannot see: 12 satellite fields is what the GSA layout has). System id 4 = BeiDou.
TEST(NmeaReceivers, Nmea41GsaWithSystemId) {
  NmeaParser p;
  EXPECT_EQ(feed(p, line("$GNGSA,A,3,05,07,10,11,,,,,,,,,1.1,0.5,1.0,4*33")), 1);
  EXPECT_EQ(p.fix_mode(), 3);
  EXPECT_EQ(p.hdop_e2(), 50);
  EXPECT_EQ(p.counters().malformed, 0u);
  // The same page's NMEA 4.0 example, without the id.
  EXPECT_EQ(feed(p, line("$GNGSA,A,3,01,04,06,09,11,17,20,23,31,,,,1.1,0.5,1.0*25")), 1);
  // Trimble Alloy's GSA writes one-digit satellite ids (https://receiverhelp.trimble.com/alloy-gnss/en-us/nmea0183-messages-gsa.html).
  EXPECT_EQ(feed(p, line("$GNGSA,A,3,21,5,29,25,12,10,26,2,,,,,1.2,0.7,1.0*27")), 1);
  EXPECT_EQ(p.hdop_e2(), 70);
  EXPECT_EQ(p.counters().malformed, 0u);
}

// ---- 4. what counts as a fix ---------------------------------------------------------------------

// Garmin GPSmap 76S in simulator mode, quality 8 (tests/gps/testdata/GPSmap-76S.log, gpsd):
// reported, not a fix.
TEST(NmeaReceivers, SimulatorQualityIsReportedButIsNoFix) {
  NmeaParser p;
  EXPECT_EQ(feed(p, line("$GPGGA,125106,3854.5087,N,07726.4523,W,8,10,2.0,268.8,M,-33.9,M,,*7F")), 1);
  EXPECT_EQ(p.fix_quality(), gps::kQualitySimulation);
  EXPECT_TRUE(p.valid(gps::kLocation));  // gpsd reports this position too
  EXPECT_FALSE(p.has_fix());
  EXPECT_FALSE(gps::is_measured_fix(p));
  EXPECT_EQ(p.counters().with_fix, 0u);
}

// Quality 6 (estimated, dead reckoning) and 7 (manual input), per the GGA quality table of NMEA
// 2.3 ("6 = estimated (dead reckoning) (2.3 feature), 7 = Manual input mode, 8 = Simulation
// mode", https://mpt-internal.uni-hohenheim.de/doku.php?id=excersize%3Am_r%3Anmea_strings) in
// the example sentence of the same page, "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47",
// with the quality digit changed (no published dead-reckoning sentence was found).
TEST(NmeaReceivers, EstimatedAndManualQualitiesAreNoFix) {
  NmeaParser p;
  EXPECT_EQ(feed(p, line("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47")), 1);
  EXPECT_TRUE(p.has_fix());
  EXPECT_TRUE(gps::is_measured_fix(p));
  for (char quality : {'6', '7'}) {
    std::string body = "GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,";
    body.replace(body.find(",E,1,") + 3, 1, 1, quality);
    EXPECT_EQ(feed(p, sentence(body)), 1) << quality;
    EXPECT_EQ(p.fix_quality(), (uint8_t)(quality - '0'));
    EXPECT_FALSE(p.has_fix()) << quality;
    EXPECT_FALSE(gps::is_measured_fix(p)) << quality;
  }
  // An NMEA 2.2 RMC of the same epoch says only 'A': the quality 7 it follows still rules.
  EXPECT_EQ(feed(p, line("$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A")), 1);
  EXPECT_TRUE(p.has_fix());
  EXPECT_FALSE(gps::is_measured_fix(p));
  EXPECT_EQ(p.counters().with_fix, 2u);
}

// Quality 1 with 0 satellites: Haicom 305N (tests/gps/testdata/haicom-305N.log, gpsd reports
// "mode":1, no fix, after it): no fix.
TEST(NmeaReceivers, QualityOneWithNoSatellitesIsNoFix) {
  NmeaParser p;
  EXPECT_EQ(feed(p, line("$GPGGA,095304.802,2712.6520,S,15303.1397,E,1,00,17.0,3.0,M,42.2,M,,*7E")), 1);
  EXPECT_EQ(p.fix_quality(), gps::kQualityGps);  // reported as sent
  EXPECT_EQ(p.satellites(), 0);
  EXPECT_FALSE(p.has_fix());
  EXPECT_FALSE(gps::is_measured_fix(p));
  EXPECT_EQ(p.counters().with_fix, 0u);
}

// The mission-start check on a real capture: NOAA ship Ronald H. Brown, ATOMIC 2020 cruise, raw
// GPS log gps02003906_raw.txt (https://downloads.psl.noaa.gov/psd3/cruises/ATOMIC_2020/RHB/flux/Raw_Share/20039/gps02003906_raw.txt):
// DGPS, 6 satellites, HDOP 1.2, GSA 3D.
TEST(NmeaReceivers, MissionFixCheck) {
  const gps::FixRequirement need = {6, 200, 2000};
  NmeaParser p;
  EXPECT_EQ(gps::mission_fix_refusals(p, need, 0), gps::kRefuseNoFix | gps::kRefuseStale | gps::kRefuseNot3d |
                                                       gps::kRefuseFewSatellites | gps::kRefuseHighHdop);
  feed(p, line("$GPGGA,060000.00,1353.25162451,N,05445.30213512,W,2,06,1.2,2.9,M,-40.8,M,5.0,0138*76"), 1000);
  EXPECT_EQ(gps::mission_fix_refusals(p, need, 1000), 0);  // no GSA yet: the altitude makes it 3D
  feed(p, line("$GPGSA,M,3,05,06,09,13,17,19,,,,,,,2.5,1.2,2.3*3D"), 1100);
  EXPECT_EQ(gps::mission_fix_refusals(p, need, 1500), 0);
  // 2 s after the GGA its position and count are stale; the GSA, 0.1 s younger, is not yet.
  EXPECT_EQ(gps::mission_fix_refusals(p, need, 3000), gps::kRefuseStale | gps::kRefuseFewSatellites);
  EXPECT_EQ(gps::mission_fix_refusals(p, need, 3100),
            gps::kRefuseStale | gps::kRefuseNot3d | gps::kRefuseFewSatellites | gps::kRefuseHighHdop);
  const gps::FixRequirement seven = {7, 200, 2000};
  EXPECT_EQ(gps::mission_fix_refusals(p, seven, 1500), gps::kRefuseFewSatellites);
  const gps::FixRequirement hdop_1 = {6, 100, 2000};
  EXPECT_EQ(gps::mission_fix_refusals(p, hdop_1, 1500), gps::kRefuseHighHdop);
  // Haicom 305N's 2D GSA with HDOP 17 (tests/gps/testdata/haicom-305N.log).
  feed(p, line("$GPGSA,A,2,05,12,30,,,,,,,,,,17.0,17.0,0.0*36"), 1600);
  EXPECT_EQ(gps::mission_fix_refusals(p, need, 1700), gps::kRefuseNot3d | gps::kRefuseHighHdop);
  // A simulated position with everything else good is still refused.
  NmeaParser sim;
  feed(sim, line("$GPGGA,125106,3854.5087,N,07726.4523,W,8,10,2.0,268.8,M,-33.9,M,,*7F"), 0);
  EXPECT_EQ(gps::mission_fix_refusals(sim, need, 0), gps::kRefuseNoFix);
}

// ---- 5. GLL and GNS ------------------------------------------------------------------------------

// gpsd's GLL example "$GPGLL,4916.45,N,12311.12,W,225444,A,A*5C" (driver_nmea0183.c, processGLL),
// Trimble's "$GPGLL,3953.88008971,N,10506.75318910,W,034138.00,A,D*7A"
// (https://help.fieldsystems.trimble.com/alloy/nmea0183-messages-gll.htm), the NMEA 2.2 GLL of
// the TN-204 (tests/gps/testdata/tn204.log) and a u-blox NEO-6M without a fix, "$GPGLL,,,,,,V,N*64"
// (http://chris.cnie.de/avr/neo-6.html).
TEST(NmeaReceivers, Gll) {
  NmeaParser p;
  EXPECT_EQ(feed(p, line("$GPGLL,4916.45,N,12311.12,W,225444,A,A*5C"), 10), 1);
  EXPECT_EQ(p.last_sentence(), gps::Sentence::kGll);
  EXPECT_EQ(p.location().lat_e7, e7(49, 16.45, false));
  EXPECT_EQ(p.location().lon_e7, e7(123, 11.12, true));
  EXPECT_EQ(p.time().hour, 22);
  EXPECT_EQ(p.location_time_of_day_ms(), ((22u * 60u + 54u) * 60u + 44u) * 1000u);
  EXPECT_EQ(p.fix_quality(), gps::kQualityGps);
  EXPECT_TRUE(p.has_fix());
  EXPECT_EQ(feed(p, line("$GPGLL,3953.88008971,N,10506.75318910,W,034138.00,A,D*7A")), 1);
  EXPECT_EQ(p.location().lat_e7, e7(39, 53.88008971, false));
  EXPECT_EQ(p.fix_quality(), gps::kQualityDgps);
  EXPECT_EQ(feed(p, line("$GPGLL,3348.605,N,11821.126,W,230149,A*34")), 1);
  EXPECT_EQ(p.location().lat_e7, e7(33, 48.605, false));
  EXPECT_TRUE(p.has_fix());
  EXPECT_EQ(feed(p, line("$GPGLL,,,,,,V,N*64")), 1);
  EXPECT_FALSE(p.has_fix());
  EXPECT_EQ(p.location().lat_e7, e7(33, 48.605, false));  // kept, but no fix
  EXPECT_EQ(p.counters().malformed, 0u);
  EXPECT_EQ(p.counters().with_fix, 3u);
  // Status V with a position: the position is not taken.
  NmeaParser q;
  EXPECT_EQ(feed(q, line("$GPGLL,3854.5087,N,07726.4523,W,125106,V,S*55")), 1);  // GPSmap-76S.log
  EXPECT_FALSE(q.valid(gps::kLocation));
}

// A receiver that sends only GLL and VTG navigates: EM-406a manual's VTG
// "$GPVTG,309.62,T,,M,0.13,N,0.2,K*6E" (same page as its RMC above), and the NOAA capture's
// GLL + VTG pair "$GPGLL,1353.25162451,N,05445.30213512,W,060000.00,A,D*7B",
// "$GPVTG,70.52,T,87.27,M,10.17,N,18.83,K,D*29".
TEST(NmeaReceivers, GllAndVtgOnlyReceiverGivesPositionSpeedAndCourse) {
  NmeaParser p;
  EXPECT_EQ(feed(p,
                 line("$GPGLL,1353.25162451,N,05445.30213512,W,060000.00,A,D*7B") +
                     line("$GPVTG,70.52,T,87.27,M,10.17,N,18.83,K,D*29"),
                 500),
            2);
  EXPECT_TRUE(gps::is_measured_fix(p));
  EXPECT_EQ(p.location().lat_e7, e7(13, 53.25162451, false));
  EXPECT_EQ(p.speed_knots_e3(), 10170u);
  EXPECT_EQ(p.course_cdeg(), 7052);
  // An NMEA 2.2 GLL (no mode letter) with VTG: no quality is ever reported, still a fix.
  NmeaParser q;
  EXPECT_EQ(feed(q, line("$GPGLL,3348.605,N,11821.126,W,230149,A*34") + line("$GPVTG,309.62,T,,M,0.13,N,0.2,K*6E")), 2);
  EXPECT_FALSE(q.valid(gps::kFixQuality));
  EXPECT_TRUE(gps::is_measured_fix(q));
  EXPECT_EQ(q.course_cdeg(), 30962);
}

// GNS from the Leica receivers' GNS page (https://solutions.abtech.com/knowledge-base/gns-gnss-fix-data-a.7):
// NMEA 4.0 GPS only "$GPGNS,150254.00,4724.5290110,N,00937.0837286,E,A,10,0.8,366.282,100.143,,*33"
// and NMEA 4.1 multi-constellation "$GNGNS,145339.00,4724.5292786,N,00937.0838968,E,AANA,22,0.5,367.334,100.143,,,V*19"
// (mode per constellation: GPS A, GLONASS A, Galileo N, BeiDou A).
TEST(NmeaReceivers, Gns) {
  NmeaParser p;
  EXPECT_EQ(feed(p, line("$GPGNS,150254.00,4724.5290110,N,00937.0837286,E,A,10,0.8,366.282,100.143,,*33")), 1);
  EXPECT_EQ(p.last_sentence(), gps::Sentence::kGns);
  EXPECT_EQ(p.location().lat_e7, e7(47, 24.5290110, false));
  EXPECT_EQ(p.location().lon_e7, e7(9, 37.0837286, false));
  EXPECT_EQ(p.satellites(), 10);
  EXPECT_EQ(p.hdop_e2(), 80);
  EXPECT_EQ(p.altitude_mm(), 366282);
  EXPECT_STREQ(p.constellation_modes(), "A");
  EXPECT_TRUE(p.has_fix());
  EXPECT_EQ(feed(p, line("$GNGNS,145339.00,4724.5292786,N,00937.0838968,E,AANA,22,0.5,367.334,100.143,,,V*19")), 1);
  EXPECT_EQ(p.last_talker(), gps::Talker::kGN);
  EXPECT_STREQ(p.constellation_modes(), "AANA");
  EXPECT_EQ(p.fix_quality(), gps::kQualityGps);
  EXPECT_EQ(p.satellites(), 22);
  EXPECT_EQ(p.hdop_e2(), 50);
  EXPECT_EQ(p.altitude_mm(), 367334);
  EXPECT_EQ(p.time().minute, 53);
  EXPECT_TRUE(gps::is_measured_fix(p));
  EXPECT_EQ(p.counters().malformed, 0u);
  EXPECT_EQ(p.counters().with_fix, 2u);
}

// u-blox ZED-F9P Interface Description (UBX-18010854 R04) p. 18 prints
// "$GPGNS,091547.00,5114.50897,N,00012.28663,W,AA,10,0.83,111.1,45.6,,,V*71"; its *71 does not
// match the text (the XOR is 0x15), so the text is fed with a computed checksum.
// https://manualshive.com/ru/manual/u-blox/zed-f9p/zed-f9p_interface-description_3128143-26.html
// The best constellation's mode is the sentence's quality; all N is no position; a mode letter
// outside the table, or too many constellations, is malformed.
TEST(NmeaReceivers, GnsModesPerConstellation) {
  const std::string body = "GPGNS,091547.00,5114.50897,N,00012.28663,W,AA,10,0.83,111.1,45.6,,,V";
  ASSERT_NE(nmea_test::xor_of(body), 0x71);
  NmeaParser p;
  EXPECT_EQ(feed(p, sentence(body)), 1);
  EXPECT_EQ(p.location().lon_e7, e7(0, 12.28663, true));
  EXPECT_STREQ(p.constellation_modes(), "AA");
  EXPECT_TRUE(p.has_fix());
  struct Case {
    const char* modes;
    uint8_t quality;
    bool location;
    bool fix;
  } cases[] = {{"NDAN", gps::kQualityDgps, true, true},
               {"NR", gps::kQualityRtkFixed, true, true},
               {"EN", gps::kQualityEstimated, true, false},
               {"NNNN", gps::kQualityInvalid, false, false}};
  for (const Case& c : cases) {
    NmeaParser q;
    std::string b = "GPGNS,091547.00,5114.50897,N,00012.28663,W," + std::string(c.modes) + ",10,0.83,111.1,45.6,,,V";
    EXPECT_EQ(feed(q, sentence(b)), 1) << c.modes;
    EXPECT_EQ(q.fix_quality(), c.quality) << c.modes;
    EXPECT_EQ(q.valid(gps::kLocation), c.location) << c.modes;
    EXPECT_EQ(q.has_fix(), c.fix) << c.modes;
    EXPECT_STREQ(q.constellation_modes(), c.modes);
  }
  for (const char* modes : {"AX", "A1", "AAAAAAA", "A.A"}) {
    NmeaParser q;
    std::string b = "GPGNS,091547.00,5114.50897,N,00012.28663,W," + std::string(modes) + ",10,0.83,111.1,45.6,,,V";
    EXPECT_EQ(feed(q, sentence(b)), 0) << modes;
    EXPECT_EQ(q.counters().malformed, 1u) << modes;
  }
  // Modes that say a fix with 0 satellites: no fix.
  NmeaParser z;
  EXPECT_EQ(feed(z, sentence("GPGNS,091547.00,5114.50897,N,00012.28663,W,AA,00,0.83,111.1,45.6,,,V")), 1);
  EXPECT_FALSE(z.has_fix());
}

// ---- 6. impossible numbers in a no-fix sentence -----------------------------------------------------

// A real no-fix pair from a receiver (github.com/hb9kns/gpsnmea, scratch.md, "NMEA sample"):
// "$GPRMC,210209.000,V,5347.5779,N,00754.1630,E,000.0,000.0,300717,,,N*77" and
// "$GPGGA,210210.000,5347.5779,N,00754.1630,E,0,00,0.0,52.8,M,0.0,M,,0000*59". The issue reports
// receivers that print 60.0000 minutes in this state; no published sentence with it was found,
// so the minutes of these two are set to 60.0000 here (and the checksum computed).
TEST(NmeaReceivers, ImpossiblePositionInANoFixSentenceIsNoPositionNotAnError) {
  NmeaParser p;
  EXPECT_EQ(feed(p, line("$GPRMC,210209.000,V,5347.5779,N,00754.1630,E,000.0,000.0,300717,,,N*77")), 1);
  EXPECT_EQ(feed(p, line("$GPGGA,210210.000,5347.5779,N,00754.1630,E,0,00,0.0,52.8,M,0.0,M,,0000*59")), 1);
  EXPECT_EQ(p.counters().impossible_no_fix, 0u);
  EXPECT_EQ(feed(p, sentence("GPRMC,210211.000,V,5360.0000,N,00754.1630,E,000.0,000.0,300717,,,N")), 1);
  EXPECT_EQ(feed(p, sentence("GPGGA,210212.000,5347.5779,N,00760.0000,E,0,00,0.0,52.8,M,0.0,M,,0000")), 1);
  EXPECT_EQ(feed(p, sentence("GPGLL,9100.0000,N,00754.1630,E,210213.000,V,N")), 1);
  const gps::Counters& c = p.counters();
  EXPECT_EQ(c.impossible_no_fix, 3u);
  EXPECT_EQ(c.malformed, 0u);
  EXPECT_FALSE(p.valid(gps::kLocation));
  EXPECT_FALSE(p.has_fix());
  EXPECT_EQ(p.time().second, 13);  // the rest of the sentence is kept
  EXPECT_EQ(p.date().year, 2017);
  // The same numbers in a sentence that claims a fix are malformed, and nothing is kept.
  EXPECT_EQ(feed(p, sentence("GPGGA,210214.000,5360.0000,N,00754.1630,E,1,05,1.2,52.8,M,0.0,M,,0000")), 0);
  EXPECT_EQ(feed(p, sentence("GPRMC,210215.000,A,5347.5779,N,00760.0000,E,000.0,000.0,300717,,,A")), 0);
  EXPECT_EQ(c.malformed, 2u);
  EXPECT_EQ(c.impossible_no_fix, 3u);
  EXPECT_EQ(p.time().second, 13);
  // Wrong digit counts stay a syntax error even without a fix.
  EXPECT_EQ(feed(p, sentence("GPGGA,210216.000,347.5779,N,00754.1630,E,0,00,0.0,52.8,M,0.0,M,,0000")), 0);
  EXPECT_EQ(c.malformed, 3u);
}

// ---- 7. rejections by reason ---------------------------------------------------------------------

// Proprietary Garmin sentences from the TN-204 capture (tests/gps/testdata/tn204.log) are another
// talker; GSV from the GPSlim236 capture is a GNSS sentence type not parsed here.
TEST(NmeaReceivers, UnsupportedTalkerAndTypeAreCountedApart) {
  NmeaParser p;
  EXPECT_EQ(
      feed(p, line("$PGRMZ,162,f,3*1E") + line("$PGRMM,NAD83*29") +
                  line("$GPGSV,3,3,11,04,14,040,,24,02,020,,20,00,342,*4D") + sentence("") + sentence("GPGGAX,1")),
      0);
  const gps::Counters& c = p.counters();
  EXPECT_EQ(c.passed_checksum, 5u);
  EXPECT_EQ(c.unsupported_talker, 3u);  // PGRMZ, PGRMM, and the empty name
  EXPECT_EQ(c.unsupported_type, 2u);    // GSV, and a six-letter GP name
  EXPECT_EQ(c.malformed, 0u);
}

}  // namespace
