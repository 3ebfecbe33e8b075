// SPDX-License-Identifier: BSD-3-Clause
// Flight safety end to end (issue 10): the firmware's own bring-up and loop on the host HAL with
// the GY-80 chip models, the pilot's inputs as receiver pulses, the failures as a user would meet
// them on the field (a wire off, a receiver's own failsafe, a chip gone, a tumble, a flat pack,
// a watchdog reset), checked on the ESC outputs, flight::status() and the console.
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
using safety::State;

bool in_failsafe(State s) { return s == State::kFailsafeHold || s == State::kFailsafeDescend; }

void take_off(Field& f) {
  f.boot_and_arm();
  ASSERT_EQ(f.state(), State::kArmed) << f.console;
  f.rc[0] = 1700;
  f.run_s(1.0);
  ASSERT_GT(f.pulse_us(0), 1300);
}

// ---- 1. kill acts whenever channel 6's own pulses are valid ------------------------------------
TEST(FirmwareSafety, KillActsWithinTwoFramesWhileAStickChannelIsLost) {
  Field f;
  take_off(f);
  f.wire[3] = false;  // the yaw wire comes off: the four-stick link is lost
  f.run_s(0.3);
  ASSERT_TRUE(in_failsafe(f.state())) << f.console;
  f.rc[5] = kLow;
  f.next_frame();
  f.next_frame();  // two frames in "kill"
  EXPECT_EQ(f.state(), State::kDisarmed) << f.console;
  EXPECT_TRUE(f.all_pulses(1000)) << f.pulse_us(0);
}

TEST(FirmwareSafety, KillActsInTheDescendStageToo) {
  Field f;
  take_off(f);
  f.wire[0] = false;  // throttle wire off
  f.run_s(1.5);
  ASSERT_EQ(f.state(), State::kFailsafeDescend) << f.console;
  f.rc[5] = kLow;
  f.next_frame();
  f.next_frame();
  EXPECT_EQ(f.state(), State::kDisarmed);
  EXPECT_TRUE(f.all_pulses(1000));
}

// ---- 2. arming needs an observed off -> on of real channel-6 pulses -------------------------------
TEST(FirmwareSafety, ChannelSixArrivingLateAlreadyInRunArmsNothing) {
  Field f;
  f.wire[5] = false;  // sticks up, channel 6 silent
  f.rc[5] = kHigh;
  f.power_up();
  f.run_s(5.0);
  f.wire[5] = true;  // channel 6 arrives, already in "run"
  f.run_s(1.0);
  EXPECT_EQ(f.state(), State::kDisarmed) << f.console;
  EXPECT_TRUE(f.all_pulses(1000));
  f.arm();  // a real cycle arms
  EXPECT_EQ(f.state(), State::kArmed) << f.console;
}

TEST(FirmwareSafety, TransmitterOnAfterBootWithChannelSixOneIterationLateArmsNothing) {
  Field f;
  f.transmitter_on = false;
  f.rc[5] = kHigh;
  f.power_up();
  f.run_s(5.0);
  f.transmitter_on = true;
  f.wire[5] = false;  // the frames that bring the link up carry the sticks only...
  f.next_frame();
  f.next_frame();
  ASSERT_TRUE(flight::status().rc_link);
  // ...and channel 6's first pulse lands in the next radio iteration, already in "run".
  for (bool& w : f.wire) w = false;
  f.wire[5] = true;
  f.frame();
  f.step();
  for (bool& w : f.wire) w = true;
  f.run_s(1.0);
  EXPECT_EQ(f.state(), State::kDisarmed) << f.console;
  EXPECT_TRUE(f.all_pulses(1000));
}

// ---- 3. losing only channel 6 is a failsafe of its own ----------------------------------------------
TEST(FirmwareSafety, LosingOnlyTheKillChannelInFlightLandsAndDisarms) {
  Field f;
  take_off(f);
  f.wire[5] = false;
  f.run_s(0.5);
  EXPECT_TRUE(in_failsafe(f.state())) << f.console;
  f.run_s(1.0);  // the status line names it
  EXPECT_NE(f.console.find("kill-channel-lost"), std::string::npos) << f.console;
  f.run_s(22.0);
  EXPECT_EQ(f.state(), State::kDisarmed);
  EXPECT_TRUE(f.all_pulses(1000));
}

