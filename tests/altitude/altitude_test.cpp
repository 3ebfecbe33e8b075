// SPDX-License-Identifier: BSD-3-Clause
// The vertical estimator against a known trajectory with BMP085-like noise and drift, an
// accelerometer with noise and bias, and a barometer that stops; the altitude-hold stick, the
// hover learner and the landing detector. The error bounds are the ones docs/altitude.md states.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <random>

#include "altitude.h"

namespace {

constexpr float kDt = 0.01f;
// The BMP085 at oversampling 3 (ultra high resolution): 0.03 hPa RMS, 0.25 m; the firmware reads
// it at ~30 Hz. Tests use 0.3 m to leave margin. ADXL345 at 100 Hz: ~0.04 m/s^2 RMS (datasheet's
// 1.1 LSB at 3.9 mg/LSB) plus vibration: 0.5 m/s^2 here.
constexpr float kBaroNoise_m = 0.3f;
constexpr float kAccelNoise_m_s2 = 0.5f;
constexpr int kBaroEvery = 3;  // 33 Hz

struct Truth {
  float h, v, a;
};

struct Scores {
  float h_rms = 0, h_max = 0, v_rms = 0, v_max = 0;
  int n = 0;
  void add(float eh, float ev) {
    h_rms += eh * eh;
    v_rms += ev * ev;
    h_max = std::max(h_max, std::fabs(eh));
    v_max = std::max(v_max, std::fabs(ev));
    ++n;
  }
  void finish() {
    h_rms = std::sqrt(h_rms / n);
    v_rms = std::sqrt(v_rms / n);
  }
};

// Flies `truth(t)` for `seconds`, scoring from `score_from` s. accel_bias(t) and baro_drift(t) add
// to the sensors; baro_ok(t) false: no barometer reading.
Scores fly(
    altitude::VerticalEstimator& est, const std::function<Truth(float)>& truth, float seconds, float score_from,
    uint32_t seed, const std::function<float(float)>& accel_bias = [](float) { return 0.3f; },
    const std::function<float(float)>& baro_drift = [](float) { return 0.0f; },
    const std::function<bool(float)>& baro_ok = [](float) { return true; }) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> baro_n(0, kBaroNoise_m), acc_n(0, kAccelNoise_m_s2);
  Scores r;
  const int steps = (int)std::lround(seconds / kDt);
  for (int i = 0; i < steps; ++i) {
    const float t = i * kDt;
    const Truth x = truth(t);
    est.predict(x.a + accel_bias(t) + acc_n(rng), kDt);
    if (i % kBaroEvery == 0 && baro_ok(t)) est.correct(100.0f + x.h + baro_drift(t) + baro_n(rng));
    if (t >= score_from) r.add(est.height_m() - x.h, est.climb_rate_m_s() - x.v);
  }
  r.finish();
  return r;
}

Truth hover(float) { return {5.0f, 0, 0}; }
// Up and down between 2 and 12 m: climb rate +-2.5 m/s, accelerations to 2 m/s^2.
Truth wave(float t) {
  const float w = 0.8f, amp = 5.0f;
  return {7.0f + amp * std::sin(w * t), amp * w * std::cos(w * t), -amp * w * w * std::sin(w * t)};
}

// Starts the estimator in the air: the first barometer reading defines the reference 100 m.
altitude::VerticalEstimator airborne() {
  altitude::VerticalEstimator est;
  est.correct(100.0f);
  return est;
}

TEST(UpAcceleration, IsZeroStillAtAnyAttitudeAndSignedUp) {
  for (float roll : {0.0f, 0.3f, -0.7f}) {
    for (float pitch : {0.0f, 0.4f, -0.2f}) {
      const float sr = std::sin(roll), cr = std::cos(roll), sp = std::sin(pitch), cp = std::cos(pitch);
      // Gravity's reaction in the body frame: f = -R^T (0, 0, g).
      const quad::Vec3f f = {sp * 9.80665f, -sr * cp * 9.80665f, -cr * cp * 9.80665f};
      EXPECT_NEAR(altitude::up_acceleration_m_s2(f, sr, cr, sp, cp), 0.0f, 1e-4f);
      const quad::Vec3f f2 = {f.x * 1.1f, f.y * 1.1f, f.z * 1.1f};  // 1.1 g of thrust: climbing
      EXPECT_NEAR(altitude::up_acceleration_m_s2(f2, sr, cr, sp, cp), 0.980665f, 1e-3f);
    }
  }
}

