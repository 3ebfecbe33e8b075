// SPDX-License-Identifier: BSD-3-Clause
#include "params.h"

#include "cli_io.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

namespace model {
namespace {

enum class Kind { kNumber, kSwitch, kCount };

struct Entry {
  const char* key;
  Kind kind;
  double Params::*number;
  bool Params::*flag;
  int Params::*count;
};

// File order. Pointers to members keep the key list and the struct in one place.
const Entry kEntries[] = {
    {"mass_kg", Kind::kNumber, &Params::mass_kg, nullptr, nullptr},
    {"ixx_kg_m2", Kind::kNumber, &Params::ixx_kg_m2, nullptr, nullptr},
    {"iyy_kg_m2", Kind::kNumber, &Params::iyy_kg_m2, nullptr, nullptr},
    {"izz_kg_m2", Kind::kNumber, &Params::izz_kg_m2, nullptr, nullptr},
    {"rotor_inertia_kg_m2", Kind::kNumber, &Params::rotor_inertia_kg_m2, nullptr, nullptr},
    {"gravity_m_s2", Kind::kNumber, &Params::gravity_m_s2, nullptr, nullptr},
    {"thrust_factor_n_s2", Kind::kNumber, &Params::thrust_factor_n_s2, nullptr, nullptr},
    {"drag_factor_n_m_s2", Kind::kNumber, &Params::drag_factor_n_m_s2, nullptr, nullptr},
    {"arm_length_m", Kind::kNumber, &Params::arm_length_m, nullptr, nullptr},
    {"moment_arm_factor", Kind::kNumber, &Params::moment_arm_factor, nullptr, nullptr},
    {"max_thrust_per_motor_n", Kind::kNumber, &Params::max_thrust_per_motor_n, nullptr, nullptr},
    {"gyro_residual_scale", Kind::kNumber, &Params::gyro_residual_scale, nullptr, nullptr},
    {"esc_min_pulse_us", Kind::kNumber, &Params::esc_min_pulse_us, nullptr, nullptr},
    {"esc_max_pulse_us", Kind::kNumber, &Params::esc_max_pulse_us, nullptr, nullptr},
    {"motor_start_pulse_us", Kind::kNumber, &Params::motor_start_pulse_us, nullptr, nullptr},
    {"motor_lag", Kind::kSwitch, nullptr, &Params::motor_lag, nullptr},
    {"motor_time_constant_s", Kind::kNumber, &Params::motor_time_constant_s, nullptr, nullptr},
    {"linear_drag", Kind::kSwitch, nullptr, &Params::linear_drag, nullptr},
    {"drag_xy_n_s_m", Kind::kNumber, &Params::drag_xy_n_s_m, nullptr, nullptr},
    {"drag_z_n_s_m", Kind::kNumber, &Params::drag_z_n_s_m, nullptr, nullptr},
    {"rotational_drag_n_m_s", Kind::kNumber, &Params::rotational_drag_n_m_s, nullptr, nullptr},
    {"ground_contact", Kind::kSwitch, nullptr, &Params::ground_contact, nullptr},
    {"actuator_delay_s", Kind::kNumber, &Params::actuator_delay_s, nullptr, nullptr},
    {"sensor_delay_s", Kind::kNumber, &Params::sensor_delay_s, nullptr, nullptr},
    {"substeps", Kind::kCount, nullptr, nullptr, &Params::substeps},
};

bool fail(std::string* error, const std::string& why) {
  if (error) *error = why;
  return false;
}

std::string trim(const std::string& s) {
  const char* ws = " \t\r\n";
  size_t a = s.find_first_not_of(ws);
  if (a == std::string::npos) return "";
  size_t b = s.find_last_not_of(ws);
  return s.substr(a, b - a + 1);
}

bool parse_number(const std::string& text, double* out) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool parse_switch(const std::string& text, bool* out) {
  if (text == "on" || text == "true" || text == "1") {
    *out = true;
    return true;
  }
  if (text == "off" || text == "false" || text == "0") {
    *out = false;
    return true;
  }
  return false;
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

}  // namespace

double Params::max_rotor_speed_rad_s() const { return std::sqrt(max_thrust_per_motor_n / thrust_factor_n_s2); }

double Params::hover_rotor_speed_rad_s() const {
  return std::sqrt(mass_kg * gravity_m_s2 / (4.0 * thrust_factor_n_s2));
}

bool validate(const Params& p, std::string* error) {
  struct Positive {
    const char* key;
    double v;
  };
  const Positive positive[] = {
      {"mass_kg", p.mass_kg},
      {"ixx_kg_m2", p.ixx_kg_m2},
      {"iyy_kg_m2", p.iyy_kg_m2},
      {"izz_kg_m2", p.izz_kg_m2},
      {"gravity_m_s2", p.gravity_m_s2},
      {"thrust_factor_n_s2", p.thrust_factor_n_s2},
      {"arm_length_m", p.arm_length_m},
      {"moment_arm_factor", p.moment_arm_factor},
      {"max_thrust_per_motor_n", p.max_thrust_per_motor_n},
  };
  for (const Positive& c : positive) {
    if (!(c.v > 0)) return fail(error, std::string(c.key) + " must be positive, got " + fmt(c.v));
  }
  const Positive non_negative[] = {
      {"rotor_inertia_kg_m2", p.rotor_inertia_kg_m2},
      {"drag_factor_n_m_s2", p.drag_factor_n_m_s2},
      {"drag_xy_n_s_m", p.drag_xy_n_s_m},
      {"drag_z_n_s_m", p.drag_z_n_s_m},
      {"rotational_drag_n_m_s", p.rotational_drag_n_m_s},
      {"actuator_delay_s", p.actuator_delay_s},
      {"sensor_delay_s", p.sensor_delay_s},
  };
  for (const Positive& c : non_negative) {
    if (!(c.v >= 0)) return fail(error, std::string(c.key) + " must not be negative, got " + fmt(c.v));
  }
  if (p.moment_arm_factor > 1.0) {
    return fail(error,
                "moment_arm_factor must be at most 1 (the arm cannot exceed l), got " + fmt(p.moment_arm_factor));
  }
  if (p.actuator_delay_s > 1.0 || p.sensor_delay_s > 1.0) {
    return fail(error, "delays above 1 s are not supported");
  }
  // Triangle inequality of a rigid body's principal moments.
  if (p.ixx_kg_m2 + p.iyy_kg_m2 < p.izz_kg_m2 || p.iyy_kg_m2 + p.izz_kg_m2 < p.ixx_kg_m2 ||
      p.izz_kg_m2 + p.ixx_kg_m2 < p.iyy_kg_m2) {
    return fail(error, "inertias violate Ixx + Iyy >= Izz (and permutations): not a rigid body");
  }
  if (4.0 * p.max_thrust_per_motor_n <= p.mass_kg * p.gravity_m_s2) {
    return fail(error, "4 * max_thrust_per_motor_n = " + fmt(4.0 * p.max_thrust_per_motor_n) +
                           " N cannot lift mass_kg * gravity_m_s2 = " + fmt(p.mass_kg * p.gravity_m_s2) + " N");
  }
  if (!(p.esc_min_pulse_us < p.motor_start_pulse_us && p.motor_start_pulse_us < p.esc_max_pulse_us)) {
    return fail(error, "need esc_min_pulse_us < motor_start_pulse_us < esc_max_pulse_us");
  }
  if (p.esc_min_pulse_us < 0 || p.esc_max_pulse_us > 5000) {
    return fail(error, "ESC pulses must lie in 0..5000 us");
  }
  if (p.motor_lag && !(p.motor_time_constant_s > 0)) {
    return fail(error, "motor_time_constant_s must be positive when motor_lag is on");
  }
  if (p.motor_time_constant_s < 0) return fail(error, "motor_time_constant_s must not be negative");
  if (p.substeps < 1 || p.substeps > 1000) {
    return fail(error, "substeps must be 1..1000, got " + std::to_string(p.substeps));
  }
  return true;
}

bool parse_params(const std::string& text, const std::string& name, const Params& base, Params* out, std::string* error,
                  std::vector<std::string>* keys_set) {
  Params p = base;
  std::set<std::string> seen;
  std::istringstream in(text);
  std::string raw;
  int line_no = 0;
  while (std::getline(in, raw)) {
    ++line_no;
    const std::string where = name + ":" + std::to_string(line_no) + ": ";
    std::string line = raw.substr(0, raw.find('#'));
    line = trim(line);
    if (line.empty()) continue;
    size_t eq = line.find('=');
    if (eq == std::string::npos) return fail(error, where + "expected 'key = value', got " + cli_io::excerpt(line));
    std::string key = trim(line.substr(0, eq));
    std::string value = trim(line.substr(eq + 1));
    if (key.empty() || value.empty())
      return fail(error, where + "expected 'key = value', got " + cli_io::excerpt(line));
    const Entry* entry = nullptr;
    for (const Entry& e : kEntries) {
      if (key == e.key) entry = &e;
    }
    if (!entry) return fail(error, where + "unknown key " + cli_io::excerpt(key));
    if (!seen.insert(key).second) return fail(error, where + "key " + cli_io::excerpt(key) + " given twice");
    switch (entry->kind) {
      case Kind::kNumber: {
        double v;
        if (!parse_number(value, &v)) {
          return fail(error, where + key + " = " + cli_io::excerpt(value) + " is not a finite number");
        }
        p.*(entry->number) = v;
        break;
      }
      case Kind::kSwitch: {
        bool v;
        if (!parse_switch(value, &v))
          return fail(error, where + key + " = " + cli_io::excerpt(value) + " is not on/off");
        p.*(entry->flag) = v;
        break;
      }
      case Kind::kCount: {
        double v;
        if (!parse_number(value, &v) || v != std::floor(v) || std::fabs(v) > 1e6) {
          return fail(error, where + key + " = " + cli_io::excerpt(value) + " is not an integer");
        }
        p.*(entry->count) = static_cast<int>(v);
        break;
      }
    }
    if (keys_set) keys_set->push_back(key);
  }
  std::string why;
  if (!validate(p, &why)) return fail(error, name + ": " + why);
  *out = p;
  return true;
}

bool load_params(const std::string& path, const Params& base, Params* out, std::string* error,
                 std::vector<std::string>* keys_set) {
  cli_io::InputOptions options;
  options.what = "parameter file";
  options.max_bytes = kMaxParamsFileBytes;
  std::string text;
  try {
    text = cli_io::read_text_file(path, options);
  } catch (const cli_io::Error& e) {
    return fail(error, e.what());
  }
  return parse_params(text, path, base, out, error, keys_set);
}

std::vector<std::pair<std::string, std::string>> param_entries(const Params& p) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const Entry& e : kEntries) {
    switch (e.kind) {
      case Kind::kNumber: out.emplace_back(e.key, fmt(p.*(e.number))); break;
      case Kind::kSwitch: out.emplace_back(e.key, p.*(e.flag) ? "on" : "off"); break;
      case Kind::kCount: out.emplace_back(e.key, std::to_string(p.*(e.count))); break;
    }
  }
  return out;
}

}  // namespace model
