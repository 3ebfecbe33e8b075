// SPDX-License-Identifier: BSD-3-Clause
// The record, the corrector, gestures, console commands and the session's procedures, on
// synthetic inputs (the fits against the chip models are in fits_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "calibration.h"

namespace {

using calibration::Command;
using calibration::CommandKind;
using calibration::Message;
using calibration::Procedure;

calibration::Calibration fresh_record() { return calibration::defaults(stick_mapping::Config(), 1000, 2000); }

TEST(Record, DefaultsCorrectNothing) {
  calibration::Calibration c = fresh_record();
  calibration::Corrector corr;
  corr.configure(c);
  quad::ImuSample s = {{0.1f, -0.2f, -9.7f}, {0.01f, 0.02f, 0.03f}, {0.2f, 0.01f, 0.4f}, 0, 0x0F};
  const quad::ImuSample before = s;
  corr.apply(s, 0x0F);
  // Member by member: memcmp would compare the struct's padding after `healthy` too.
  auto same = [](const quad::Vec3f& a, const quad::Vec3f& b) { return a.x == b.x && a.y == b.y && a.z == b.z; };
  EXPECT_TRUE(same(s.accel_m_s2, before.accel_m_s2));
  EXPECT_TRUE(same(s.gyro_rad_s, before.gyro_rad_s));
  EXPECT_TRUE(same(s.mag_gauss, before.mag_gauss));
  EXPECT_EQ(s.t_us, before.t_us);
  EXPECT_EQ(s.healthy, before.healthy);
  EXPECT_FALSE(corr.trimmed());
  EXPECT_EQ(c.rc[0].min_us, 1024);
  EXPECT_EQ(c.rc[1].center_us, 1536);
  EXPECT_EQ(c.done, 0);
}

TEST(Record, TrimRotationLevelsTheMeasuredUpAndKeepsLengths) {
  const float n = std::sqrt(0.1f * 0.1f + 0.05f * 0.05f + 1.0f);
  const quad::Vec3f up = {0.1f / n, -0.05f / n, -1.0f / n};
  float r[9];
  calibration::trim_rotation(up, r);
  const float x = r[0] * up.x + r[1] * up.y + r[2] * up.z;
  const float y = r[3] * up.x + r[4] * up.y + r[5] * up.z;
  const float z = r[6] * up.x + r[7] * up.y + r[8] * up.z;
  EXPECT_NEAR(x, 0, 1e-6);
  EXPECT_NEAR(y, 0, 1e-6);
  EXPECT_NEAR(z, -1, 1e-6);
  // Orthonormal: R R' = I.
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      float d = 0;
      for (int k = 0; k < 3; ++k) d += r[3 * i + k] * r[3 * j + k];
      EXPECT_NEAR(d, i == j ? 1.0f : 0.0f, 1e-6);
    }
}

TEST(Record, TheCorrectorAppliesOffsetScaleTrimAndIron) {
  calibration::Calibration c = fresh_record();
  c.accel_offset_m_s2 = {0.5f, -0.5f, 0.2f};
  c.accel_scale = {1.1f, 0.9f, 1.0f};
  c.hard_iron_gauss = {0.1f, 0.0f, -0.1f};
  c.soft_iron[0] = 2.0f;  // xx
  calibration::Corrector corr;
  corr.configure(c);
  quad::ImuSample s = {{1.5f, 0.5f, -9.0f}, {0, 0, 0}, {0.3f, 0.2f, 0.3f}, 0, 0x0F};
  corr.apply(s, 0x0F);
  EXPECT_NEAR(s.accel_m_s2.x, 1.1f, 1e-6);
  EXPECT_NEAR(s.accel_m_s2.y, 0.9f, 1e-6);
  EXPECT_NEAR(s.accel_m_s2.z, -9.2f, 1e-5);
  EXPECT_NEAR(s.mag_gauss.x, 0.4f, 1e-6);
  EXPECT_NEAR(s.mag_gauss.z, 0.4f, 1e-6);
  // A compass reading that is not new is left alone (the estimator does not use it).
  quad::ImuSample stale = {{0, 0, -9.8f}, {0, 0, 0}, {0.3f, 0.2f, 0.3f}, 0, 0x0F};
  corr.apply(stale, quad::kSensorAccel | quad::kSensorGyro);
  EXPECT_FLOAT_EQ(stale.mag_gauss.x, 0.3f);
  // A level trim rotates all three vectors: a board that sees level as tilted reads level.
  c.level_up = {0.0872f, 0.0f, -0.9962f};  // 5 deg
  c.done |= calibration::kDoneLevel;
  corr.configure(c);
  EXPECT_TRUE(corr.trimmed());
  quad::ImuSample t = {
      {0.0872f * 9.8f / 1.1f + 0.5f, -0.5f, -0.9962f * 9.8f + 0.2f}, {0, 0, 0.1f}, {0.1f, 0, -0.1f}, 0, 0x0F};
  corr.apply(t, 0x0F);
  EXPECT_NEAR(t.accel_m_s2.x, 0.0f, 1e-3);
  EXPECT_NEAR(t.accel_m_s2.z, -9.8f, 1e-3);
  EXPECT_NEAR(t.gyro_rad_s.x, 0.1f * 0.0872f, 1e-4);  // the board's z rate is partly the craft's x rate
}

