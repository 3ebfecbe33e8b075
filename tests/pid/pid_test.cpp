// SPDX-License-Identifier: BSD-3-Clause
// Hand-computed sequences: every expected number below is worked out in the comment beside it
// from the equations in pid.h, not taken from the implementation.
#include <gtest/gtest.h>

#include <cmath>

#include "pid.h"

namespace {

pid::Config config(float kp, float ki, float td, float ts, float lo = -10.0f, float hi = 10.0f) {
  pid::Config c;
  c.kp = kp;
  c.ki_per_s = ki;
  c.td_s = td;
  c.sample_time_s = ts;
  c.out_min = lo;
  c.out_max = hi;
  return c;
}

TEST(Pid, StepResponseOfProportionalPlusIntegral) {
  // Kp 2, Ki 0.5/s, Ts 0.1 s -> ki = 0.05 per sample; error 1 constant.
  pid::Pid p(config(2.0f, 0.5f, 0.0f, 0.1f));
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.0f), 2.05f);  // sum 0.05 + P 2
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.0f), 2.10f);
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.0f), 2.15f);
  EXPECT_FLOAT_EQ(p.integral(), 0.15f);
}

TEST(Pid, DerivativeActsOnTheMeasurementOnly) {
  // Kp 1, Td 0.2 s, Ts 0.1 s -> kd = 2 per (input change per sample).
  pid::Pid p(config(1.0f, 0.0f, 0.2f, 0.1f));
  EXPECT_FLOAT_EQ(p.compute(0.0f, 0.0f), 0.0f);
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.0f), 1.0f);  // setpoint step: P only, no derivative kick
  // Input ramp 0.1 per sample, setpoint 0: P = -y, D = -2 * 0.1.
  p.reset();
  EXPECT_FLOAT_EQ(p.compute(0.0f, 0.0f), 0.0f);   // first sample primes the history
  EXPECT_FLOAT_EQ(p.compute(0.0f, 0.1f), -0.3f);  // -0.1 - 0.2
  EXPECT_FLOAT_EQ(p.compute(0.0f, 0.2f), -0.4f);  // -0.2 - 0.2
  EXPECT_FLOAT_EQ(p.compute(0.0f, 0.2f), -0.2f);  // ramp stopped: D back to 0
}

TEST(Pid, SaturationAndRecoveryWithoutWindup) {
  // Kp 1, Ki 10/s, Ts 0.1 -> ki = 1; limits +-2.
  pid::Pid p(config(1.0f, 10.0f, 0.0f, 0.1f, -2.0f, 2.0f));
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.0f), 2.0f);  // sum 1, out 1 + 1 = 2
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.0f), 2.0f);  // sum 2, out 3 -> 2
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.0f), 2.0f);  // sum 3 -> clamped 2
  EXPECT_FLOAT_EQ(p.integral(), 2.0f);
  // Error reverses to -1: sum 2 - 1 = 1, out -1 + 1 = 0 at once (a wound-up sum of 3 would
  // have given 1 and kept pushing the wrong way).
  EXPECT_FLOAT_EQ(p.compute(0.0f, 1.0f), 0.0f);
  EXPECT_FLOAT_EQ(p.compute(0.0f, 1.0f), -1.0f);  // sum 0
  EXPECT_FLOAT_EQ(p.compute(0.0f, 1.0f), -2.0f);  // sum -1, out -2
  EXPECT_FLOAT_EQ(p.compute(0.0f, 1.0f), -2.0f);  // sum -2, out -3 -> -2
  EXPECT_FLOAT_EQ(p.integral(), -2.0f);
}

TEST(Pid, RetuningKiMidRunCausesNoBump) {
  // Kp 0, Ki 1/s, Ts 0.1: five samples of error 1 -> sum 0.5.
  pid::Pid p(config(0.0f, 1.0f, 0.0f, 0.1f));
  for (int i = 0; i < 5; ++i) p.compute(1.0f, 0.0f);
  EXPECT_FLOAT_EQ(p.output(), 0.5f);
  ASSERT_TRUE(p.set_tunings(0.0f, 3.0f, 0.0f));
  // Ki inside the sum: 0.5 + 3 * 0.1 = 0.8, not Ki * integral(e) = 3 * 0.6 = 1.8.
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.0f), 0.8f);
}

