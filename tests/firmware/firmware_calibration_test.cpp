// SPDX-License-Identifier: BSD-3-Clause
// Field calibration end to end on the host HAL: from the stick gesture or the console command,
// through the procedure and the EEPROM record, to a changed estimate, sticks or ESC pins after
// a power cycle. The GY-80 chip models carry the errors a real board has.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "field.h"

namespace {
using field::Field;
using field::kHigh;
using field::kLow;
using field::kStickCenter;
using field::kStickMin;

constexpr float kG = 9.80665f;
constexpr float kDeg = 3.14159265f / 180.0f;

// The board sits pitched 4 deg nose-up on a level frame: level reads as a 4 deg pitch.
// Prints the console line that starts with `prefix` (the figures a pilot sees).
void print_line(const std::string& console, const std::string& prefix) {
  const size_t at = console.find(prefix);
  if (at == std::string::npos) return;
  std::printf("%s\n", console.substr(at, console.find('\r', at) - at).c_str());
}

void tilt_board(Field& f, float pitch_rad) {
  f.board.set_specific_force_m_s2({kG * std::sin(pitch_rad), 0.0f, -kG * std::cos(pitch_rad)});
}

// The level gesture: throttle low, yaw left, pitch back, roll centred, channel 6 in kill.
void level_gesture(Field& f) {
  f.rc[0] = 1100;
  f.rc[3] = 1100;
  f.rc[2] = 1100;
  f.run_s(1.3);
  f.rc[3] = kStickCenter;
  f.rc[2] = kStickCenter;
  f.rc[0] = kStickMin;
}

TEST(FirmwareCalibration, ABlankEepromSaysSoAndArmingIsRefusedNotCalibrated) {
  Field f;
  f.eeprom = Field::Eeprom::kBlank;
  f.power_up();
  EXPECT_NE(f.console.find("calibration: eeprom blank, defaults"), std::string::npos) << f.console;
  f.run_s(5.0);
  f.arm();
  f.run_s(1.1);
  EXPECT_EQ(f.state(), safety::State::kDisarmed);
  EXPECT_TRUE(f.all_pulses(1000));
  EXPECT_NE(f.console.find("arming refused: accel-not-calibrated esc-not-calibrated"), std::string::npos) << f.console;
}

TEST(FirmwareCalibration, ACorruptedRecordFallsBackToDefaultsAndSaysWhy) {
  Field f;
  f.power_up();
  EXPECT_NE(f.console.find("calibration: loaded level esc"), std::string::npos) << f.console;
  hal::fake::eeprom_cells()[calibration::kRecord.address + 10] ^= 0x40;  // a flipped bit
  f.eeprom = Field::Eeprom::kKeep;
  f.console.clear();
  f.power_up();
  EXPECT_NE(f.console.find("calibration: eeprom bad-crc, defaults"), std::string::npos) << f.console;
  EXPECT_EQ(flight::status().calibration_done, 0);
  // A record of another layout version: the same.
  calibration::Calibration c = Field::bench_calibration();
  storage::Record old = calibration::kRecord;
  old.version = (uint8_t)(calibration::kLayoutVersion + 1);
  storage::encode(old, &c, hal::fake::eeprom_cells() + old.address);
  f.console.clear();
  f.power_up();
  EXPECT_NE(f.console.find("calibration: eeprom new-layout, defaults"), std::string::npos) << f.console;
}

TEST(FirmwareCalibration, LevelByGestureLevelsATiltedBoardAndSurvivesAPowerCycle) {
  Field f;
  f.eeprom = Field::Eeprom::kBlank;
  f.power_up();
  tilt_board(f, 4.0f * kDeg);
  f.run_s(4.0);  // gyro calibrated, the estimate settles on the board's tilt
  EXPECT_NEAR(flight::status().attitude.pitch_rad, 4.0f * kDeg, 0.3f * kDeg);
  level_gesture(f);
  f.run_s(2.0);
  EXPECT_NE(f.console.find("cal level: started"), std::string::npos) << f.console;
  EXPECT_NE(f.console.find("cal level: done, saved trim roll=0.0 pitch=4.0 deg"), std::string::npos) << f.console;
  ASSERT_TRUE(f.run_until_saved());
  f.run_s(5.0);  // the complementary filter (tau 1 s) follows the corrected accelerometer
  EXPECT_NEAR(flight::status().attitude.pitch_rad, 0.0f, 0.3f * kDeg);
  // In the EEPROM, and used after a power cycle.
  calibration::Calibration c;
  ASSERT_EQ(f.stored(c), storage::Status::kOk);
  EXPECT_TRUE(c.done & calibration::kDoneLevel);
  f.eeprom = Field::Eeprom::kKeep;
  f.console.clear();
  f.power_up();
  tilt_board(f, 4.0f * kDeg);
  EXPECT_NE(f.console.find("calibration: loaded level"), std::string::npos) << f.console;
  f.run_s(4.0);
  EXPECT_NEAR(flight::status().attitude.pitch_rad, 0.0f, 0.3f * kDeg);
}

TEST(FirmwareCalibration, GesturesAreIgnoredWithChannelSixInRunOrArmed) {
  Field f;
  f.boot_and_arm();
  ASSERT_EQ(f.state(), safety::State::kArmed);
  f.rc[3] = 1100;  // yaw left, pitch back, throttle low: the level gesture, while armed
  f.rc[2] = 1100;
  f.run_s(2.0);
  EXPECT_EQ(f.console.find("cal level"), std::string::npos) << f.console;
  EXPECT_FALSE(flight::status().calibrating);
}

TEST(FirmwareCalibration, TheConsoleRefusesWhileArmedAndArmingIsRefusedWhileCalibrating) {
  Field f;
  f.boot_and_arm();
  ASSERT_EQ(f.state(), safety::State::kArmed);
  f.type("cal level");
  f.run_s(0.2);
  EXPECT_NE(f.console.find("cal level: refused: armed"), std::string::npos) << f.console;
  f.rc[5] = kLow;  // disarm
  f.run_s(0.2);
  f.type("cal compass");
  f.run_s(0.2);
  ASSERT_TRUE(flight::status().calibrating);
  f.arm();
  f.run_s(1.1);
  EXPECT_EQ(f.state(), safety::State::kDisarmed);
  EXPECT_NE(f.console.find("arming refused: calibrating"), std::string::npos) << f.console;
  f.type("cal abort");
  f.run_s(0.2);
  EXPECT_NE(f.console.find("cal compass: aborted"), std::string::npos) << f.console;
  f.type("cal frobnicate");
  f.run_s(0.2);
  EXPECT_NE(f.console.find("commands: cal level"), std::string::npos) << f.console;
}

TEST(FirmwareCalibration, EscRangeFromTheConsoleDrivesMaxThenMinOnTheMotorPins) {
  Field f;
  f.eeprom = Field::Eeprom::kBlank;
  f.power_up();
  f.run_s(1.0);
  f.rc[0] = 1600;  // throttle up: refused
  f.run_s(0.1);
  f.type("cal esc");
  f.run_s(0.2);
  EXPECT_NE(f.console.find("cal esc: refused: throttle up"), std::string::npos) << f.console;
  EXPECT_TRUE(f.all_pulses(1000));
  f.rc[0] = kStickMin;
  f.run_s(0.1);
  f.type("cal esc");
  f.run_s(0.3);
  EXPECT_NE(f.console.find("REMOVE THE PROPELLERS"), std::string::npos) << f.console;
  EXPECT_TRUE(f.all_pulses(1000)) << "nothing before the confirmation";
  f.type("cal confirm");  // channel 6 still in kill: the sequence waits
  f.run_s(0.1);
  EXPECT_NE(f.console.find("cal esc: channel 6 in kill: set it to run"), std::string::npos) << f.console;
  EXPECT_TRUE(f.all_pulses(1000));
  f.rc[5] = kHigh;  // run: an arm request, refused while calibrating
  f.run_s(0.2);
  EXPECT_EQ(f.state(), safety::State::kDisarmed);
  f.type("cal confirm");
  f.run_s(0.1);
  EXPECT_TRUE(f.all_pulses(2000)) << f.pulse_us(0);
  f.run_s(3.0);  // the battery goes in, the ESCs beep
  EXPECT_TRUE(f.all_pulses(2000));
  f.type("cal confirm");
  f.run_s(0.1);
  EXPECT_TRUE(f.all_pulses(1000));
  f.run_s(4.5);
  EXPECT_NE(f.console.find("cal esc: done, saved range=1000..2000us"), std::string::npos) << f.console;
  ASSERT_TRUE(f.run_until_saved());
  calibration::Calibration c;
  ASSERT_EQ(f.stored(c), storage::Status::kOk);
  EXPECT_TRUE(c.done & calibration::kDoneEsc);
  // Still refused: the accelerometer is not calibrated yet; only that.
  f.run_s(1.0);
  f.console.clear();
  f.arm();
  f.run_s(1.1);
  EXPECT_NE(f.console.find("arming refused: accel-not-calibrated\r\n"), std::string::npos) << f.console;
}

// `cal esc`, channel 6 to run, `cal confirm`: the maximum on the pins.
void esc_at_max(Field& f) {
  f.power_up();
  f.run_s(5.0);  // past the boot grace: a calibrated board would arm if the session let it
  f.type("cal esc");
  f.run_s(0.2);
  f.rc[5] = kHigh;
  f.run_s(0.2);
  ASSERT_EQ(f.state(), safety::State::kDisarmed);
  f.type("cal confirm");
  f.run_s(0.1);
  ASSERT_TRUE(f.all_pulses(2000)) << f.console;
}

// The stored record: the ESC range not taught.
void nothing_taught(Field& f) {
  f.run_s(5.0);
  EXPECT_FALSE(flight::status().calibrating);
  EXPECT_FALSE(flight::status().calibration_saving);
  calibration::Calibration c;
  ASSERT_EQ(f.stored(c), storage::Status::kOk);
  EXPECT_EQ(c.done, Field::bench_calibration().done) << "the record is the bench's, untouched";
}

TEST(FirmwareCalibration, EscSequenceStopsAtOnceWhenTheThrottleComesUp) {
  Field f;
  esc_at_max(f);
  f.rc[0] = 1700;
  f.run_s(0.05);  // the next receiver frame
  EXPECT_TRUE(f.all_pulses(1000));
  EXPECT_NE(f.console.find("cal esc: aborted: throttle-up, minimum out, nothing taught"), std::string::npos)
      << f.console;
}

// The kill switch wins: at the maximum pulse, the iteration whose radio task sees channel 6 in
// kill puts the minimum on all four ESC pins, and nothing is taught.
TEST(FirmwareCalibration, EscSequenceStopsInTheLoopTheKillSwitchIsSeen) {
  Field f;
  esc_at_max(f);
  f.rc[5] = kLow;
  int loops = 0;
  while (flight::status().kill_switch != receiver::Switch::Position::kOff && loops < 20) {
    ASSERT_TRUE(f.all_pulses(2000)) << "the maximum until the switch is seen, loop " << loops;
    f.step();
    ++loops;
  }
  ASSERT_LT(loops, 20) << "the kill switch never read kill";
  EXPECT_TRUE(f.all_pulses(1000)) << "loop " << loops << ": " << f.pulse_us(0) << " us";
  f.run_s(0.1);
  EXPECT_TRUE(f.all_pulses(1000));
  EXPECT_NE(f.console.find("cal esc: aborted: kill-switch, minimum out, nothing taught"), std::string::npos)
      << f.console;
  f.type("cal confirm");  // too late: nothing restarts
  f.run_s(0.2);
  EXPECT_TRUE(f.all_pulses(1000));
  nothing_taught(f);
  std::printf("kill switch at the ESC maximum: minimum on the pins in the loop it was read (%d loops after the flip)\n",
              loops);
}

// Also at the minimum step: the kill switch ends it, the range is not stored.
TEST(FirmwareCalibration, EscKillSwitchAtTheMinimumStepTeachesNothing) {
  Field f;
  esc_at_max(f);
  f.type("cal confirm");
  f.run_s(1.0);
  ASSERT_TRUE(f.all_pulses(1000));
  ASSERT_TRUE(flight::status().calibrating);
  f.rc[5] = kLow;
  f.run_s(0.1);
  EXPECT_FALSE(flight::status().calibrating);
  EXPECT_NE(f.console.find("cal esc: aborted: kill-switch"), std::string::npos) << f.console;
  nothing_taught(f);
}

// The transmitter switched off at the maximum: the receiver declares the link lost (200 ms) and
// the pins go to the minimum, not stay at the maximum.
TEST(FirmwareCalibration, EscSequenceStopsWhenTheRadioIsLost) {
  Field f;
  esc_at_max(f);
  f.transmitter_on = false;
  int loops = 0;
  while (flight::status().rc_link && loops < 100) {
    f.step();
    ++loops;
  }
  ASSERT_LT(loops, 100);
  EXPECT_TRUE(f.all_pulses(1000)) << f.pulse_us(0) << " us";
  EXPECT_NE(f.console.find("cal esc: aborted: radio-lost"), std::string::npos) << f.console;
  f.transmitter_on = true;
  nothing_taught(f);
  // And never started without it.
  f.transmitter_on = false;
  f.run_s(0.5);
  f.console.clear();
  f.type("cal esc");
  f.run_s(0.2);
  EXPECT_NE(f.console.find("cal esc: refused: radio or channel 6 not seen"), std::string::npos) << f.console;
}

// Channel 6's wire off (the sticks still heard): the kill switch can no longer be seen: stop.
TEST(FirmwareCalibration, EscSequenceStopsWhenChannelSixIsLost) {
  Field f;
  esc_at_max(f);
  f.wire[5] = false;
  f.run_s(0.4);
  EXPECT_TRUE(flight::status().rc_link);
  EXPECT_TRUE(f.all_pulses(1000)) << f.pulse_us(0) << " us";
  EXPECT_NE(f.console.find("cal esc: aborted: kill-channel-lost"), std::string::npos) << f.console;
}

TEST(FirmwareCalibration, TransmitterEndsFromTheConsoleChangeTheMappedSticks) {
  Field f;
  f.power_up();
  f.run_s(1.0);
  // A transmitter whose sticks give 1100..1900 us, centred at 1500: full roll is only 0.7 of the
  // paper's default range.
  f.rc[0] = 1100;
  f.rc[1] = f.rc[2] = f.rc[3] = 1500;
  f.run_s(0.5);
  f.rc[1] = 1900;
  f.run_s(0.2);
  const float before = flight::telemetry().setpoints.roll_rad;
  EXPECT_NEAR(before, 0.7f * 45.0f * kDeg, 3.0f * kDeg);
  f.rc[1] = 1500;
  f.type("cal rc");
  f.run_s(1.0);
  EXPECT_NE(f.console.find("cal rc: centres taken"), std::string::npos) << f.console;
  for (uint8_t ch = 0; ch < 4; ++ch) {
    const uint16_t keep = f.rc[ch];
    f.rc[ch] = 1100;
    f.run_s(0.3);
    f.rc[ch] = 1900;
    f.run_s(0.3);
    f.rc[ch] = keep;
  }
  f.run_s(1.5);
  EXPECT_NE(f.console.find("cal rc: done, saved ch1=1100/"), std::string::npos) << f.console;
  ASSERT_TRUE(f.run_until_saved());
  f.rc[1] = 1900;
  f.run_s(0.2);
  EXPECT_NEAR(flight::telemetry().setpoints.roll_rad, 45.0f * kDeg, 0.5f * kDeg);
  // The receiver's failsafe throttle now sits below the calibrated 1100 us minimum: a receiver
  // set to put out 1040 us on loss (above config.h's 975 us) is link loss, not a closed stick.
  f.rc[1] = 1500;
  f.rc[0] = 1040;
  f.run_s(0.1);
  EXPECT_TRUE(flight::status().rc_throttle_failsafe);
  EXPECT_FALSE(flight::status().rc_link);
  f.rc[0] = 1100;
  f.run_s(0.3);
  EXPECT_TRUE(flight::status().rc_link);
  // Kept over a power cycle.
  f.eeprom = Field::Eeprom::kKeep;
  f.power_up();
  f.rc[1] = 1900;
  f.run_s(0.5);
  EXPECT_NEAR(flight::telemetry().setpoints.roll_rad, 45.0f * kDeg, 0.5f * kDeg);
  f.rc[0] = 1040;
  f.run_s(0.1);
  EXPECT_TRUE(flight::status().rc_throttle_failsafe);
}

// Body-to-earth rotations.
struct Rot {
  float m[3][3];
};
Rot rot(float roll, float pitch, float yaw) {
  const float cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch);
  const float cy = std::cos(yaw), sy = std::sin(yaw);
  return {{{cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr},
           {sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr},
           {-sp, cp * sr, cp * cr}}};
}
quad::Vec3f to_body(const Rot& r, const float v[3]) {
  quad::Vec3f b = {0, 0, 0};
  b.x = r.m[0][0] * v[0] + r.m[1][0] * v[1] + r.m[2][0] * v[2];
  b.y = r.m[0][1] * v[0] + r.m[1][1] * v[1] + r.m[2][1] * v[2];
  b.z = r.m[0][2] * v[0] + r.m[1][2] * v[1] + r.m[2][2] * v[2];
  return b;
}
const float kField[3] = {0.22f, 0.0f, 0.42f};  // what Field::power_up() sets (level, north)
void place(Field& f, const Rot& r) {
  const float up[3] = {0, 0, -kG};
  f.board.set_specific_force_m_s2(to_body(r, up));
  f.board.set_field_gauss(to_body(r, kField));
}
// The heading error of the level craft pointing at `yaw`, after the estimate settled.
float heading_error(Field& f, float yaw) {
  place(f, rot(0, 0, yaw));
  f.run_s(25.0);  // heading tau 5 s
  return std::remainder(flight::status().attitude.yaw_rad - yaw, 2.0f * 3.14159265f);
}

