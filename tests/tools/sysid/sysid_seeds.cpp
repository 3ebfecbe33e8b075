// SPDX-License-Identifier: BSD-3-Clause
// The spread behind the fixed-seed tests: each of the paper's models swept as in the tests
// (synth.h), fitted over N noise seeds (default 30; argv[1] overrides), worst coefficient error
// and delay error printed as median / 90th percentile / worst. Built with the tests, run by hand
// (build/host/tests/tools/sysid/sysid_seeds): about 10 s.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "synth.h"

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 30;
  struct Case {
    const char* name;
    sysid::TransferFunction tf;
    chirp::SweepConfig sweep;
    double noise, w0, w1;
    std::vector<std::pair<std::string, double>> fixed;
  };
  const std::vector<Case> cases = {
      {"roll", synth::roll(), synth::roll_pitch_sweep(), 0.005, 0.7, 25, {{"b0", 0.0}}},
      {"pitch", synth::pitch(), synth::roll_pitch_sweep(), 0.005, 0.7, 25, {{"b0", 0.0}}},
      {"yaw", synth::yaw(), synth::yaw_sweep(), 0.01, 1, 40, {}},
  };
  std::printf("%d noise seeds per model; errors: median / 90th percentile / worst\n", seeds);
  for (const Case& c : cases) {
    std::vector<double> coef, delay;
    double coherence = 1, cost = 0;
    int refused = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
      const synth::Log log = synth::chirp_log(c.tf, c.sweep, c.noise, (unsigned)seed);
      const sysid::FrequencyResponse fr = sysid::estimate_frequency_response(log.u, log.y, synth::kDt, {});
      sysid::FitOptions o;
      o.num_order = c.tf.num_order();
      o.den_order = c.tf.den_order();
      o.fit_delay = true;
      o.w_min_rad_s = c.w0;
      o.w_max_rad_s = c.w1;
      o.fixed = c.fixed;
      const sysid::FitResult r = sysid::fit_transfer_function(fr, o);
      if (r.refused) {
        ++refused;
        continue;
      }
      double worst = 0;
      for (size_t i = 0; i < c.tf.num.size(); ++i) {
        if (c.tf.num[i] != 0) worst = std::max(worst, std::fabs(r.model.num[i] / c.tf.num[i] - 1));
      }
      for (size_t i = 1; i < c.tf.den.size(); ++i) worst = std::max(worst, std::fabs(r.model.den[i] / c.tf.den[i] - 1));
      coef.push_back(100 * worst);
      delay.push_back(1000 * std::fabs(r.model.delay_s - c.tf.delay_s));
      coherence = std::min(coherence, r.coherence_mean);
      cost = std::max(cost, r.cost_J);
    }
    if (coef.empty()) {
      std::printf("%-6s every fit refused\n", c.name);
      continue;
    }
    std::sort(coef.begin(), coef.end());
    std::sort(delay.begin(), delay.end());
    auto pct = [](const std::vector<double>& v, double p) { return v[(size_t)std::floor(p * (double)(v.size() - 1))]; };
    std::printf(
        "%-6s coefficient %.2f / %.2f / %.2f %%, delay %.2f / %.2f / %.2f ms, "
        "mean coherence >= %.3f, J <= %.2f, refused %d\n",
        c.name, pct(coef, 0.5), pct(coef, 0.9), coef.back(), pct(delay, 0.5), pct(delay, 0.9), delay.back(), coherence,
        cost, refused);
  }
  return 0;
}
