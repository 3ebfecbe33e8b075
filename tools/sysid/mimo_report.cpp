// SPDX-License-Identifier: BSD-3-Clause
// The frequency-response matrix as JSON and as a PNG grid (one column per input, three rows per
// output: magnitude, phase, coherence).
#include <cmath>

#include "plot.h"
#include "sysid.h"

namespace sysid {
namespace {
nlohmann::json finite_or_null(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr));
  return a;
}
}  // namespace

nlohmann::json to_json(const MimoResponse& fr) {
  nlohmann::json j;
  j["inputs"] = fr.input_names;
  j["outputs"] = fr.output_names;
  j["input_hold"] = to_string(fr.hold);
  j["dt_s"] = fr.dt_s;
  j["windows_s"] = fr.windows_s;
  j["window_averages"] = fr.averages;
  j["frequencies_rad_s"] = fr.w_rad_s;
  nlohmann::json el = nlohmann::json::array();
  for (size_t o = 0; o < fr.outputs(); ++o) {
    for (size_t i = 0; i < fr.inputs(); ++i) {
      const MimoElement& e = fr.at(o, i);
      std::vector<double> mag1, ph1;
      for (size_t g = 0; g < fr.w_rad_s.size(); ++g) {
        mag1.push_back(20.0 * std::log10(std::max(std::abs(e.h_single[g]), 1e-20)));
        ph1.push_back(std::arg(e.h_single[g]) * 57.29577951308232);
      }
      const auto band = fr.input_band(i);
      el.push_back({{"input", fr.input_names[i]},
                    {"output", fr.output_names[o]},
                    {"input_band_rad_s", {band.first, band.second}},
                    {"magnitude_db", finite_or_null(e.magnitude_db)},
                    {"phase_deg", finite_or_null(e.phase_deg)},
                    {"partial_coherence", finite_or_null(e.coherence)},
                    {"random_error", finite_or_null(e.random_error)},
                    {"single_input",
                     {{"magnitude_db", finite_or_null(mag1)},
                      {"phase_deg_wrapped", finite_or_null(ph1)},
                      {"coherence", finite_or_null(e.coherence_single)}}}});
    }
  }
  j["elements"] = el;
  nlohmann::json mc = nlohmann::json::object();
  for (size_t o = 0; o < fr.outputs(); ++o) mc[fr.output_names[o]] = finite_or_null(fr.multiple_coherence[o]);
  j["multiple_coherence"] = mc;
  return j;
}

void plot_mimo(const std::string& png_path, const MimoResponse& fr, const std::string& title) {
  plot::Figure f;
  f.title = title;
  f.columns = (int)fr.inputs();
  f.width_px = 480 * f.columns;
  f.height_px = 230 * 3 * (int)fr.outputs();
  const double x0 = fr.w_rad_s.front(), x1 = fr.w_rad_s.back();
  std::vector<plot::Panel> mags, phases, cohs;
  for (size_t o = 0; o < fr.outputs(); ++o) {
    std::vector<plot::Panel> row[3];
    for (size_t i = 0; i < fr.inputs(); ++i) {
      const MimoElement& e = fr.at(o, i);
      const std::string pair = fr.output_names[o] + " / " + fr.input_names[i];
      plot::Panel mag{pair + ": magnitude", "", "dB", true, false, 0, 0, {}, x0, x1};
      plot::Panel ph{pair + ": phase", "", "deg", true, false, 0, 0, {}, x0, x1};
      plot::Panel coh{pair + ": coherence", "rad/s", "g2", true, false, 0, 1.05, {}, x0, x1};
      plot::Series m{"conditioned", {}, {}, "points", 1}, p{"conditioned", {}, {}, "points", 1};
      plot::Series cp{"partial", {}, {}, "lines", 2}, cs{"single-input", {}, {}, "lines", 1};
      for (size_t g = 0; g < fr.w_rad_s.size(); ++g) {
        const double w = fr.w_rad_s[g];
        cp.x.push_back(w);
        cp.y.push_back(e.coherence[g]);
        cs.x.push_back(w);
        cs.y.push_back(e.coherence_single[g]);
        // Below 0.3 the conditioned response is mostly noise and would only stretch the axes.
        if (e.coherence[g] < 0.3 || !std::isfinite(e.magnitude_db[g])) continue;
        m.x.push_back(w);
        m.y.push_back(e.magnitude_db[g]);
        p.x.push_back(w);
        p.y.push_back(e.phase_deg[g]);
      }
      if (m.x.empty()) {  // gnuplot needs a series: mark the panel empty with the threshold band
        m = {"no coherent points", {x0, x1}, {0, 0}, "lines", 1};
        p = {"no coherent points", {x0, x1}, {0, 0}, "lines", 1};
      }
      mag.series.push_back(m);
      ph.series.push_back(p);
      coh.series = {cp, cs, {"0.6", {x0, x1}, {0.6, 0.6}, "lines", 1}};
      row[0].push_back(mag);
      row[1].push_back(ph);
      row[2].push_back(coh);
    }
    for (auto& r : row) f.panels.insert(f.panels.end(), r.begin(), r.end());
  }
  std::string err;
  if (!plot::render_png(png_path, f, &err)) throw Error(err);
}

}  // namespace sysid