TEST(Pid, ManualToAutomaticIsBumpless) {
  // Kp 1, Ki 1/s, Td 0.5 s, Ts 0.1 -> ki 0.1, kd 5.
  pid::Pid p(config(1.0f, 1.0f, 0.5f, 0.1f));
  p.set_mode(pid::Mode::kManual);
  p.set_manual_output(0.7f);
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.1f), 0.7f);  // manual: the input is ignored
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.5f), 0.7f);
  p.set_mode(pid::Mode::kAutomatic);
  // Initialize: sum = 0.7; the first sample primes the derivative (input jump 0.5 -> 0.8 is
  // not differentiated). e = 0.2: sum 0.7 + 0.02 = 0.72, out 0.2 + 0.72 = 0.92.
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.8f), 0.92f);
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.8f), 0.94f);  // sum 0.74
}

TEST(Pid, SampleTimeChangeRescalesKiAndKdWithoutBump) {
  // Ki 2/s, Td 0.3 s. At Ts 0.1: ki 0.2, kd 3. At Ts 0.05: ki 0.1, kd 6.
  pid::Pid p(config(0.0f, 2.0f, 0.3f, 0.1f));
  p.compute(1.0f, 0.0f);
  EXPECT_FLOAT_EQ(p.integral(), 0.2f);
  ASSERT_TRUE(p.set_sample_time(0.05f));
  EXPECT_FLOAT_EQ(p.integral(), 0.2f);           // the sum is untouched
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.0f), 0.3f);  // 0.2 + 0.1
  // Input step of 0.01 with setpoint 1.01 (error stays 1): D = -6 * 0.01 = -0.06.
  EXPECT_NEAR(p.compute(1.01f, 0.01f), 0.4f - 0.06f, 1e-6);
  EXPECT_FALSE(p.set_sample_time(0.0f));
  EXPECT_FALSE(p.set_sample_time(-0.01f));
  EXPECT_FALSE(p.set_sample_time(NAN));
  EXPECT_FLOAT_EQ(p.sample_time_s(), 0.05f);
}

TEST(Pid, ReverseDirectionNegatesAllGains) {
  pid::Pid p(config(2.0f, 1.0f, 0.1f, 0.1f));
  p.set_direction(pid::Direction::kReverse);
  // e = 1: P -2, sum -0.1.
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.0f), -2.1f);
  // Input +0.1 (e 0.9): P -1.8, sum -0.19, D: kd = -1 -> -(-1)(0.1) = +0.1.
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.1f), -1.8f - 0.19f + 0.1f);
  // Switching back keeps the sum (PID_v1 only negates the gains): e 0.9 -> sum -0.19 + 0.09.
  p.set_direction(pid::Direction::kDirect);
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.1f), 1.8f - 0.10f);
}

TEST(Pid, ProportionalOnMeasurement) {
  pid::Config c = config(2.0f, 0.0f, 0.0f, 0.1f);
  c.proportional_on = pid::ProportionalOn::kMeasurement;
  pid::Pid p(c);
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.0f), 0.0f);   // no P on the error
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.5f), -1.0f);  // sum -= 2 * 0.5
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.5f), -1.0f);  // no change in input: the sum holds
  EXPECT_FLOAT_EQ(p.compute(2.0f, 0.5f), -1.0f);  // setpoint step: no proportional kick either
}

TEST(Pid, IntegralHoldBeforeTakeOff) {
  // Kp 1, Ki 1/s, Ts 0.1; error 1 while held: sum stays 0, output is P alone.
  pid::Pid p(config(1.0f, 1.0f, 0.0f, 0.1f));
  p.compute(1.0f, 0.0f);
  EXPECT_FLOAT_EQ(p.integral(), 0.1f);
  p.set_integral_hold(true);
  EXPECT_FLOAT_EQ(p.integral(), 0.0f);
  for (int i = 0; i < 10; ++i) EXPECT_FLOAT_EQ(p.compute(1.0f, 0.0f), 1.0f);
  EXPECT_TRUE(p.integral_held());
  p.set_integral_hold(false);
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.0f), 1.1f);  // integrating again from zero
}