TEST(Record, TransmitterCalibrationReplacesTheSticksEnds) {
  calibration::Calibration c = fresh_record();
  c.rc[1] = {1100, 1490, 1900};
  stick_mapping::Config base;
  EXPECT_EQ(calibration::stick_config(c, base).roll.min_us, 1024);  // not done: unchanged
  c.done |= calibration::kDoneTransmitter;
  const stick_mapping::Config s = calibration::stick_config(c, base);
  EXPECT_EQ(s.roll.min_us, 1100);
  EXPECT_EQ(s.roll.center_us, 1490);
  EXPECT_EQ(s.roll.max_us, 1900);
  EXPECT_EQ(s.roll.deadband_us, base.roll.deadband_us);
  stick_mapping::StickMapping m;
  EXPECT_TRUE(m.configure(s));
}

TEST(Record, TransmitterCalibrationMovesTheReceiversFailsafeThresholds) {
  calibration::Calibration c = fresh_record();
  const receiver::Config base;  // 900..2100 us valid, throttle failsafe below 975 us
  c.rc[0] = {1100, 0, 1900};
  c.rc[1] = {1100, 1490, 1900};
  c.rc[2] = {1120, 1510, 1880};
  c.rc[3] = {1090, 1505, 1910};
  receiver::Config r = calibration::receiver_config(c, base);
  EXPECT_EQ(r.throttle_failsafe_us, base.throttle_failsafe_us) << "not done: config.h's";
  EXPECT_EQ(r.failsafe_us[1], base.failsafe_us[1]);
  c.done |= calibration::kDoneTransmitter;
  r = calibration::receiver_config(c, base);
  EXPECT_EQ(r.throttle_failsafe_us, 1100 - calibration::kThrottleFailsafeMargin_us);
  EXPECT_EQ(r.min_valid_us, base.min_valid_us) << "never narrowed";
  EXPECT_EQ(r.max_valid_us, base.max_valid_us);
  EXPECT_EQ(r.failsafe_us[receiver::kThrottle], 1100);
  EXPECT_EQ(r.failsafe_us[receiver::kRoll], 1490);
  EXPECT_EQ(r.failsafe_us[receiver::kPitch], 1510);
  EXPECT_EQ(r.failsafe_us[receiver::kYaw], 1505);
  EXPECT_EQ(r.failsafe_us[receiver::kKill], base.failsafe_us[receiver::kKill]);
  EXPECT_EQ(r.hold_ms, base.hold_ms);
  // A transmitter at 125 %: the ends beyond config.h's valid range widen it.
  c.rc[0] = {870, 0, 2130};
  c.rc[1] = {880, 1500, 2120};
  r = calibration::receiver_config(c, base);
  EXPECT_EQ(r.min_valid_us, 870 - calibration::kValidMargin_us);
  EXPECT_EQ(r.max_valid_us, 2130 + calibration::kValidMargin_us);
  EXPECT_EQ(r.throttle_failsafe_us, 820);
  EXPECT_LT(r.min_valid_us, r.throttle_failsafe_us) << "the failsafe throttle stays a valid pulse";
  // The throttle-value failsafe switched off stays off.
  receiver::Config off = base;
  off.throttle_failsafe_us = 0;
  EXPECT_EQ(calibration::receiver_config(c, off).throttle_failsafe_us, 0);
}