TEST(VerticalEstimator, HoverWithNoiseAndBias) {
  // Bound: height RMS < 0.15 m, worst < 0.45 m; climb rate RMS < 0.15 m/s after 20 s settling,
  // over 10 seeds, with 0.3 m baro noise, 0.5 m/s^2 accelerometer noise and 0.3 m/s^2 bias.
  for (uint32_t seed = 1; seed <= 10; ++seed) {
    altitude::VerticalEstimator est = airborne();
    const Scores r = fly(
        est,
        [](float t) {
          Truth x = hover(t);
          x.h = 0;
          return x;
        },
        80, 20, seed);
    EXPECT_LT(r.h_rms, 0.15f) << seed;
    EXPECT_LT(r.h_max, 0.45f) << seed;
    EXPECT_LT(r.v_rms, 0.15f) << seed;
    EXPECT_NEAR(est.accel_bias_m_s2(), 0.3f, 0.1f) << seed;
    if (seed == 1)
      std::printf("hover: h rms %.3f max %.3f m, v rms %.3f max %.3f m/s\n", r.h_rms, r.h_max, r.v_rms, r.v_max);
  }
}

TEST(VerticalEstimator, TracksClimbAndDescent) {
  // Bound: through +-2.5 m/s and 3.2 m/s^2: height RMS < 0.2 m, climb rate RMS < 0.2 m/s.
  for (uint32_t seed = 1; seed <= 5; ++seed) {
    altitude::VerticalEstimator est = airborne();
    const Scores r = fly(
        est,
        [](float t) {
          Truth x = wave(t);
          x.h -= 7.0f;
          return x;
        },
        60, 15, seed);
    EXPECT_LT(r.h_rms, 0.2f) << seed;
    EXPECT_LT(r.v_rms, 0.2f) << seed;
    if (seed == 1)
      std::printf("wave: h rms %.3f max %.3f m, v rms %.3f max %.3f m/s\n", r.h_rms, r.h_max, r.v_rms, r.v_max);
  }
}

TEST(VerticalEstimator, AccelerometerBiasStepIsLearnt) {
  // The bias jumps from 0.3 to 0.8 m/s^2 (a knock, a temperature change): the height error
  // peaks near 0.4 tau^2 per m/s^2 of step (tau 2.5 s: 1.0 m) and the bias state follows within
  // 30 s. A step is the worst case; a thermal bias drifts over minutes.
  altitude::VerticalEstimator est = airborne();
  const Scores r = fly(
      est,
      [](float) {
        return Truth{0, 0, 0};
      },
      60, 0, 3, [](float t) { return t < 30 ? 0.3f : 0.8f; });
  EXPECT_LT(r.h_max, 1.2f);
  EXPECT_NEAR(est.accel_bias_m_s2(), 0.8f, 0.1f);
  std::printf("bias step 0.5 m/s^2: worst h %.3f m\n", r.h_max);
}

TEST(VerticalEstimator, BaroDriftOnTheGroundIsAbsorbedInFlightFollowed) {
  // BMP085 thermal drift while the board warms on the ground (1.5 m over 60 s): disarmed the
  // height stays 0 (the offset follows); at arming the height starts at 0 within 0.3 m.
  altitude::VerticalEstimator est;
  est.set_on_ground(true);
  fly(
      est,
      [](float) {
        return Truth{0, 0, 0};
      },
      60, 0, 4, [](float) { return 0.2f; }, [](float t) { return 1.5f * t / 60.0f; });
  EXPECT_EQ(est.height_m(), 0.0f);
  EXPECT_NEAR(est.baro_offset_m(), 101.5f, 0.3f);
  EXPECT_NEAR(est.accel_bias_m_s2(), 0.2f, 0.05f);
  est.set_on_ground(false);
  // In flight a drift of the barometer is a drift of the height (nothing else measures
  // height): the estimate follows the drifting barometer within 0.4 m, it does not diverge.
  std::mt19937 rng(5);
  std::normal_distribution<float> n(0, kBaroNoise_m);
  float worst = 0;
  for (int i = 0; i < 3000; ++i) {
    const float t = i * kDt, drift = 1.5f + 0.02f * t;
    est.predict(0.2f, kDt);
    if (i % kBaroEvery == 0) est.correct(100.0f + drift + n(rng));
    if (t > 5) worst = std::max(worst, std::fabs(est.height_m() - (drift - 1.5f)));
  }
  EXPECT_LT(worst, 0.4f);
}

