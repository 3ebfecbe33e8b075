// SPDX-License-Identifier: BSD-3-Clause
// Library tests for tools/sysid. Expectations come from closed-form responses, hand-computed
// costs and statistics (Bendat & Piersol), and the paper's published models; never from this
// implementation's own output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <sstream>

#include <Eigen/Dense>

#include "synth.h"
#include "sysid.h"

namespace {

constexpr double kPi = 3.14159265358979323846;
using sysid::InputHold;
using sysid::TransferFunction;

sysid::Table table_of(const std::string& text, std::string* note = nullptr) {
  std::istringstream in(text);
  return sysid::parse_csv(in, "log.csv", note);
}

sysid::SegmentRequest request(const char* u = "u", const char* y = "y") {
  sysid::SegmentRequest r;
  r.input = u;
  r.output = y;
  r.min_samples = 3;
  return r;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const sysid::Error& e) {
    return e.what();
  }
  return "(no error)";
}

// ---- Logs -----------------------------------------------------------------------------------

TEST(Csv, ReadsHeaderRowsCommentsAndOtherSeparators) {
  sysid::Table t = table_of("# quad log\n t_s ; u ; \"y\"\n0;1;2\n\n0.01;3;-4.5e-1\n");
  ASSERT_EQ(t.names.size(), 3u);
  EXPECT_EQ(t.names[2], "y");
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_DOUBLE_EQ(t.columns[1][1], 3.0);
  EXPECT_DOUBLE_EQ(t.columns[2][1], -0.45);
  EXPECT_EQ(t.line[1], 5);
  EXPECT_EQ(t.find("u"), 1);
  EXPECT_EQ(t.find("nope"), -1);
}

TEST(Csv, DropsATornLastLineButNotATornMiddleLine) {
  std::string note;
  sysid::Table t = table_of("t,u,y\n0,1,2\n0.01,1,2\n0.02,1\n", &note);
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_NE(note.find("log.csv:4"), std::string::npos) << note;
  EXPECT_NE(error_of([] { table_of("t,u,y\n0,1,2\n0.01,1\n0.02,1,2\n"); }).find("log.csv:3: 2 fields"),
            std::string::npos);
  EXPECT_NE(error_of([] { table_of("t,u,y\n0,1,2,3\n"); }).find("4 fields"), std::string::npos);
}

TEST(Csv, RejectsEmptyHeaderOnlyAndDuplicateColumns) {
  EXPECT_NE(error_of([] { table_of(""); }).find("no header"), std::string::npos);
  EXPECT_NE(error_of([] { table_of("t,u,y\n"); }).find("no data rows"), std::string::npos);
  EXPECT_NE(error_of([] { table_of("t,u,u\n0,1,2\n"); }).find("appears twice"), std::string::npos);
  EXPECT_NE(error_of([] { sysid::read_csv("/nonexistent/dir/log.csv"); }).find("no such log"), std::string::npos);
}

TEST(Segment, NamesTheMissingColumnAndListsTheOthers) {
  sysid::Table t = table_of("t,u,y\n0,1,2\n0.01,2,3\n0.02,3,1\n");
  std::string e = error_of([&] { sysid::extract_segment(t, request("roll_sp", "y")); });
  EXPECT_NE(e.find("no input column 'roll_sp' (columns: t, u, y)"), std::string::npos) << e;
  sysid::SegmentRequest r = request();
  r.time = "clock";
  EXPECT_NE(error_of([&] { sysid::extract_segment(t, r); }).find("no time column 'clock'"), std::string::npos);
  sysid::Table nt = table_of("a,u,y\n0,1,2\n");
  EXPECT_NE(error_of([&] { sysid::extract_segment(nt, request()); }).find("--time"), std::string::npos);
}

TEST(Segment, RefusesNanTextBackwardsTimeAndFlatSignals) {
  sysid::Table nan_in = table_of("t,u,y\n0,1,2\n0.01,nan,3\n0.02,3,1\n");
  EXPECT_NE(error_of([&] { sysid::extract_segment(nan_in, request()); }).find("log.csv:3: input 'u' is NaN"),
            std::string::npos);
  sysid::Table text_out = table_of("t,u,y\n0,1,2\n0.01,2,abc\n0.02,3,1\n");
  EXPECT_NE(error_of([&] { sysid::extract_segment(text_out, request()); }).find("output 'y' is NaN or not a number"),
            std::string::npos);
  sysid::Table back = table_of("t,u,y\n0,1,2\n0.02,2,3\n0.01,3,1\n");
  EXPECT_NE(error_of([&] { sysid::extract_segment(back, request()); }).find("time does not increase"),
            std::string::npos);
  sysid::Table flat = table_of("t,u,y\n0,1,2\n0.01,1,3\n0.02,1,1\n");
  EXPECT_NE(error_of([&] { sysid::extract_segment(flat, request()); }).find("input 'u' is constant"),
            std::string::npos);
  sysid::Table still = table_of("t,u,y\n0,1,2\n0.01,2,2\n0.02,3,2\n");
  EXPECT_NE(error_of([&] { sysid::extract_segment(still, request()); }).find("output 'y' is constant"),
            std::string::npos);
  // A NaN outside the window does not matter.
  sysid::SegmentRequest r = request();
  r.has_t0 = true;
  r.t0_s = 0.015;
  sysid::Table late = table_of("t,u,y\n0,nan,2\n0.01,2,3\n0.02,3,1\n0.03,1,4\n0.04,2,2\n");
  EXPECT_EQ(sysid::extract_segment(late, r).t_s.size(), 3u);
}