// The receiver with the derived thresholds: a pulse of the wide transmitter is a pulse, a
// receiver failsafe throttle just below the calibrated minimum is link loss.
TEST(Record, TheDerivedThresholdsActInTheReceiver) {
  calibration::Calibration c = fresh_record();
  c.rc[0] = {1100, 0, 1900};
  c.done |= calibration::kDoneTransmitter;
  receiver::Receiver rx;
  rx.configure(calibration::receiver_config(c, receiver::Config()));
  hal::pulse_capture::Snapshot snap = {};
  uint32_t t = 0;
  auto frame = [&](uint16_t throttle_us) {
    t += 22 * 2000;  // 22 ms in 0.5 us ticks
    for (uint8_t ch = 0; ch < quad::kReceiverChannels; ++ch) {
      snap.width_ticks[ch] = (uint16_t)((ch == 0 ? throttle_us : 1500) * 2);
      snap.fall_ticks[ch] = t;
      ++snap.pulse_count[ch];
    }
    rx.update(snap, t);
  };
  for (int i = 0; i < 5; ++i) frame(1100);
  ASSERT_TRUE(rx.link_ok());
  for (int i = 0; i < 3; ++i) frame(1040);  // above config.h's 975 us: a stick value there
  EXPECT_TRUE(rx.throttle_failsafe());
  EXPECT_FALSE(rx.link_ok());
}

TEST(Record, StickPlausibility) {
  EXPECT_TRUE(calibration::plausible_stick({1100, 1500, 1900}, true));
  EXPECT_FALSE(calibration::plausible_stick({1400, 1500, 1600}, true));  // barely moved
  EXPECT_FALSE(calibration::plausible_stick({1100, 1800, 1900}, true));  // centre near an end
  EXPECT_TRUE(calibration::plausible_stick({1100, 0, 1900}, false));     // the throttle has none
  EXPECT_FALSE(calibration::plausible_stick({700, 1500, 1900}, true));   // not a servo pulse
  EXPECT_FALSE(calibration::plausible_stick({0xFFFF, 0, 0}, true));      // never seen
}

// ---- gestures ----------------------------------------------------------------------------
TEST(Gestures, TheDocumentedTable) {
  uint16_t p[6] = {1100, 1500, 1100, 1100, 1100, 1100};
  EXPECT_EQ(calibration::gesture_of(p), Procedure::kLevel);
  p[0] = 1900;
  EXPECT_EQ(calibration::gesture_of(p), Procedure::kSixPosition);
  p[3] = 1900;
  EXPECT_EQ(calibration::gesture_of(p), Procedure::kCompass);
  p[0] = 1100;
  EXPECT_EQ(calibration::gesture_of(p), Procedure::kTransmitter);
  p[2] = 1500;  // pitch centred: no gesture
  EXPECT_EQ(calibration::gesture_of(p), Procedure::kNone);
  p[2] = 1100;
  p[1] = 1900;  // roll out of the centre: no gesture
  EXPECT_EQ(calibration::gesture_of(p), Procedure::kNone);
}

TEST(Gestures, FireOnceAfterASecondAndOnlyWhenAllowed) {
  calibration::GestureDetector g;
  const uint16_t p[6] = {1100, 1500, 1100, 1100, 1100, 1100};
  int fired = 0;
  for (int i = 0; i < 99; ++i) fired += g.update(p, false, true, true, 10) != Procedure::kNone;
  EXPECT_EQ(fired, 0);
  EXPECT_EQ(g.update(p, false, true, true, 10), Procedure::kLevel);
  for (int i = 0; i < 300; ++i) fired += g.update(p, false, true, true, 10) != Procedure::kNone;
  EXPECT_EQ(fired, 0) << "held on: once";
  calibration::GestureDetector armed, run, no_link;
  for (int i = 0; i < 300; ++i) {
    fired += armed.update(p, true, true, true, 10) != Procedure::kNone;
    fired += run.update(p, false, false, true, 10) != Procedure::kNone;  // channel 6 in run
    fired += no_link.update(p, false, true, false, 10) != Procedure::kNone;
  }
  EXPECT_EQ(fired, 0);
}

// ---- console commands ----------------------------------------------------------------------
Command feed(calibration::CommandReader& r, const std::string& s) {
  Command c = {CommandKind::kNone, Procedure::kNone, 0};
  for (char ch : s) {
    Command d = r.feed((uint8_t)ch);
    if (d.kind != CommandKind::kNone) c = d;
  }
  return c;
}

