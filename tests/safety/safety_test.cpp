// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <string>

#include "hal/system.h"
#include "safety.h"

#include <stddef.h>
#include <string.h>

namespace {
using safety::State;
using safety::Supervisor;

constexpr uint16_t kDt = 10;  // ms, the 100 Hz loop
// Everything fine, switch in "run", no arm request.
constexpr uint32_t kGood = safety::kArmingConditions;

uint16_t run(Supervisor& s, uint32_t conditions, int iterations, float collective = 0.5f) {
  for (int i = 0; i < iterations; ++i) s.update(conditions, collective, kDt);
  return 0;
}

void arm(Supervisor& s) {
  s.update(kGood | safety::kArmRequest, 0.0f, kDt);
  ASSERT_EQ(s.state(), State::kArmed);
}

TEST(SafetyTable, PureLookupFindsTheFirstMatchingRow) {
  uint8_t n = 0;
  const safety::Transition* table = safety::transitions(&n);
  ASSERT_GT(n, 0);
  // Kill beats everything, in every armed state.
  for (State st : {State::kArmed, State::kFailsafeHold, State::kFailsafeDescend}) {
    const safety::Transition* t =
        safety::find_transition(table, n, st, safety::kRcLinkOk | safety::kKillSwitchOn | safety::kRcRecovered);
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(t->to, State::kDisarmed);
  }
  // With the stick link down the kill switch (from channel 6's own valid pulses) still decides.
  const safety::Transition* t = safety::find_transition(table, n, State::kArmed, safety::kKillSwitchOn);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->to, State::kDisarmed);
  // Without it, the link loss in the air is the first stage of the failsafe.
  t = safety::find_transition(table, n, State::kArmed, safety::kKillChannelOk | safety::kImuHealthy);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->to, State::kFailsafeHold);
  // Nothing applies to a disarmed craft without an arm request.
  EXPECT_EQ(safety::find_transition(table, n, State::kDisarmed, kGood), nullptr);
}

TEST(SafetyTable, FindTransitionOnACustomTable) {
  const safety::Transition table[] = {
      {1u << (uint8_t)State::kDisarmed, State::kArmed, safety::Reason::kArmed, 0x3, 0x4},
  };
  EXPECT_EQ(safety::find_transition(table, 1, State::kDisarmed, 0x3)->to, State::kArmed);
  EXPECT_EQ(safety::find_transition(table, 1, State::kDisarmed, 0x1), nullptr);  // all_of
  EXPECT_EQ(safety::find_transition(table, 1, State::kDisarmed, 0x7), nullptr);  // none_of
  EXPECT_EQ(safety::find_transition(table, 1, State::kArmed, 0x3), nullptr);     // from
}

TEST(Supervisor, ArmsOnRequestWhenEverythingIsReady) {
  Supervisor s;
  run(s, kGood, 10);
  EXPECT_EQ(s.state(), State::kDisarmed);  // no request, no arming
  arm(s);
  EXPECT_TRUE(s.armed());
  EXPECT_EQ(s.last_refusal(), 0);
}

TEST(Supervisor, RefusalReasonsAreANamedBitmask) {
  Supervisor s;
  uint32_t c = (uint32_t)((kGood & ~safety::kThrottleLow & ~safety::kGyroCalibrated) | safety::kArmRequest);
  s.update(c, 0.6f, kDt);
  EXPECT_EQ(s.state(), State::kDisarmed);
  EXPECT_EQ(s.last_refusal(), safety::kThrottleLow | safety::kGyroCalibrated);
  EXPECT_EQ(s.refusals(), 1);
  EXPECT_STREQ(safety::refusal_name(safety::kThrottleLow), "throttle-not-low");
  EXPECT_STREQ(safety::refusal_name(safety::kRcLinkOk), "rc-link-lost");
  EXPECT_EQ(safety::arming_blockers(kGood), 0);
}

TEST(Supervisor, KillSwitchStopsTheMotorsAtOnce) {
  Supervisor s;
  arm(s);
  run(s, kGood, 100);
  s.update(kGood | safety::kKillSwitchOn, 0.6f, kDt);
  EXPECT_EQ(s.state(), State::kDisarmed);
  quad::Setpoints sp = s.apply({0.1f, 0.1f, 0.1f, 0.6f});
  EXPECT_EQ(sp.collective, 0.0f);
}

