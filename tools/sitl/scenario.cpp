// SPDX-License-Identifier: BSD-3-Clause
#include "scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

namespace sitl {
namespace {

const std::set<std::string>& quantities() {
  static const std::set<std::string> q = {
      // the model's true state
      "roll", "pitch", "yaw", "altitude", "climb", "speed", "rotor_min", "rotor_max", "on_ground",
      // the ESC pulses decoded from the timers (us)
      "esc1", "esc2", "esc3", "esc4", "esc_min", "esc_max",
      // the firmware's console status lines
      "state", "rx", "imu", "cal", "fw_roll", "fw_pitch", "fw_yaw", "fw_overruns", "fw_missed", "failsafes",
      "i2c_recoveries", "fw_loop_max", "console", "status_lines",
      // the harness's own measurements
      "max_loop_cycles", "mean_loop_cycles", "p99_loop_cycles", "loop_overruns", "tick_jitter_cycles", "iterations",
      "resets", "stack_bytes", "twi_bytes", "spi_bytes",
      // the model's true position about the origin (m) and the scenario's waypoints reached
      "north", "east", "distance", "waypoints_reached"};
  return q;
}

bool parse_number(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return end && *end == 0 && std::isfinite(*v);
}

bool parse_time(const std::string& s, double* v) { return parse_number(s, v) && *v >= 0; }

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> w;
  std::string cur;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
      if (!quoted) {
        w.push_back(cur);
        cur.clear();
      }
    } else if (!quoted && (c == ' ' || c == '\t' || c == '\r')) {
      if (!cur.empty()) w.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) w.push_back(cur);
  return w;
}

bool parse_condition(const std::vector<std::string>& w, size_t i, Condition* c, std::string* why) {
  if (w.size() != i + 3) {
    *why = "a condition is <quantity> <op> <value>";
    return false;
  }
  std::string q = w[i];
  if (q.size() > 2 && q.front() == '|' && q.back() == '|') {
    c->absolute = true;
    q = q.substr(1, q.size() - 2);
  }
  if (!known_quantity(q)) {
    *why = "unknown quantity '" + q + "'";
    return false;
  }
  static const std::set<std::string> ops = {"<", "<=", ">", ">=", "==", "!=", "contains"};
  if (!ops.count(w[i + 1])) {
    *why = "unknown operator '" + w[i + 1] + "'";
    return false;
  }
  c->quantity = q;
  c->op = w[i + 1];
  c->text = w[i + 2];
  c->numeric = parse_number(c->text, &c->number);
  const bool textual = q == "state" || q == "rx" || q == "cal" || q == "console";
  if (c->op == "contains" && q != "console") {
    *why = "'contains' applies to console only";
    return false;
  }
  if (!textual && !c->numeric && q != "imu") {
    *why = q + " needs a number, not '" + c->text + "'";
    return false;
  }
  if (textual && c->op != "==" && c->op != "!=" && c->op != "contains") {
    *why = q + " compares with == or !=";
    return false;
  }
  c->source.clear();
  for (size_t k = i; k < w.size(); ++k) c->source += (k > i ? " " : "") + w[k];
  return true;
}