TEST(Commands, ParsesTheCommandSet) {
  calibration::CommandReader r;
  EXPECT_EQ(feed(r, "cal level\r\n").procedure, Procedure::kLevel);
  EXPECT_EQ(feed(r, "cal accel\n").procedure, Procedure::kSixPosition);
  EXPECT_EQ(feed(r, "cal compass\r").procedure, Procedure::kCompass);
  EXPECT_EQ(feed(r, "  cal   rc \n").procedure, Procedure::kTransmitter);
  EXPECT_EQ(feed(r, "cal esc\n").kind, CommandKind::kStart);
  EXPECT_EQ(feed(r, "cal confirm\n").kind, CommandKind::kConfirm);
  EXPECT_EQ(feed(r, "cal done\n").kind, CommandKind::kDone);
  EXPECT_EQ(feed(r, "cal abort\n").kind, CommandKind::kAbort);
  EXPECT_EQ(feed(r, "cal show\n").kind, CommandKind::kShow);
  Command d = feed(r, "cal decl -2.5\n");
  EXPECT_EQ(d.kind, CommandKind::kDeclination);
  EXPECT_NEAR(d.value, -2.5f * 3.14159265f / 180.0f, 1e-6);
}

TEST(Commands, RefusesGarbage) {
  calibration::CommandReader r;
  EXPECT_EQ(feed(r, "cal\n").kind, CommandKind::kUnknown);
  EXPECT_EQ(feed(r, "cal levelx\n").kind, CommandKind::kUnknown);
  EXPECT_EQ(feed(r, "cal level now\n").kind, CommandKind::kUnknown);
  EXPECT_EQ(feed(r, "cal decl\n").kind, CommandKind::kUnknown);
  EXPECT_EQ(feed(r, "cal decl 12abc\n").kind, CommandKind::kUnknown);
  EXPECT_EQ(feed(r, "cal decl 400\n").kind, CommandKind::kUnknown);
  EXPECT_EQ(feed(r, "cal decl 1.2.3\n").kind, CommandKind::kUnknown);
  EXPECT_EQ(feed(r, "cal decl -\n").kind, CommandKind::kUnknown);
  EXPECT_NEAR(feed(r, "cal decl +.5\n").value, 0.5f * 3.14159265f / 180.0f, 1e-6);
  EXPECT_NEAR(feed(r, "cal decl 12\n").value, 12.0f * 3.14159265f / 180.0f, 1e-6);
  EXPECT_EQ(feed(r, "hello\n").kind, CommandKind::kUnknown);
  EXPECT_EQ(feed(r, "\r\n\r\n").kind, CommandKind::kNone);  // empty lines say nothing
  // An overlong line is dropped whole, and the next line is read normally.
  EXPECT_EQ(feed(r, std::string(100, 'x') + "cal level\n").kind, CommandKind::kNone);
  EXPECT_EQ(feed(r, "cal level\n").procedure, Procedure::kLevel);
  // Arbitrary bytes never crash it.
  for (int b = 0; b < 256; ++b) r.feed((uint8_t)b);
  EXPECT_EQ(feed(r, "\ncal abort\n").kind, CommandKind::kAbort);
}

// ---- the session ---------------------------------------------------------------------------
class SessionTest : public ::testing::Test {
 protected:
  SessionTest() { s.set_work(work); }
  // The procedures' sums, lent by the caller (the firmware: a block of the SD log's ring).
  alignas(4) uint8_t work[calibration::Session::kWorkBytes];
  calibration::Session s;
  calibration::Calibration cal = fresh_record();
  quad::ReceiverPulses rx = {{1024, 1536, 1536, 1536, 1100, 1100}, 0x3F, 0};
  quad::ImuSample raw = {{0, 0, -calibration::kGravity_m_s2}, {0, 0, 0}, {0.2f, 0, 0.4f}, 0, 0x0F};
  uint32_t now_ms = 0;
  bool armed = false;
  bool throttle_low = true;
  bool link = true;
  bool kill = true;  // channel 6 where the pilot keeps it on the ground
  bool kill_channel = true;

  calibration::Inputs in() {
    return calibration::Inputs{now_ms, armed, throttle_low, link, &rx, &raw, 0x07, 0x0F, kill, kill_channel};
  }
  void step(int n = 1) {
    for (int i = 0; i < n; ++i) {
      now_ms += 10;
      s.update(in(), cal);
    }
  }
  std::string events() {
    std::string out;
    calibration::Event e;
    while (s.next_event(e)) {
      out += calibration::message_name(e.message);
      out += ";";
    }
    return out;
  }
  void command(CommandKind k, Procedure p = Procedure::kNone) { s.command(Command{k, p, 0}, in(), cal); }
  // What the ESC outputs get this iteration: 0 = the mixer's (disarmed: the minimum).
  uint16_t esc_pulse() {
    quad::MotorPulses m = {{1000, 1000, 1000, 1000}};
    if (!s.esc_override(in(), m, cal)) return 0;
    return m.pulse_us[0];
  }
  // The sequence up to the maximum pulse: started with channel 6 in kill, then run, confirmed.
  void esc_to_max() {
    kill = true;
    s.start(Procedure::kEsc, in());
    step(10);
    kill = false;
    step();
    command(CommandKind::kConfirm);
  }
  // The last event's message and value.
  calibration::Event last_event() {
    calibration::Event e = {Procedure::kNone, Message::kCount, 0}, next;
    while (s.next_event(next)) e = next;
    return e;
  }
};

