// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include "receiver.h"

namespace {

// Builds capture snapshots the way hal::pulse_capture would, on a test-owned clock.
class Rx {
 public:
  uint32_t now = 1000;  // ticks (0.5 us)
  hal::pulse_capture::Snapshot snap = {};
  receiver::Receiver rx;

  void pulse(int ch, uint16_t us) {
    snap.width_ticks[ch] = (uint16_t)(us * 2);
    snap.fall_ticks[ch] = now;
    ++snap.pulse_count[ch];
  }
  void frame(uint16_t t, uint16_t r, uint16_t p, uint16_t y, uint16_t s = 1000, uint16_t k = 1000) {
    const uint16_t v[6] = {t, r, p, y, s, k};
    for (int ch = 0; ch < 6; ++ch) pulse(ch, v[ch]);
  }
  void advance_ms(uint32_t ms) { now += ms * 2000; }
  void update() { rx.update(snap, now); }
};

TEST(Receiver, NeverSeenUntilTheSticksArrive) {
  Rx r;
  r.update();
  EXPECT_EQ(r.rx.link(), receiver::Link::kNeverSeen);
  EXPECT_EQ(r.rx.valid_mask(), 0);
  EXPECT_EQ(r.rx.pulses().pulse_us[receiver::kThrottle], 1000);  // safe defaults
}

TEST(Receiver, GoodFramesGiveMicrosecondsAndFreshBits) {
  Rx r;
  r.frame(1100, 1500, 1499, 1901, 1000, 2000);
  r.update();
  EXPECT_TRUE(r.rx.link_ok());
  EXPECT_EQ(r.rx.pulses().pulse_us[0], 1100);
  EXPECT_EQ(r.rx.pulses().pulse_us[3], 1901);
  EXPECT_EQ(r.rx.pulses().pulse_us[5], 2000);
  EXPECT_EQ(r.rx.pulses().fresh, 0x3F);
  EXPECT_EQ(r.rx.valid_mask(), 0x3F);
  r.advance_ms(10);
  r.update();
  EXPECT_EQ(r.rx.pulses().fresh, 0);  // nothing new
  EXPECT_EQ(r.rx.valid_mask(), 0x3F);
}

TEST(Receiver, OutOfRangePulsesAreRejectedAndTheLastGoodValueHeld) {
  Rx r;
  r.frame(1200, 1500, 1500, 1500);
  r.update();
  r.advance_ms(22);
  r.frame(1200, 2500, 1500, 1500);  // roll glitches to 2500 us
  r.pulse(2, 850);                  // and pitch to 850 us
  r.update();
  EXPECT_EQ(r.rx.pulses().pulse_us[1], 1500);
  EXPECT_EQ(r.rx.pulses().pulse_us[2], 1500);
  EXPECT_EQ(r.rx.rejected_pulses(), 2);
  EXPECT_TRUE(r.rx.link_ok());
}

TEST(Receiver, LinkLostAfter200msWithoutStickPulses) {
  Rx r;
  r.frame(1500, 1500, 1500, 1500);
  r.update();
  r.advance_ms(200);
  r.update();
  EXPECT_TRUE(r.rx.link_ok());
  r.advance_ms(1);
  r.update();
  EXPECT_EQ(r.rx.link(), receiver::Link::kLost);
  EXPECT_EQ(r.rx.link_losses(), 1);
  r.frame(1500, 1500, 1500, 1500);
  r.update();
  EXPECT_TRUE(r.rx.link_ok());
}

TEST(Receiver, OneDeadStickChannelLosesTheLink) {
  Rx r;
  for (int i = 0; i < 20; ++i) {
    r.pulse(0, 1100);
    r.pulse(1, 1500);
    r.pulse(2, 1500);
    if (i == 0) r.pulse(3, 1500);  // yaw wire comes loose after the first frame
    r.update();
    r.advance_ms(22);
  }
  EXPECT_EQ(r.rx.link(), receiver::Link::kLost);
  EXPECT_EQ(r.rx.valid_mask() & 0x08, 0);
}

TEST(Receiver, HeldChannelsTakeFailsafeValuesAfter300ms) {
  Rx r;
  r.frame(1700, 1800, 1200, 1600, 1900, 2000);
  r.update();
  r.advance_ms(300);
  r.update();
  EXPECT_EQ(r.rx.pulses().pulse_us[0], 1700);  // still within the hold
  r.advance_ms(1);
  r.update();
  EXPECT_EQ(r.rx.pulses().pulse_us[0], 1000);  // throttle to minimum
  EXPECT_EQ(r.rx.pulses().pulse_us[1], 1500);  // sticks centred
  EXPECT_EQ(r.rx.pulses().pulse_us[4], 1900);  // switches keep their position
  EXPECT_EQ(r.rx.pulses().pulse_us[5], 2000);
  EXPECT_EQ(r.rx.valid_mask(), 0);
}

TEST(Receiver, SilenceLongerThanTheClockWrapStaysInvalid) {
  Rx r;
  r.frame(1500, 1500, 1500, 1500);
  r.update();
  r.advance_ms(500);
  r.update();
  ASSERT_EQ(r.rx.valid_mask(), 0);
  r.now += 0xFFFFFFFFu - 2000000u;  // nearly a full wrap later, same age modulo 2^32
  r.update();
  EXPECT_EQ(r.rx.valid_mask(), 0);
  EXPECT_FALSE(r.rx.link_ok());
}

TEST(Receiver, PulsesOlderThanTheHoldAtStartAreIgnored) {
  Rx r;
  r.frame(1500, 1500, 1500, 1500);  // captured long before the receiver first looks
  r.advance_ms(400);
  r.update();
  EXPECT_EQ(r.rx.valid_mask(), 0);
  EXPECT_EQ(r.rx.link(), receiver::Link::kNeverSeen);
  r.frame(1500, 1500, 1500, 1500);
  r.update();
  EXPECT_TRUE(r.rx.link_ok());
}

using receiver::Switch;
using Event = receiver::Switch::Event;

// The switch on its own with a one-frame debounce: position and events from fresh pulses.
TEST(Switch, NeedsTheSwitchCycledAndHasHysteresis) {
  Switch t(1400, 1600, 1);
  EXPECT_EQ(t.update(1900, true), Event::kNone);  // high when first seen: ignored
  EXPECT_TRUE(t.on());
  EXPECT_EQ(t.update(1100, true), Event::kOff);
  EXPECT_EQ(t.update(1500, true), Event::kNone);  // in the dead band
  EXPECT_TRUE(t.off());
  EXPECT_EQ(t.update(1700, true), Event::kOn);
  EXPECT_EQ(t.update(1550, true), Event::kNone);  // noise above the low threshold
  EXPECT_EQ(t.update(1700, true), Event::kNone);  // still the same press
  EXPECT_EQ(t.update(1200, true), Event::kOff);
}

TEST(Switch, LearnsOnlyFromFreshPulses) {
  Switch t(1400, 1600, 1);
  // A held or made-up value (the receiver's failsafe 1000 us) is not a position.
  EXPECT_EQ(t.update(1000, false), Event::kNone);
  EXPECT_EQ(t.position(), Switch::Position::kUnknown);
  EXPECT_EQ(t.update(1900, true), Event::kNone);  // so this is not a kill -> run change
  EXPECT_TRUE(t.on());
}

TEST(Switch, AChangeNeedsConsecutiveAgreeingFrames) {
  Switch t(1400, 1600, 2);
  t.update(1100, true);
  t.update(1100, true);
  ASSERT_TRUE(t.off());
  EXPECT_EQ(t.update(1900, true), Event::kNone);
  EXPECT_EQ(t.update(1900, false), Event::kNone);  // no new pulse: no new vote
  EXPECT_EQ(t.update(1900, true), Event::kOn);
  EXPECT_EQ(t.update(1200, true), Event::kNone);  // one corrupted frame...
  EXPECT_EQ(t.update(1900, true), Event::kNone);  // ...is forgotten by the next good one
  EXPECT_EQ(t.update(1200, true), Event::kNone);
  EXPECT_EQ(t.update(1500, true), Event::kNone);  // dead band breaks the run
  EXPECT_EQ(t.update(1200, true), Event::kNone);
  EXPECT_TRUE(t.on());
  EXPECT_EQ(t.update(1200, true), Event::kOff);  // two in a row
}

TEST(Switch, ForgetMakesThePositionUnknownAndWantsItSeenOffAgain) {
  Switch t(1400, 1600, 1);
  t.update(1100, true);
  t.update(1900, true);
  t.forget();
  EXPECT_EQ(t.position(), Switch::Position::kUnknown);
  EXPECT_EQ(t.update(1900, true), Event::kNone);  // back in "on": not a change
  EXPECT_EQ(t.update(1100, true), Event::kOff);
  EXPECT_EQ(t.update(1900, true), Event::kOn);
}

TEST(Switch, ASilentChannelTurnsItOff) {
  // A channel-5 wire that comes off: the script must stop, not keep sweeping.
  Switch t(1400, 1600, 1);
  t.update(1100, true, true);
  ASSERT_EQ(t.update(1900, true, true), Event::kOn);
  EXPECT_EQ(t.update(1900, false, false), Event::kOff);
  EXPECT_EQ(t.position(), Switch::Position::kUnknown);
  EXPECT_EQ(t.update(1900, false, false), Event::kNone);  // once
  EXPECT_EQ(t.update(1900, true, true), Event::kNone);    // back in "on": no new start
}

// Channel 6: kill from its own valid pulses, arming only from a kill -> run change with the link up.
struct Ch6 {
  receiver::KillSwitch k{Switch(1400, 1600, 2)};
  receiver::KillSwitchOutput frame(uint16_t us, bool link = true, bool alive = true) {
    k.update(us, true, alive, link);
    return k.update(us, true, alive, link);  // two frames: past the debounce
  }
};

TEST(KillSwitch, KillActsWithTheStickLinkDown) {
  Ch6 c;
  c.frame(1900);
  receiver::KillSwitchOutput o = c.frame(1100, false);
  EXPECT_TRUE(o.kill);
  EXPECT_TRUE(o.channel_ok);
}

TEST(KillSwitch, AKillNeedsTwoFramesAndOneBadFrameIsIgnored) {
  receiver::KillSwitch k{Switch(1400, 1600, 2)};
  k.update(1900, true, true, true);
  k.update(1900, true, true, true);
  EXPECT_FALSE(k.update(1200, true, true, true).kill);
  EXPECT_FALSE(k.update(1900, true, true, true).kill);
  EXPECT_FALSE(k.update(1200, true, true, true).kill);
  EXPECT_TRUE(k.update(1200, true, true, true).kill);
}

TEST(KillSwitch, ArmsOnlyOnAKillToRunChangeSeenWithTheLinkUp) {
  Ch6 c;
  EXPECT_FALSE(c.frame(1100, false).arm_request);  // kill seen, link down
  EXPECT_FALSE(c.frame(1900, true).arm_request);   // so this arms nothing
  EXPECT_FALSE(c.frame(1100, true).arm_request);   // kill seen with the link
  EXPECT_TRUE(c.frame(1900, true).arm_request);
  EXPECT_FALSE(c.frame(1900, true).arm_request);  // once
}

TEST(KillSwitch, ALostChannelIsNoKillAndForgetsTheKillItSaw) {
  Ch6 c;
  c.frame(1100);
  receiver::KillSwitchOutput o = c.frame(1100, true, false);
  EXPECT_FALSE(o.channel_ok);
  EXPECT_FALSE(o.kill);
  EXPECT_FALSE(c.frame(1900).arm_request);  // back, already in run: no arm
}

TEST(KillSwitch, ALinkDropBetweenKillAndRunArmsNothing) {
  Ch6 c;
  c.frame(1100);
  c.frame(1100, false);
  EXPECT_FALSE(c.frame(1900).arm_request);
}

TEST(Receiver, ThrottleBelowTheFailsafeValueIsLinkLossAfterThreeFrames) {
  Rx r;
  r.frame(1500, 1500, 1500, 1500);
  r.update();
  ASSERT_TRUE(r.rx.link_ok());
  for (int i = 0; i < 2; ++i) {
    r.advance_ms(22);
    r.frame(950, 1500, 1500, 1500);
    r.update();
    EXPECT_TRUE(r.rx.link_ok()) << i;
    EXPECT_EQ(r.rx.pulses().pulse_us[receiver::kThrottle], 1500) << "the made-up value is never a stick";
    EXPECT_FALSE(r.rx.pulses().fresh & 1);
  }
  r.advance_ms(22);
  r.frame(950, 1500, 1500, 1500);
  r.update();
  EXPECT_FALSE(r.rx.link_ok());
  EXPECT_TRUE(r.rx.throttle_failsafe());
  EXPECT_EQ(r.rx.rejected_pulses(), 0) << "a failsafe value is not a bad pulse";
  r.advance_ms(22);
  r.frame(1100, 1500, 1500, 1500);  // the transmitter is back
  r.update();
  EXPECT_TRUE(r.rx.link_ok());
  EXPECT_FALSE(r.rx.throttle_failsafe());
}

TEST(Receiver, ThrottleFailsafeValueZeroTurnsTheCheckOff) {
  receiver::Config c;
  c.throttle_failsafe_us = 0;
  Rx r;
  r.rx = receiver::Receiver(c);
  for (int i = 0; i < 5; ++i) {
    r.frame(950, 1500, 1500, 1500);
    r.update();
    r.advance_ms(22);
  }
  EXPECT_TRUE(r.rx.link_ok());
  EXPECT_EQ(r.rx.pulses().pulse_us[receiver::kThrottle], 950);
}

TEST(Receiver, AliveMaskTellsAChannelGoneQuietWithinTheLinkTimeout) {
  Rx r;
  r.frame(1500, 1500, 1500, 1500, 1000, 1900);
  r.update();
  EXPECT_EQ(r.rx.alive_mask(), 0x3F);
  for (int i = 0; i < 10; ++i) {  // channel 6 goes quiet, the sticks carry on
    r.advance_ms(22);
    for (int ch = 0; ch < 5; ++ch) r.pulse(ch, 1500);
    r.update();
  }
  EXPECT_EQ(r.rx.alive_mask(), 0x1F);
  EXPECT_TRUE(r.rx.link_ok());
}

}  // namespace
