// SPDX-License-Identifier: BSD-3-Clause
// mimo_synth.h - synthetic multi-axis flight logs for the mimo/ss tests and the benchmark:
// quad-model's 6-DOF nonlinear model (default parameters, rotational drag on, motor lag off,
// an actuator delay) with a roll-pitch coupling put in on purpose (the IMU mounted turned
// about z), flown closed loop by a PD attitude controller so that the off-axis inputs follow
// each sweep (correlated inputs, which bias single-input estimates), one sweep per axis in its
// own record, Gaussian noise on every output. The truth is the model's hover linearization
// seen in the IMU's axes.
#pragma once

#include <cmath>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "chirp.h"
#include "hover_structure.h"
#include "linear.h"
#include "model.h"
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

// The misalignment the tests put in on purpose: the IMU turned about the body z axis by this
// angle, so the logged rates and angles are the body's rotated into the IMU's axes.
constexpr double kMisalignDeg = 20.0;
constexpr double kDelayS = 0.02;  // the model's actuator delay, the same on every input

// The 5-state rotation (p q r phi theta) from body axes into the misaligned IMU's axes.
inline Eigen::MatrixXd imu_rotation(double misalign_deg) {
  const double a = misalign_deg * M_PI / 180.0, c = std::cos(a), s = std::sin(a);
  Eigen::MatrixXd t = Eigen::MatrixXd::Identity(5, 5);
  t(0, 0) = c, t(0, 1) = s, t(1, 0) = -s, t(1, 1) = c;
  t(3, 3) = c, t(3, 4) = s, t(4, 3) = -s, t(4, 4) = c;
  return t;
}

// The model's matrices of a structure at its parameters' values.
inline void matrices(const sysid::StateSpaceStructure& s, Eigen::MatrixXd* a, Eigen::MatrixXd* b) {
  const std::vector<double> th = s.values();
  auto v = [&](const sysid::StateSpaceStructure::Entry& e) {
    return e.parameter < 0 ? e.value : e.value * th[e.parameter];
  };
  a->resize(5, 5);
  b->resize(5, 3);
  for (int r = 0; r < 5; ++r) {
    for (int c = 0; c < 5; ++c) (*a)(r, c) = v(s.a[r][c]);
    for (int c = 0; c < 3; ++c) (*b)(r, c) = v(s.b[r][c]);
  }
}

// What the log of the misaligned craft obeys to first order: quad-model's hover linearization
// seen in the IMU's axes, x_imu = T x, so A' = T A T^-1, B' = T B. For this symmetric craft
// (Ixx = Iyy) the rotation leaves A's rate block alone and puts the coupling into B
// (L_delta_lon = sin a / Iyy, M_delta_lat = -sin a / Ixx); Lq and Mp stay 0. Throws if the
// rotation would change an entry the structure holds fixed (the structure could not fit it).
inline sysid::StateSpaceStructure truth(double misalign_deg = kMisalignDeg) {
  sysid::StateSpaceStructure s = sysid::hover_structure(params());
  Eigen::MatrixXd a, b;
  matrices(s, &a, &b);
  const Eigen::MatrixXd t = imu_rotation(misalign_deg);
  const Eigen::MatrixXd at = t * a * t.inverse(), bt = t * b;
  auto put = [&](std::vector<std::vector<sysid::StateSpaceStructure::Entry>>& m, const Eigen::MatrixXd& v) {
    for (int r = 0; r < (int)v.rows(); ++r) {
      for (int c = 0; c < (int)v.cols(); ++c) {
        sysid::StateSpaceStructure::Entry& e = m[r][c];
        if (e.parameter >= 0) s.params[e.parameter].value = v(r, c) / e.value;
        else if (std::fabs(e.value - v(r, c)) > 1e-9 * (1 + std::fabs(v(r, c))))
          throw sysid::Error("mimo_synth: the misalignment changes a fixed entry");
      }
    }
  };
  put(s.a, at);
  put(s.b, bt);
  for (const auto& d : s.delays) s.params[d.parameter].value = kDelayS;
  return s;
}