TEST(Segment, WindowEmptyOrTooShortSaysSo) {
  sysid::Table t = table_of("t,u,y\n0,1,2\n0.01,2,3\n0.02,3,1\n0.03,1,4\n");
  sysid::SegmentRequest r = request();
  r.has_t0 = r.has_t1 = true;
  r.t0_s = 5;
  r.t1_s = 6;
  std::string e = error_of([&] { sysid::extract_segment(t, r); });
  EXPECT_NE(e.find("holds no samples (the log spans 0 to 0.03 s)"), std::string::npos) << e;
  r.t0_s = 0.0;
  r.t1_s = 0.015;
  r.min_samples = 3;
  e = error_of([&] { sysid::extract_segment(t, r); });
  EXPECT_NE(e.find("holds 2 samples, at least 3"), std::string::npos) << e;
  r.t0_s = 0.02;
  r.t1_s = 0.01;
  EXPECT_NE(error_of([&] { sysid::extract_segment(t, r); }).find("must be after"), std::string::npos);
}

TEST(Segment, ResamplesJitterOntoTheMedianStep) {
  // Loop iterations that come late by up to 40 %: input and output are straight lines in time,
  // which linear interpolation must reproduce exactly on the uniform grid.
  std::ostringstream csv;
  csv << "time,u,y\n";
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> late(0.0, 0.004);
  double t = 10.0;
  for (int k = 0; k < 200; ++k) {
    csv.precision(12);
    csv << t << "," << 2 * t << "," << 5 - t << "\n";
    t += 0.01 + (k % 3 == 0 ? late(rng) : 0.0);
  }
  sysid::Segment s = sysid::extract_segment(table_of(csv.str()), request());
  EXPECT_TRUE(s.resampled);
  EXPECT_GT(s.jitter, 0.1);
  EXPECT_NEAR(s.dt_s, 0.01, 1e-12);
  for (size_t k = 0; k < s.t_s.size(); ++k) {
    EXPECT_NEAR(s.t_s[k], 10.0 + 0.01 * (double)k, 1e-9);
    EXPECT_NEAR(s.input[k], 2 * s.t_s[k], 1e-9);
    EXPECT_NEAR(s.output[k], 5 - s.t_s[k], 1e-9);
  }
}

TEST(Segment, KeepsUniformSamplesAndRefusesGaps) {
  std::ostringstream csv;
  csv << "t_s,u,y\n";
  for (int k = 0; k < 50; ++k) csv << k * 0.01 << "," << k % 7 << "," << k % 5 << "\n";
  sysid::Segment s = sysid::extract_segment(table_of(csv.str()), request());
  EXPECT_FALSE(s.resampled);
  EXPECT_NEAR(s.dt_s, 0.01, 1e-12);
  EXPECT_EQ(s.t_s.size(), 50u);
  csv << "0.6,1,2\n0.61,2,3\n";  // 0.49 -> 0.6: 11 steps missing
  std::string e = error_of([&] { sysid::extract_segment(table_of(csv.str()), request()); });
  EXPECT_NE(e.find("a gap of 0.11 s"), std::string::npos) << e;
  EXPECT_NE(e.find("after t = 0.49 s"), std::string::npos) << e;
}

// ---- Models and simulation ------------------------------------------------------------------

std::vector<double> step(size_t n, size_t at, double height = 1.0) {
  std::vector<double> u(n, 0.0);
  for (size_t k = at; k < n; ++k) u[k] = height;
  return u;
}

TEST(Simulate, FirstOrderStepWithAFractionalDelayIsExact) {
  const TransferFunction tf{{12.0}, {1.0, 4.0}, 0.0237};
  const double dt = 0.01;
  const std::vector<double> y = sysid::simulate(tf, step(200, 10), dt, InputHold::kZeroOrder);
  for (size_t k = 0; k < y.size(); ++k) {
    const double t = k * dt - 0.1 - 0.0237;  // the held step starts at 0.1 s
    const double expect = t >= 0 ? 3.0 * (1.0 - std::exp(-4.0 * t)) : 0.0;
    ASSERT_NEAR(y[k], expect, 1e-10) << "k = " << k;
  }
}

TEST(Simulate, SecondOrderBandPassStepMatchesTheClosedForm) {
  // The paper's roll model: a step of b s / (s^2 + 2 sigma s + wn^2) is b/wd e^(-sigma t) sin(wd t).
  const TransferFunction tf = synth::roll();
  const double dt = 0.01, sigma = 3.894 / 2, wd = std::sqrt(3.967 - sigma * sigma);
  const std::vector<double> y = sysid::simulate(tf, step(800, 50, 0.1), dt, InputHold::kZeroOrder);
  for (size_t k = 0; k < y.size(); ++k) {
    const double t = k * dt - 0.5 - 0.197;
    const double expect = t >= 0 ? 0.1 * 2.305 / wd * std::exp(-sigma * t) * std::sin(wd * t) : 0.0;
    ASSERT_NEAR(y[k], expect, 1e-10) << "k = " << k;
  }
}