TEST(Supervisor, LinkLossOnTheGroundDisarms) {
  Supervisor s;
  arm(s);
  s.update(kGood & ~safety::kRcLinkOk, 0.0f, kDt);  // throttle still low
  EXPECT_EQ(s.state(), State::kDisarmed);
}

TEST(Supervisor, LinkLossInFlightHoldsLevelThenDescendsThenDisarms) {
  Supervisor s;
  arm(s);
  const uint32_t flying = (uint32_t)(kGood & ~safety::kThrottleLow);
  run(s, flying, 200, 0.55f);
  const uint32_t lost = (uint32_t)(flying & ~safety::kRcLinkOk);
  s.update(lost, 0.0f, kDt);
  ASSERT_EQ(s.state(), State::kFailsafeHold);
  EXPECT_EQ(s.failsafes(), 1);
  quad::Setpoints pilot = {0.5f, -0.3f, 1.0f, 0.0f};
  pilot.roll_mode = pilot.pitch_mode = quad::AxisMode::kRate;  // an acro pilot
  pilot.roll_rate_rad_s = 2.0f;
  quad::Setpoints sp = s.apply(pilot);
  EXPECT_EQ(sp.roll_mode, quad::AxisMode::kAngle);  // the failsafe flies level, not "no rate"
  EXPECT_EQ(sp.pitch_mode, quad::AxisMode::kAngle);
  EXPECT_EQ(sp.yaw_mode, quad::AxisMode::kRate);
  EXPECT_EQ(sp.roll_rad, 0.0f);
  EXPECT_EQ(sp.pitch_rad, 0.0f);
  EXPECT_EQ(sp.yaw_rate_rad_s, 0.0f);
  EXPECT_FLOAT_EQ(sp.collective, 0.55f);  // the last collective the pilot gave
  run(s, lost, 99);
  EXPECT_EQ(s.state(), State::kFailsafeHold);  // 1 s of hold
  run(s, lost, 1);
  ASSERT_EQ(s.state(), State::kFailsafeDescend);
  EXPECT_FLOAT_EQ(s.apply({0, 0, 0, 0.9f}).collective, 0.35f);
  run(s, lost, 1999);
  EXPECT_EQ(s.state(), State::kFailsafeDescend);
  run(s, lost, 1);
  EXPECT_EQ(s.state(), State::kDisarmed);
  // No automatic re-arm when the link comes back: the switch must be cycled.
  run(s, kGood, 200);
  EXPECT_EQ(s.state(), State::kDisarmed);
}

TEST(Supervisor, LinkBackForHalfASecondReturnsControl) {
  Supervisor s;
  arm(s);
  const uint32_t flying = (uint32_t)(kGood & ~safety::kThrottleLow);
  run(s, flying, 10, 0.5f);
  s.update(flying & ~safety::kRcLinkOk, 0.0f, kDt);
  ASSERT_EQ(s.state(), State::kFailsafeHold);
  run(s, flying, 49);  // 490 ms of link: not yet
  EXPECT_EQ(s.state(), State::kFailsafeHold);
  run(s, flying, 1);
  EXPECT_EQ(s.state(), State::kArmed);
}

TEST(Supervisor, AFlickeringLinkDoesNotRecover) {
  Supervisor s;
  arm(s);
  const uint32_t flying = (uint32_t)(kGood & ~safety::kThrottleLow);
  run(s, flying, 10, 0.5f);
  for (int i = 0; i < 30; ++i) {
    run(s, flying, 20);                      // 200 ms up
    run(s, flying & ~safety::kRcLinkOk, 1);  // then a drop
  }
  EXPECT_TRUE(s.in_failsafe());
}

TEST(Supervisor, FailsafeNeverClimbs) {
  Supervisor s;
  arm(s);
  const uint32_t flying = (uint32_t)(kGood & ~safety::kThrottleLow);
  run(s, flying, 10, 0.2f);  // flying low collective, below the descent value
  run(s, flying & ~safety::kRcLinkOk, 101);
  ASSERT_EQ(s.state(), State::kFailsafeDescend);
  EXPECT_FLOAT_EQ(s.apply({0, 0, 0, 0}).collective, 0.2f);
}

