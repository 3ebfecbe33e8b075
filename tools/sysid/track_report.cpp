// SPDX-License-Identifier: BSD-3-Clause
#include "track_report.h"

#include <cmath>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_io.h"
#include "cli_text.h"
#include "plot.h"
#include "sysid.h"

namespace sysid {
namespace {

const std::vector<double>& column(const Table& t, const char* name) {
  const int c = t.find(name);
  if (c < 0) throw cli_io::BadInput(t.source + ": no column '" + name + "' (docs/sysid.md, \"Mission track\")");
  for (size_t i = 0; i < t.rows(); ++i) {
    if (!std::isfinite(t.columns[c][i])) {
      throw cli_io::BadInput(t.source + ":" + std::to_string(t.line[i]) + ": " + name + " is not a number");
    }
  }
  return t.columns[c];
}

}  // namespace

int run_track(const TrackOptions& o) {
  std::string note;
  const Table tr = read_csv(o.track, &note);
  if (!note.empty()) std::cerr << "quad-sysid: note: " << note << "\n";
  const Table wp = read_csv(o.waypoints);
  const auto& t = column(tr, "t_s");
  const auto& n = column(tr, "north_m");
  const auto& e = column(tr, "east_m");
  const auto& wn = column(wp, "north_m");
  const auto& we = column(wp, "east_m");
  const int rc = wp.find("radius_m");
  if (tr.rows() < 2) throw cli_io::BadInput(o.track + ": fewer than two track points");
  if (wp.rows() < 1) throw cli_io::BadInput(o.waypoints + ": no waypoint");
  // A waypoint is reached in order: the closest approach after the previous one was reached.
  size_t from = 0;
  bool all = true;
  nlohmann::json jw = nlohmann::json::array();
  std::cout << "waypoint  north_m  east_m  radius_m  closest_m  at_s    reached\n";
  for (size_t k = 0; k < wp.rows(); ++k) {
    const double radius = rc >= 0 && std::isfinite(wp.columns[rc][k]) ? wp.columns[rc][k] : o.default_radius_m;
    double best = INFINITY;
    size_t at = from, reached_at = tr.rows();
    for (size_t i = from; i < tr.rows(); ++i) {
      const double d = std::hypot(n[i] - wn[k], e[i] - we[k]);
      if (d < best) best = d, at = i;
      if (d <= radius && reached_at == tr.rows()) reached_at = i;
    }
    const bool reached = reached_at < tr.rows();
    all = all && reached;
    if (reached) from = reached_at;
    std::cout << k + 1 << "         " << f(wn[k]) << "  " << f(we[k]) << "  " << f(radius) << "  " << f(best) << "  "
              << f(t[at]) << "  " << (reached ? "yes" : "NO") << "\n";
    jw.push_back({{"north_m", wn[k]},
                  {"east_m", we[k]},
                  {"radius_m", radius},
                  {"closest_m", best},
                  {"closest_t_s", t[at]},
                  {"reached", reached},
                  {"reached_t_s", reached ? nlohmann::json(t[reached_at]) : nlohmann::json(nullptr)}});
  }
  cli_io::Outputs out;
  if (!o.json.empty())
    out.add(o.json, nlohmann::json{{"track", o.track}, {"waypoints", jw}, {"all_reached", all}}.dump(1) + "\n");
  if (!o.plot.empty()) {
    plot::Figure fig;
    fig.title = "track against the waypoints (" + o.track + ")";
    fig.height_px = 800;
    plot::Panel p{"north-east", "east (m)", "north (m)", false, true, 0, 0, {}};
    p.series.push_back({"track", e, n, "lines", 2});
    plot::Series ws{"waypoints", {}, {}, "linespoints", 1};
    for (size_t k = 0; k < wp.rows(); ++k) ws.x.push_back(we[k]), ws.y.push_back(wn[k]);
    p.series.push_back(ws);
    for (size_t k = 0; k < wp.rows(); ++k) {
      const double radius = rc >= 0 && std::isfinite(wp.columns[rc][k]) ? wp.columns[rc][k] : o.default_radius_m;
      plot::Series c{k == 0 ? "acceptance radius" : "", {}, {}, "lines", 1};
      for (int a = 0; a <= 48; ++a) {
        c.x.push_back(we[k] + radius * std::sin(a * M_PI / 24));
        c.y.push_back(wn[k] + radius * std::cos(a * M_PI / 24));
      }
      p.series.push_back(c);
    }
    fig.panels = {p};
    std::string err;
    if (!plot::render_png(out.stage(o.plot), fig, &err)) throw cli_io::BadInput(err);
  }
  out.commit();
  std::cout << (all ? "every waypoint reached" : "a waypoint was not reached") << "\n";
  if (!o.plot.empty()) std::cout << "track: " << o.plot << "\n";
  if (o.check && !all) {
    std::cerr << "quad-sysid: a waypoint was not reached within its acceptance radius\n";
    return 3;
  }
  return 0;
}

}  // namespace sysid