TEST(Simulate, SampledHoldInterpolatesARampLinearly) {
  // a/(s+a) on the ramp r (t - t0)+: r (t' - (1 - e^(-a t'))/a), t' = t - t0 - tau.
  const TransferFunction tf{{4.0}, {1.0, 4.0}, 0.015};
  const double dt = 0.01, r = 2.0, t0 = 0.2;
  std::vector<double> u(300);
  for (size_t k = 0; k < u.size(); ++k) u[k] = r * std::max(0.0, k * dt - t0);
  const std::vector<double> y = sysid::simulate(tf, u, dt, InputHold::kSampled);
  for (size_t k = 0; k < y.size(); ++k) {
    const double t = k * dt - t0 - 0.015;
    const double expect = t >= 0 ? r * (t - (1.0 - std::exp(-4.0 * t)) / 4.0) : 0.0;
    ASSERT_NEAR(y[k], expect, 1e-10) << "k = " << k;
  }
}

TEST(Simulate, ProperModelFeedsThroughAndAWholeStepDelayShifts) {
  // (s + 3)/(s + 1): step response 3 - 2 e^(-t), 1 at the instant of the step.
  const TransferFunction tf{{1.0, 3.0}, {1.0, 1.0}, 0.02};
  const double dt = 0.01;
  const std::vector<double> y = sysid::simulate(tf, step(100, 5), dt, InputHold::kZeroOrder);
  for (size_t k = 0; k < y.size(); ++k) {
    const double t = k * dt - 0.05 - 0.02;
    const double expect = t >= -1e-12 ? 3.0 - 2.0 * std::exp(-t) : 0.0;
    ASSERT_NEAR(y[k], expect, 1e-10) << "k = " << k;
  }
  // A pure gain with a 3-step delay; before the record the input is taken as u[0].
  const TransferFunction gain{{2.0}, {1.0}, 0.03};
  const std::vector<double> u{5, 1, 2, 3, 4, 6};
  const std::vector<double> g = sysid::simulate(gain, u, dt, InputHold::kZeroOrder);
  const std::vector<double> expect{10, 10, 10, 10, 2, 4};
  for (size_t k = 0; k < u.size(); ++k) EXPECT_NEAR(g[k], expect[k], 1e-12);
}

TEST(Simulate, StartsInEquilibriumWithTheFirstInput) {
  const TransferFunction tf{{12.0}, {1.0, 4.0}, 0.1};
  const std::vector<double> y = sysid::simulate(tf, std::vector<double>(50, 1.5), 0.01, InputHold::kSampled);
  for (double v : y) EXPECT_NEAR(v, 4.5, 1e-12);
}

TEST(Model, RootsAndChecks) {
  // (s + 1)(s + 2)(s^2 + 2 s + 5) = s^4 + 5 s^3 + 13 s^2 + 19 s + 10
  const std::vector<std::complex<double>> r = sysid::roots({1, 5, 13, 19, 10});
  ASSERT_EQ(r.size(), 4u);
  const std::vector<std::complex<double>> expect{{-1, 0}, {-2, 0}, {-1, 2}, {-1, -2}};
  for (const auto& e : expect) {
    double nearest = INFINITY;
    for (const auto& q : r) nearest = std::min(nearest, std::abs(q - e));
    EXPECT_LT(nearest, 1e-9) << e;
  }
  EXPECT_TRUE(sysid::roots({3.0}).empty());
  EXPECT_NE(error_of([] { sysid::check_model({{1.0}, {2.0, 1.0}, 0}); }).find("monic"), std::string::npos);
  EXPECT_NE(error_of([] {
              sysid::check_model({{1.0, 0, 0}, {1.0, 1.0}, 0});
            }).find("not realizable"),
            std::string::npos);
  EXPECT_NE(error_of([] { sysid::check_model({{1.0}, {1.0, 1.0}, -0.1}); }).find("delay"), std::string::npos);
  EXPECT_NE(error_of([] { sysid::check_model({{NAN}, {1.0, 1.0}, 0}); }).find("not finite"), std::string::npos);
  const std::complex<double> h = TransferFunction{{2.305, 0.0}, {1.0, 3.894, 3.967}, 0.197}.response(2.0);
  const std::complex<double> s(0, 2.0);
  const std::complex<double> direct = 2.305 * s / (s * s + 3.894 * s + 3.967) * std::exp(-0.197 * s);
  EXPECT_NEAR(std::abs(h - direct), 0.0, 1e-12);
}

// ---- Frequency response ---------------------------------------------------------------------

TEST(FrequencyResponse, RandomErrorIsBendatAndPiersol) {
  EXPECT_NEAR(sysid::random_error(0.8, 10), 0.1118, 1e-4);  // sqrt(0.2)/(sqrt(0.8) sqrt(20))
  EXPECT_NEAR(sysid::random_error(0.6, 5), 0.2582, 1e-4);
  EXPECT_EQ(sysid::random_error(1.0, 3), 0.0);
  EXPECT_TRUE(std::isinf(sysid::random_error(0.0, 3)));
  // Few averages: coherence (11 * 0.8 - 1) / 10 = 0.78 and 10 averages.
  EXPECT_NEAR(sysid::random_error_few_averages(0.8, 11), std::sqrt(0.22) / (std::sqrt(0.78) * std::sqrt(20.0)), 1e-12);
  EXPECT_TRUE(std::isinf(sysid::random_error_few_averages(0.25, 4)));  // 1/n: no coherence at all
  EXPECT_TRUE(std::isinf(sysid::random_error_few_averages(0.9, 1)));
}