bool check_event(const std::vector<std::string>& w, std::string* why) {
  const std::string& cmd = w[0];
  auto want = [&](size_t n) {
    if (w.size() == n) return true;
    *why = "'" + cmd + "' takes " + std::to_string(n - 1) + " argument(s)";
    return false;
  };
  auto one_of = [&](const std::string& v, std::initializer_list<const char*> opts) {
    for (const char* o : opts)
      if (v == o) return true;
    *why = "'" + cmd + "': unknown value '" + v + "'";
    return false;
  };
  double v = 0;
  if (cmd == "throttle" || cmd == "roll" || cmd == "pitch" || cmd == "yaw") {
    if (!want(2)) return false;
    if (w[1] == "center") return true;
    if (!parse_number(w[1], &v) || v < 0 || v > 3000) {
      *why = cmd + " wants a pulse in us (0..3000) or 'center'";
      return false;
    }
    return true;
  }
  if (cmd == "kill") return want(2) && one_of(w[1], {"kill", "run"});
  if (cmd == "script") return want(2) && one_of(w[1], {"on", "off"});
  if (cmd == "althold") return want(2) && one_of(w[1], {"on", "off"});
  if (cmd == "hold") {
    if (!want(2)) return false;
    if (w[1] == "off") return true;
    if (!parse_number(w[1], &v) || v < 0 || v > 100) {
      *why = "hold wants an altitude in m (0..100) or 'off'";
      return false;
    }
    return true;
  }
  if (cmd == "radio") return want(2) && one_of(w[1], {"lost", "ok"});
  if (cmd == "wire") {
    if (!want(3)) return false;
    if (!parse_number(w[1], &v) || v < 1 || v > 7 || v != std::floor(v)) {
      *why = "wire wants a channel 1..7";
      return false;
    }
    return one_of(w[2], {"cut", "ok"});
  }
  if (cmd == "glitch") {
    double us = 0;
    if (!want(3)) return false;
    if (!parse_number(w[1], &v) || v < 1 || v > 7 || v != std::floor(v) || !parse_number(w[2], &us) || us < 1 ||
        us > 15000) {
      *why = "glitch wants a channel 1..7 and a pulse in us (1..15000)";
      return false;
    }
    return true;
  }
  if (cmd == "sensor") {
    return want(3) && one_of(w[1], {"accel", "gyro", "mag", "baro"}) && one_of(w[2], {"absent", "garbage", "ok"});
  }
  if (cmd == "gps") return want(2) && one_of(w[1], {"outage", "garbage", "ok"});
  if (cmd == "sd") return want(2) && one_of(w[1], {"pulled", "stalled", "ok"});
  if (cmd == "battery") {
    if (!want(2)) return false;
    if (!parse_number(w[1], &v) || v < 0 || v > 20.1) {
      *why = "battery wants pack volts (0..20; the divider clips above 20.1 V)";
      return false;
    }
    return true;
  }
  if (cmd == "stuck-loop" || cmd == "brownout") return want(1);
  if (cmd == "phase") {
    if (w.size() >= 2) return true;
    *why = "phase wants a name";
    return false;
  }
  if (cmd == "gust") {
    double s = 0;
    if (!want(3)) return false;
    if (!parse_number(w[1], &v) || std::fabs(v) > 500 || !parse_number(w[2], &s) || s <= 0 || s > 60) {
      *why = "gust wants a differential pulse in us (|x| <= 500) and a duration in s (0..60]";
      return false;
    }
    return true;
  }
  *why = "unknown command '" + cmd + "'";
  return false;
}

}  // namespace

bool known_quantity(const std::string& q) { return quantities().count(q) != 0; }