struct Log {
  std::vector<double> t;
  std::vector<std::vector<double>> u;              // 3 torques, N m
  std::vector<std::vector<double>> y;              // p q r phi theta, IMU axes
  std::vector<std::pair<double, double>> records;  // t0, t1 of each sweep
};

struct Noise {
  double rate_rad_s = 0.02, angle_rad = 0.004;
};

// Excitation amplitudes (N m): sweeps as a pilot's stick would do on this craft (a few deg/s
// to tens of deg/s), doublets larger, so their response stands well above the sensor noise
// (the doublet is short: a 0.004 N m doublet moves p by ~0.1 rad/s, five times the noise).
struct Amplitude {
  double sweep_roll_pitch = 0.004, sweep_yaw = 0.006;
  double doublet_roll_pitch = 0.02, doublet_yaw = 0.03;
};

// Sweeps (or doublets, `doublets` true) on roll, pitch and yaw torque one after the other, each
// a record of its own, flown by quad-model's 6-DOF nonlinear model (tools/model, RK4, rotor
// speeds commanded through the inverse of Eq. (2) so the torques are what the law asked,
// delayed by the actuator delay) from a hover trim, under a PD attitude loop that closes on the
// IMU's (noise-free) readings: the off-axis inputs follow each sweep, as on a real craft.
inline Log fly(unsigned seed, bool doublets = false, Noise noise = Noise(), double sweep_s = 75.0,
               double misalign_deg = kMisalignDeg, Amplitude amp = Amplitude(), std::vector<int> order = {0, 1, 2}) {
  model::Params p = params();
  p.actuator_delay_s = kDelayS;
  p.ground_contact = false;
  model::Trim trim;
  std::string err;
  if (!model::hover_trim(p, 10.0, &trim, &err)) throw sysid::Error("mimo_synth: " + err);
  model::Quadcopter craft(p);
  craft.reset(trim.x, trim.rotor_rad_s);
  const Eigen::MatrixXd rot = imu_rotation(misalign_deg);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  Log log;
  log.u.assign(3, {});
  log.y.assign(5, {});
  double t = 0;
  for (int axis : order) {
    std::vector<double> exc;
    if (doublets) {
      chirp::DoubletConfig dc;
      dc.amplitude = (float)(axis == 2 ? amp.doublet_yaw : amp.doublet_roll_pitch);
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
      c.amplitude = (float)(axis == 2 ? amp.sweep_yaw : amp.sweep_roll_pitch);
      chirp::Sweep sw(c);
      sw.start();
      while (sw.phase() != chirp::Phase::kDone) exc.push_back(sw.update((float)kDt));
    }
    const double t0 = t;
    for (double e : exc) {
      const model::Vec12 x = craft.state();
      Eigen::VectorXd body(5);
      body << x[model::kP], x[model::kQ], x[model::kR], x[model::kRoll], x[model::kPitch];
      const Eigen::VectorXd imu = rot * body;
      // PD attitude hold on roll and pitch, rate damping on yaw (a 100 Hz loop), in IMU axes.
      Eigen::Vector3d cmd(-0.04 * imu(3) - 0.035 * imu(0), -0.04 * imu(4) - 0.035 * imu(1), -0.02 * imu(2));
      cmd(axis) += e;
      log.t.push_back(t);
      for (int i = 0; i < 3; ++i) log.u[i].push_back(cmd(i));
      for (int o = 0; o < 5; ++o) log.y[o].push_back(imu(o) + (o < 3 ? noise.rate_rad_s : noise.angle_rad) * n01(rng));
      model::VirtualInputs u = trim.u;
      u.roll_n_m += cmd(0);
      u.pitch_n_m += cmd(1);
      u.yaw_n_m += cmd(2);
      model::Rotors rotors;
      if (!model::rotor_speeds_for(p, u, &rotors)) throw sysid::Error("mimo_synth: a rotor would stop");
      craft.set_rotor_speed_commands(rotors);
      craft.step(kDt);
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