TEST(Supervisor, CallersCannotForgeTimerFlags) {
  Supervisor s;
  arm(s);
  const uint32_t flying = (uint32_t)(kGood & ~safety::kThrottleLow);
  run(s, flying, 10, 0.5f);
  s.update(flying & ~safety::kRcLinkOk, 0.0f, kDt);
  s.update((flying & ~safety::kRcLinkOk) | safety::kHoldExpired | safety::kRcRecovered, 0.0f, kDt);
  EXPECT_EQ(s.state(), State::kFailsafeHold);
}

TEST(Supervisor, DisarmedOutputsZeroCollective) {
  Supervisor s;
  EXPECT_EQ(s.apply({0.1f, 0.1f, 0.1f, 0.8f}).collective, 0.0f);
}

// ---- issue 10: kill without the link, channel 6 lost, sensors, battery, tumble, landing -----
constexpr uint32_t kFlying = kGood & ~safety::kThrottleLow;

Supervisor flying_supervisor(float collective = 0.55f) {
  Supervisor s;
  s.update(kGood | safety::kArmRequest, 0.0f, kDt);
  run(s, kFlying, 100, collective);
  return s;
}

TEST(Supervisor, WithAValidHeightTheFailsafeHoldsThenDescendsAtTheRateUntilTouchdown) {
  Supervisor s = flying_supervisor();
  const uint32_t lost = (uint32_t)((kFlying | safety::kHeightValid) & ~safety::kRcLinkOk);
  s.update(lost, 0.0f, kDt);
  ASSERT_EQ(s.state(), State::kFailsafeHold);
  quad::Setpoints sp = s.apply({0.2f, 0, 0, 0.9f}, true, 0.6f);
  EXPECT_EQ(sp.vertical_mode, quad::VerticalMode::kClimbRate);  // stage 1: hold the height
  EXPECT_EQ(sp.climb_rate_m_s, 0.0f);
  EXPECT_FLOAT_EQ(sp.collective, 0.6f);
  EXPECT_EQ(sp.roll_rad, 0.0f);
  run(s, lost, 100);
  ASSERT_EQ(s.state(), State::kFailsafeDescend);
  sp = s.apply({0, 0, 0, 0.9f}, true, 0.6f);
  EXPECT_EQ(sp.vertical_mode, quad::VerticalMode::kClimbRate);
  EXPECT_FLOAT_EQ(sp.climb_rate_m_s, -0.5f);  // LAND_SPEED
  EXPECT_FLOAT_EQ(sp.collective, 0.57f);      // the learnt hover less the margin
  // No estimate: the fixed descent collective, as before.
  sp = s.apply({0, 0, 0, 0.9f}, false, 0.6f);
  EXPECT_EQ(sp.vertical_mode, quad::VerticalMode::kCollective);
  EXPECT_FLOAT_EQ(sp.collective, 0.35f);
  // 20 s of descent is not the end while the estimate is valid (10 m at 0.5 m/s takes 20 s)...
  run(s, lost, 3000);
  EXPECT_EQ(s.state(), State::kFailsafeDescend);
  // ...touchdown is, with the reason "landed".
  s.update(lost | safety::kTouchdown, 0.0f, kDt);
  EXPECT_EQ(s.state(), State::kDisarmed);
  EXPECT_EQ(s.last_reason(), safety::Reason::kLanded);
}

TEST(Supervisor, TheControlledDescentHasItsOwnLimitAndTheFallbackCountsOnlyItsOwnTime) {
  Supervisor s = flying_supervisor();
  const uint32_t lost = (uint32_t)((kFlying | safety::kHeightValid) & ~safety::kRcLinkOk);
  run(s, lost, 101);
  ASSERT_EQ(s.state(), State::kFailsafeDescend);
  // A touchdown without a valid estimate means nothing.
  run(s, (lost & ~safety::kHeightValid) | safety::kTouchdown, 10);
  EXPECT_EQ(s.state(), State::kFailsafeDescend);
  // 30 s on the estimate, then 19.8 s on the fallback: still descending; 20 s of fallback: over.
  run(s, lost, 3000);
  run(s, lost & ~safety::kHeightValid, 1980);
  EXPECT_EQ(s.state(), State::kFailsafeDescend);
  run(s, lost & ~safety::kHeightValid, 10);
  EXPECT_EQ(s.state(), State::kDisarmed);
  EXPECT_EQ(s.last_reason(), safety::Reason::kDescendExpired);
  // On the estimate alone the limit is 60 s.
  Supervisor t = flying_supervisor();
  run(t, lost, 101);
  run(t, lost, 5999);
  EXPECT_EQ(t.state(), State::kFailsafeDescend);
  run(t, lost, 1);
  EXPECT_EQ(t.state(), State::kDisarmed);
  EXPECT_EQ(t.last_reason(), safety::Reason::kDescendExpired);
}