TEST(FirmwareCalibration, CompassByGestureRemovesHardAndSoftIronFromTheHeading) {
  Field f;
  devices::LinearErrors iron;
  iron.matrix = {{{{1.12, 0.05, 0.0}}, {{0.05, 0.90, 0.03}}, {{0.0, 0.03, 1.0}}}};
  iron.offset = {{0.15, -0.10, 0.05}};
  f.power_up();
  f.board.set_mag_errors(iron);
  f.run_s(3.0);
  const float yaw = 60.0f * kDeg;
  const float before = heading_error(f, yaw);
  EXPECT_GT(std::fabs(before), 10.0f * kDeg) << "the iron must matter for the test to mean anything";
  // The compass gesture: throttle high, yaw right, pitch back.
  f.rc[0] = 1900;
  f.rc[3] = 1900;
  f.rc[2] = 1100;
  f.run_s(1.3);
  f.rc[0] = kStickMin;
  f.rc[3] = f.rc[2] = kStickCenter;
  ASSERT_NE(f.console.find("cal compass: started"), std::string::npos) << f.console;
  // The pilot turns the craft through every attitude.
  for (int n = 0; n < 8000 && flight::status().calibrating; ++n) {
    const float t = n * 0.01f;
    place(f, rot(0.61f * t, 1.4f * std::sin(0.37f * t), 0.9f * t));
    f.step();
  }
  f.run_s(0.1);  // the console line
  EXPECT_NE(f.console.find("cal compass: done, saved"), std::string::npos) << f.console;
  print_line(f.console, "cal compass: done");
  ASSERT_TRUE(f.run_until_saved());
  const float after = heading_error(f, yaw);
  std::printf("heading error at 60 deg: %.2f deg before, %.2f deg after the compass calibration\n", before / kDeg,
              after / kDeg);
  EXPECT_LT(std::fabs(after), 1.5f * kDeg) << "before " << before / kDeg << " deg";
  f.eeprom = Field::Eeprom::kKeep;
  f.power_up();
  f.board.set_mag_errors(iron);
  EXPECT_LT(std::fabs(heading_error(f, -100.0f * kDeg)), 1.5f * kDeg);
}

