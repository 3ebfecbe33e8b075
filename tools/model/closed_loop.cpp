// SPDX-License-Identifier: BSD-3-Clause
#include "closed_loop.h"

#include <algorithm>
#include <cmath>

namespace model {
namespace {

float quad::AttitudeState::*const kSensedField[kSensed] = {
    &quad::AttitudeState::roll_rad,        &quad::AttitudeState::pitch_rad,        &quad::AttitudeState::yaw_rad,
    &quad::AttitudeState::roll_rate_rad_s, &quad::AttitudeState::pitch_rate_rad_s, &quad::AttitudeState::yaw_rate_rad_s,
    &quad::AttitudeState::altitude_m,      &quad::AttitudeState::climb_rate_m_s,
};

Vec4 to_vec(const quad::VirtualCommands& u) { return Vec4(u.collective, u.roll, u.pitch, u.yaw); }

quad::VirtualCommands from_vec(const Vec4& v) {
  return quad::VirtualCommands{static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]),
                               static_cast<float>(v[3])};
}

}  // namespace

quad::AttitudeState attitude_state_of(const Output& out) {
  const Vec12& x = out.x;
  const Eigen::Matrix3d r = rotation_body_to_ned(x[kRoll], x[kPitch], x[kYaw]);
  const double zdot = r.row(2).dot(Eigen::Vector3d(x[kU], x[kV], x[kW]));
  quad::AttitudeState s;
  s.roll_rad = static_cast<float>(x[kRoll]);
  s.pitch_rad = static_cast<float>(x[kPitch]);
  s.yaw_rad = static_cast<float>(x[kYaw]);
  s.roll_rate_rad_s = static_cast<float>(x[kP]);
  s.pitch_rate_rad_s = static_cast<float>(x[kQ]);
  s.yaw_rate_rad_s = static_cast<float>(x[kR]);
  s.altitude_m = static_cast<float>(-x[kZ]);
  s.climb_rate_m_s = static_cast<float>(-zdot);
  return s;
}

std::vector<std::string> sensed_labels() { return {"roll", "pitch", "yaw", "p", "q", "r", "altitude", "climb"}; }

MatrixXd sensed_matrix_at_hover() {
  MatrixXd c = MatrixXd::Zero(kSensed, 12);
  c(0, kRoll) = c(1, kPitch) = c(2, kYaw) = 1;
  c(3, kP) = c(4, kQ) = c(5, kR) = 1;
  c(6, kZ) = -1;
  c(7, kW) = -1;
  return c;
}

InputMap mixer_inputs(const Params& p, const MixStep& mix) {
  InputMap m;
  m.name = "normalized virtual commands (through the mixer)";
  m.labels = {"U1", "U2", "U3", "U4"};
  m.units = {"1", "1", "1", "1"};
  m.to_rotors = [p, mix](const Vec4& u) {
    const Pulses pulses = mix(from_vec(u));
    Rotors o;
    for (int i = 0; i < 4; ++i) o[i] = esc_rotor_speed_rad_s(p, pulses[i]);
    return o;
  };
  auto thrust = [&](double c) {
    const Rotors o = m.to_rotors(Vec4(c, 0, 0, 0));
    return p.thrust_factor_n_s2 * (o[0] * o[0] + o[1] * o[1] + o[2] * o[2] + o[3] * o[3]);
  };
  const double weight = p.mass_kg * p.gravity_m_s2;
  double lo = 0, hi = 1;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (thrust(mid) < weight ? lo : hi) = mid;
  }
  // The pulses are whole microseconds: of the two neighbours take the closer thrust.
  const double c = std::fabs(thrust(lo) - weight) <= std::fabs(thrust(hi) - weight) ? lo : hi;
  m.at_trim = Vec4(c, 0, 0, 0);
  return m;
}

MatrixXd input_jacobian_by_fit(const Params& p, const Trim& trim, const InputMap& map, const Vec4& h, int points) {
  MatrixXd b = MatrixXd::Zero(12, 4);
  for (int j = 0; j < 4; ++j) {
    Vec12 sxy = Vec12::Zero();
    double sxx = 0;
    for (int k = -points; k <= points; ++k) {
      Vec4 u = map.at_trim;
      const double dx = k * h[j];
      u[j] += dx;
      sxy += dx * derivative12(p, trim.x, map.to_rotors(u));
      sxx += dx * dx;
    }
    b.col(j) = sxy / sxx;  // the x values are centred, so the intercept drops out
  }
  return b;
}