TEST(Conditions, HeightValidityAndTouchdownAreObserved) {
  const safety::Limits l = safety::make_limits(0.05f, 0.4f, 1.0f, 4000);
  safety::Observations o = {true, true, false, false, 0.5f, true, 0, 0, 0xFF, true, 5000, true, true, true, false};
  EXPECT_EQ(safety::conditions(o, l) & (safety::kHeightValid | safety::kTouchdown), 0u);
  o.height_valid = true;
  o.touchdown = true;
  EXPECT_EQ(safety::conditions(o, l) & (safety::kHeightValid | safety::kTouchdown),
            safety::kHeightValid | safety::kTouchdown);
}

TEST(Supervisor, KillActsWithTheStickLinkDownInEveryArmedState) {
  for (int stage = 0; stage < 3; ++stage) {
    Supervisor s = flying_supervisor();
    const uint32_t lost = kFlying & ~safety::kRcLinkOk;
    if (stage >= 1) run(s, lost, 1);
    if (stage >= 2) run(s, lost, 100);
    ASSERT_TRUE(s.armed()) << stage;
    s.update(lost | safety::kKillSwitchOn, 0.6f, kDt);
    EXPECT_EQ(s.state(), State::kDisarmed) << stage;
    EXPECT_EQ(s.last_reason(), safety::Reason::kKillSwitch);
  }
}

TEST(Supervisor, LosingTheKillChannelInFlightIsAFailsafeThatNeedsItBackToRecover) {
  Supervisor s = flying_supervisor();
  const uint32_t no_ch6 = kFlying & ~safety::kKillChannelOk;
  s.update(no_ch6, 0.55f, kDt);
  ASSERT_EQ(s.state(), State::kFailsafeHold);
  EXPECT_EQ(s.failsafe_reason(), safety::Reason::kKillChannelLost);
  run(s, no_ch6, 100);  // the sticks are fine but channel 6 stays away: descend
  EXPECT_EQ(s.state(), State::kFailsafeDescend);
  EXPECT_EQ(s.failsafe_reason(), safety::Reason::kKillChannelLost);
  run(s, kFlying, 50);  // channel 6 back for 0.5 s
  EXPECT_EQ(s.state(), State::kArmed);
}

TEST(Supervisor, LosingTheKillChannelOnTheGroundDisarms) {
  Supervisor s;
  arm(s);
  s.update(kGood & ~safety::kKillChannelOk, 0.0f, kDt);
  EXPECT_EQ(s.state(), State::kDisarmed);
  EXPECT_EQ(s.last_reason(), safety::Reason::kKillChannelLost);
}

TEST(Supervisor, ImuLossInFlightDescendsAtOnceAndLatches) {
  Supervisor s = flying_supervisor(0.6f);
  const uint32_t no_imu = kFlying & ~safety::kImuHealthy;
  s.update(no_imu, 0.6f, kDt);
  ASSERT_EQ(s.state(), State::kFailsafeDescend);
  EXPECT_EQ(s.failsafe_reason(), safety::Reason::kImuLost);
  EXPECT_FLOAT_EQ(s.apply({0.3f, 0.3f, 1.0f, 0.9f}).collective, 0.35f);
  EXPECT_EQ(s.apply({0.3f, 0.3f, 1.0f, 0.9f}).roll_rad, 0.0f);
  run(s, kFlying, 200);  // the chip answers again: not trusted back in this flight
  EXPECT_EQ(s.state(), State::kFailsafeDescend);
  run(s, kFlying, 1800);
  EXPECT_EQ(s.state(), State::kDisarmed);
  EXPECT_EQ(s.last_reason(), safety::Reason::kDescendExpired);
}