TEST_F(SessionTest, LevelTakesTheTiltOfAStillBoard) {
  const float t = 0.06f;  // 3.4 deg of pitch in the mounting
  raw.accel_m_s2 = {calibration::kGravity_m_s2 * std::sin(t), 0, -calibration::kGravity_m_s2 * std::cos(t)};
  s.start(Procedure::kLevel, in());
  step(120);
  EXPECT_FALSE(s.active());
  EXPECT_NE(events().find("done"), std::string::npos);
  EXPECT_TRUE(cal.done & calibration::kDoneLevel);
  EXPECT_TRUE(s.take_changed());
  EXPECT_NEAR(s.figures().trim_pitch_rad, t, 1e-4);
  calibration::Corrector c;
  c.configure(cal);
  quad::ImuSample x = raw;
  c.apply(x, 0x0F);
  EXPECT_NEAR(x.accel_m_s2.x, 0, 1e-4);
}

TEST_F(SessionTest, LevelRefusesATiltedCraftAndMotion) {
  raw.accel_m_s2 = {calibration::kGravity_m_s2 * std::sin(0.4f), 0, -calibration::kGravity_m_s2 * std::cos(0.4f)};
  s.start(Procedure::kLevel, in());
  step(120);
  EXPECT_NE(events().find("failed"), std::string::npos);
  EXPECT_FALSE(cal.done & calibration::kDoneLevel);
  EXPECT_FALSE(s.take_changed());
  // Moving through the whole time limit: told to hold still, then timed out, nothing stored.
  s.start(Procedure::kLevel, in());
  for (int i = 0; i < 1100; ++i) {
    raw.accel_m_s2.x = (i % 20 < 10) ? 1.0f : -1.0f;
    step();
  }
  const std::string ev = events();
  EXPECT_NE(ev.find("moved"), std::string::npos) << ev;
  EXPECT_NE(ev.find("timed out"), std::string::npos) << ev;
  EXPECT_FALSE(cal.done & calibration::kDoneLevel);
}

TEST_F(SessionTest, NoProcedureWithoutWorkingMemoryAndItStaysWhileOneRuns) {
  calibration::Session bare;
  EXPECT_FALSE(bare.start(Procedure::kLevel, in()));
  calibration::Event e;
  ASSERT_TRUE(bare.next_event(e));
  EXPECT_EQ(e.message, Message::kRefusedNoMemory);
  EXPECT_FALSE(bare.active());
  ASSERT_TRUE(s.start(Procedure::kCompass, in()));
  s.set_work(nullptr);  // ignored while it runs
  EXPECT_TRUE(s.has_work());
  command(CommandKind::kAbort);
  s.set_work(nullptr);
  EXPECT_FALSE(s.has_work());
  EXPECT_LE(calibration::Session::kWorkBytes, 512) << "a block of the log's ring";
}

TEST_F(SessionTest, RefusedWhileArmedOrBusy) {
  armed = true;
  s.start(Procedure::kLevel, in());
  EXPECT_FALSE(s.active());
  EXPECT_EQ(events(), "refused: armed;");
  armed = false;
  s.start(Procedure::kCompass, in());
  s.start(Procedure::kLevel, in());
  EXPECT_EQ(s.procedure(), Procedure::kCompass);
  EXPECT_NE(events().find("refused: another"), std::string::npos);
  command(CommandKind::kAbort);
  EXPECT_FALSE(s.active());
}