TEST(VerticalEstimator, CoastsWhenTheBarometerStopsThenGoesInvalid) {
  // Climbing at 1 m/s with the bias learnt, the barometer stops at 30 s: valid for 2 s of
  // coasting with the height within 0.3 m and the climb rate within 0.2 m/s, then invalid.
  altitude::VerticalEstimator est = airborne();
  auto climb = [](float t) { return Truth{t, 1.0f, 0}; };
  fly(est, climb, 30, 0, 6, [](float) { return 0.3f; });
  ASSERT_TRUE(est.valid());
  std::mt19937 rng(6);
  std::normal_distribution<float> acc_n(0, kAccelNoise_m_s2);
  float worst_h = 0, worst_v = 0;
  int steps = 0;
  for (; steps < 400 && est.valid(); ++steps) {
    const float t = 30 + steps * kDt;
    est.predict(0.3f + acc_n(rng), kDt);
    worst_h = std::max(worst_h, std::fabs(est.height_m() - climb(t + kDt).h));
    worst_v = std::max(worst_v, std::fabs(est.climb_rate_m_s() - 1.0f));
  }
  EXPECT_NEAR(steps * kDt, 2.0f, 0.02f);
  EXPECT_FALSE(est.valid());
  EXPECT_LT(worst_h, 0.3f);
  EXPECT_LT(worst_v, 0.2f);
  std::printf("coast 2 s: worst h %.3f m, v %.3f m/s\n", worst_h, worst_v);
  // The barometer back: valid at once, from the barometer's height, on the same reference.
  est.correct(100.0f + 34.0f);
  EXPECT_TRUE(est.valid());
  EXPECT_NEAR(est.height_m(), 34.0f, 1e-4f);
}

TEST(VerticalEstimator, GroundEffectDeadZoneNearTheGround) {
  // Rotors turning at 0.2 m: the barometer reads 0.4 m low (downwash). Inside the dead zone the
  // estimate does not follow it down; higher up the same error is believed.
  altitude::VerticalEstimator est = airborne();
  est.set_rotors_turning(true);
  for (int i = 0; i < 2000; ++i) {
    est.predict(0, kDt);
    if (i % kBaroEvery == 0) est.correct(100.0f + 0.2f - 0.4f);
  }
  EXPECT_GT(est.height_m(), -0.05f);
  altitude::VerticalEstimator high = airborne();
  high.set_rotors_turning(true);
  for (int i = 0; i < 2000; ++i) {
    high.predict(0, kDt);
    if (i % kBaroEvery == 0) high.correct(100.0f + 5.0f - 0.4f);
  }
  EXPECT_NEAR(high.height_m(), 4.6f, 0.05f);
}

TEST(VerticalEstimator, BadInputsChangeNothing) {
  altitude::VerticalEstimator est = airborne();
  for (int i = 0; i < 300; ++i) {
    est.predict(0.5f, kDt);
    if (i % kBaroEvery == 0) est.correct(101.0f);
  }
  const float h = est.height_m(), v = est.climb_rate_m_s();
  est.correct(NAN);
  est.predict(NAN, kDt);
  est.predict(1.0f, -1.0f);
  est.predict(1.0f, NAN);
  est.predict(1.0f, 5.0f);
  EXPECT_EQ(est.height_m(), h);
  EXPECT_EQ(est.climb_rate_m_s(), v);
  EXPECT_TRUE(std::isfinite(est.accel_bias_m_s2()));
  altitude::VerticalEstimator fresh;
  EXPECT_FALSE(fresh.valid());  // nothing without a barometer
}

TEST(AltitudeHold, StickCentreHoldsDeflectionClimbsAtTheLimits) {
  altitude::HoldConfig c;
  EXPECT_EQ(altitude::stick_climb_rate_m_s(0.5f, c), 0.0f);
  EXPECT_EQ(altitude::stick_climb_rate_m_s(0.59f, c), 0.0f);  // inside the dead band
  EXPECT_NEAR(altitude::stick_climb_rate_m_s(1.0f, c), 2.5f, 1e-6f);
  EXPECT_NEAR(altitude::stick_climb_rate_m_s(0.0f, c), -2.5f, 1e-6f);
  EXPECT_NEAR(altitude::stick_climb_rate_m_s(0.8f, c), 1.25f, 1e-5f);
  EXPECT_EQ(altitude::stick_climb_rate_m_s(NAN, c), 0.0f);
  c.descend_max_m_s = 1.0f;
  EXPECT_NEAR(altitude::stick_climb_rate_m_s(-3.0f, c), -1.0f, 1e-6f);
}