TEST(FrequencyResponse, GainWithOutputNoiseGivesTheSnrCoherenceAndCalibratedErrors) {
  // y = 2 u + n with white u and n of unit variance: H = 2 (6.02 dB, 0 deg), coherence
  // 4 / (4 + 1) = 0.8, and the scatter of |H| and phase about the truth is the random error.
  double coh = 0, mag = 0, phase = 0, err_mag = 0, err_phase = 0, psd = 0;
  int count = 0, all = 0;
  for (unsigned seed = 1; seed <= 8; ++seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    std::vector<double> u(6000), y(6000);
    for (size_t i = 0; i < u.size(); ++i) {
      u[i] = n(rng);
      y[i] = 2.0 * u[i] + n(rng);
    }
    sysid::FrequencyResponseOptions o;
    o.hold = InputHold::kSampled;
    const sysid::FrequencyResponse fr = sysid::estimate_frequency_response(u, y, 0.01, o);
    for (size_t i = 0; i < fr.w_rad_s.size(); ++i) {
      if (fr.w_rad_s[i] >= 5) {
        // Means where the short windows give many independent frequencies (neighbouring
        // low-frequency points share their few averages).
        coh += fr.coherence[i];
        mag += fr.magnitude_db[i];
        phase += std::arg(fr.h[i]) * 180 / kPi;
        ++count;
      }
      const double em = (std::abs(fr.h[i]) / 2.0 - 1.0) / fr.random_error[i];
      const double ep = std::arg(fr.h[i]) / fr.random_error[i];
      err_mag += em * em;
      err_phase += ep * ep;
      psd += fr.gxx[i];
      ++all;
    }
  }
  EXPECT_NEAR(coh / count, 0.8, 0.03);
  // Neighbouring frequencies are correlated (about 30 independent ones per record above
  // 5 rad/s): the standard deviations of these means are about 0.05 dB and 0.3 deg.
  EXPECT_NEAR(mag / count, 20 * std::log10(2.0), 0.2);
  EXPECT_NEAR(phase / count, 0.0, 1.0);
  // Mean squared error in units of the reported random error: 1 if calibrated.
  EXPECT_GT(err_mag / all, 0.7);
  EXPECT_LT(err_mag / all, 1.5);
  EXPECT_GT(err_phase / all, 0.7);
  EXPECT_LT(err_phase / all, 1.5);
  // Unit white noise at dt = 0.01 s: one-sided density dt / pi per rad/s.
  EXPECT_NEAR(psd / all, 0.01 / kPi, 0.1 * 0.01 / kPi);
}

TEST(FrequencyResponse, ZeroOrderHoldCorrectionRecoversTheContinuousResponse) {
  // A held random command through 10/(s+10) e^(-0.05 s), no noise. Up to 30 rad/s (a
  // twentieth of the sample rate), where aliasing of the sampled output stays below 0.05 dB.
  const TransferFunction tf{{10.0}, {1.0, 10.0}, 0.05};
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> u(8000);
  for (double& v : u) v = n(rng);
  const std::vector<double> y = sysid::simulate(tf, u, 0.01, InputHold::kZeroOrder);
  sysid::FrequencyResponseOptions o;
  const sysid::FrequencyResponse zoh = sysid::estimate_frequency_response(u, y, 0.01, o);
  o.hold = InputHold::kSampled;
  const sysid::FrequencyResponse raw = sysid::estimate_frequency_response(u, y, 0.01, o);
  int checked = 0;
  double mean_abs_db = 0;
  for (size_t i = 0; i < zoh.w_rad_s.size(); ++i) {
    const double w = zoh.w_rad_s[i];
    if (w < 0.5 || w > 30) continue;
    // Within three of its own random errors of the continuous model (the windows cut the
    // delayed response, which leaves some incoherent output even without noise)...
    const std::complex<double> t = tf.response(w);
    const double eps = zoh.random_error[i];
    const double ddb = zoh.magnitude_db[i] - 20 * std::log10(std::abs(t));
    EXPECT_LT(std::fabs(ddb), std::max(0.1, 3 * 8.686 * eps)) << "w = " << w;
    double dp = zoh.phase_deg[i] - std::arg(t) * 180 / kPi;
    dp -= 360 * std::round(dp / 360);
    EXPECT_LT(std::fabs(dp), std::max(0.6, 3 * 57.3 * eps)) << "w = " << w;
    EXPECT_GT(zoh.coherence[i], 0.95);
    mean_abs_db += std::fabs(ddb);
    // ...and exactly the hold's exp(-jw dt/2) sin(w dt/2)/(w dt/2) apart from the raw estimate.
    const double x = 0.5 * w * 0.01;
    double dr = raw.phase_deg[i] - zoh.phase_deg[i];
    dr -= 360 * std::round(dr / 360);
    EXPECT_NEAR(dr, -x * 180 / kPi, 1e-9) << "w = " << w;
    EXPECT_NEAR(raw.magnitude_db[i] - zoh.magnitude_db[i], 20 * std::log10(std::sin(x) / x), 1e-9);
    EXPECT_EQ(raw.coherence[i], zoh.coherence[i]);
    ++checked;
  }
  EXPECT_LT(mean_abs_db / checked, 0.15);
  EXPECT_GT(checked, 40);
}