Trace fly(const Params& p, const Trim& trim, double hover_collective, const LawStep& law, const MixStep& mix,
          const Excitation& ex, double t_end_s, const LoopConfig& loop, int warmup) {
  Params free_air = p;
  free_air.ground_contact = false;
  Quadcopter q(free_air);
  q.reset(trim.x + ex.initial_offset, trim.rotor_rad_s);
  const int sub = std::max(1, static_cast<int>(std::lround(loop.loop_dt_s / loop.model_dt_s)));
  const double h = loop.loop_dt_s / sub;
  const long loops = std::lround(t_end_s / loop.loop_dt_s);
  const quad::Setpoints trim_sp = {0, 0, 0, static_cast<float>(hover_collective)};
  {
    Output at_trim;
    at_trim.x = trim.x;
    const quad::AttitudeState s = attitude_state_of(at_trim);
    for (int k = 0; k < warmup; ++k) law(s, trim_sp, static_cast<float>(loop.loop_dt_s));
  }
  Trace tr;
  for (long k = 0; k <= loops; ++k) {
    const double t = k * loop.loop_dt_s;
    quad::Setpoints sp = trim_sp;
    if (ex.step_t_s >= 0 && t >= ex.step_t_s - 1e-9) {
      sp.roll_rad += ex.step.roll_rad;
      sp.pitch_rad += ex.step.pitch_rad;
      sp.yaw_rate_rad_s += ex.step.yaw_rate_rad_s;
      sp.collective += ex.step.collective;
    }
    quad::VirtualCommands u = law(attitude_state_of(q.sensed_output()), sp, static_cast<float>(loop.loop_dt_s));
    if (ex.add_duration_s > 0 && t >= ex.add_t0_s - 1e-9 && t < ex.add_t0_s + ex.add_duration_s - 1e-9) {
      u.collective += ex.add.collective;
      u.roll += ex.add.roll;
      u.pitch += ex.add.pitch;
      u.yaw += ex.add.yaw;
    }
    const Pulses pulses = mix(u);
    tr.t_s.push_back(t);
    tr.x.push_back(q.state());
    tr.u.push_back(u);
    tr.pulses.push_back(pulses);
    if (k == loops) break;
    q.set_pulses_us(pulses);
    for (int i = 0; i < sub; ++i) q.step(h);
  }
  return tr;
}

std::vector<MatrixXd> markov_parameters(const DiscreteSystem& s, int n) {
  std::vector<MatrixXd> y;
  y.push_back(s.D);
  MatrixXd ak_b = s.B;
  for (int k = 1; k <= n; ++k) {
    y.push_back(s.C * ak_b);
    ak_b = s.A * ak_b;
  }
  return y;
}

DiscreteSystem realize(const std::vector<MatrixXd>& markov, double dt_s, double tol, int max_order, int rows,
                       int cols) {
  const int n = static_cast<int>(markov.size()) - 1;
  const int p = static_cast<int>(markov[0].rows()), m = static_cast<int>(markov[0].cols());
  if (rows <= 0) rows = n / 2;
  if (cols <= 0) cols = n - rows;
  rows = std::max(1, std::min(rows, n - 1));
  cols = std::max(1, std::min(cols, n - rows));
  MatrixXd h0(rows * p, cols * m), h1(rows * p, cols * m);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      h0.block(i * p, j * m, p, m) = markov[i + j + 1];
      h1.block(i * p, j * m, p, m) = markov[i + j + 2 <= n ? i + j + 2 : n];
    }
  }
  Eigen::JacobiSVD<MatrixXd> svd(h0, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  int order = 0;
  while (order < sv.size() && order < max_order && sv[order] > tol * sv[0]) ++order;
  DiscreteSystem s;
  s.dt_s = dt_s;
  s.D = markov[0];
  s.singular_values = sv;
  if (order == 0) {
    s.A = MatrixXd::Zero(0, 0);
    s.B = MatrixXd::Zero(0, m);
    s.C = MatrixXd::Zero(p, 0);
    return s;
  }
  const MatrixXd u = svd.matrixU().leftCols(order), v = svd.matrixV().leftCols(order);
  const Eigen::VectorXd sr = sv.head(order).cwiseSqrt();
  const Eigen::VectorXd sri = sr.cwiseInverse();
  s.A = sri.asDiagonal() * u.transpose() * h1 * v * sri.asDiagonal();
  s.B = (sr.asDiagonal() * v.transpose()).leftCols(m);
  s.C = (u * sr.asDiagonal()).topRows(p);
  return s;
}

