// SPDX-License-Identifier: BSD-3-Clause
// The whole firmware (app::setup and app::run_iteration, i.e. bring-up, the task table, the
// flight wiring) on the host HAL: the four GY-80 chip models on the emulated TWI bus, receiver
// frames as pin edges on PK0..PK5, NMEA bytes on USART2, simulated time. What a pilot would do
// on the field, checked on the ESC outputs and the console.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "field.h"

namespace {
using field::Field;
using field::kHigh;
using field::kLow;
using field::kStickCenter;
using field::kStickMin;

TEST(FirmwareApp, BootsDisarmedWithMotorsStoppedAndCalibratesTheGyro) {
  Field f;
  f.power_up();
  EXPECT_NE(f.console.find("quadfc "), std::string::npos) << f.console;
  EXPECT_NE(f.console.find("self-test ok"), std::string::npos) << f.console;
  EXPECT_EQ(f.console.find("imu: sensor"), std::string::npos) << "all four chips answer: " << f.console;
  EXPECT_TRUE(f.all_pulses(1000));
  f.run_s(1.0);
  EXPECT_FALSE(flight::status().gyro_calibrated);  // needs 2 s of stillness
  f.run_s(1.5);
  EXPECT_TRUE(flight::status().gyro_calibrated);
  EXPECT_EQ(flight::status().imu_healthy & 0x0F, 0x0F);
  EXPECT_EQ(f.state(), safety::State::kDisarmed);
  EXPECT_TRUE(f.all_pulses(1000));
  EXPECT_NE(f.console.find("disarmed rx=ok imu=0x0f cal=ok"), std::string::npos) << f.console;
  EXPECT_EQ(app::loop_stats().overruns(), 0u);
  EXPECT_EQ(app::loop_stats().missed_ticks(), 0u);
}

TEST(FirmwareApp, ArmsWhenTheKillSwitchIsReleasedWithTheThrottleDown) {
  Field f;
  f.boot_and_arm();
  ASSERT_EQ(f.state(), safety::State::kArmed) << f.console;
  EXPECT_TRUE(f.all_pulses(1100)) << f.pulse_us(0);  // idle, evenly: no torque on the ground
  f.rc[0] = 1650;                                    // throttle up
  f.run_s(0.5);
  for (uint8_t m = 0; m < 4; ++m) EXPECT_GT(f.pulse_us(m), 1300) << "motor " << m + 1;
}

TEST(FirmwareApp, AKillSwitchAlreadyInRunAtPowerUpArmsNothing) {
  Field f;
  f.rc[5] = kHigh;
  f.power_up();
  f.run_s(6.0);
  EXPECT_EQ(f.state(), safety::State::kDisarmed);
  EXPECT_TRUE(f.all_pulses(1000));
}

TEST(FirmwareApp, RefusesToArmWithTheThrottleUpAndSaysWhy) {
  Field f;
  f.power_up();
  f.run_s(5.0);
  f.rc[0] = 1600;
  f.arm();
  f.run_s(1.1);
  EXPECT_EQ(f.state(), safety::State::kDisarmed);
  EXPECT_TRUE(f.all_pulses(1000));
  EXPECT_NE(f.console.find("arming refused: throttle-not-low"), std::string::npos) << f.console;
}

TEST(FirmwareApp, CannotArmWithoutAnImuAndSaysWhy) {
  Field f;
  f.power_up(false);
  EXPECT_NE(f.console.find("imu: sensor 0 failed"), std::string::npos) << f.console;
  f.run_s(5.0);
  f.arm();
  f.run_s(1.1);
  EXPECT_EQ(f.state(), safety::State::kDisarmed);
  EXPECT_TRUE(f.all_pulses(1000));
  EXPECT_NE(f.console.find("imu-unhealthy"), std::string::npos) << f.console;
  EXPECT_NE(f.console.find("gyro-calibrating"), std::string::npos) << f.console;
}

TEST(FirmwareApp, ArmingWaitsForTheBootGracePeriod) {
  Field f;
  f.power_up();
  f.run_s(2.5);  // gyro calibrated, but only 2.5 s since reset
  f.arm();
  EXPECT_EQ(f.state(), safety::State::kDisarmed);
  f.run_s(1.1);
  EXPECT_NE(f.console.find("boot-grace"), std::string::npos) << f.console;
}

TEST(FirmwareApp, TheKillSwitchStopsTheMotorsAtOnce) {
  Field f;
  f.boot_and_arm();
  f.rc[0] = 1700;
  f.run_s(0.5);
  ASSERT_GT(f.pulse_us(0), 1300);
  f.rc[5] = kLow;
  f.run_s(0.03);  // the next frame
  EXPECT_EQ(f.state(), safety::State::kDisarmed);
  EXPECT_TRUE(f.all_pulses(1000));
}

TEST(FirmwareApp, RollStickRightSpeedsUpTheLeftMotors) {
  Field f;
  f.boot_and_arm();
  f.rc[0] = 1650;
  f.rc[1] = 1800;  // roll right: the level (board-fixed) craft is below its setpoint
  f.run_s(0.3);
  // Motors 3 and 4 are on the left (Eq. 2): positive roll torque raises them.
  EXPECT_GT(f.pulse_us(2), f.pulse_us(0));
  EXPECT_GT(f.pulse_us(3), f.pulse_us(1));
  f.rc[1] = kStickCenter;
  f.rc[2] = 1300;  // pitch down (nose down): the rear motors speed up
  f.run_s(0.3);
  EXPECT_GT(f.pulse_us(1), f.pulse_us(0));
  EXPECT_GT(f.pulse_us(2), f.pulse_us(3));
}

TEST(FirmwareApp, TransmitterLossInFlightHoldsThenDescendsThenDisarms) {
  Field f;
  f.boot_and_arm();
  f.rc[0] = 1700;
  f.run_s(1.0);
  f.transmitter_on = false;
  f.run_s(0.25);
  ASSERT_EQ(f.state(), safety::State::kFailsafeHold) << f.console;
  uint16_t held = f.pulse_us(0);
  EXPECT_GT(held, 1300);  // the last collective, level
  f.run_s(1.0);
  ASSERT_EQ(f.state(), safety::State::kFailsafeDescend);
  EXPECT_LT(f.pulse_us(0), held);
  f.run_s(20.0);
  EXPECT_EQ(f.state(), safety::State::kDisarmed);
  EXPECT_TRUE(f.all_pulses(1000));
  // The transmitter comes back: no automatic re-arm.
  f.transmitter_on = true;
  f.run_s(2.0);
  EXPECT_EQ(f.state(), safety::State::kDisarmed);
  EXPECT_NE(f.console.find("failsafes=1"), std::string::npos) << f.console;
}

TEST(FirmwareApp, TransmitterLossOnTheGroundDisarmsAtOnce) {
  Field f;
  f.boot_and_arm();
  f.transmitter_on = false;
  f.run_s(0.3);
  EXPECT_EQ(f.state(), safety::State::kDisarmed);
  EXPECT_TRUE(f.all_pulses(1000));
}

TEST(FirmwareApp, AnImuChipPulledOffMidFlightNeverStallsTheLoop) {
  Field f;
  f.boot_and_arm();
  f.rc[0] = 1650;
  f.run_s(0.5);
  f.detach_imu_chip(0x53);  // the accelerometer
  f.run_s(2.0);
  EXPECT_EQ(flight::status().imu_healthy & 0x01, 0);
  EXPECT_EQ(app::loop_stats().overruns(), 0u);
  EXPECT_EQ(app::loop_stats().missed_ticks(), 0u);
  f.attach_imu();  // plugged back in: picked up again
  f.run_s(1.5);
  EXPECT_EQ(flight::status().imu_healthy & 0x0F, 0x0F);
}

TEST(FirmwareApp, TheChirpRunsOnChannelFiveAndStopsWithIt) {
  Field f;
  f.boot_and_arm();
  f.rc[0] = 1650;
  f.run_s(0.5);
  f.rc[4] = kHigh;
  f.run_s(0.3);  // channel 5 is debounced over ~200 ms (nine frames)
  EXPECT_TRUE(flight::status().script_active);
  // After the 3 s trim hold the sweep moves the roll setpoint: the left/right pulse difference
  // changes sign over the first slow cycle (0.5 rad/s: about 12 s per cycle).
  f.run_s(3.0);
  int min_diff = 10000, max_diff = -10000;
  for (int i = 0; i < 1200; ++i) {
    f.step();
    int diff = (int)f.pulse_us(2) - (int)f.pulse_us(0);
    min_diff = std::min(min_diff, diff);
    max_diff = std::max(max_diff, diff);
  }
  EXPECT_LT(min_diff, -5);
  EXPECT_GT(max_diff, 5);
  f.rc[4] = kLow;
  f.run_s(0.3);
  EXPECT_FALSE(flight::status().script_active);
}

std::string nmea(const std::string& body) {
  unsigned char sum = 0;
  for (char c : body) sum ^= (unsigned char)c;
  const char* hex = "0123456789ABCDEF";
  return "$" + body + "*" + hex[sum >> 4] + hex[sum & 0x0F] + "\r\n";
}

TEST(FirmwareApp, GpsSentencesOnUsart2GiveAFixAndAPosition) {
  Field f;
  f.power_up();
  for (int s = 0; s < 5; ++s) {
    char t[16];
    ASSERT_LT(std::snprintf(t, sizeof t, "1200%02d.000", s), (int)sizeof t);
    f.gps_wire += nmea(std::string("GPGGA,") + t + ",3720.1000,N,12152.8000,W,1,08,1.1,25.0,M,-30.0,M,,");
    f.gps_wire += nmea(std::string("GPRMC,") + t + ",A,3720.1000,N,12152.8000,W,0.0,0.0,131226,,,A");
    f.run_s(1.0);
  }
  EXPECT_TRUE(f.gps_wire.empty());
  flight::Status s = flight::status();
  EXPECT_TRUE(s.gps_fix);
  EXPECT_EQ(s.gps_satellites, 8);
  EXPECT_TRUE(s.position_valid);
  EXPECT_NEAR(s.north_m, 0.0f, 1.0f);  // the first fix is the origin
  EXPECT_EQ(s.gps_failed_checksums, 0);
  EXPECT_NE(f.console.find("gps=fix/8"), std::string::npos) << f.console;
}

TEST(FirmwareApp, WatchdogIsArmedAndKickedEveryIteration) {
  Field f;
  f.power_up();
  EXPECT_TRUE(hal::fake::watchdog_enabled());
  uint32_t before = hal::fake::watchdog_kicks();
  f.run_s(1.0);
  EXPECT_EQ(hal::fake::watchdog_kicks() - before, 100u);
}

}  // namespace