TEST_F(SessionTest, SixPositionCapturesEachFaceOnceAndFits) {
  s.start(Procedure::kSixPosition, in());
  const float g = calibration::kGravity_m_s2;
  const quad::Vec3f faces[6] = {{g, 0, 0}, {-g, 0, 0}, {0, g, 0}, {0, -g, 0}, {0, 0, g}, {0, 0, -g}};
  for (int k = 0; k < 6; ++k) {
    raw.accel_m_s2 = {faces[k].x * 1.02f + 0.3f, faces[k].y * 0.98f - 0.2f, faces[k].z + 0.1f};
    step(110);
    if (k == 2) {  // the same face again: not counted
      raw.accel_m_s2 = {faces[0].x * 1.02f + 0.3f, 0 - 0.2f, 0.1f};
      raw.accel_m_s2.x += 0.0f;
      step(50);
      raw.accel_m_s2.y += 3.0f;  // turning
      step(20);
      raw.accel_m_s2 = {faces[0].x * 1.02f + 0.3f, -0.2f, 0.1f};
      step(110);
      EXPECT_NE(events().find("face already done"), std::string::npos);
      raw.accel_m_s2 = {faces[k].x * 1.02f + 0.3f, faces[k].y * 0.98f - 0.2f, faces[k].z + 0.1f};
    }
  }
  EXPECT_FALSE(s.active());
  EXPECT_TRUE(cal.done & calibration::kDoneSixPosition);
  EXPECT_NEAR(cal.accel_offset_m_s2.x, 0.3f, 1e-3);
  EXPECT_NEAR(cal.accel_scale.x, 1 / 1.02f, 1e-3);
  EXPECT_NEAR(cal.accel_scale.y, 1 / 0.98f, 1e-3);
}

TEST_F(SessionTest, EscSequenceNeedsConfirmationsAndPutsMaxThenMin) {
  s.start(Procedure::kEsc, in());  // channel 6 in kill, as on the ground
  EXPECT_NE(events().find("REMOVE THE PROPELLERS"), std::string::npos);
  EXPECT_EQ(esc_pulse(), 1000);  // nothing before the confirmation
  step(100);
  EXPECT_EQ(esc_pulse(), 1000);
  command(CommandKind::kConfirm);  // still in kill: refused, the sequence waits
  EXPECT_EQ(events(), "channel 6 in kill: set it to run, then 'cal confirm';");
  EXPECT_EQ(esc_pulse(), 1000);
  EXPECT_TRUE(s.active());
  kill = false;
  step();
  command(CommandKind::kConfirm);
  EXPECT_EQ(esc_pulse(), 2000);
  step(500);
  EXPECT_EQ(esc_pulse(), 2000);
  command(CommandKind::kConfirm);
  EXPECT_EQ(esc_pulse(), 1000);
  step(390);
  EXPECT_TRUE(s.active());
  step(20);
  EXPECT_FALSE(s.active());
  EXPECT_EQ(esc_pulse(), 0) << "no override once done";
  EXPECT_TRUE(cal.done & calibration::kDoneEsc);
}

TEST_F(SessionTest, EscStopsFromTheInputsAlone) {
  using calibration::esc_stops;
  calibration::Inputs i = in();
  i.kill = false;
  EXPECT_EQ(esc_stops(i, true), 0);
  EXPECT_EQ(esc_stops(i, false), 0);
  i.kill = true;  // kill: a stop once channel 6 was seen in run, not before
  EXPECT_EQ(esc_stops(i, false), 0);
  EXPECT_EQ(esc_stops(i, true), calibration::kEscStopKillSwitch);
  i.kill = false;
  i.kill_channel_ok = false;  // channel 6 silent: the kill switch cannot be seen, whatever it last said
  EXPECT_EQ(esc_stops(i, false), calibration::kEscStopKillChannelLost);
  i.kill = true;
  EXPECT_EQ(esc_stops(i, true), calibration::kEscStopKillChannelLost);
  i = in();
  i.kill = false;
  i.rc_link = false;  // the stick link lost (whatever the throttle flag says)
  i.throttle_low = false;
  EXPECT_EQ(esc_stops(i, true), calibration::kEscStopRadioLost);
  i.rc_link = true;
  EXPECT_EQ(esc_stops(i, true), calibration::kEscStopThrottleUp);
  i.throttle_low = true;
  i.armed = true;
  EXPECT_EQ(esc_stops(i, true), calibration::kEscStopArmed);
  // Inputs that leave channel 6 out say "not seen": no ESC range.
  calibration::Inputs bare = {0, false, true, true, &rx, &raw, 0x07, 0x0F};
  EXPECT_NE(esc_stops(bare, false) & calibration::kEscStopKillChannelLost, 0);
  EXPECT_STREQ(calibration::esc_stop_name(calibration::kEscStopKillSwitch), "kill-switch");
  EXPECT_STREQ(calibration::esc_stop_name(calibration::kEscStopRadioLost), "radio-lost");
}