std::vector<MatrixXd> probe_law(const LawFactory& make_law, const quad::Setpoints& sp,
                                const quad::AttitudeState& trim_state, double loop_dt_s, int samples, double delta,
                                int warmup) {
  std::vector<MatrixXd> y(samples + 1, MatrixXd::Zero(4, kSensed));
  const float dt = static_cast<float>(loop_dt_s);
  for (int j = 0; j < kSensed; ++j) {
    std::vector<Vec4> plus, minus;
    for (int sign = -1; sign <= 1; sign += 2) {
      LawStep law = make_law();
      for (int w = 0; w < warmup; ++w) law(trim_state, sp, dt);
      std::vector<Vec4>& out = sign > 0 ? plus : minus;
      for (int k = 0; k <= samples; ++k) {
        quad::AttitudeState s = trim_state;
        if (k == 0) s.*kSensedField[j] += static_cast<float>(sign * delta);
        out.push_back(to_vec(law(s, sp, dt)));
      }
    }
    for (int k = 0; k <= samples; ++k) y[k].col(j) = (plus[k] - minus[k]) / (2 * delta);
  }
  return y;
}

MatrixXd close_loop(const MatrixXd& a, const MatrixXd& b, const MatrixXd& c, const DiscreteSystem& law,
                    int delay_samples) {
  MatrixXd phi, gam;
  c2d_zoh(a, b, law.dt_s, &phi, &gam);
  const int n = static_cast<int>(a.rows()), nc = static_cast<int>(law.A.rows()), m = static_cast<int>(b.cols());
  const int d = std::max(0, delay_samples);
  const int total = n + nc + m * d;
  MatrixXd z = MatrixXd::Zero(total, total);
  // The law: xi' = Ac xi + Bc y, u = Cc xi + Dc y, y = C x.
  const MatrixXd bc_c = law.B * c, dc_c = law.D * c;
  if (nc > 0) {
    z.block(n, 0, nc, n) = bc_c;
    z.block(n, n, nc, nc) = law.A;
  }
  if (d == 0) {
    z.topLeftCorner(n, n) = phi + gam * dc_c;
    if (nc > 0) z.block(0, n, n, nc) = gam * law.C;
  } else {
    z.topLeftCorner(n, n) = phi;
    z.block(0, n + nc + m * (d - 1), n, m) = gam;  // the oldest output reaches the plant
    z.block(n + nc, 0, m, n) = dc_c;
    if (nc > 0) z.block(n + nc, n, m, nc) = law.C;
    for (int i = 1; i < d; ++i) z.block(n + nc + m * i, n + nc + m * (i - 1), m, m) = MatrixXd::Identity(m, m);
  }
  return z;
}

ResponseFigures response_figures(const std::vector<double>& t, const std::vector<double>& y, double t0_s,
                                 double final_value, double band_rel, double band_abs) {
  ResponseFigures f;
  double initial = final_value;
  bool have_initial = false;
  for (size_t k = 0; k < t.size(); ++k) {
    if (t[k] < t0_s - 1e-9) continue;
    if (!have_initial) {
      initial = y[k];
      have_initial = true;
    }
    const double e = std::fabs(y[k] - final_value);
    if (e > f.peak) {
      f.peak = e;
      f.t_peak_s = t[k] - t0_s;
    }
  }
  const double band = band_abs > 0 ? band_abs : band_rel * f.peak;
  f.settle_s = 0;
  for (size_t k = 0; k < t.size(); ++k) {
    if (t[k] < t0_s - 1e-9) continue;
    if (std::fabs(y[k] - final_value) > band) f.settle_s = t[k] - t0_s;
  }
  f.settled = !y.empty() && std::fabs(y.back() - final_value) <= band;
  const double span = final_value - initial;
  if (std::fabs(span) > 0) {
    double beyond = 0;
    for (size_t k = 0; k < t.size(); ++k) {
      if (t[k] < t0_s - 1e-9) continue;
      beyond = std::max(beyond, (y[k] - final_value) * (span > 0 ? 1 : -1));
    }
    f.overshoot = beyond / std::fabs(span);
  }
  return f;
}

}  // namespace model