TEST(Supervisor, ALatchingCauseDuringTheHoldTakesOver) {
  Supervisor s = flying_supervisor();
  const uint32_t lost = kFlying & ~safety::kRcLinkOk;
  s.update(lost, 0.0f, kDt);
  ASSERT_EQ(s.failsafe_reason(), safety::Reason::kRcLinkLost);
  s.update(lost | safety::kBatteryCritical, 0.0f, kDt);
  EXPECT_EQ(s.state(), State::kFailsafeDescend);
  EXPECT_EQ(s.failsafe_reason(), safety::Reason::kBatteryCritical);
  EXPECT_EQ(s.failsafes(), 1);                      // one failsafe, not two
  run(s, kFlying | safety::kBatteryCritical, 100);  // the link back does not end it
  EXPECT_EQ(s.state(), State::kFailsafeDescend);
}

TEST(Supervisor, BatteryCriticalInFlightDescendsAndOnTheGroundDisarms) {
  Supervisor s = flying_supervisor();
  s.update(kFlying | safety::kBatteryCritical, 0.55f, kDt);
  EXPECT_EQ(s.state(), State::kFailsafeDescend);
  Supervisor g;
  arm(g);
  g.update(kGood | safety::kBatteryCritical, 0.0f, kDt);
  EXPECT_EQ(g.state(), State::kDisarmed);
}

TEST(Supervisor, ArmingNeedsTheKillChannelAndAPackAboveTheWarning) {
  Supervisor s;
  s.update((kGood & ~safety::kBatteryOk & ~safety::kKillChannelOk) | safety::kArmRequest, 0.0f, kDt);
  EXPECT_EQ(s.state(), State::kDisarmed);
  EXPECT_EQ(s.last_refusal(), safety::kBatteryOk | safety::kKillChannelOk);
  EXPECT_STREQ(safety::refusal_name(safety::kBatteryOk), "battery-low");
  EXPECT_STREQ(safety::refusal_name(safety::kKillChannelOk), "kill-channel-lost");
}

TEST(Supervisor, ASustainedTumbleDisarmsAShortOneDoesNot) {
  Supervisor s = flying_supervisor();
  run(s, kFlying | safety::kTumbleTilt, 99);
  run(s, kFlying, 1);  // back upright before 1 s
  run(s, kFlying | safety::kTumbleTilt, 99);
  EXPECT_EQ(s.state(), State::kArmed);
  run(s, kFlying | safety::kTumbleTilt, 1);
  EXPECT_EQ(s.state(), State::kDisarmed);
  EXPECT_EQ(s.last_reason(), safety::Reason::kTumble);
}

TEST(Supervisor, ATumbleDisarmsInAFailsafeToo) {
  Supervisor s = flying_supervisor();
  run(s, (kFlying & ~safety::kRcLinkOk) | safety::kTumbleTilt, 100);
  EXPECT_EQ(s.state(), State::kDisarmed);
}

TEST(Supervisor, FiveSecondsAtLowThrottleWhileArmedDisarms) {
  Supervisor s = flying_supervisor();
  run(s, kGood, 499, 0.0f);
  EXPECT_EQ(s.state(), State::kArmed);
  run(s, kFlying, 1);  // a touch of throttle starts it over
  run(s, kGood, 499, 0.0f);
  EXPECT_EQ(s.state(), State::kArmed);
  run(s, kGood, 1, 0.0f);
  EXPECT_EQ(s.state(), State::kDisarmed);
  EXPECT_EQ(s.last_reason(), safety::Reason::kLanded);
}

TEST(Supervisor, TiltBeyondUsesTheBodyZComponent) {
  const float deg = 3.14159265f / 180.0f;
  EXPECT_FALSE(safety::tilt_beyond(45 * deg, 0, 60 * deg));
  EXPECT_TRUE(safety::tilt_beyond(65 * deg, 0, 60 * deg));
  EXPECT_TRUE(safety::tilt_beyond(46 * deg, 46 * deg, 60 * deg));  // past 60 deg combined
  EXPECT_TRUE(safety::tilt_beyond(180 * deg, 0, 60 * deg));        // upside down
}

