// SPDX-License-Identifier: BSD-3-Clause
// The filters against their analytic frequency responses: a sine goes through the filter, and
// the steady-state gain is measured by correlating the output with sin and cos over whole
// periods (a lock-in amplifier), then compared with the closed-form magnitude.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "filters.h"

namespace {

// Bilinear transform with pre-warping maps the analog Butterworth of order n exactly, with
// frequency warped: |H(f)| = 1 / sqrt(1 + (tan(pi f / fs) / tan(pi fc / fs))^(2n)).
double bilinear_butterworth_gain(int order, double f, double fc, double fs) {
  double r = std::tan(M_PI * f / fs) / std::tan(M_PI * fc / fs);
  return 1.0 / std::sqrt(1.0 + std::pow(r, 2 * order));
}

// y = a y + (1 - a) x: H(z) = (1 - a) / (1 - a z^-1).
double ema_gain(double a, double f, double fs) {
  double w = 2 * M_PI * f / fs;
  return (1 - a) / std::sqrt(1 - 2 * a * std::cos(w) + a * a);
}

// Steady-state gain of `filter` at f, measured on samples.
template <class F>
double measured_gain(F& filter, double f, double fs) {
  filter.reset(0.0f);
  const int per_period = (int)std::lround(fs / f);
  const int settle = 2000, periods = 40;
  const int n = periods * per_period;
  double fi = fs / per_period;  // a whole number of samples per period
  double i_sum = 0, q_sum = 0;
  for (int k = 0; k < settle + n; ++k) {
    double t = k / fs;
    float y = filter.update((float)std::sin(2 * M_PI * fi * t));
    if (k >= settle) {
      i_sum += y * std::sin(2 * M_PI * fi * t);
      q_sum += y * std::cos(2 * M_PI * fi * t);
    }
  }
  return 2.0 * std::sqrt(i_sum * i_sum + q_sum * q_sum) / n;
}

struct Case {
  double fc, fs;
};

TEST(LowPass1, MagnitudeFollowsTheBilinearFirstOrderResponse) {
  for (Case c : {Case{10, 100}, Case{2, 100}, Case{30, 400}}) {
    filters::LowPass1 lp;
    ASSERT_TRUE(lp.design((float)c.fc, (float)c.fs));
    for (double f : {c.fc / 10, c.fc / 2, c.fc, 2 * c.fc, 0.4 * c.fs}) {
      double fi = c.fs / std::lround(c.fs / f);
      double want = bilinear_butterworth_gain(1, fi, c.fc, c.fs);
      EXPECT_NEAR(measured_gain(lp, fi, c.fs), want, 0.002 + 0.005 * want)
          << "fc " << c.fc << " fs " << c.fs << " f " << fi;
    }
  }
}

TEST(Butterworth2, MagnitudeFollowsTheBilinearSecondOrderResponse) {
  for (Case c : {Case{10, 100}, Case{5, 100}, Case{20, 100}, Case{50, 400}}) {
    filters::Butterworth2 bw;
    ASSERT_TRUE(bw.design((float)c.fc, (float)c.fs));
    for (double f : {c.fc / 10, c.fc / 2, c.fc, 1.5 * c.fc, 2 * c.fc, 0.4 * c.fs}) {
      double fi = c.fs / std::lround(c.fs / f);
      double want = bilinear_butterworth_gain(2, fi, c.fc, c.fs);
      EXPECT_NEAR(measured_gain(bw, fi, c.fs), want, 0.002 + 0.005 * want)
          << "fc " << c.fc << " fs " << c.fs << " f " << fi;
    }
  }
}

TEST(Butterworth2, MinusThreeDecibelsAtTheCutoffAndFortyPerDecadeBeyond) {
  filters::Butterworth2 bw;
  ASSERT_TRUE(bw.design(4.0f, 100.0f));
  EXPECT_NEAR(measured_gain(bw, 4.0, 100.0), 1.0 / std::sqrt(2.0), 0.003);
  // An order of magnitude above (in the pre-warped frequency) it is down by 100.
  double g = measured_gain(bw, 25.0, 100.0);  // tan(pi/4) / tan(pi 0.04) = 7.92
  EXPECT_NEAR(g, 1.0 / std::sqrt(1.0 + std::pow(7.9158, 4)), 0.002);
}

TEST(Butterworth2, CoefficientsMatchTheTransferFunction) {
  // Evaluated directly, H(e^jw) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2).
  filters::Butterworth2 bw;
  ASSERT_TRUE(bw.design(12.0f, 100.0f));
  for (double f : {0.0, 3.0, 12.0, 30.0, 49.0}) {
    std::complex<double> z1 = std::polar(1.0, -2 * M_PI * f / 100.0);
    double b0 = bw.b0(), b1 = bw.b1(), b2 = bw.b2(), a1 = bw.a1(), a2 = bw.a2();
    std::complex<double> h = (b0 + b1 * z1 + b2 * z1 * z1) / (1.0 + a1 * z1 + a2 * z1 * z1);
    EXPECT_NEAR(std::abs(h), bilinear_butterworth_gain(2, f, 12.0, 100.0), 1e-5) << f;
  }
  EXPECT_NEAR(bw.b0() + bw.b1() + bw.b2(), 1.0 + bw.a1() + bw.a2(), 1e-6);  // unity DC gain
}

TEST(LowPass1, PaperEmaFormFollowsItsOwnResponse) {
  // The paper's y = a y + (1 - a) x with a = tau / (tau + dt).
  filters::LowPass1 lp;
  const double tau = 0.05, dt = 0.01;
  ASSERT_TRUE(lp.design_ema((float)tau, (float)dt));
  double a = tau / (tau + dt);
  EXPECT_NEAR(lp.a1(), -a, 1e-7);
  EXPECT_NEAR(lp.b0(), 1 - a, 1e-7);
  for (double f : {0.5, 2.0, 5.0, 20.0, 40.0}) {
    double fi = 100.0 / std::lround(100.0 / f);
    EXPECT_NEAR(measured_gain(lp, fi, 100.0), ema_gain(a, fi, 100.0), 0.003) << fi;
  }
}

TEST(Filters, ResetIsASteadyStateAndDcPassesUnchanged) {
  filters::Butterworth2 bw;
  filters::LowPass1 lp;
  ASSERT_TRUE(bw.design(5.0f, 100.0f));
  ASSERT_TRUE(lp.design(5.0f, 100.0f));
  bw.reset(-9.81f);
  lp.reset(-9.81f);
  for (int i = 0; i < 50; ++i) {
    // Float coefficients leave the DC gain a few 1e-7 off one.
    EXPECT_NEAR(bw.update(-9.81f), -9.81f, 1e-4);
    EXPECT_NEAR(lp.update(-9.81f), -9.81f, 1e-4);
  }
}

TEST(Filters, ImpossibleDesignsAreRefusedAndPassThrough) {
  filters::Butterworth2 bw;
  EXPECT_FALSE(bw.design(50.0f, 100.0f));  // at Nyquist
  EXPECT_FALSE(bw.design(0.0f, 100.0f));
  EXPECT_FALSE(bw.design(NAN, 100.0f));
  EXPECT_EQ(bw.update(3.5f), 3.5f);
  filters::LowPass1 lp;
  EXPECT_FALSE(lp.design(10.0f, -1.0f));
  EXPECT_FALSE(lp.design_ema(0.1f, 0.0f));
  EXPECT_EQ(lp.update(-2.0f), -2.0f);
}

TEST(Filters, Vec3FilterFiltersEachAxis) {
  filters::Vec3Filter<filters::Butterworth2> f;
  ASSERT_TRUE(f.design(10.0f, 100.0f));
  f.reset({1.0f, 2.0f, 3.0f});
  quad::Vec3f y = f.update({1.0f, 2.0f, 3.0f});
  EXPECT_NEAR(y.x, 1.0f, 1e-6);
  EXPECT_NEAR(y.y, 2.0f, 1e-6);
  EXPECT_NEAR(y.z, 3.0f, 1e-6);
  filters::Butterworth2 single;
  ASSERT_TRUE(single.design(10.0f, 100.0f));
  single.reset(2.0f);
  EXPECT_EQ(f.update({0.0f, 5.0f, 0.0f}).y, single.update(5.0f));
}

}  // namespace