TEST(FrequencyResponse, CompositeTakesLongWindowsLowAndShortWindowsHigh) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> u(6000), y(6000);
  for (size_t i = 0; i < u.size(); ++i) {
    u[i] = n(rng);
    y[i] = u[i] + 0.5 * n(rng);
  }
  const sysid::FrequencyResponse fr = sysid::estimate_frequency_response(u, y, 0.01, {});
  ASSERT_EQ(fr.windows_s.size(), 5u);
  EXPECT_NEAR(fr.windows_s.front(), 30.0, 1e-9);  // half the 60 s record
  EXPECT_NEAR(fr.windows_s.back(), 5.0, 1e-9);
  EXPECT_GT(fr.averages.back(), 4 * fr.averages.front());
  EXPECT_EQ(fr.window.front(), 0);
  EXPECT_EQ(fr.window.back(), 4);
  EXPECT_NEAR(fr.w_rad_s.front(), 4 * kPi / 30.0, 1e-9);  // two periods in the longest window
  EXPECT_NEAR(fr.w_rad_s.back(), 0.5 * kPi / 0.01, 1e-9);
}

TEST(FrequencyResponse, RefusesWindowsThatDoNotFitAndBadSignals) {
  std::vector<double> u(1000), y(1000);
  for (size_t i = 0; i < u.size(); ++i) u[i] = y[i] = std::sin(0.1 * i);
  sysid::FrequencyResponseOptions o;
  o.windows_s = {20.0};
  EXPECT_NE(error_of([&] { sysid::estimate_frequency_response(u, y, 0.01, o); }).find("longer than the 10 s record"),
            std::string::npos);
  o.windows_s = {9.0};
  EXPECT_NE(error_of([&] { sysid::estimate_frequency_response(u, y, 0.01, o); }).find("only once"), std::string::npos);
  o.windows_s = {0.1};
  EXPECT_NE(error_of([&] { sysid::estimate_frequency_response(u, y, 0.01, o); }).find("shorter than 16"),
            std::string::npos);
  y[10] = NAN;
  EXPECT_NE(error_of([&] { sysid::estimate_frequency_response(u, y, 0.01, {}); }).find("not finite"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              sysid::estimate_frequency_response({1, 2}, {1, 2}, 0.01, {});
            }).find("at least 64"),
            std::string::npos);
}

// ---- Fit ------------------------------------------------------------------------------------

// The exact response of a model on a log grid, coherence `coh` everywhere.
sysid::FrequencyResponse exact_response(const TransferFunction& tf, double w0, double w1, double coh = 1.0) {
  sysid::FrequencyResponse fr;
  double prev = 0;
  for (int i = 0; i < 70; ++i) {
    const double w = w0 * std::pow(w1 / w0, i / 69.0);
    const std::complex<double> h = tf.response(w);
    double ph = std::arg(h) * 180 / kPi;
    if (i > 0) ph += 360 * std::round((prev - ph) / 360);
    prev = ph;
    fr.w_rad_s.push_back(w);
    fr.h.push_back(h);
    fr.magnitude_db.push_back(20 * std::log10(std::abs(h)));
    fr.phase_deg.push_back(ph);
    fr.coherence.push_back(coh);
    fr.random_error.push_back(0);
    fr.gxx.push_back(1);
    fr.gyy.push_back(1);
    fr.window.push_back(0);
  }
  fr.dt_s = 0.01;
  return fr;
}

void expect_model_near(const TransferFunction& got, const TransferFunction& want, double rel, double delay_s) {
  ASSERT_EQ(got.num.size(), want.num.size());
  ASSERT_EQ(got.den.size(), want.den.size());
  for (size_t i = 0; i < want.num.size(); ++i) {
    if (want.num[i] == 0) {
      EXPECT_NEAR(got.num[i], 0.0, 1e-12);
    } else {
      EXPECT_NEAR(got.num[i] / want.num[i], 1.0, rel) << "num[" << i << "] = " << got.num[i];
    }
  }
  for (size_t i = 0; i < want.den.size(); ++i) {
    EXPECT_NEAR(got.den[i] / want.den[i], 1.0, rel) << "den[" << i << "] = " << got.den[i];
  }
  EXPECT_NEAR(got.delay_s, want.delay_s, delay_s);
}

struct ExactCase {
  const char* name;
  TransferFunction tf;
  std::vector<std::pair<std::string, double>> fixed;
  double w0, w1;
};

TEST(Fit, RecoversExactResponsesWithoutAnInitialGuess) {
  const std::vector<ExactCase> cases = {
      {"roll", synth::roll(), {{"b0", 0.0}}, 0.5, 25},
      {"pitch", synth::pitch(), {{"b0", 0.0}}, 0.5, 25},
      {"yaw", synth::yaw(), {}, 1, 40},
      {"first order", {{8.0}, {1.0, 5.0}, 0.03}, {}, 0.3, 30},
      {"third order", {{50.0}, {1.0, 5.0, 31.0, 75.0}, 0.1}, {}, 0.3, 30},  // (s+3)(s^2+2s+25)
  };
  for (const ExactCase& c : cases) {
    SCOPED_TRACE(c.name);
    sysid::FitOptions o;
    o.num_order = c.tf.num_order();
    o.den_order = c.tf.den_order();
    o.fit_delay = true;
    o.fixed = c.fixed;
    o.w_min_rad_s = c.w0;
    o.w_max_rad_s = c.w1;
    const sysid::FitResult r = sysid::fit_transfer_function(exact_response(c.tf, c.w0, c.w1), o);
    ASSERT_FALSE(r.refused) << r.refusal;
    expect_model_near(r.model, c.tf, 1e-6, 1e-7);
    EXPECT_LT(r.cost_J, 1e-8);
    EXPECT_EQ(r.quality, "good");
    EXPECT_EQ(r.points_used, 70);
  }
}