TEST(Supervisor, ARestoreHoldsLevelUntilTheLinkIsHeardThenThePilotFlies) {
  Supervisor s;
  s.restore_armed(0.6f);
  EXPECT_EQ(s.state(), State::kArmed);
  EXPECT_EQ(s.last_reason(), safety::Reason::kWatchdogRestore);
  const uint32_t nothing_yet =
      kGood & ~(safety::kRcLinkOk | safety::kKillChannelOk | safety::kGyroCalibrated | safety::kBootSettled);
  run(s, nothing_yet, 5, 0.0f);  // 50 ms: the receiver not heard yet
  EXPECT_EQ(s.state(), State::kArmed);
  quad::Setpoints sp = s.apply({0.3f, 0.2f, 0.1f, 0.0f});
  EXPECT_FLOAT_EQ(sp.collective, 0.6f);
  EXPECT_EQ(sp.roll_rad, 0.0f);
  run(s, kFlying, 1, 0.62f);  // heard: the pilot has it
  EXPECT_EQ(s.state(), State::kArmed);
  EXPECT_FLOAT_EQ(s.apply({0.3f, 0.2f, 0.1f, 0.62f}).roll_rad, 0.3f);
}

TEST(Supervisor, ARestoreWithoutTheLinkFallsIntoTheLinkFailsafeAtTheSavedCollective) {
  Supervisor s;
  s.restore_armed(0.6f);
  run(s, kFlying & ~safety::kRcLinkOk, 26, 0.0f);
  EXPECT_EQ(s.state(), State::kFailsafeHold);
  EXPECT_FLOAT_EQ(s.apply({0, 0, 0, 0}).collective, 0.6f);
}

TEST(Arbiter, WhoFlies) {
  using safety::Source;
  EXPECT_EQ(safety::setpoint_source(State::kDisarmed, true, true), Source::kNone);
  EXPECT_EQ(safety::setpoint_source(State::kFailsafeHold, true, true), Source::kFailsafe);
  EXPECT_EQ(safety::setpoint_source(State::kArmed, true, true), Source::kNavigator);
  EXPECT_EQ(safety::setpoint_source(State::kArmed, true, false), Source::kScript);
  EXPECT_EQ(safety::setpoint_source(State::kArmed, false, false), Source::kPilot);
}

TEST(Arbiter, AMissionNeedsCompassAndBarometerAChirpDoesNot) {
  const uint8_t all = quad::kSensorAccel | quad::kSensorGyro | quad::kSensorMag | quad::kSensorBaro;
  EXPECT_TRUE(safety::script_allowed(State::kArmed, true, all));
  EXPECT_FALSE(safety::script_allowed(State::kArmed, true, all & ~quad::kSensorMag));
  EXPECT_FALSE(safety::script_allowed(State::kArmed, true, all & ~quad::kSensorBaro));
  EXPECT_TRUE(safety::script_allowed(State::kArmed, false, all & ~quad::kSensorMag));
  EXPECT_FALSE(safety::script_allowed(State::kFailsafeHold, false, all));
  EXPECT_FALSE(safety::script_allowed(State::kDisarmed, false, all));
  EXPECT_EQ(safety::sensors_lost(0x0F, 0x0B), quad::kSensorMag);
}

TEST(ResetRecord, SealedIsIntactAndAnyFlippedBitIsNot) {
  safety::ResetRecord r = {};
  r.state = (uint8_t)State::kArmed;
  r.flying = 1;
  r.collective = 0.55f;
  r.gyro_bias_rad_s = {0.01f, -0.02f, 0.003f};
  safety::seal(r);
  EXPECT_TRUE(safety::intact(r));
  uint8_t* bytes = (uint8_t*)&r;
  for (size_t i = 0; i < offsetof(safety::ResetRecord, crc) + 2; ++i) {
    for (uint8_t b = 0; b < 8; ++b) {
      bytes[i] ^= (uint8_t)(1u << b);
      EXPECT_FALSE(safety::intact(r)) << i << ":" << (int)b;
      bytes[i] ^= (uint8_t)(1u << b);
    }
  }
}