bool parse_scenario(const std::string& text, const std::string& name, Scenario* out, std::string* error) {
  Scenario s;
  s.name = name;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  double last_event_s = 0;
  auto fail = [&](const std::string& why) {
    *error = name + " line " + std::to_string(n) + ": " + why;
    return false;
  };
  while (std::getline(in, line)) {
    ++n;
    size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::vector<std::string> w = split(line);
    if (w.empty()) continue;
    double a = 0, b = 0;
    if (w[0] == "seed") {
      if (w.size() != 2 || !parse_number(w[1], &a) || a < 0 || a > 4294967295.0 || a != std::floor(a))
        return fail("seed wants a whole number");
      s.seed = (uint32_t)a;
    } else if (w[0] == "eeprom") {
      if (w.size() != 2 || (w[1] != "blank" && w[1] != "calibrated")) return fail("eeprom wants blank or calibrated");
      s.blank_eeprom = w[1] == "blank";
    } else if (w[0] == "board-tilt") {
      if (w.size() != 3 || !parse_number(w[1], &a) || !parse_number(w[2], &b) || std::fabs(a) > 30 || std::fabs(b) > 30)
        return fail("board-tilt wants roll and pitch in degrees (|x| <= 30)");
      s.board_roll_deg = a;
      s.board_pitch_deg = b;
    } else if (w[0] == "duration") {
      if (w.size() != 2 || !parse_number(w[1], &a) || a <= 0 || a > 36000)
        return fail("duration wants seconds (0..36000]");
      s.duration_s = a;
    } else if (w[0] == "origin") {
      double c = 0;
      if (w.size() != 4 || !parse_number(w[1], &a) || !parse_number(w[2], &b) || !parse_number(w[3], &c) ||
          std::fabs(a) > 89 || std::fabs(b) > 180)
        return fail("origin wants latitude (|x| <= 89), longitude (|x| <= 180) and altitude");
      s.origin_lat_deg = a;
      s.origin_lon_deg = b;
      s.origin_alt_m = c;
    } else if (w[0] == "waypoint") {
      Waypoint wp;
      wp.line = n;
      if (w.size() != 4 || !parse_number(w[1], &wp.north_m) || !parse_number(w[2], &wp.east_m) ||
          !parse_number(w[3], &wp.radius_m) || wp.radius_m <= 0 || std::fabs(wp.north_m) > 1e5 ||
          std::fabs(wp.east_m) > 1e5)
        return fail("waypoint wants north and east of the origin (m, |x| <= 100 km) and a radius > 0 (m)");
      s.waypoints.push_back(wp);
    } else if (w[0] == "battery" && w.size() == 2) {
      if (!parse_number(w[1], &a) || a < 0 || a > 20.1) return fail("battery wants pack volts (0..20)");
      s.battery_v = a;
    } else if (w[0] == "at" || w[0] == "by" || w[0] == "end" || w[0] == "from") {
      Assertion as;
      as.line = n;
      size_t i = 0;
      std::string why;
      if (w[0] == "end") {
        as.kind = Assertion::Kind::kEnd;
        i = 1;
      } else if (w[0] == "from") {
        if (w.size() < 4 || !parse_time(w[1], &a) || w[2] != "to" || !parse_time(w[3], &b) || b < a)
          return fail("'from T0 to T1 expect ...' with T0 <= T1");
        as.kind = Assertion::Kind::kDuring;
        as.t0_s = a;
        as.t1_s = b;
        i = 4;
      } else {
        if (w.size() < 2 || !parse_time(w[1], &a)) return fail("'" + w[0] + "' wants a time in s");
        as.kind = w[0] == "at" ? Assertion::Kind::kAt : Assertion::Kind::kBy;
        // by: from the last event written above it (its stimulus) to T, so a condition already
        // true at power-up does not pass by accident.
        as.t0_s = as.kind == Assertion::Kind::kAt ? a : std::min(a, last_event_s);
        as.t1_s = a;
        i = 2;
      }
      if (w.size() <= i || w[i] != "expect") return fail("an assertion reads '... expect <condition>'");
      if (!parse_condition(w, i + 1, &as.cond, &why)) return fail(why);
      s.assertions.push_back(as);
    } else {
      if (!parse_time(w[0], &a)) return fail("a statement starts with a time in s, a setting or an assertion");
      if (w.size() < 2) return fail("a time wants a command after it");
      Event e;
      e.t_s = a;
      e.line = n;
      e.words.assign(w.begin() + 1, w.end());
      last_event_s = a;
      std::string why;
      if (!check_event(e.words, &why)) return fail(why);
      s.events.push_back(e);
    }
  }
  std::stable_sort(s.events.begin(), s.events.end(), [](const Event& x, const Event& y) { return x.t_s < y.t_s; });
  for (const Assertion& as : s.assertions) {
    if (as.kind != Assertion::Kind::kEnd && as.t1_s > s.duration_s) {
      n = as.line;
      return fail("assertion after the end of the run (duration " + std::to_string(s.duration_s) + " s)");
    }
  }
  *out = s;
  return true;
}

bool load_scenario(const std::string& path, Scenario* out, std::string* error) {
  std::ifstream f(path);
  if (!f) {
    *error = "cannot open " + path;
    return false;
  }
  std::stringstream ss;
  ss << f.rdbuf();
  std::string name = path;
  size_t slash = name.find_last_of('/');
  if (slash != std::string::npos) name = name.substr(slash + 1);
  return parse_scenario(ss.str(), name, out, error);
}

}  // namespace sitl
