// SPDX-License-Identifier: BSD-3-Clause
// mission_file.cpp - a mission from QGroundControl's .plan (JSON) or from a CSV of waypoints.
//
// .plan: mission.items, each a "SimpleItem" with command, frame, params[7] (param1..4, latitude,
// longitude, altitude; null is NaN: "leave as is" for param1..4), autoContinue. Complex items
// (surveys, corridor scans) are expanded by QGroundControl only: refused here.
// CSV: lat_deg,lon_deg,alt_m[,hold_s[,radius_m]] per line, '#' comments, an optional header
// line; each row a MAV_CMD_NAV_WAYPOINT in MAV_FRAME_GLOBAL_RELATIVE_ALT (altitude above home).
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_io.h"
#include "link.h"

namespace quadlink {

namespace {

constexpr size_t kMaxItems = 1000;

int32_t degrees_e7(double deg, double limit, const std::string& where, const char* what) {
  if (!std::isfinite(deg) || std::fabs(deg) > limit) {
    throw cli_io::BadInput(where + ": " + what + " " + std::to_string(deg) + " is outside +-" +
                           std::to_string((int)limit) + " degrees");
  }
  return (int32_t)std::lround(deg * 1e7);
}

double number(const nlohmann::json& v, const std::string& where) {
  if (v.is_null()) return NAN;
  if (!v.is_number()) throw cli_io::BadInput(where + ": a parameter is not a number");
  return v.get<double>();
}

std::vector<MissionItem> read_plan(const std::string& path, const std::string& text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw cli_io::BadInput(path + ": not a QGroundControl .plan (JSON: " + cli_io::one_line(e.what(), 120) + ")");
  }
  if (!j.is_object() || !j.contains("mission") || !j["mission"].contains("items") ||
      !j["mission"]["items"].is_array()) {
    throw cli_io::BadInput(path + ": no mission.items in this .plan");
  }
  std::vector<MissionItem> out;
  int n = 0;
  for (const auto& it : j["mission"]["items"]) {
    const std::string where = path + ": item " + std::to_string(++n);
    if (!it.is_object() || it.value("type", "") != "SimpleItem") {
      throw cli_io::BadInput(where +
                             ": only simple items are supported (a survey or other complex item: "
                             "convert it to waypoints in QGroundControl)");
    }
    if (!it.contains("command") || !it["command"].is_number_integer() || !it.contains("params") ||
        !it["params"].is_array() || it["params"].size() != 7) {
      throw cli_io::BadInput(where + ": needs command and params[7]");
    }
    MissionItem m;
    const int64_t command = it["command"].get<int64_t>();
    const int64_t frame = it.value("frame", (int64_t)mav::kFrameGlobalRelativeAlt);
    if (command < 0 || command > 65535 || frame < 0 || frame > 255) {
      throw cli_io::BadInput(where + ": command or frame out of range");
    }
    m.command = (uint16_t)command;
    m.frame = (uint8_t)frame;
    m.autocontinue = it.value("autoContinue", true) ? 1 : 0;
    const auto& p = it["params"];
    for (int i = 0; i < 4; ++i) m.param[i] = (float)number(p[(size_t)i], where);
    const double lat = number(p[4], where), lon = number(p[5], where), alt = number(p[6], where);
    m.lat_e7 = degrees_e7(lat, 90, where, "latitude");
    m.lon_e7 = degrees_e7(lon, 180, where, "longitude");
    if (!std::isfinite(alt)) throw cli_io::BadInput(where + ": no altitude");
    m.alt_m = (float)alt;
    out.push_back(m);
  }
  return out;
}

std::vector<MissionItem> read_csv(const std::string& path) {
  cli_io::InputOptions io;
  io.what = "mission";
  io.max_line_bytes = 4096;
  cli_io::Input in(path, io);
  std::vector<MissionItem> out;
  std::string line;
  while (in.next_line(&line)) {
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    if (line.find_first_not_of(" \t\r,") == std::string::npos) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    std::vector<double> v;
    bool numeric = true;
    for (const std::string& c : cells) {
      char* end = nullptr;
      const double d = std::strtod(c.c_str(), &end);
      while (end && (*end == ' ' || *end == '\t')) ++end;
      if (c.find_first_not_of(" \t") == std::string::npos || *end != '\0') {
        numeric = false;
        break;
      }
      v.push_back(d);
    }
    if (!numeric && out.empty() && in.line_number() == 1) continue;  // a header line
    if (!numeric || v.size() < 3 || v.size() > 5) {
      throw cli_io::BadInput(in.where() + ": expected lat_deg,lon_deg,alt_m[,hold_s[,radius_m]], got " +
                             cli_io::excerpt(line));
    }
    MissionItem m;
    m.lat_e7 = degrees_e7(v[0], 90, in.where(), "latitude");
    m.lon_e7 = degrees_e7(v[1], 180, in.where(), "longitude");
    if (!std::isfinite(v[2]) || std::fabs(v[2]) > 10000) {
      throw cli_io::BadInput(in.where() + ": altitude " + cli_io::excerpt(cells[2]) + " m is not a height");
    }
    m.alt_m = (float)v[2];
    for (size_t i = 3; i < v.size(); ++i) {
      if (!std::isfinite(v[i]) || v[i] < 0) {
        throw cli_io::BadInput(in.where() + ": " + (i == 3 ? "hold_s" : "radius_m") + " must be >= 0");
      }
      m.param[i - 3] = (float)v[i];  // NAV_WAYPOINT: param1 hold time, param2 acceptance radius
    }
    out.push_back(m);
    if (out.size() > kMaxItems)
      throw cli_io::BadInput(path + ": more than " + std::to_string(kMaxItems) + " waypoints");
  }
  return out;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

std::vector<MissionItem> read_mission(const std::string& path) {
  std::vector<MissionItem> items;
  if (ends_with(path, ".plan")) {
    cli_io::InputOptions io;
    io.what = "QGroundControl plan";
    io.max_bytes = 16 * 1024 * 1024;
    items = read_plan(path, cli_io::read_text_file(path, io));
  } else {
    items = read_csv(path);
  }
  if (items.empty()) throw cli_io::BadInput(path + ": no waypoints in it");
  if (items.size() > kMaxItems) throw cli_io::BadInput(path + ": more than " + std::to_string(kMaxItems) + " items");
  return items;
}

}  // namespace quadlink