TEST(ResetRecord, ClassifiesTheCauseEvenWhenTheBootloaderClearedMcusr) {
  using safety::ResetKind;
  EXPECT_EQ(safety::classify_reset(0, false), ResetKind::kPowerOn);
  EXPECT_EQ(safety::classify_reset(0, true), ResetKind::kWarm);
  EXPECT_EQ(safety::classify_reset(hal::system::kResetWatchdog, true), ResetKind::kWatchdog);
  EXPECT_EQ(safety::classify_reset(hal::system::kResetBrownOut, true), ResetKind::kBrownOut);
  EXPECT_EQ(safety::classify_reset(hal::system::kResetExternal, true), ResetKind::kExternal);
  EXPECT_EQ(safety::classify_reset(hal::system::kResetPowerOn, true), ResetKind::kPowerOn);
  EXPECT_STREQ(safety::reset_kind_name(ResetKind::kWarm), "brown-out/external");
}

TEST(ResetRecord, ResumesArmedOnlyAfterAWatchdogResetInFlight) {
  using safety::ResetKind;
  safety::ResetRecord r = {};
  r.state = (uint8_t)State::kArmed;
  r.flying = 1;
  safety::seal(r);
  EXPECT_TRUE(safety::resume_armed(ResetKind::kWatchdog, r));
  EXPECT_FALSE(safety::resume_armed(ResetKind::kWarm, r));
  EXPECT_FALSE(safety::resume_armed(ResetKind::kPowerOn, r));
  r.flying = 0;  // armed but idling on the ground
  safety::seal(r);
  EXPECT_FALSE(safety::resume_armed(ResetKind::kWatchdog, r));
  r.flying = 1;
  r.state = (uint8_t)State::kDisarmed;
  safety::seal(r);
  EXPECT_FALSE(safety::resume_armed(ResetKind::kWatchdog, r));
  r.state = (uint8_t)State::kArmed;
  safety::seal(r);
  r.collective = 0.9f;  // torn: written after the seal
  EXPECT_FALSE(safety::resume_armed(ResetKind::kWatchdog, r));
}

TEST(Conditions, FromMeasuredValues) {
  const float deg = 3.14159265f / 180.0f;
  const safety::Limits limits = safety::make_limits(0.05f, 25 * deg, 60 * deg, 4000);
  safety::Observations o = {true, true, false, true, 0.0f, true,  0,    0,    0x0F,
                            true, 5000, true,  true, true, false, true, true, false};
  EXPECT_EQ(safety::conditions(o, limits), kGood | safety::kArmRequest);
  o.collective = 0.06f;
  o.roll_rad = 30 * deg;
  o.imu_healthy = 0x0D;  // no gyro
  o.since_boot_ms = 3999;
  o.battery_ok = false;
  o.battery_critical = true;
  o.kill = true;
  o.kill_channel_ok = false;
  uint32_t c = safety::conditions(o, limits);
  EXPECT_EQ(safety::arming_blockers(c), safety::kThrottleLow | safety::kAttitudeLevel | safety::kImuHealthy |
                                            safety::kBootSettled | safety::kBatteryOk | safety::kKillChannelOk);
  EXPECT_TRUE(c & safety::kKillSwitchOn);
  EXPECT_TRUE(c & safety::kBatteryCritical);
  EXPECT_FALSE(c & safety::kTumbleTilt);
  o.roll_rad = 70 * deg;
  EXPECT_TRUE(safety::conditions(o, limits) & safety::kTumbleTilt);
  o.attitude_valid = false;  // no estimate: neither level nor tumbling
  c = safety::conditions(o, limits);
  EXPECT_FALSE(c & (safety::kTumbleTilt | safety::kAttitudeLevel));
  o.imu_healthy = 0x03;  // compass and baro are not flight-critical
  EXPECT_TRUE(safety::conditions(o, limits) & safety::kImuHealthy);
}