TEST(AltitudeHold, EngagesInTheAirHoldsAndSlewsTheClimbRate) {
  altitude::AltitudeHold hold;
  EXPECT_FALSE(hold.update(true, true, true, 0.1f, 0, kDt, 0.5f));   // on the ground: not yet
  EXPECT_FALSE(hold.update(true, false, true, 3.0f, 0, kDt, 0.5f));  // no estimate
  ASSERT_TRUE(hold.update(true, true, true, 3.0f, 0, kDt, 0.5f));
  quad::Setpoints pilot = {0.1f, 0, 0, 0.5f};
  quad::Setpoints sp = hold.apply(pilot, 0.55f);
  EXPECT_EQ(sp.vertical_mode, quad::VerticalMode::kAltitude);
  EXPECT_EQ(sp.altitude_m, 3.0f);
  EXPECT_EQ(sp.collective, 0.55f);
  EXPECT_EQ(sp.roll_rad, 0.1f);
  // Full stick up: the command reaches 2.5 m/s at 2.5 m/s^2, so after 1 s.
  for (int i = 0; i < 50; ++i) hold.update(true, true, true, 3.0f, 0, kDt, 1.0f);
  EXPECT_NEAR(hold.climb_command_m_s(), 1.25f, 0.03f);
  for (int i = 0; i < 100; ++i) hold.update(true, true, true, 3.0f, 0, kDt, 1.0f);
  EXPECT_NEAR(hold.climb_command_m_s(), 2.5f, 1e-5f);
  EXPECT_LE(hold.target_m(), 3.0f + 1.5f + 1e-5f);  // the leash: the craft did not follow
  // Switch off or the estimate lost: the pilot's collective again.
  EXPECT_FALSE(hold.update(false, true, true, 3.0f, 0, kDt, 0.5f));
  EXPECT_EQ(hold.apply(pilot, 0.55f).vertical_mode, quad::VerticalMode::kCollective);
  EXPECT_EQ(hold.apply(pilot, 0.55f).collective, 0.5f);
}

TEST(HoverLearner, LearnsTheSteadyCollectiveOnly) {
  altitude::HoverLearner learn;
  EXPECT_EQ(learn.hover(), 0.5f);
  for (int i = 0; i < 3000; ++i) learn.update(0.62f, true, 3.0f, 0.1f, 1.0f, kDt);
  EXPECT_NEAR(learn.hover(), 0.62f, 0.01f);  // 30 s = 6 time constants
  const float h = learn.hover();
  for (int i = 0; i < 500; ++i) learn.update(0.9f, true, 3.0f, 2.0f, 1.0f, kDt);   // climbing
  for (int i = 0; i < 500; ++i) learn.update(0.9f, true, 3.0f, 0.0f, 0.9f, kDt);   // tilted
  for (int i = 0; i < 500; ++i) learn.update(0.3f, true, 0.2f, 0.0f, 1.0f, kDt);   // touching down
  for (int i = 0; i < 500; ++i) learn.update(0.1f, false, 3.0f, 0.0f, 1.0f, kDt);  // not flying
  EXPECT_EQ(learn.hover(), h);
  for (int i = 0; i < 50000; ++i) learn.update(1.0f, true, 3.0f, 0.0f, 1.0f, kDt);
  EXPECT_EQ(learn.hover(), 0.8f);  // bounded
}

TEST(LandDetector, NeedsStillAndPushingDownForTheTriggerTime) {
  altitude::LandDetector land;
  for (int i = 0; i < 99; ++i) EXPECT_FALSE(land.update(quad::VerticalMode::kClimbRate, 0.05f, 0.3f, 0.5f, 10));
  EXPECT_TRUE(land.update(quad::VerticalMode::kClimbRate, 0.05f, 0.3f, 0.5f, 10));
  EXPECT_FALSE(land.update(quad::VerticalMode::kClimbRate, -0.5f, 0.3f, 0.5f, 10));  // still sinking: in the air
  for (int i = 0; i < 200; ++i)
    EXPECT_FALSE(land.update(quad::VerticalMode::kClimbRate, 0.0f, 0.5f, 0.5f, 10));  // hovering
  for (int i = 0; i < 200; ++i)
    EXPECT_FALSE(land.update(quad::VerticalMode::kCollective, 0.0f, 0.3f, 0.5f, 10));  // no vertical mode
}

TEST(Airborne, ArmedValidAndNotLanded) {
  EXPECT_TRUE(altitude::airborne(true, true, false));
  EXPECT_FALSE(altitude::airborne(false, true, false));
  EXPECT_FALSE(altitude::airborne(true, false, false));
  EXPECT_FALSE(altitude::airborne(true, true, true));
}

TEST(ThrottleForSafety, InHoldTheLandingDetectorSaysLow) {
  EXPECT_EQ(altitude::throttle_for_safety(0.02f, false, false, 0.5f), 0.02f);
  EXPECT_EQ(altitude::throttle_for_safety(0.02f, true, false, 0.5f), 0.5f);  // stick down = descend, in the air
  EXPECT_EQ(altitude::throttle_for_safety(0.5f, true, true, 0.5f), 0.0f);
}

}  // namespace
