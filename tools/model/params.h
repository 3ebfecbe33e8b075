// SPDX-License-Identifier: BSD-3-Clause
// params.h - the quadcopter model's physical parameters and switches, read from a small text
// file of `key = value` lines (units in the key names, `#` starts a comment).
//
// The defaults below ARE the project's default set (tools/model/params/default.params says the
// same, line by line, with the derivation of every number; a test keeps the two equal). The
// paper's literal table is tools/model/params/paper-literal.params. Every unit correction
// against the paper (../shared/paper/NOTES.md, slip 3) is stated at the field.
#pragma once

#include <string>
#include <vector>

namespace model {

struct Params {
  // --- rigid body (paper's table "Calculated quadcopter platform parameters") ---
  double mass_kg = 1.8;  // table: 1800 g
  double ixx_kg_m2 = 7.06e-3;
  double iyy_kg_m2 = 7.06e-3;
  double izz_kg_m2 = 7.865e-3;
  double rotor_inertia_kg_m2 = 1.42e-3;  // J_TP = 14.2e-4 as printed (a rod estimate of a 12 in
                                         // blade gives ~1.5e-4; kept: it only scales the
                                         // gyroscopic term, which is zero at a balanced hover)
  double gravity_m_s2 = 9.81;

  // --- rotors (Eq. (2)) ---
  // Thrust per rotor T = b Omega^2 (b in N s^2, the table's "meters" is a slip). The table's
  // b = 4.5e-4 would hover at 99 rad/s (about 950 rpm), impossible for 12x6 props on 800 kV
  // motors on 4S; the default is a 12x6 static thrust coefficient C_T = 0.11:
  // b = C_T rho D^4 / (4 pi^2) = 0.11 * 1.225 * 0.3048^4 / 39.48 = 2.95e-5 N s^2.
  double thrust_factor_n_s2 = 2.95e-5;
  // Rotor drag torque Q = d Omega^2 (d in N m s^2, not metres), from a static power coefficient
  // C_P = 0.045: d = C_P rho D^5 / (2 pi)^3 = 5.85e-7 N m s^2. Check against the thrust stand:
  // at 0.9 kgf this is 96 W of shaft power for 150 W electrical, at 1.3 kgf 166 W for 300 W.
  // (The table's ratio d/b = 0.04 m would need (d/b) T O = 335 W of shaft power at 1.3 kgf,
  // more than the 300 W going in; ours is d/b = 0.0198 m.)
  double drag_factor_n_m_s2 = 5.85e-7;
  // l of Eq. (2): each motor's distance from the roll axis and from the pitch axis (the moment
  // arm). The table's "8.25 meters" is 8.25 in = 0.2096 m. We read it as this projected arm, so
  // Eq. (2) holds as printed for the X frame, and the centre-to-motor distance is l sqrt 2 =
  // 0.296 m: 12 in props fit on the diagonals (adjacent motors 0.42 m apart). Read as the
  // centre-to-motor distance they would not (0.296 m apart, less than a 0.305 m prop), though
  // the table's inertias would fit it better (four ~90 g motor+ESC pairs at 0.296 m give
  // Ixx = 4 m l^2 = 0.016 kg m^2 on their own, twice the table's 7.06e-3). libs/airframe reads l
  // the same way, so gains mean the same thing in the model and in the control library.
  double arm_length_m = 0.20955;
  // Roll/pitch moment arm = moment_arm_factor * l: 1 for l as above; sin 45 deg = 0.7071 if you
  // enter a measured centre-to-motor distance as arm_length_m.
  double moment_arm_factor = 1.0;
  // Thrust at full pulse from the thrust stand: 1.3 kgf per motor at 300 W (thrust to weight
  // 4 * 1.3 / 1.8 = 2.9, the paper's "2.8"). The full-pulse rotor speed follows from b.
  double max_thrust_per_motor_n = 12.7486;  // 1.3 kgf * 9.80665
  // The gyroscopic residual is Omega_r = scale * (O1 - O2 + O3 - O4) (CW rotors 1 and 3 spin
  // about body +z, down). Eq. (2) multiplies the signed sum by b (slip 2): scale = b there.
  double gyro_residual_scale = 1.0;

  // --- ESC: pulse width to steady rotor speed ---
  // Omega_ss = Omega_max * (pulse - esc_min) / (esc_max - esc_min) above motor_start, 0 below;
  // speed linear in throttle, as a sensorless ESC driving a fixed-voltage motor roughly is.
  double esc_min_pulse_us = 1000.0;
  double esc_max_pulse_us = 2000.0;
  double motor_start_pulse_us = 1040.0;

  // --- switchable extras (the paper's model has none of them) ---
  bool motor_lag = true;                // first-order motor+ESC lag on the rotor speed
  double motor_time_constant_s = 0.05;  // assumed; not measured in the paper
  bool linear_drag = true;              // F = -k v on the body velocities, M = -k_rot omega
  double drag_xy_n_s_m = 0.3;           // assumed: ~20 m/s terminal speed at 20 deg of tilt
  double drag_z_n_s_m = 0.5;
  double rotational_drag_n_m_s = 0.0;
  bool ground_contact = true;     // rests on the ground (z = 0) until thrust > weight
  double actuator_delay_s = 0.0;  // pulses reach the ESCs this much later
  double sensor_delay_s = 0.0;    // sensed_output() is this old

  // --- integration ---
  int substeps = 1;  // RK4 steps per step() call

  // Derived figures.
  double moment_arm_m() const { return arm_length_m * moment_arm_factor; }
  double max_rotor_speed_rad_s() const;
  double hover_rotor_speed_rad_s() const;  // level hover, four equal rotors
};

// A parameter file is a few dozen lines: anything near this size is not one.
constexpr unsigned long kMaxParamsFileBytes = 1 << 20;

// Reads `path` over a copy of `base` (keys not in the file keep base's values). Returns false
// with a one-line reason in *error ("<path>:<line>: ...") on an unreadable file, a malformed
// line, an unknown or repeated key, a value that is not a finite number (or on/off for the
// switches), or a set that fails validate(). `keys_set` (optional) receives the keys the file set.
bool load_params(const std::string& path, const Params& base, Params* out, std::string* error,
                 std::vector<std::string>* keys_set = nullptr);
// Same, from text (name is used in messages).
bool parse_params(const std::string& text, const std::string& name, const Params& base, Params* out, std::string* error,
                  std::vector<std::string>* keys_set = nullptr);

// Physical sanity: positive mass, inertias, factors; thrust enough to hover; ESC pulses ordered;
// delays and drag non-negative. One-line reason on failure.
bool validate(const Params& p, std::string* error);

// Every key the file format knows, in file order, with its current value as text.
std::vector<std::pair<std::string, std::string>> param_entries(const Params& p);

}  // namespace model