TEST(Pid, PaperDerivativeSignFlip) {
  // Td 0.2, Ts 0.1 -> kd 2; input ramp 0.1 per sample.
  pid::Config c = config(0.0f, 0.0f, 0.2f, 0.1f);
  pid::Pid standard(c);
  c.derivative_sign = pid::DerivativeSign::kPaperFlipped;
  pid::Pid flipped(c);
  standard.compute(0.0f, 0.0f);
  flipped.compute(0.0f, 0.0f);
  EXPECT_FLOAT_EQ(standard.compute(0.0f, 0.1f), -0.2f);
  EXPECT_FLOAT_EQ(flipped.compute(0.0f, 0.1f), 0.2f);
}

TEST(Pid, DerivativeLowPass) {
  // fc 5 Hz at Ts 0.01: alpha = 1 - exp(-2 pi 5 0.01); Td 0.01 -> kd 1. One input step of 1:
  // d_f = alpha, then alpha (1 - alpha), alpha (1 - alpha)^2 ...
  pid::Config c = config(0.0f, 0.0f, 0.01f, 0.01f);
  c.derivative_cutoff_hz = 5.0f;
  pid::Pid p(c);
  double alpha = 1.0 - std::exp(-2.0 * M_PI * 5.0 * 0.01);
  p.compute(0.0f, 0.0f);
  EXPECT_NEAR(p.compute(0.0f, 1.0f), -alpha, 1e-6);
  EXPECT_NEAR(p.compute(0.0f, 1.0f), -alpha * (1 - alpha), 1e-6);
  EXPECT_NEAR(p.compute(0.0f, 1.0f), -alpha * (1 - alpha) * (1 - alpha), 1e-6);
  EXPECT_FALSE(p.set_derivative_cutoff(-1.0f));
  EXPECT_FALSE(p.set_derivative_cutoff(NAN));
  EXPECT_FLOAT_EQ(p.derivative_cutoff_hz(), 5.0f);
}

TEST(Pid, OutputLimitsClampTheRunningStateAndRejectNonsense) {
  pid::Pid p(config(0.0f, 10.0f, 0.0f, 0.1f));
  for (int i = 0; i < 5; ++i) p.compute(1.0f, 0.0f);
  EXPECT_FLOAT_EQ(p.output(), 5.0f);
  ASSERT_TRUE(p.set_output_limits(-1.0f, 1.0f));
  EXPECT_FLOAT_EQ(p.output(), 1.0f);
  EXPECT_FLOAT_EQ(p.integral(), 1.0f);
  EXPECT_FALSE(p.set_output_limits(1.0f, 1.0f));
  EXPECT_FALSE(p.set_output_limits(2.0f, -2.0f));
  EXPECT_FALSE(p.set_output_limits(NAN, 1.0f));
  EXPECT_FLOAT_EQ(p.out_min(), -1.0f);
}

TEST(Pid, RejectsNegativeOrNonFiniteGains) {
  pid::Pid p(config(1.0f, 2.0f, 3.0f, 0.1f));
  EXPECT_FALSE(p.set_tunings(-1.0f, 0.0f, 0.0f));
  EXPECT_FALSE(p.set_tunings(0.0f, -1.0f, 0.0f));
  EXPECT_FALSE(p.set_tunings(0.0f, 0.0f, -1.0f));
  EXPECT_FALSE(p.set_tunings(INFINITY, 0.0f, 0.0f));
  EXPECT_FLOAT_EQ(p.kp(), 1.0f);
  EXPECT_FLOAT_EQ(p.ki_per_s(), 2.0f);
  EXPECT_FLOAT_EQ(p.td_s(), 3.0f);
  pid::Config bad = config(1.0f, 0.0f, 0.0f, 0.0f);
  EXPECT_FALSE(p.configure(bad));
  EXPECT_FLOAT_EQ(p.sample_time_s(), 0.1f);
}

TEST(Pid, NonFiniteInputHoldsTheLastOutputAndState) {
  pid::Pid p(config(1.0f, 1.0f, 0.1f, 0.1f));
  p.compute(1.0f, 0.0f);
  float out = p.output();
  float sum = p.integral();
  EXPECT_FLOAT_EQ(p.compute(1.0f, NAN), out);
  EXPECT_FLOAT_EQ(p.compute(INFINITY, 0.0f), out);
  EXPECT_FLOAT_EQ(p.integral(), sum);
  // The history is intact: the next good sample continues as if the bad ones never came.
  EXPECT_FLOAT_EQ(p.compute(1.0f, 0.0f), 1.0f + 0.2f);
}

}  // namespace
