// SPDX-License-Identifier: BSD-3-Clause
// track_report.h - quad-sysid track: a flown track against the mission's waypoints (the
// `./tools/demo --mission` figure). Columns (docs/sysid.md, "Mission track"):
//   track CSV:     t_s, north_m, east_m [, alt_m]   (north/east of the mission origin, m)
//   waypoints CSV: north_m, east_m [, radius_m]     (the acceptance radius; default 3 m)
#pragma once

#include <string>

namespace sysid {

struct TrackOptions {
  std::string track, waypoints, plot, json;
  double default_radius_m = 3.0;
  bool check = false;  // exit 3 when a waypoint was never reached
};

int run_track(const TrackOptions& options);

}  // namespace sysid
