// SPDX-License-Identifier: BSD-3-Clause
// view.cpp - link statistics and the craft as the watch view shows it.
#include <cmath>
#include <cstdio>
#include <string>

#include "link.h"
#include "safety.h"

namespace quadlink {

using namespace telemetry;

double DirectionStats::loss_pct() const {
  const double all = (double)(frames + unchecked + lost);
  return all > 0 ? 100.0 * (double)lost / all : 0.0;
}

std::string format_stats(const DirectionStats& s) {
  char b[256];
  std::snprintf(
      b, sizeof b,
      "%llu bytes, %llu frames, %llu bad CRC, %llu lost (%.1f %%), %llu duplicate, %llu unchecked, %llu noise "
      "bytes, %llu bytes dropped",
      (unsigned long long)s.bytes, (unsigned long long)s.frames, (unsigned long long)s.bad_crc,
      (unsigned long long)s.lost, s.loss_pct(), (unsigned long long)s.duplicates, (unsigned long long)s.unchecked,
      (unsigned long long)s.noise_bytes, (unsigned long long)s.dropped_bytes);
  return b;
}

void LinkCounter::feed(const uint8_t* p, size_t n, const std::function<void(const GroundFrame&)>& on_frame) {
  bytes_ += n;
  for (size_t i = 0; i < n; ++i) {
    if (!parser_.feed(p[i])) continue;
    const GroundFrame& f = parser_.frame();
    // Each sender numbers its frames 0..255 in turn: a forward gap is frames lost on the way, a
    // step back (or the same number) a duplicate or a reordering, never a loss. A gap over half
    // the range is a step back.
    const uint16_t key = (uint16_t)(f.system_id << 8 | f.component_id);
    auto it = last_seq_.find(key);
    if (it != last_seq_.end()) {
      const uint8_t gap = (uint8_t)(f.sequence - it->second - 1);
      if (gap < 128) {
        lost_ += gap;
        it->second = f.sequence;
      } else {
        ++duplicates_;
      }
    } else {
      last_seq_[key] = f.sequence;
    }
    if (on_frame) on_frame(f);
  }
}

DirectionStats LinkCounter::stats() const {
  DirectionStats s;
  const GroundParserStats& p = parser_.stats();
  s.bytes = bytes_;
  s.frames = p.frames;
  s.unchecked = p.unchecked;
  s.bad_crc = p.bad_crc;
  s.noise_bytes = p.noise_bytes;
  s.lost = lost_;
  s.duplicates = duplicates_;
  return s;
}

std::string mode_name(uint32_t custom_mode) {
  switch ((safety::Source)custom_mode) {
    case safety::Source::kNone: return "none";
    case safety::Source::kPilot: return "pilot";
    case safety::Source::kFailsafe: return "failsafe";
    case safety::Source::kScript: return "script";
    case safety::Source::kNavigator: return "navigator";
  }
  return "mode " + std::to_string(custom_mode);
}

std::string severity_name(uint8_t severity) {
  static const char* const kNames[] = {"EMERGENCY", "ALERT", "CRITICAL", "ERROR", "WARNING", "NOTICE", "INFO", "DEBUG"};
  return severity < 8 ? kNames[severity] : "SEVERITY " + std::to_string(severity);
}

namespace {

std::string state_name(uint8_t s) {
  static const char* const kNames[] = {"UNINIT",   "BOOT",      "CALIBRATING", "STANDBY",           "ACTIVE",
                                       "CRITICAL", "EMERGENCY", "POWEROFF",    "FLIGHT_TERMINATION"};
  return s < 9 ? kNames[s] : "state " + std::to_string(s);
}

double deg(float rad) { return (double)rad * 180.0 / M_PI; }

}  // namespace

std::string CraftView::on_frame(const GroundFrame& f) {
  if (!f.checked) return "";
  GcsHeartbeat hb;
  StatustextIn text;
  MissionItemReached reached_msg;
  if (decode(f, hb)) {
    if (hb.type == kMavTypeGcs) return "";  // another ground station on the same link
    have_heartbeat = true;
    heartbeat = hb;
    system_id = f.system_id;
    component_id = f.component_id;
  } else if (decode(f, attitude)) {
    have_attitude = true;
  } else if (decode(f, status)) {
    have_status = true;
  } else if (decode(f, gps)) {
    have_gps = true;
  } else if (decode(f, position)) {
    have_position = true;
  } else if (decode(f, mission)) {
    have_mission = true;
  } else if (decode(f, text)) {
    std::string line = severity_name(text.severity) + ": " + text.text;
    events.push_back(line);
    if (events.size() > kEvents) events.erase(events.begin());
    return line;
  } else if (decode(f, reached_msg)) {
    reached = reached_msg.seq;
    std::string line = "MISSION_ITEM_REACHED " + std::to_string(reached_msg.seq);
    events.push_back(line);
    if (events.size() > kEvents) events.erase(events.begin());
    return line;
  }
  return "";
}

std::string render(const CraftView& v, const DirectionStats& from_craft, const DirectionStats* to_craft) {
  std::string out;
  char b[320];
  if (v.have_heartbeat) {
    const bool armed = (v.heartbeat.base_mode & kModeFlagSafetyArmed) != 0;
    std::snprintf(b, sizeof b, "craft     system %u component %u, %s, mode %s, %s\n", v.system_id, v.component_id,
                  armed ? "ARMED" : "disarmed", mode_name(v.heartbeat.custom_mode).c_str(),
                  state_name(v.heartbeat.system_status).c_str());
  } else {
    std::snprintf(b, sizeof b, "craft     no HEARTBEAT yet\n");
  }
  out += b;
  if (v.have_attitude) {
    const Attitude& a = v.attitude;
    std::snprintf(b, sizeof b,
                  "attitude  roll %+7.2f deg  pitch %+7.2f deg  yaw %+7.2f deg   rates %+7.1f %+7.1f %+7.1f deg/s  "
                  "(t %.3f s)\n",
                  deg(a.roll_rad), deg(a.pitch_rad), deg(a.yaw_rad), deg(a.rollspeed_rad_s), deg(a.pitchspeed_rad_s),
                  deg(a.yawspeed_rad_s), a.time_boot_ms / 1000.0);
  } else {
    std::snprintf(b, sizeof b, "attitude  none yet\n");
  }
  out += b;
  if (v.have_status) {
    const SysStatus& s = v.status;
    std::string rem = s.battery_remaining_pct >= 0 ? ", " + std::to_string(s.battery_remaining_pct) + " % left" : "";
    std::snprintf(b, sizeof b,
                  "battery   %.2f V%s   load %.1f %%   sensors present 0x%08x healthy 0x%08x   craft rx errors %u\n",
                  s.voltage_battery_mv / 1000.0, rem.c_str(), s.load_permille / 10.0, (unsigned)s.sensors_present,
                  (unsigned)s.sensors_health, s.errors_comm);
  } else {
    std::snprintf(b, sizeof b, "battery   no SYS_STATUS yet\n");
  }
  out += b;
  if (v.have_gps) {
    const GpsRawInt& g = v.gps;
    static const char* const kFix[] = {"no GPS", "no fix", "2D", "3D", "DGPS", "RTK float", "RTK fixed"};
    std::snprintf(b, sizeof b, "gps       %s, %u satellites, %.7f %.7f, %.1f m MSL, hdop %.2f\n",
                  g.fix_type < 7 ? kFix[g.fix_type] : "fix ?", g.satellites_visible, g.lat_e7 * 1e-7, g.lon_e7 * 1e-7,
                  g.alt_mm / 1000.0, g.eph == 0xFFFF ? NAN : g.eph / 100.0);
    out += b;
  }
  if (v.have_position) {
    const GlobalPositionInt& p = v.position;
    std::snprintf(b, sizeof b, "position  %.7f %.7f, %.2f m above home, velocity n %.2f e %.2f d %.2f m/s\n",
                  p.lat_e7 * 1e-7, p.lon_e7 * 1e-7, p.relative_alt_mm / 1000.0, p.vx_cm_s / 100.0, p.vy_cm_s / 100.0,
                  p.vz_cm_s / 100.0);
    out += b;
  }
  if (!v.have_gps && !v.have_position) out += "gps       not on the link\n";
  if (v.have_mission) {
    std::snprintf(b, sizeof b, "mission   current item %u of %u, last reached %d\n", v.mission.seq, v.mission.total,
                  v.reached);
    out += b;
  }
  out += "link in   " + format_stats(from_craft) + "\n";
  if (to_craft) out += "link out  " + format_stats(*to_craft) + "\n";
  for (const std::string& e : v.events) out += "event     " + e + "\n";
  return out;
}

}  // namespace quadlink
