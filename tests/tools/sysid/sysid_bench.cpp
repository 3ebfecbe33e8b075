// SPDX-License-Identifier: BSD-3-Clause
// How long a 60 s, 100 Hz flight log takes through quad-sysid: the paper's roll model swept by
// the firmware's chirp (3 s trim, 54 s sweep 0.5..25 rad/s, 3 s trim), with output noise.
// Prints the library stages (median of 7 runs) and the whole CLI run; asserts nothing.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "synth.h"

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main() {
  try {
    chirp::SweepConfig sweep = synth::roll_pitch_sweep();
    sweep.sweep_s = 54.0f;
    const synth::Log log = synth::chirp_log(synth::roll(), sweep, 0.005, 1);
    const std::string csv = "sysid_bench_roll.csv";
    synth::write_csv(csv, log, "roll_sp", "roll");

    std::vector<double> t_read, t_fr, t_fit, t_total;
    sysid::FitResult fit;
    for (int rep = 0; rep < 7; ++rep) {
      const Clock::time_point t0 = Clock::now();
      const sysid::Table table = sysid::read_csv(csv);
      sysid::SegmentRequest req;
      req.input = "roll_sp";
      req.output = "roll";
      const sysid::Segment seg = sysid::extract_segment(table, req);
      t_read.push_back(ms_since(t0));
      const Clock::time_point t1 = Clock::now();
      const sysid::FrequencyResponse fr = sysid::estimate_frequency_response(seg.input, seg.output, seg.dt_s, {});
      t_fr.push_back(ms_since(t1));
      const Clock::time_point t2 = Clock::now();
      sysid::FitOptions o;
      o.num_order = 1;
      o.den_order = 2;
      o.fit_delay = true;
      o.fixed = {{"b0", 0.0}};
      o.w_min_rad_s = 0.7;
      o.w_max_rad_s = 25;
      fit = sysid::fit_transfer_function(fr, o);
      t_fit.push_back(ms_since(t2));
      t_total.push_back(ms_since(t0));
    }
    std::printf("sysid bench: %zu samples (%.0f s at 100 Hz), roll model, 5 windows, delay scan 0..0.5 s\n",
                log.t.size(), log.t.size() * synth::kDt);
    std::printf("  read CSV + segment     %8.2f ms\n", median(t_read));
    std::printf("  frequency response     %8.2f ms\n", median(t_fr));
    std::printf("  fit (scan + LM + CR)   %8.2f ms\n", median(t_fit));
    std::printf("  total                  %8.2f ms (median of 7)\n", median(t_total));
    std::printf("  fitted %s, J = %.2f\n", sysid::describe(fit.model).c_str(), fit.cost_J);

    const std::string cmd = std::string(QUAD_SYSID_BIN) + " fit --csv " + csv +
                            " --input roll_sp --output roll --num 1 --den 2 --delay --fix b0=0 --wmin 0.7 --wmax 25"
                            " --json sysid_bench_fit.json > /dev/null";
    std::vector<double> t_cli;
    for (int rep = 0; rep < 3; ++rep) {
      const Clock::time_point t0 = Clock::now();
      if (std::system(cmd.c_str()) != 0) {
        std::fprintf(stderr, "sysid bench: quad-sysid failed\n");
        return 1;
      }
      t_cli.push_back(ms_since(t0));
    }
    std::printf("  quad-sysid fit, whole process (JSON, no plot): %.1f ms (median of 3)\n", median(t_cli));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sysid bench: %s\n", e.what());
    return 1;
  }
}
