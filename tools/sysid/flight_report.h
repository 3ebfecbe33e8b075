// SPDX-License-Identifier: BSD-3-Clause
// flight_report.h - quad-sysid report: a whole flight-test log analysed the way the paper did it,
// next to what the model predicts (docs/sysid.md, "The flight report").
//   segments (rows with the script flag) -> per chirp: frequency response, transfer-function fits
//   in the paper's structures, the same chirp flown through quad-model's closed loop of the same
//   law (model::fly_script) and estimated the same way -> comparison over the sweep band;
//   per doublet: the identified model and the model's closed loop against the measurement.
#pragma once

#include <string>

namespace sysid {

struct ReportOptions {
  std::string csv;
  std::string out_dir;
  std::string json;  // also write the results here ("" : only DIR/report.json)
  std::string law;   // "" : the law the firmware is built with
  std::string params = "default";
  double compute_delay_s = 0.006;  // sensors read -> ESC pulse (the firmware's sensors and
                                   // control tasks, ~4.9 ms, plus half a 400 Hz ESC frame)
  double match_db = 2.0, match_deg = 10.0, coherence_goal = 0.8;
  bool check = false;  // exit 3 when an axis misses the acceptance criterion
  bool plots = true;
};

// Prints the table, writes DIR/report.md, DIR/report.json and the PNGs, prints the report's
// path last. Returns the exit code; throws cli_io errors for bad input.
int run_report(const ReportOptions& options);

}  // namespace sysid
