// SPDX-License-Identifier: BSD-3-Clause
// synth.h - synthetic flight logs for the sysid tests and benchmark: the paper's identified
// models driven by the firmware's own excitation (libs/chirp), simulated exactly
// (sysid::simulate, itself checked against closed-form responses in sysid_test), with
// Gaussian output noise from a fixed seed.
#pragma once

#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "chirp.h"
#include "sysid.h"

namespace synth {

constexpr double kDt = 0.01;  // the 100 Hz loop

struct Log {
  std::vector<double> t, u, y;
};

// The paper's models (Ji & Turkoglu 2015, identified with CIFER).
inline sysid::TransferFunction roll() { return {{2.305, 0.0}, {1.0, 3.894, 3.967}, 0.197}; }
inline sysid::TransferFunction pitch() { return {{2.008, 0.0}, {1.0, 3.206, 4.058}, 0.2}; }
inline sysid::TransferFunction yaw() { return {{10.68, 138.8}, {1.0, 11.64, 163.8}, 0.0592}; }

// Sweeps an automated chirp can fly (the paper's C1 = 4, C2 = 0.0187, 3 s trim either side,
// amplitude about 10 % of the stick range: +-45 deg roll/pitch, +-135 deg/s yaw rate), from
// Tischler's rules: start near half the bandwidth, end around 2.5 w_180 (w_180 is about
// 10 rad/s for roll and pitch, 28 rad/s for yaw; yaw stops at 40 rad/s = 6.4 Hz, 16 loop
// steps per cycle), T_rec >= 4-5 periods of w_min. Roll and pitch sweep for 75 s (six periods
// of 0.5 rad/s; ArduPilot's SID_T_REC default is 70 s): over 30 noise seeds the worst
// coefficient error is 4.3 % at 75 s against 6.6 % at 60 s, the longer record giving the
// longest window a finer resolution where the paper's band-pass models rise steeply.
inline chirp::SweepConfig roll_pitch_sweep() {
  chirp::SweepConfig c;
  c.w_min_rad_s = 0.5f;
  c.w_max_rad_s = 25.0f;
  c.sweep_s = 75.0f;
  c.amplitude = 0.08f;  // rad (4.6 deg)
  return c;
}
inline chirp::SweepConfig yaw_sweep() {
  chirp::SweepConfig c;
  c.w_min_rad_s = 1.0f;
  c.w_max_rad_s = 40.0f;
  c.sweep_s = 60.0f;
  c.amplitude = 0.24f;  // rad/s (13.5 deg/s)
  c.axis = chirp::Axis::kYaw;
  return c;
}

inline void add_noise(Log* log, double noise_std, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise_std);
  for (double& y : log->y) y += noise_std > 0 ? n(rng) : 0.0;
}

// Trim value `trim_u` on the input and `trim_y` on the output: the model acts on deviations.
inline Log chirp_log(const sysid::TransferFunction& tf, const chirp::SweepConfig& cfg, double noise_std, unsigned seed,
                     double trim_u = 0, double trim_y = 0) {
  chirp::Sweep sweep(cfg);
  sweep.start();
  Log log;
  std::vector<double> du;
  for (int k = 0; sweep.phase() != chirp::Phase::kDone; ++k) {
    const double e = sweep.update((float)kDt);
    log.t.push_back(k * kDt);
    du.push_back(e);
  }
  const std::vector<double> y = sysid::simulate(tf, du, kDt, sysid::InputHold::kZeroOrder);
  for (size_t i = 0; i < du.size(); ++i) {
    log.u.push_back(trim_u + du[i]);
    log.y.push_back(trim_y + y[i]);
  }
  add_noise(&log, noise_std, seed);
  return log;
}

inline Log doublet_log(const sysid::TransferFunction& tf, float amplitude, float half_period_s, double record_s,
                       double noise_std, unsigned seed, double trim_u = 0, double trim_y = 0) {
  chirp::DoubletConfig cfg;
  cfg.amplitude = amplitude;
  cfg.half_period_s = half_period_s;
  cfg.trim_hold_s = 1.0f;
  chirp::Doublet d(cfg);
  d.start();
  Log log;
  std::vector<double> du;
  const int n = (int)(record_s / kDt + 0.5);
  for (int k = 0; k < n; ++k) {
    log.t.push_back(k * kDt);
    du.push_back(d.update((float)kDt));
  }
  const std::vector<double> y = sysid::simulate(tf, du, kDt, sysid::InputHold::kZeroOrder);
  for (size_t i = 0; i < du.size(); ++i) {
    log.u.push_back(trim_u + du[i]);
    log.y.push_back(trim_y + y[i]);
  }
  add_noise(&log, noise_std, seed);
  return log;
}

inline void write_csv(const std::string& path, const Log& log, const char* u_name = "u", const char* y_name = "y") {
  std::ofstream out(path);
  out.precision(10);
  out << "t_s," << u_name << "," << y_name << ",unused\n";
  for (size_t i = 0; i < log.t.size(); ++i) out << log.t[i] << "," << log.u[i] << "," << log.y[i] << ",0\n";
}

}  // namespace synth
