// SPDX-License-Identifier: BSD-3-Clause
// mimo_synth.h - synthetic multi-axis flight logs for the mimo/ss tests, the seed sweep and the
// benchmark: the rotational dynamics of quad-model's hover linearization (sysid::hover_structure
// of the default parameters with rotational drag on) with a roll-pitch coupling put in on
// purpose (a product of inertia Ixy), flown closed loop by a PD attitude controller so that the
// off-axis inputs follow each sweep (correlated inputs, which bias single-input estimates),
// one sweep per axis in its own record, delays per input, Gaussian noise on every output.
#pragma once

#include <cmath>
#include <deque>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "chirp.h"
#include "hover_structure.h"
#include "linear.h"
#include "params.h"
#include "sysid.h"

namespace mimo_synth {

constexpr double kDt = 0.01;

inline model::Params params() {
  model::Params p;
  std::string err;
  model::load_params(std::string(QUAD_MODEL_PARAMS_DIR) + "/default.params", model::Params(), &p, &err);
  p.rotational_drag_n_m_s = 0.005;  // on, so Lp, Mq, Nr are not zero
  p.motor_lag = false;              // the delays stand for the lag here
  return p;
}

inline int index_of(const sysid::StateSpaceStructure& s, const std::string& name) {
  for (size_t i = 0; i < s.params.size(); ++i)
    if (s.params[i].name == name) return (int)i;
  return -1;
}

// The craft with the coupling: rigid body with inertia [[Ixx, -Ixy, 0], [-Ixy, Iyy, 0],
// [0, 0, Izz]] and rotational drag krot, so rates' = I^-1 (torque - krot rates).
inline sysid::StateSpaceStructure truth(double ixy_fraction = 0.3) {
  const model::Params p = params();
  sysid::StateSpaceStructure s = sysid::hover_structure(p);
  Eigen::Matrix3d inertia;
  const double ixy = ixy_fraction * p.ixx_kg_m2;
  inertia << p.ixx_kg_m2, -ixy, 0, -ixy, p.iyy_kg_m2, 0, 0, 0, p.izz_kg_m2;
  const Eigen::Matrix3d inv = inertia.inverse();
  const double k = p.rotational_drag_n_m_s;
  auto set = [&](const char* n, double v) { s.params[index_of(s, n)].value = v; };
  set("Lp", -k * inv(0, 0));
  set("Lq", -k * inv(0, 1));
  set("Mp", -k * inv(1, 0));
  set("Mq", -k * inv(1, 1));
  set("Nr", -k * inv(2, 2));
  set("L_delta_lat", inv(0, 0));
  set("L_delta_lon", inv(0, 1));
  set("M_delta_lat", inv(1, 0));
  set("M_delta_lon", inv(1, 1));
  set("N_delta_ped", inv(2, 2));
  set("tau_lat", 0.02);
  set("tau_lon", 0.03);
  set("tau_ped", 0.01);
  return s;
}

struct Log {
  std::vector<double> t;
  std::vector<std::vector<double>> u;              // 3 torques, N m
  std::vector<std::vector<double>> y;              // p q r phi theta
  std::vector<std::pair<double, double>> records;  // t0, t1 of each sweep
};

struct Noise {
  double rate_rad_s = 0.02, angle_rad = 0.004;
};

// Sweeps (or doublets, `doublets` true) on roll, pitch and yaw torque one after the other, each
// a record of its own, flown under the PD loop; the controller sees the noise-free state.
inline Log fly(const sysid::StateSpaceStructure& s, unsigned seed, bool doublets = false, Noise noise = Noise(),
               double sweep_s = 75.0) {
  Eigen::MatrixXd a(5, 5), b(5, 3);
  const std::vector<double> th = s.values();
  for (int r = 0; r < 5; ++r) {
    for (int c = 0; c < 5; ++c)
      a(r, c) = s.a[r][c].parameter < 0 ? s.a[r][c].value : s.a[r][c].value * th[s.a[r][c].parameter];
    for (int c = 0; c < 3; ++c)
      b(r, c) = s.b[r][c].parameter < 0 ? s.b[r][c].value : s.b[r][c].value * th[s.b[r][c].parameter];
  }
  Eigen::MatrixXd ad, bd;
  model::c2d_zoh(a, b, kDt, &ad, &bd);
  int delay_steps[3];
  for (int i = 0; i < 3; ++i) delay_steps[i] = (int)std::lround(th[s.delays[i].parameter] / kDt);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  Log log;
  log.u.assign(3, {});
  log.y.assign(5, {});
  Eigen::VectorXd x = Eigen::VectorXd::Zero(5);
  std::deque<Eigen::Vector3d> line[3];
  double t = 0;
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> exc;
    if (doublets) {
      chirp::DoubletConfig dc;
      dc.amplitude = axis == 2 ? 0.006f : 0.004f;
      dc.half_period_s = axis == 2 ? 0.5f : 0.7f;
      dc.trim_hold_s = 1.0f;
      chirp::Doublet d(dc);
      d.start();
      for (int k = 0; k < 800; ++k) exc.push_back(d.update((float)kDt));
    } else {
      chirp::SweepConfig c;
      c.w_min_rad_s = 0.5f;
      c.w_max_rad_s = axis == 2 ? 30.0f : 25.0f;
      c.sweep_s = (float)sweep_s;
      c.amplitude = axis == 2 ? 0.006f : 0.004f;  // N m
      chirp::Sweep sw(c);
      sw.start();
      while (sw.phase() != chirp::Phase::kDone) exc.push_back(sw.update((float)kDt));
    }
    const double t0 = t;
    for (double e : exc) {
      // PD attitude hold on roll and pitch, rate damping on yaw (a 100 Hz loop).
      Eigen::Vector3d cmd(-0.04 * x(3) - 0.035 * x(0), -0.04 * x(4) - 0.035 * x(1), -0.02 * x(2));
      cmd(axis) += e;
      log.t.push_back(t);
      for (int i = 0; i < 3; ++i) log.u[i].push_back(cmd(i));
      log.y[0].push_back(x(0) + noise.rate_rad_s * n01(rng));
      log.y[1].push_back(x(1) + noise.rate_rad_s * n01(rng));
      log.y[2].push_back(x(2) + noise.rate_rad_s * n01(rng));
      log.y[3].push_back(x(3) + noise.angle_rad * n01(rng));
      log.y[4].push_back(x(4) + noise.angle_rad * n01(rng));
      Eigen::Vector3d delayed;
      for (int i = 0; i < 3; ++i) {
        line[i].push_back(cmd);
        while ((int)line[i].size() > delay_steps[i] + 1) line[i].pop_front();
        delayed(i) = (int)line[i].size() == delay_steps[i] + 1 ? line[i].front()(i) : 0.0;
      }
      x = ad * x + bd * delayed;
      t += kDt;
    }
    log.records.push_back({t0, t - kDt});
  }
  return log;
}