TEST(Fit, CostIsCifersFormula) {
  // Coherence 1: W = (1.58 (1 - e^-1))^2 = 0.997502. A model 1 dB high everywhere costs 20 W;
  // a measured phase 10 deg off costs 20 W 0.01745 100.
  const TransferFunction tf = synth::pitch();
  sysid::FrequencyResponse fr = exact_response(tf, 0.5, 20);
  const std::vector<bool> all(fr.w_rad_s.size(), true);
  TransferFunction high = tf;
  for (double& c : high.num) c *= std::pow(10.0, 1.0 / 20.0);
  EXPECT_NEAR(sysid::cifer_cost(fr, all, high), 20 * 0.997502, 1e-4);
  for (double& p : fr.phase_deg) p += 10.0;
  EXPECT_NEAR(sysid::cifer_cost(fr, all, tf), 20 * 0.997502 * 0.01745 * 100, 1e-3);
  // Coherence 0.6 weighs (1.58 (1 - e^-0.6))^2 = 0.508198.
  for (double& g : fr.coherence) g = 0.6;
  EXPECT_NEAR(sysid::cifer_cost(fr, all, tf), 20 * 0.508198 * 0.01745 * 100, 1e-3);
  // Only the marked frequencies count, and J is normalized by their number.
  std::vector<bool> some(fr.w_rad_s.size(), false);
  some[3] = some[40] = true;
  EXPECT_NEAR(sysid::cifer_cost(fr, some, tf), 20 * 0.508198 * 0.01745 * 100, 1e-3);
}

TEST(Fit, CramerRaoBoundsMatchANumericalHessianOfJ) {
  // At an exact fit the Gauss-Newton Hessian is the Hessian of J: compare with central second
  // differences of cifer_cost in the raw parameters (b1, a1, a0, tau).
  const TransferFunction tf = synth::roll();
  const sysid::FrequencyResponse fr = exact_response(tf, 0.5, 25, 0.9);
  sysid::FitOptions o;
  o.num_order = 1;
  o.den_order = 2;
  o.fit_delay = true;
  o.fixed = {{"b0", 0.0}};
  const sysid::FitResult r = sysid::fit_transfer_function(fr, o);
  ASSERT_FALSE(r.refused);
  const std::vector<double> theta{2.305, 3.894, 3.967, 0.197};
  auto cost = [&](const std::vector<double>& p) {
    return sysid::cifer_cost(fr, r.used, TransferFunction{{p[0], 0.0}, {1.0, p[1], p[2]}, p[3]});
  };
  Eigen::Matrix4d h;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      const double hi = 1e-4 * std::fabs(theta[i]), hj = 1e-4 * std::fabs(theta[j]);
      auto at = [&](double di, double dj) {
        std::vector<double> p = theta;
        p[i] += di;
        p[j] += dj;
        return cost(p);
      };
      h(i, j) = (at(hi, hj) - at(hi, -hj) - at(-hi, hj) + at(-hi, -hj)) / (4 * hi * hj);
    }
  }
  const Eigen::Matrix4d inv = h.inverse();
  const char* names[] = {"b1", "a1", "a0", "tau"};
  for (int i = 0; i < 4; ++i) {
    const auto p = std::find_if(r.parameters.begin(), r.parameters.end(),
                                [&](const sysid::Parameter& q) { return q.name == names[i]; });
    ASSERT_NE(p, r.parameters.end()) << names[i];
    EXPECT_NEAR(p->cr_bound / std::sqrt(inv(i, i)), 1.0, 0.01) << names[i];
    EXPECT_NEAR(p->insensitivity / (1.0 / std::sqrt(h(i, i))), 1.0, 0.01) << names[i];
  }
  const auto b0 =
      std::find_if(r.parameters.begin(), r.parameters.end(), [](const sysid::Parameter& q) { return q.name == "b0"; });
  ASSERT_NE(b0, r.parameters.end());
  EXPECT_TRUE(b0->fixed);
  EXPECT_EQ(b0->value, 0.0);
}

TEST(Fit, RefusesNoiseOnlyData) {
  // The firmware's chirp on the input, an output that ignores it.
  synth::Log log = synth::chirp_log(synth::roll(), synth::roll_pitch_sweep(), 0.0, 1);
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 0.005);
  for (double& y : log.y) y = n(rng);
  const sysid::FrequencyResponse fr = sysid::estimate_frequency_response(log.u, log.y, synth::kDt, {});
  sysid::FitOptions o;
  o.num_order = 1;
  o.den_order = 2;
  o.fit_delay = true;
  o.fixed = {{"b0", 0.0}};
  const sysid::FitResult r = sysid::fit_transfer_function(fr, o);
  EXPECT_TRUE(r.refused);
  EXPECT_EQ(r.quality, "refused");
  EXPECT_LT(r.coherence_mean, 0.3);
  EXPECT_NE(r.refusal.find("not explained by the input"), std::string::npos) << r.refusal;
  // The automatic band follows the sweep (0.5..25 rad/s) within the longest window's resolution.
  EXPECT_LT(r.band_lo_rad_s, 0.55);
  EXPECT_GT(r.band_hi_rad_s, 24.0);
  EXPECT_LT(r.band_hi_rad_s, 40.0);
}