TEST_F(SessionTest, EscNeverStartsWithoutTheRadioOrChannelSix) {
  link = false;
  EXPECT_FALSE(s.start(Procedure::kEsc, in()));
  EXPECT_EQ(events(), "refused: radio or channel 6 not seen;");
  link = true;
  kill_channel = false;
  EXPECT_FALSE(s.start(Procedure::kEsc, in()));
  EXPECT_EQ(events(), "refused: radio or channel 6 not seen;");
  kill_channel = true;
  EXPECT_TRUE(s.start(Procedure::kEsc, in()));
}

// The kill switch engaged at each step (after it was seen in run): the override ends in the same
// iteration (esc_override() checks before it writes), nothing is taught, the reason is given.
TEST_F(SessionTest, EscKillSwitchAbortsAtEveryStep) {
  for (int at = 0; at < 3; ++at) {
    SCOPED_TRACE(at);
    s = calibration::Session();
    s.set_work(work);
    cal = fresh_record();
    kill = true;
    s.start(Procedure::kEsc, in());
    step(10);
    kill = false;
    step();
    if (at >= 1) command(CommandKind::kConfirm);
    if (at >= 2) {
      step(300);
      command(CommandKind::kConfirm);
    }
    ASSERT_EQ(esc_pulse(), at == 1 ? 2000 : 1000);
    ASSERT_TRUE(s.active());
    events();
    kill = true;
    EXPECT_EQ(esc_pulse(), 0) << "the mixer's minimum in the iteration the switch is seen";
    EXPECT_FALSE(s.active());
    const calibration::Event e = last_event();
    EXPECT_EQ(e.message, Message::kAborted);
    EXPECT_EQ(e.value, calibration::kEscStopKillSwitch);
    step(1000);
    EXPECT_FALSE(cal.done & calibration::kDoneEsc);
    EXPECT_FALSE(s.take_changed());
    command(CommandKind::kConfirm);  // a late confirmation restarts nothing
    EXPECT_EQ(esc_pulse(), 0);
  }
}

TEST_F(SessionTest, EscRadioLossAtTheMaximumGoesToTheMinimum) {
  esc_to_max();
  ASSERT_EQ(esc_pulse(), 2000);
  link = false;  // the receiver declared the link lost (200 ms without sticks)
  step();
  EXPECT_FALSE(s.active());
  EXPECT_EQ(esc_pulse(), 0);
  EXPECT_EQ(last_event().value, calibration::kEscStopRadioLost);
  link = true;
  step(1000);
  EXPECT_FALSE(cal.done & calibration::kDoneEsc);
  // Channel 6 alone lost: the same.
  esc_to_max();
  ASSERT_EQ(esc_pulse(), 2000);
  kill_channel = false;
  EXPECT_EQ(esc_pulse(), 0);
  EXPECT_EQ(last_event().value, calibration::kEscStopKillChannelLost);
  // And at the minimum step: nothing taught either.
  kill_channel = true;
  esc_to_max();
  command(CommandKind::kConfirm);
  step(100);
  link = false;
  step();
  link = true;
  step(500);
  EXPECT_FALSE(s.active());
  EXPECT_FALSE(cal.done & calibration::kDoneEsc);
}

TEST_F(SessionTest, EscNeverWithTheThrottleUpAndAbortsWhenItGoesUp) {
  throttle_low = false;
  s.start(Procedure::kEsc, in());
  EXPECT_FALSE(s.active());
  EXPECT_EQ(events(), "refused: throttle up;");
  throttle_low = true;
  esc_to_max();
  ASSERT_EQ(esc_pulse(), 2000);
  throttle_low = false;
  step();
  EXPECT_FALSE(s.active());
  EXPECT_EQ(esc_pulse(), 0);
  EXPECT_EQ(last_event().value, calibration::kEscStopThrottleUp);
  EXPECT_FALSE(cal.done & calibration::kDoneEsc);
}

TEST_F(SessionTest, EscTimesOutWithoutConfirmation) {
  s.start(Procedure::kEsc, in());
  step(3001);
  EXPECT_FALSE(s.active());
  esc_to_max();
  step(5999);
  EXPECT_EQ(esc_pulse(), 2000);
  step(2);
  EXPECT_EQ(esc_pulse(), 0);
  EXPECT_NE(events().find("timed out"), std::string::npos);
  EXPECT_FALSE(cal.done & calibration::kDoneEsc);
}

// The other procedures never drive the motors, whatever channel 6 and the link do (they run with
// the switch in kill, where the gestures start them), and the ESC stops do not concern them.
TEST_F(SessionTest, OnlyTheEscRangeOverridesTheMotors) {
  for (Procedure p : {Procedure::kLevel, Procedure::kSixPosition, Procedure::kCompass, Procedure::kTransmitter}) {
    SCOPED_TRACE((int)p);
    s = calibration::Session();
    s.set_work(work);
    ASSERT_TRUE(s.start(p, in()));
    for (int k = 0; k < 4; ++k) {
      kill = k & 1;
      link = k & 2;
      step();
      EXPECT_EQ(esc_pulse(), 0);
    }
    link = true;
    kill = true;
  }
}

