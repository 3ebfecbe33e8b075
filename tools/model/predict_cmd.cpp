// SPDX-License-Identifier: BSD-3-Clause
#include "predict_cmd.h"

#include "chirp.h"
#include "laws.h"
#include "predict.h"
#include "sysid.h"

namespace cli {

void cmd_predict(const Common& common, const PredictOptions& opt) {
  const int axis = opt.axis == "roll" ? 0 : opt.axis == "pitch" ? 1 : opt.axis == "yaw" ? 2 : -1;
  if (axis < 0) throw UsageError("--axis must be roll, pitch or yaw, got " + cli_io::excerpt(opt.axis));
  if (!(opt.w_max_rad_s > opt.w_min_rad_s)) throw UsageError("--w-max must be above --w-min");
  if (!(opt.compute_delay_s < 0.01)) throw UsageError("--compute-delay must be below one loop period (0.01 s)");
  const std::string law_name = opt.law.empty() ? active_law() : opt.law;
  model::LawFactory make = registered_law_factory(law_name);
  if (!make) throw UsageError("--law " + cli_io::excerpt(law_name) + ": not a registered law");
  const Params p = load(common, nullptr);

  // The firmware's sweep (libs/chirp), sampled at the loop rate.
  chirp::SweepConfig sc;
  sc.w_min_rad_s = (float)opt.w_min_rad_s;
  sc.w_max_rad_s = (float)opt.w_max_rad_s;
  sc.sweep_s = (float)opt.sweep_s;
  sc.amplitude = (float)opt.amplitude;
  sc.trim_hold_s = (float)opt.trim_hold_s;
  sc.axis = (chirp::Axis)axis;
  chirp::Sweep sweep(sc);
  sweep.start();
  model::ScriptRun run;
  run.axis = axis;
  run.virtual_command = opt.virtual_command;
  run.estimator = !opt.ideal;
  run.compute_delay_s = opt.compute_delay_s;
  const double dt = 0.01;
  do {
    run.signal.push_back(sweep.update((float)dt));
  } while (sweep.active());
  model::ScriptTrace tr;
  std::string err;
  if (!model::fly_script(p, make(), mixer_as_flown(), run, &tr, &err)) throw Failure(err);

  static const char* in_col[2][3] = {{"roll_sp_rad", "pitch_sp_rad", "yaw_rate_sp"}, {"script", "script", "script"}};
  static const char* out_col[3] = {"roll_rad", "pitch_rad", "r_rad_s"};
  const std::string in = opt.virtual_command ? "script" : in_col[0][axis];
  sysid::FrequencyResponseOptions fo;
  const sysid::FrequencyResponse fr =
      sysid::estimate_frequency_response(*tr.column(in), *tr.column(out_col[axis]), dt, fo);

  Out out;
  out.j["law"] = law_name;
  out.j["axis"] = opt.axis;
  out.j["input"] = in;
  out.j["output"] = out_col[axis];
  out.j["estimator"] = !opt.ideal;
  out.j["compute_delay_s"] = opt.compute_delay_s;
  out.j["frequencies_rad_s"] = fr.w_rad_s;
  out.j["magnitude_db"] = fr.magnitude_db;
  out.j["phase_deg"] = fr.phase_deg;
  out.j["coherence"] = fr.coherence;
  out.text << "law " << law_name << ", " << opt.axis << " chirp " << opt.w_min_rad_s << "-" << opt.w_max_rad_s
           << " rad/s over " << opt.sweep_s << " s, amplitude " << opt.amplitude << " at the "
           << (opt.virtual_command ? "virtual command" : "setpoint") << ", "
           << (opt.ideal ? "ideal sensing" : "the firmware's estimator") << ", compute delay "
           << opt.compute_delay_s * 1000 << " ms\n"
           << out_col[axis] << " / " << in << ":\n  w (rad/s)   dB        deg       coherence\n";
  for (double w : {0.7, 1.0, 2.0, 5.0, 10.0, 20.0}) {
    if (w < opt.w_min_rad_s || w > opt.w_max_rad_s) continue;
    size_t b = 0;
    for (size_t i = 0; i < fr.w_rad_s.size(); ++i) {
      if (std::fabs(std::log(fr.w_rad_s[i] / w)) < std::fabs(std::log(fr.w_rad_s[b] / w))) b = i;
    }
    out.text << "  " << fmt("%-11.3g", fr.w_rad_s[b]) << " " << fmt("%-9.3f", fr.magnitude_db[b]) << " "
             << fmt("%-9.2f", fr.phase_deg[b]) << " " << fmt("%.4f", fr.coherence[b]) << "\n";
  }
  if (!opt.csv.empty()) {
    std::ostringstream c;
    for (size_t i = 0; i < tr.names.size(); ++i) c << (i ? "," : "") << tr.names[i];
    c << "\n";
    for (size_t k = 0; k < tr.columns[0].size(); ++k) {
      for (size_t i = 0; i < tr.names.size(); ++i) c << (i ? "," : "") << tr.columns[i][k];
      c << "\n";
    }
    out.files.add(opt.csv, c.str());
  }
  out.finish(common);
}

}  // namespace cli