inline sysid::MimoData data(const Log& log) {
  sysid::MimoData d;
  d.input_names = {"roll_torque_n_m", "pitch_torque_n_m", "yaw_torque_n_m"};
  d.output_names = {"p", "q", "r", "phi", "theta"};
  d.dt_s = kDt;
  for (const auto& rec : log.records) {
    sysid::MimoRecord r;
    const size_t a = (size_t)std::lround(rec.first / kDt), b = (size_t)std::lround(rec.second / kDt) + 1;
    r.t_s.assign(log.t.begin() + a, log.t.begin() + b);
    for (const auto& u : log.u) r.inputs.emplace_back(u.begin() + a, u.begin() + b);
    for (const auto& y : log.y) r.outputs.emplace_back(y.begin() + a, y.begin() + b);
    d.records.push_back(r);
  }
  return d;
}

inline void write_csv(const std::string& path, const Log& log) {
  std::ofstream out(path);
  out.precision(10);
  out << "t_s,roll_torque_n_m,pitch_torque_n_m,yaw_torque_n_m,p,q,r,phi,theta\n";
  for (size_t k = 0; k < log.t.size(); ++k) {
    out << log.t[k];
    for (const auto& u : log.u) out << "," << u[k];
    for (const auto& y : log.y) out << "," << y[k];
    out << "\n";
  }
}

}  // namespace mimo_synth
