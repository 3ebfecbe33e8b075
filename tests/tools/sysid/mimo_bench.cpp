// SPDX-License-Identifier: BSD-3-Clause
// How long a 5 minute, 100 Hz log with three inputs takes through quad-sysid mimo and ss: three
// 94 s sweeps (3 s trim either side), one per axis, of the coupled craft of mimo_synth.h, five
// outputs. Prints the library stages (median of 3) and whole CLI runs; fails only if a run does.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "mimo_synth.h"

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
    const mimo_synth::Log log = mimo_synth::fly(1, false, mimo_synth::Noise(), 94.0);
    const std::string csv = "sysid_mimo_bench.csv", structure = "sysid_mimo_bench_structure.json";
    mimo_synth::write_csv(csv, log);
    {
      FILE* f = std::fopen(structure.c_str(), "w");
      const std::string text = sysid::to_json(sysid::hover_structure(mimo_synth::params())).dump(1);
      std::fputs(text.c_str(), f);
      std::fclose(f);
    }
    std::vector<double> t_read, t_fr, t_fit;
    sysid::StateSpaceFit fit;
    for (int rep = 0; rep < 3; ++rep) {
      const Clock::time_point t0 = Clock::now();
      const sysid::Table table = sysid::read_csv(csv);
      sysid::MimoRequest req;
      req.inputs = {"roll_torque_n_m", "pitch_torque_n_m", "yaw_torque_n_m"};
      req.outputs = {"p", "q", "r", "phi", "theta"};
      req.windows_s = log.records;
      const sysid::MimoData d = sysid::extract_mimo(table, req);
      t_read.push_back(ms_since(t0));
      const Clock::time_point t1 = Clock::now();
      sysid::FrequencyResponseOptions o;
      o.points_per_decade = 30;
      const sysid::MimoResponse fr = sysid::estimate_mimo_response(d, o);
      t_fr.push_back(ms_since(t1));
      const Clock::time_point t2 = Clock::now();
      fit = sysid::fit_state_space(fr, sysid::hover_structure(mimo_synth::params()));
      t_fit.push_back(ms_since(t2));
    }
    std::printf("sysid mimo bench: %zu samples (%.0f s at 100 Hz), 3 inputs, 5 outputs, 3 records, 5 windows\n",
                log.t.size(), log.t.size() * mimo_synth::kDt);
    std::printf("  read CSV + records          %8.1f ms\n", median(t_read));
    std::printf("  response matrix (MISOSA)    %8.1f ms\n", median(t_fr));
    std::printf("  state-space fit + CR bounds %8.1f ms (%d LM iterations, J_ave %.2f)\n", median(t_fit),
                fit.iterations, fit.cost_ave);
    std::string t0s, t1s;
    for (const auto& r : log.records) {
      t0s += (t0s.empty() ? "" : ",") + std::to_string(r.first);
      t1s += (t1s.empty() ? "" : ",") + std::to_string(r.second);
    }
    const std::string cols = " --csv " + csv + " --t0 " + t0s + " --t1 " + t1s;
    for (const std::string& sub :
         {std::string("mimo --inputs roll_torque_n_m,pitch_torque_n_m,yaw_torque_n_m --outputs p,q,r,phi,theta "
                      "--json sysid_mimo_bench.json"),
          std::string("ss --model ") + structure + " --json sysid_mimo_bench_ss.json"}) {
      std::vector<double> t_cli;
      for (int rep = 0; rep < 3; ++rep) {
        const Clock::time_point t0 = Clock::now();
        const std::string cmd = std::string(QUAD_SYSID_BIN) + " " + sub + cols + " > /dev/null";
        if (std::system(cmd.c_str()) != 0) {
          std::fprintf(stderr, "sysid mimo bench: quad-sysid failed: %s\n", cmd.c_str());
          return 1;
        }
        t_cli.push_back(ms_since(t0));
      }
      std::printf("  quad-sysid %s, whole process (JSON, no plot): %.0f ms (median of 3)\n",
                  sub.substr(0, sub.find(' ')).c_str(), median(t_cli));
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sysid mimo bench: %s\n", e.what());
    return 1;
  }
}