TEST(Fit, OptionErrors) {
  const sysid::FrequencyResponse fr = exact_response(synth::roll(), 0.5, 25);
  sysid::FitOptions o;
  o.num_order = 1;
  o.den_order = 2;
  o.fixed = {{"c1", 0.0}};
  EXPECT_NE(
      error_of([&] { sysid::fit_transfer_function(fr, o); }).find("--fix c1: no such parameter (b0..b1, a0..a1, tau)"),
      std::string::npos);
  o.fixed = {{"a2", 1.0}};
  EXPECT_NE(error_of([&] { sysid::fit_transfer_function(fr, o); }).find("no such parameter"), std::string::npos);
  o.fixed = {{"b0", 0}, {"b1", 1}, {"a0", 1}, {"a1", 1}};
  EXPECT_NE(error_of([&] { sysid::fit_transfer_function(fr, o); }).find("every parameter is fixed"), std::string::npos);
  o.fixed.clear();
  o.num_order = 3;
  EXPECT_NE(error_of([&] { sysid::fit_transfer_function(fr, o); }).find("not realizable"), std::string::npos);
  o.num_order = 1;
  o.w_min_rad_s = 100;
  o.w_max_rad_s = 200;
  EXPECT_NE(error_of([&] {
              sysid::fit_transfer_function(fr, o);
            }).find("no frequency of the response lies between 100 and 200 rad/s"),
            std::string::npos);
  o.w_min_rad_s = 10;
  o.w_max_rad_s = 5;
  EXPECT_NE(error_of([&] { sysid::fit_transfer_function(fr, o); }).find("--wmax must be above"), std::string::npos);
}

sysid::FitResult fit_log(const synth::Log& log, int n, int m, bool delay, double w0, double w1,
                         std::vector<std::pair<std::string, double>> fixed = {}) {
  const sysid::FrequencyResponse fr = sysid::estimate_frequency_response(log.u, log.y, synth::kDt, {});
  sysid::FitOptions o;
  o.num_order = n;
  o.den_order = m;
  o.fit_delay = delay;
  o.w_min_rad_s = w0;
  o.w_max_rad_s = w1;
  o.fixed = std::move(fixed);
  return sysid::fit_transfer_function(fr, o);
}

TEST(Fit, SystemWithoutDelay) {
  TransferFunction tf = synth::pitch();
  tf.delay_s = 0;
  const synth::Log log = synth::chirp_log(tf, synth::roll_pitch_sweep(), 0.005, 21);
  const sysid::FitResult with = fit_log(log, 1, 2, true, 0.7, 25, {{"b0", 0.0}});
  ASSERT_FALSE(with.refused) << with.refusal;
  expect_model_near(with.model, tf, 0.05, 0.005);
  EXPECT_GE(with.model.delay_s, 0.0);
  const sysid::FitResult without = fit_log(log, 1, 2, false, 0.7, 25, {{"b0", 0.0}});
  ASSERT_FALSE(without.refused) << without.refusal;
  expect_model_near(without.model, tf, 0.05, 0.0);
  EXPECT_LE(without.cost_J, sysid::kGoodCost);
  for (const sysid::Parameter& p : without.parameters) EXPECT_NE(p.name, "tau");
}

TEST(Fit, FirstOrderSystemWithDelay) {
  // A motor-like lag, 8/(s + 5) e^(-0.03 s), swept 0.3..30 rad/s.
  const TransferFunction tf{{8.0}, {1.0, 5.0}, 0.03};
  chirp::SweepConfig c;
  c.w_min_rad_s = 0.3f;
  c.w_max_rad_s = 30.0f;
  c.sweep_s = 60.0f;
  c.amplitude = 0.1f;
  const synth::Log log = synth::chirp_log(tf, c, 0.005, 31);
  const sysid::FitResult r = fit_log(log, 0, 1, true, 0.5, 30);
  ASSERT_FALSE(r.refused) << r.refusal;
  expect_model_near(r.model, tf, 0.05, 0.005);
  EXPECT_GT(r.coherence_mean, 0.8);
  EXPECT_LE(r.cost_J, sysid::kGoodCost);
  ASSERT_EQ(r.poles.size(), 1u);
  EXPECT_NEAR(r.poles[0].real(), -5.0, 0.25);
}