// The compass fit runs a bounded step per iteration once enough of the sphere was seen: the
// procedure stays active over those iterations (new samples are not taken), then stores.
TEST_F(SessionTest, CompassFitsOverSeveralIterations) {
  ASSERT_TRUE(s.start(Procedure::kCompass, in()));
  const float hard[3] = {0.1f, -0.05f, 0.08f};
  int fitting = 0;
  for (int n = 0; n < 9000 && s.active(); ++n) {
    const float t = 0.01f * (float)n;
    // A unit direction tumbling through every attitude, on a 0.45 G sphere about the hard iron.
    const float a = 0.9f * t, b = 1.4f * std::sin(0.37f * t);
    raw.mag_gauss = {hard[0] + 0.45f * std::cos(b) * std::cos(a), hard[1] + 0.45f * std::cos(b) * std::sin(a),
                     hard[2] + 0.45f * std::sin(b)};
    now_ms += 10;
    s.update(
        calibration::Inputs{now_ms, armed, throttle_low, link, &rx, &raw, quad::kSensorMag, 0x0F, kill, kill_channel},
        cal);
    if (s.fitting()) ++fitting;
  }
  EXPECT_GE(fitting, 16) << "the fit is spread over loop iterations";
  EXPECT_LT(fitting, calibration::EllipsoidFit::kMaxSolveSteps);
  ASSERT_FALSE(s.active()) << "never finished";
  EXPECT_TRUE(cal.done & calibration::kDoneCompass);
  EXPECT_NEAR(cal.hard_iron_gauss.x, hard[0], 1e-3);
  EXPECT_NEAR(cal.hard_iron_gauss.z, hard[2], 1e-3);
  EXPECT_NEAR(s.figures().field_gauss, 0.45f, 1e-3);
}

TEST_F(SessionTest, TransmitterTakesCentresThenEnds) {
  rx.pulse_us[0] = 1080;
  rx.pulse_us[1] = 1510;
  rx.pulse_us[2] = 1495;
  rx.pulse_us[3] = 1520;
  s.start(Procedure::kTransmitter, in());
  step(30);
  EXPECT_NE(events().find("centres taken"), std::string::npos);
  const uint16_t lo[4] = {1080, 1090, 1110, 1100}, hi[4] = {1930, 1920, 1890, 1900};
  for (int ch = 0; ch < 4; ++ch) {
    const uint16_t keep = rx.pulse_us[ch];
    rx.pulse_us[ch] = lo[ch];
    step(10);
    rx.pulse_us[ch] = hi[ch];
    step(10);
    rx.pulse_us[ch] = keep;
  }
  step(120);
  EXPECT_FALSE(s.active());
  EXPECT_TRUE(cal.done & calibration::kDoneTransmitter);
  EXPECT_EQ(cal.rc[1].min_us, 1090);
  EXPECT_EQ(cal.rc[1].center_us, 1510);
  EXPECT_EQ(cal.rc[2].max_us, 1890);
}

TEST_F(SessionTest, TransmitterRefusesSticksThatBarelyMoved) {
  s.start(Procedure::kTransmitter, in());
  step(30);
  rx.pulse_us[1] = 1700;
  step(5);
  rx.pulse_us[1] = 1536;
  command(CommandKind::kDone);
  EXPECT_FALSE(s.active());
  EXPECT_NE(events().find("failed"), std::string::npos);
  EXPECT_FALSE(cal.done & calibration::kDoneTransmitter);
  EXPECT_EQ(cal.rc[1].min_us, 1024);
}

TEST_F(SessionTest, DeclinationIsSetFromTheConsole) {
  s.command(Command{CommandKind::kDeclination, Procedure::kNone, 0.05f}, in(), cal);
  EXPECT_FLOAT_EQ(cal.declination_rad, 0.05f);
  EXPECT_TRUE(s.take_changed());
}

TEST_F(SessionTest, TheEventQueueDropsTheOldestWhenFull) {
  for (int i = 0; i < 10; ++i) command(CommandKind::kConfirm);  // "nothing running" x 10
  int n = 0;
  calibration::Event e;
  while (s.next_event(e)) ++n;
  EXPECT_EQ(n, calibration::Session::kQueue);
}

}  // namespace