TEST(Conditions, NotCalibratedAndCalibratingRefuseArming) {
  const float deg = 3.14159265f / 180.0f;
  const safety::Limits limits = safety::make_limits(0.05f, 25 * deg, 60 * deg, 4000);
  safety::Observations o = {true, true, false, true, 0.0f, true,  0,     0,     0x0F,
                            true, 5000, true,  true, true, false, false, false, true};
  const uint32_t c = safety::conditions(o, limits);
  EXPECT_EQ(safety::arming_blockers(c), safety::kAccelCalibrated | safety::kEscCalibrated | safety::kNotCalibrating);
  EXPECT_STREQ(safety::refusal_name(safety::kAccelCalibrated), "accel-not-calibrated");
  EXPECT_STREQ(safety::refusal_name(safety::kEscCalibrated), "esc-not-calibrated");
  EXPECT_STREQ(safety::refusal_name(safety::kNotCalibrating), "calibrating");
  // The arming row of the table: refused with any of them missing.
  safety::Supervisor s;
  s.update(c | safety::kArmRequest, 0.0f, 10);
  EXPECT_EQ(s.state(), State::kDisarmed);
  EXPECT_EQ(s.last_refusal(), safety::kAccelCalibrated | safety::kEscCalibrated | safety::kNotCalibrating);
  s.update(kGood | safety::kArmRequest, 0.0f, 10);
  EXPECT_EQ(s.state(), State::kArmed);
}

TEST(ResetRecord, RefreshedEveryIterationAndRecalledAfterAWatchdogReset) {
  safety::ResetRecord r = {};
  const quad::Vec3f bias = {0.01f, 0.02f, -0.03f};
  safety::refresh(r, State::kArmed, safety::Reason::kNone, 0.6f, 0.05f, bias);
  safety::refresh(r, State::kArmed, safety::Reason::kNone, 0.6f, 0.05f, bias);
  EXPECT_EQ(r.sequence, 2);
  EXPECT_TRUE(r.flying);
  EXPECT_TRUE(safety::intact(r));
  safety::Recall a = safety::recall(r, hal::system::kResetWatchdog);
  EXPECT_EQ(a.kind, safety::ResetKind::kWatchdog);
  EXPECT_TRUE(a.resume);
  EXPECT_EQ(a.watchdog_recoveries, 1);
  EXPECT_FLOAT_EQ(a.collective, 0.6f);
  EXPECT_FLOAT_EQ(a.gyro_bias_rad_s.z, -0.03f);
  r.watchdog_recoveries = a.watchdog_recoveries;
  safety::refresh(r, State::kArmed, safety::Reason::kNone, 0.02f, 0.05f, bias);  // idling on the ground
  EXPECT_FALSE(r.flying);
  safety::Recall b = safety::recall(r, hal::system::kResetWatchdog);
  EXPECT_FALSE(b.resume);
  EXPECT_EQ(b.watchdog_recoveries, 1);         // kept, not counted
  EXPECT_FLOAT_EQ(b.gyro_bias_rad_s.x, 0.0f);  // not resuming: calibrate
  safety::ResetRecord garbage;
  memset(&garbage, 0xA5, sizeof garbage);
  safety::Recall c = safety::recall(garbage, 0);
  EXPECT_EQ(c.kind, safety::ResetKind::kPowerOn);
  EXPECT_FALSE(c.resume);
  EXPECT_EQ(c.watchdog_recoveries, 0);
}

TEST(ResetRecord, ALatchedFailsafeGoesOnAfterARestore) {
  safety::ResetRecord r = {};
  safety::refresh(r, State::kFailsafeDescend, safety::Reason::kBatteryCritical, 0.5f, 0.05f, {0, 0, 0});
  const safety::Recall a = safety::recall(r, hal::system::kResetWatchdog);
  ASSERT_TRUE(a.resume);
  EXPECT_EQ(a.failsafe_reason, safety::Reason::kBatteryCritical);
  Supervisor s;
  s.restore_armed(a.collective, a.failsafe_reason);
  EXPECT_EQ(s.state(), State::kFailsafeDescend);
  EXPECT_EQ(s.failsafe_reason(), safety::Reason::kBatteryCritical);
  run(s, kFlying, 100, 0.6f);  // the link is fine, the pack is still flat
  EXPECT_EQ(s.state(), State::kFailsafeDescend);
  Supervisor t;  // a link failsafe in progress is not latched: the usual rules decide again
  t.restore_armed(0.5f, safety::Reason::kRcLinkLost);
  EXPECT_EQ(t.state(), State::kArmed);
}

}  // namespace