TEST(Fit, ThePaperModelsFromChirpLogsWithNoise) {
  // The library path; the CLI test repeats this through CSV files.
  struct Case {
    const char* name;
    TransferFunction tf;
    chirp::SweepConfig sweep;
    double noise, w0, w1;
    std::vector<std::pair<std::string, double>> fixed;
  };
  const std::vector<Case> cases = {
      {"roll", synth::roll(), synth::roll_pitch_sweep(), 0.005, 0.7, 25, {{"b0", 0.0}}},
      {"pitch", synth::pitch(), synth::roll_pitch_sweep(), 0.005, 0.7, 25, {{"b0", 0.0}}},
      {"yaw", synth::yaw(), synth::yaw_sweep(), 0.01, 1, 40, {}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const synth::Log log = synth::chirp_log(c.tf, c.sweep, c.noise, 1);
    const sysid::FitResult r = fit_log(log, 1, 2, true, c.w0, c.w1, c.fixed);
    ASSERT_FALSE(r.refused) << r.refusal;
    expect_model_near(r.model, c.tf, 0.05, 0.005);
    EXPECT_GT(r.coherence_mean, 0.8);
    EXPECT_LE(r.cost_J, sysid::kGoodCost);
    for (const sysid::Parameter& p : r.parameters) {
      if (!p.fixed) {
        EXPECT_LT(p.cr_bound, 0.2 * std::fabs(p.value)) << p.name;
      }
    }
    EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  }
}

// ---- Validation -----------------------------------------------------------------------------

sysid::Segment segment_of(const synth::Log& log) {
  sysid::Segment s;
  s.t_s = log.t;
  s.input = log.u;
  s.output = log.y;
  s.dt_s = synth::kDt;
  return s;
}

TEST(Validate, GainErrorGivesTheHandComputedMetrics) {
  // y = u over whole periods of a sine; a model 1.5 times too large predicts 1.5 u:
  // e = -0.5 u, Theil = 0.5 / (1 + 1.5) = 0.2, NRMSE = 0.5, peak error 0.5.
  synth::Log log;
  for (int k = 0; k < 400; ++k) {
    log.t.push_back(k * 0.01);
    log.u.push_back(std::sin(2 * kPi * k / 200.0));
    log.y.push_back(log.u.back());
  }
  const sysid::Validation v = sysid::validate({{1.5}, {1.0}, 0.0}, segment_of(log), InputHold::kZeroOrder, 0.0);
  EXPECT_NEAR(v.output_bias, 0.0, 1e-12);
  EXPECT_NEAR(v.theil, 0.2, 1e-9);
  EXPECT_NEAR(v.nrmse, 0.5, 1e-9);
  EXPECT_NEAR(v.peak_error, 0.5, 1e-9);
  EXPECT_NEAR(v.rms_error, 0.5 / std::sqrt(2.0), 1e-9);
}

TEST(Validate, ThePaperRollModelOnADoublet) {
  // Trim 0.05 rad of setpoint and 0.03 rad of roll angle, output noise 0.005 rad.
  const double noise = 0.005;
  const synth::Log log = synth::doublet_log(synth::roll(), 0.1f, 1.0f, 8.0, noise, 41, 0.05, 0.03);
  const sysid::Validation v = sysid::validate(synth::roll(), segment_of(log), InputHold::kZeroOrder);
  EXPECT_NEAR(v.input_trim, 0.05, 1e-12);
  EXPECT_NEAR(v.output_bias, 0.03, 0.003);
  double y2 = 0, p2 = 0;
  for (size_t i = 0; i < v.t_s.size(); ++i) {
    y2 += (v.measured[i] - 0.03) * (v.measured[i] - 0.03);
    p2 += (v.predicted[i] - v.output_bias) * (v.predicted[i] - v.output_bias);
  }
  const double n = (double)v.t_s.size();
  // With the true model the error is the noise: U = sigma / (rms y + rms yhat).
  const double expect = noise / (std::sqrt(y2 / n) + std::sqrt(p2 / n));
  EXPECT_NEAR(v.theil, expect, 0.2 * expect);
  EXPECT_LT(v.theil, 0.15);
  EXPECT_NEAR(v.rms_error, noise, 0.1 * noise);
  EXPECT_LT(v.peak_error, 5 * noise);
  // A model without the delay is visibly worse.
  TransferFunction late = synth::roll();
  late.delay_s = 0;
  const sysid::Validation w = sysid::validate(late, segment_of(log), InputHold::kZeroOrder);
  EXPECT_GT(w.theil, 2 * v.theil);
}

// ---- Reports --------------------------------------------------------------------------------

TEST(Report, JsonRoundTripAndRefusal) {
  const sysid::FrequencyResponse fr = exact_response(synth::yaw(), 1, 40);
  sysid::FitOptions o;
  o.num_order = 1;
  o.den_order = 2;
  o.fit_delay = true;
  const sysid::FitResult r = sysid::fit_transfer_function(fr, o);
  const nlohmann::json j = sysid::to_json(fr, r);
  for (const char* key : {"num", "den", "delay_s", "cost_J", "coherence_mean", "frequencies_rad_s", "magnitude_db",
                          "phase_deg", "coherence"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["frequencies_rad_s"].size(), fr.w_rad_s.size());
  InputHold hold = InputHold::kSampled;
  const TransferFunction back = sysid::model_from_json(nlohmann::json::parse(j.dump()), &hold);
  EXPECT_EQ(hold, InputHold::kZeroOrder);
  expect_model_near(back, synth::yaw(), 1e-6, 1e-7);
  EXPECT_EQ(sysid::describe({{2.305, 0.0}, {1.0, 3.894, 3.967}, 0.197}),
            "(2.305 s) / (s^2 + 3.894 s + 3.967) e^(-0.197 s)");
  EXPECT_EQ(sysid::describe({{-1.0, 2.0}, {1.0, -1.0}, 0}), "(-s + 2) / (s - 1)");
  nlohmann::json refused = j;
  refused["refused"] = true;
  refused["refusal"] = "too little coherence";
  EXPECT_NE(error_of([&] { sysid::model_from_json(refused); }).find("refused (too little coherence)"),
            std::string::npos);
  nlohmann::json broken = j;
  broken["num"] = "x";
  EXPECT_NE(error_of([&] { sysid::model_from_json(broken); }).find("must be numbers"), std::string::npos);
}

}  // namespace