TEST(FirmwareSafety, LosingOnlyTheKillChannelOnTheGroundDisarmsAtOnce) {
  Field f;
  f.boot_and_arm();
  ASSERT_EQ(f.state(), State::kArmed);
  f.wire[5] = false;
  f.run_s(0.3);
  EXPECT_EQ(f.state(), State::kDisarmed);
}

// ---- 4. one corrupted channel-6 pulse does not disarm ------------------------------------------------
TEST(FirmwareSafety, OneCorruptedKillPulseDoesNotStopTheMotors) {
  Field f;
  take_off(f);
  f.rc[5] = 1200;  // one bad frame
  f.next_frame();
  f.rc[5] = kHigh;
  f.run_s(0.5);
  EXPECT_EQ(f.state(), State::kArmed) << f.console;
  EXPECT_GT(f.pulse_us(0), 1300);
}

// ---- 5. throttle below the receiver-failsafe threshold is link loss ------------------------------
TEST(FirmwareSafety, AReceiverDrivingThrottleBelow975usIsLinkLossInTheAir) {
  Field f;
  take_off(f);
  f.rc[0] = 950;  // the receiver's own failsafe: pulses keep coming, throttle below the stick range
  f.run_s(0.3);
  ASSERT_EQ(f.state(), State::kFailsafeHold) << f.console;
  EXPECT_GT(f.pulse_us(0), 1300);  // the last real collective, not the receiver's made-up one
  EXPECT_FALSE(flight::status().rc_link);
}

// ---- 6. flight-critical sensor lost in flight --------------------------------------------------------
TEST(FirmwareSafety, GyroLostInFlightStartsTheDescentAndDisarmsOnTheGround) {
  Field f;
  take_off(f);
  f.detach_imu_chip(0x69);  // the L3G4200D stops answering
  f.run_s(0.5);
  EXPECT_EQ(f.state(), State::kFailsafeDescend) << f.console;
  f.run_s(1.0);
  EXPECT_NE(f.console.find("gyro-lost"), std::string::npos) << f.console;
  f.run_s(21.0);
  EXPECT_EQ(f.state(), State::kDisarmed);
  EXPECT_TRUE(f.all_pulses(1000));
}

TEST(FirmwareSafety, AccelerometerLostInFlightStartsTheDescent) {
  Field f;
  take_off(f);
  f.detach_imu_chip(0x53);
  f.run_s(0.5);
  EXPECT_EQ(f.state(), State::kFailsafeDescend) << f.console;
  f.run_s(1.0);
  EXPECT_NE(f.console.find("accel-lost"), std::string::npos) << f.console;
}

TEST(FirmwareSafety, CompassLostInFlightIsNamedAndTheCraftFliesOnInStabilize) {
  Field f;
  take_off(f);
  f.detach_imu_chip(0x1E);
  f.run_s(1.5);
  EXPECT_EQ(f.state(), State::kArmed) << f.console;
  EXPECT_NE(f.console.find("compass-lost"), std::string::npos) << f.console;
  f.detach_imu_chip(0x77);
  f.run_s(1.5);
  EXPECT_EQ(f.state(), State::kArmed);
  EXPECT_NE(f.console.find("baro-lost"), std::string::npos) << f.console;
}

// ---- 9. tumble and landing -----------------------------------------------------------------------------
TEST(FirmwareSafety, ASustainedTumbleDisarms) {
  Field f;
  take_off(f);
  // On its side: gravity along the body y axis, and it stays there.
  f.board.set_specific_force_m_s2({0.0f, -9.80665f, 0.0f});
  f.run_s(5.0);
  EXPECT_EQ(f.state(), State::kDisarmed) << f.console;
  EXPECT_TRUE(f.all_pulses(1000));
}

TEST(FirmwareSafety, AShortBankDoesNotDisarm) {
  Field f;
  take_off(f);
  f.rc[1] = 1900;  // full roll stick for half a second: a hard bank, not a tumble
  f.run_s(0.5);
  f.rc[1] = kStickCenter;
  f.run_s(1.0);
  EXPECT_EQ(f.state(), State::kArmed);
}