TEST(FirmwareCalibration, CompassRefusesTooLittleCoverage) {
  Field f;
  f.power_up();
  f.run_s(1.0);
  f.type("cal compass");
  for (int n = 0; n < 3000; ++n) {  // only yawed on the ground
    place(f, rot(0, 0, n * 0.01f));
    f.step();
  }
  f.type("cal done");
  f.run_s(0.3);
  EXPECT_NE(f.console.find("cal compass: failed: too-little-coverage"), std::string::npos) << f.console;
  calibration::Calibration c;
  ASSERT_EQ(f.stored(c), storage::Status::kOk);
  EXPECT_FALSE(c.done & calibration::kDoneCompass);
}

TEST(FirmwareCalibration, SixPositionFromTheConsoleFindsTheAccelerometerErrors) {
  Field f;
  devices::LinearErrors e;
  e.matrix = {{{{1.04, 0.0, 0.0}}, {{0.0, 0.97, 0.0}}, {{0.0, 0.0, 1.02}}}};
  e.offset = {{0.4, -0.3, 0.6}};
  f.power_up();
  f.board.set_accel_errors(e);
  f.run_s(1.0);
  f.type("cal accel");
  f.run_s(0.2);
  const float faces[6][3] = {{kG, 0, 0}, {-kG, 0, 0}, {0, kG, 0}, {0, -kG, 0}, {0, 0, kG}, {0, 0, -kG}};
  for (int k = 0; k < 6; ++k) {
    f.board.set_specific_force_m_s2({-faces[k][0], -faces[k][1], -faces[k][2]});
    f.run_s(2.0);
  }
  EXPECT_NE(f.console.find("cal accel: done, saved offset=0.4"), std::string::npos) << f.console;
  print_line(f.console, "cal accel: done");
  ASSERT_TRUE(f.run_until_saved());
  calibration::Calibration c;
  ASSERT_EQ(f.stored(c), storage::Status::kOk);
  EXPECT_NEAR(c.accel_offset_m_s2.x, 0.4f, 0.02f);
  EXPECT_NEAR(c.accel_scale.y, 1 / 0.97f, 0.002f);
  // Level again with a gravity-sized reading on every axis.
  f.board.set_specific_force_m_s2({0, 0, -kG});
  f.run_s(3.0);
  EXPECT_NEAR(flight::telemetry().accel_m_s2.z, -kG, 0.03f);
  EXPECT_NEAR(flight::telemetry().accel_m_s2.x, 0.0f, 0.03f);
}

TEST(FirmwareCalibration, DeclinationFromTheConsoleTurnsTheHeading) {
  Field f;
  f.power_up();
  f.run_s(3.0);
  f.type("cal decl 10");
  ASSERT_TRUE(f.run_until_saved());
  f.run_s(25.0);
  EXPECT_NEAR(flight::status().attitude.yaw_rad, 10.0f * kDeg, 1.0f * kDeg);
  calibration::Calibration c;
  ASSERT_EQ(f.stored(c), storage::Status::kOk);
  EXPECT_NEAR(c.declination_rad, 10.0f * kDeg, 1e-5f);
}

TEST(FirmwareCalibration, SavingNeverOverrunsTheLoop) {
  Field f;
  f.eeprom = Field::Eeprom::kBlank;
  f.power_up();
  f.run_s(2.0);
  f.type("cal decl 3");  // a whole record on an erased chip: every cell written
  f.run_s(0.1);
  ASSERT_TRUE(flight::status().calibration_saving);
  ASSERT_TRUE(f.run_until_saved(5.0));
  EXPECT_EQ(app::loop_stats().overruns(), 0u);
  EXPECT_EQ(app::loop_stats().missed_ticks(), 0u);
}

}  // namespace
