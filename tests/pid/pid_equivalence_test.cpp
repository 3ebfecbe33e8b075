// SPDX-License-Identifier: BSD-3-Clause
// Randomized equivalence: the float library against a plain double-precision implementation of
// the same equations written straight from the continuous-gain form (Ki Ts and Td / Ts inside
// the step, the direction as a sign on every term), driven through random gains, limits,
// sample times, retunes, direction and mode switches, integral holds and input sequences.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "pid.h"

namespace {

struct ReferencePid {
  double kp = 0, ki = 0, td = 0, ts = 0.01, lo = -1, hi = 1, fc = 0;
  double sign = 1;  // DIRECT +1, REVERSE -1
  bool p_on_m = false, d_flipped = false, hold = false, automatic = true;
  double integral = 0, y_prev = 0, d_f = 0, out = 0;
  bool primed = false;

  double clamp(double v) const { return std::min(hi, std::max(lo, v)); }
  void to_automatic() {
    if (!automatic) {
      integral = hold ? 0 : clamp(out);
      d_f = 0;
      primed = false;
    }
    automatic = true;
  }
  void limits(double l, double h) {
    lo = l;
    hi = h;
    if (automatic) {
      out = clamp(out);
      integral = clamp(integral);
    }
  }
  double step(double sp, double y) {
    if (!automatic) return out;
    if (!primed) {
      y_prev = y;
      primed = true;
    }
    double e = sp - y;
    double dy = y - y_prev;
    if (hold) {
      integral = 0;
    } else {
      integral += sign * ki * ts * e;
      if (p_on_m) integral -= sign * kp * dy;
      integral = clamp(integral);
    }
    double a = fc > 0 ? 1.0 - std::exp(-2.0 * M_PI * fc * ts) : 1.0;
    d_f += a * (dy - d_f);
    double u = integral + (p_on_m ? 0.0 : sign * kp * e) - (d_flipped ? -1.0 : 1.0) * sign * (td / ts) * d_f;
    out = clamp(u);
    y_prev = y;
    return out;
  }
};

TEST(PidEquivalence, MatchesAPlainReferenceOverRandomRuns) {
  std::mt19937 rng(20150601);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int compared = 0;
  double worst = 0;
  for (int run = 0; run < 400; ++run) {
    ReferencePid ref;
    pid::Pid dut;
    auto pick_gains = [&]() {
      ref.kp = (float)(5.0 * u01(rng));
      ref.ki = (float)(u01(rng) < 0.3 ? 0.0 : 5.0 * u01(rng));
      ref.td = (float)(u01(rng) < 0.3 ? 0.0 : 0.05 * u01(rng));
      ref.p_on_m = u01(rng) < 0.25;
      ASSERT_TRUE(dut.set_tunings((float)ref.kp, (float)ref.ki, (float)ref.td,
                                  ref.p_on_m ? pid::ProportionalOn::kMeasurement : pid::ProportionalOn::kError));
    };
    auto pick_ts = [&]() {
      ref.ts = (float)(0.005 + 0.045 * u01(rng));
      ASSERT_TRUE(dut.set_sample_time((float)ref.ts));
    };
    auto pick_limits = [&]() {
      double l = (float)(-0.5 - 3.0 * u01(rng));
      double h = (float)(0.5 + 3.0 * u01(rng));
      ref.limits(l, h);
      ASSERT_TRUE(dut.set_output_limits((float)l, (float)h));
    };
    pick_gains();
    pick_ts();
    pick_limits();
    if (u01(rng) < 0.5) {
      ref.fc = (float)(2.0 + 20.0 * u01(rng));
      ASSERT_TRUE(dut.set_derivative_cutoff((float)ref.fc));
    }
    ref.d_flipped = u01(rng) < 0.2;
    dut.set_derivative_sign(ref.d_flipped ? pid::DerivativeSign::kPaperFlipped : pid::DerivativeSign::kStandard);

    double y = 0, sp = 0;
    double scale = std::max(std::fabs(ref.lo), std::fabs(ref.hi));
    for (int k = 0; k < 300; ++k) {
      double event = u01(rng);
      if (event < 0.01) {
        pick_gains();
      } else if (event < 0.02) {
        pick_ts();
      } else if (event < 0.03) {
        pick_limits();
        scale = std::max(scale, std::max(std::fabs(ref.lo), std::fabs(ref.hi)));
      } else if (event < 0.04) {
        ref.sign = -ref.sign;
        dut.set_direction(ref.sign > 0 ? pid::Direction::kDirect : pid::Direction::kReverse);
      } else if (event < 0.05) {
        ref.hold = !ref.hold;
        if (ref.hold) ref.integral = 0;
        dut.set_integral_hold(ref.hold);
      } else if (event < 0.06) {
        if (ref.automatic) {
          ref.automatic = false;
          dut.set_mode(pid::Mode::kManual);
          double m = (float)(ref.lo + (ref.hi - ref.lo) * u01(rng));
          ref.out = m;
          dut.set_manual_output((float)m);
        } else {
          ref.to_automatic();
          dut.set_mode(pid::Mode::kAutomatic);
        }
      }
      if (u01(rng) < 0.05) sp = (float)(2.0 * u01(rng) - 1.0);  // setpoint steps
      y = (float)(y + 0.05 * (u01(rng) - 0.5));                 // a wandering measurement
      double want = ref.step(sp, y);
      double got = dut.compute((float)sp, (float)y);
      double err = std::fabs(got - want);
      worst = std::max(worst, err / scale);
      ASSERT_LE(err, 2e-4 * scale) << "run " << run << " step " << k;
      ++compared;
    }
  }
  std::printf("pid equivalence: %d samples compared, worst |float - double| = %.3g of the output range\n", compared,
              worst);
}

}  // namespace