TEST(FirmwareSafety, LandedAtLowThrottleDisarmsAfterTheDelay) {
  Field f;
  take_off(f);
  f.rc[0] = kStickMin;  // landed, throttle down
  f.run_s(3.0);
  EXPECT_EQ(f.state(), State::kArmed);  // not yet
  f.run_s(3.0);
  EXPECT_EQ(f.state(), State::kDisarmed) << f.console;
  EXPECT_TRUE(f.all_pulses(1000));
}

}  // namespace

namespace {

// ---- 7. the reset cause, through the Mega's bootloader (which clears MCUSR) ----------------------
TEST(FirmwareSafety, APowerOnThroughTheBootloaderIsReportedAsPowerOn) {
  Field f;
  f.power_up();  // RAM holds power-on garbage; MCUSR as the bootloader leaves it: 0
  EXPECT_NE(f.console.find("reset=power-on"), std::string::npos) << f.console;
  EXPECT_EQ(flight::status().reset_cause, safety::ResetKind::kPowerOn);
}

TEST(FirmwareSafety, AWatchdogResetThroughTheBootloaderIsReportedAsWatchdog) {
  Field f;
  f.power_up();
  f.run_s(1.0);
  hal::fake::watchdog_expire();  // the loop hung: the watchdog interrupt, then the reset
  f.warm_restart(0);
  EXPECT_NE(f.console.find("reset=watchdog"), std::string::npos) << f.console;
  EXPECT_EQ(flight::status().reset_cause, safety::ResetKind::kWatchdog);
}

TEST(FirmwareSafety, AResetWithTheRamKeptButNoWatchdogIsABrownOutOrTheButton) {
  Field f;
  f.power_up();
  f.run_s(1.0);
  f.warm_restart(0);
  EXPECT_NE(f.console.find("reset=brown-out/external"), std::string::npos) << f.console;
  f.warm_restart(hal::system::kResetBrownOut);  // without the bootloader MCUSR says which
  EXPECT_EQ(flight::status().reset_cause, safety::ResetKind::kBrownOut);
}

// ---- 8. a watchdog reset in flight ----------------------------------------------------------------
TEST(FirmwareSafety, AWatchdogResetInFlightComesBackArmedWithinHalfASecond) {
  Field f;
  take_off(f);
  hal::fake::watchdog_expire();
  f.warm_restart(0);
  // From the reset (the clock restarts at 0) to all four motors back above idle.
  int steps = 0;
  while (steps < 100 &&
         !(f.pulse_us(0) > 1300 && f.pulse_us(1) > 1300 && f.pulse_us(2) > 1300 && f.pulse_us(3) > 1300)) {
    f.step();
    ++steps;
  }
  const double back_s = hal::fake::clock_total_ticks() / 2e6;
  std::printf("watchdog restore: motors back %.3f s after the reset (%d iterations)\n", back_s, steps);
  EXPECT_LT(back_s, 0.5);
  EXPECT_EQ(f.state(), State::kArmed);
  f.run_s(0.5);
  flight::Status s = flight::status();
  EXPECT_EQ(s.state, State::kArmed) << f.console;
  EXPECT_TRUE(s.gyro_calibrated);  // the saved bias, no new calibration
  EXPECT_EQ(s.watchdog_recoveries, 1);
  for (uint8_t m = 0; m < 4; ++m) EXPECT_GT(f.pulse_us(m), 1300) << "motor " << m + 1;
  EXPECT_NE(f.console.find("recovered armed after watchdog (1)"), std::string::npos) << f.console;
  // The pilot has it, and the kill switch still works.
  f.rc[5] = kLow;
  f.next_frame();
  f.next_frame();
  EXPECT_EQ(f.state(), State::kDisarmed);
}

TEST(FirmwareSafety, AWatchdogResetDuringTheBatteryFailsafeGoesOnDescending) {
  Field f;
  take_off(f);
  f.battery_v = 13.0;  // 3.25 V per cell
  f.set_battery_v(f.battery_v);
  f.run_s(12.0);
  ASSERT_EQ(f.state(), State::kFailsafeDescend);
  hal::fake::watchdog_expire();
  f.warm_restart(0);
  // The monitor starts over (it would need 10 s to call the pack critical again): the record
  // carries the latched failsafe across the reset.
  f.run_s(0.5);
  EXPECT_EQ(f.state(), State::kFailsafeDescend) << f.console;
  EXPECT_EQ(flight::status().failsafe_reason, safety::Reason::kBatteryCritical);
}

TEST(FirmwareSafety, AWatchdogResetWhileDisarmedOrIdlingComesBackDisarmed) {
  Field f;
  f.boot_and_arm();  // armed but idling on the ground: not flying
  hal::fake::watchdog_expire();
  f.warm_restart(0);
  f.run_s(0.5);
  EXPECT_EQ(f.state(), State::kDisarmed);
  EXPECT_TRUE(f.all_pulses(1000));
  EXPECT_EQ(flight::status().watchdog_recoveries, 0);
}

TEST(FirmwareSafety, AfterAPowerCycleTheRecordIsGoneAndTheCraftBootsDisarmed) {
  Field f;
  take_off(f);
  f.power_up();  // power cycle: RAM lost
  f.run_s(0.5);
  EXPECT_EQ(f.state(), State::kDisarmed);
  EXPECT_TRUE(f.all_pulses(1000));
}

// ---- 10. battery monitor --------------------------------------------------------------------------
TEST(FirmwareSafety, TheStatusLineShowsThePackVoltage) {
  Field f;
  f.battery_v = 16.0;
  f.power_up();
  f.run_s(3.0);
  EXPECT_NEAR(flight::status().battery_v, 16.0f, 0.1f);
  EXPECT_NE(f.console.find("bat=16.0V"), std::string::npos) << f.console;
}

TEST(FirmwareSafety, ArmingIsRefusedBelowTheWarningLevel) {
  Field f;
  f.battery_v = 13.6;  // 3.4 V per cell
  f.power_up();
  f.run_s(5.0);
  f.arm();
  f.run_s(1.1);
  EXPECT_EQ(f.state(), State::kDisarmed);
  EXPECT_NE(f.console.find("battery-low"), std::string::npos) << f.console;
}

TEST(FirmwareSafety, ARadioLossDescendsOnTheHeightEstimateAndTouchdownDisarms) {
  // The field does not move, so to the estimate the craft sits still however the loop pushes:
  // the failsafe's descent (a climb-rate setpoint) winds the collective down, the landing
  // detector calls it touchdown, and the supervisor disarms with "landed", long before 20 s.
  Field f;
  take_off(f);
  f.run_s(3.0);  // the barometer heard, the estimate valid
  f.transmitter_on = false;
  f.run_s(1.5);
  ASSERT_EQ(f.state(), State::kFailsafeDescend) << f.console;
  f.run_s(8.0);
  EXPECT_EQ(f.state(), State::kDisarmed) << f.console;
  EXPECT_NE(f.console.find("by=landed"), std::string::npos) << f.console;
  EXPECT_TRUE(f.all_pulses(1000));
}

TEST(FirmwareSafety, ALowPackInFlightWarnsAndACriticalOneSustainedStartsTheDescent) {
  Field f;
  take_off(f);
  // The field does not fly: with a barometer the estimate would see a craft that never sinks and
  // the landing detector would end the descent (the next test). Without one, the fixed-collective
  // descent flies, whose latching this test is about.
  f.detach_imu_chip(devices::Bmp085Model::kAddress);
  f.set_battery_v(13.8);  // 3.45 V per cell: warning
  f.run_s(3.0);
  EXPECT_EQ(f.state(), State::kArmed);
  EXPECT_NE(f.console.find("bat=13.8V low"), std::string::npos) << f.console;
  f.set_battery_v(12.4);  // 3.1 V per cell: a sag under a punch first
  f.run_s(2.0);
  f.set_battery_v(14.8);
  f.run_s(3.0);
  EXPECT_EQ(f.state(), State::kArmed) << "a short sag is no failsafe";
  f.set_battery_v(13.0);  // 3.25 V per cell, and it stays there
  f.run_s(13.0);
  EXPECT_EQ(f.state(), State::kFailsafeDescend) << f.console;
  EXPECT_NE(f.console.find("battery-critical"), std::string::npos) << f.console;
  f.set_battery_v(14.0);  // it recovers a little with less load: the descent goes on
  f.run_s(2.0);
  EXPECT_EQ(f.state(), State::kFailsafeDescend);
}

}  // namespace
