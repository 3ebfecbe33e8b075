// SPDX-License-Identifier: BSD-3-Clause
#include "linear.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include <unsupported/Eigen/MatrixFunctions>

namespace model {
namespace {

bool fail(std::string* error, const std::string& why) {
  if (error) *error = why;
  return false;
}

Rotors to_rotors(const Vec4& v) { return Rotors{v[0], v[1], v[2], v[3]}; }

// The four trimmed rows: w', p', q', r'.
Vec4 trim_residual(const Params& p, const Vec12& x, const Vec4& o) {
  const Vec12 dx = derivative12(p, x, to_rotors(o));
  return Vec4(dx[kW], dx[kP], dx[kQ], dx[kR]);
}

}  // namespace

bool hover_trim(const Params& p, double altitude_m, Trim* trim, std::string* error) {
  Trim t;
  t.x = Vec12::Zero();
  t.x[kZ] = -altitude_m;
  Vec4 o = Vec4::Constant(p.hover_rotor_speed_rad_s());
  int it = 0;
  for (; it < 50; ++it) {
    const Vec4 r = trim_residual(p, t.x, o);
    if (r.cwiseAbs().maxCoeff() < 1e-12) break;
    Eigen::Matrix4d j;
    for (int k = 0; k < 4; ++k) {
      const double h = 1e-6 * std::max(1.0, std::fabs(o[k]));
      Vec4 op = o, om = o;
      op[k] += h;
      om[k] -= h;
      j.col(k) = (trim_residual(p, t.x, op) - trim_residual(p, t.x, om)) / (2 * h);
    }
    o -= j.fullPivLu().solve(r);
  }
  t.iterations = it;
  t.rotor_rad_s = to_rotors(o);
  t.residual = derivative12(p, t.x, t.rotor_rad_s).cwiseAbs().maxCoeff();
  if (!(t.residual < 1e-9))
    return fail(error, "hover trim did not converge (residual " + std::to_string(t.residual) + ")");
  for (int i = 0; i < 4; ++i) {
    if (o[i] >= p.max_rotor_speed_rad_s())
      return fail(error, "hover needs more than full pulse on motor " + std::to_string(i + 1));
    t.pulse_us[i] = esc_pulse_us(p, o[i]);
    if (t.pulse_us[i] < p.motor_start_pulse_us) {
      return fail(error, "hover needs a pulse below motor start on motor " + std::to_string(i + 1));
    }
  }
  t.u = virtual_inputs(p, t.rotor_rad_s);
  *trim = t;
  return true;
}

InputMap rotor_speed_inputs(const Trim& trim) {
  InputMap m;
  m.name = "rotor speed";
  m.labels = {"O1", "O2", "O3", "O4"};
  m.units = {"rad/s", "rad/s", "rad/s", "rad/s"};
  m.to_rotors = [](const Vec4& u) { return to_rotors(u); };
  m.at_trim = Vec4(trim.rotor_rad_s[0], trim.rotor_rad_s[1], trim.rotor_rad_s[2], trim.rotor_rad_s[3]);
  return m;
}

InputMap pulse_inputs(const Params& p, const Trim& trim) {
  InputMap m;
  m.name = "ESC pulse";
  m.labels = {"pulse1", "pulse2", "pulse3", "pulse4"};
  m.units = {"us", "us", "us", "us"};
  m.to_rotors = [p](const Vec4& u) {
    Rotors o;
    for (int i = 0; i < 4; ++i) o[i] = esc_rotor_speed_rad_s(p, u[i]);
    return o;
  };
  m.at_trim = Vec4(trim.pulse_us[0], trim.pulse_us[1], trim.pulse_us[2], trim.pulse_us[3]);
  return m;
}

InputMap physical_virtual_inputs(const Params& p, const Trim& trim) {
  InputMap m;
  m.name = "virtual inputs (physical)";
  m.labels = {"U1", "U2", "U3", "U4"};
  m.units = {"N", "N m", "N m", "N m"};
  m.to_rotors = [p](const Vec4& u) {
    VirtualInputs v;
    v.thrust_n = u[0];
    v.roll_n_m = u[1];
    v.pitch_n_m = u[2];
    v.yaw_n_m = u[3];
    Rotors o{};
    rotor_speeds_for(p, v, &o);  // near hover every rotor is well inside its range
    return o;
  };
  m.at_trim = Vec4(trim.u.thrust_n, trim.u.roll_n_m, trim.u.pitch_n_m, trim.u.yaw_n_m);
  return m;
}

namespace {
void snap_small(MatrixXd* m, double noise_floor) {
  const double big = m->cwiseAbs().maxCoeff();
  for (int i = 0; i < m->rows(); ++i) {
    for (int j = 0; j < m->cols(); ++j) {
      if (std::fabs((*m)(i, j)) < noise_floor * big) (*m)(i, j) = 0;
    }
  }
}
}  // namespace

Linear linearize(const Params& p, const Trim& trim, const InputMap& map, double rel_step, double noise_floor) {
  Linear lin;
  lin.x0 = trim.x;
  lin.u0 = map.at_trim;
  lin.input_name = map.name;
  lin.A = MatrixXd::Zero(12, 12);
  lin.B = MatrixXd::Zero(12, 4);
  const Rotors o0 = map.to_rotors(map.at_trim);
  for (int j = 0; j < 12; ++j) {
    const double h = rel_step * std::max(1.0, std::fabs(trim.x[j]));
    Vec12 xp = trim.x, xm = trim.x;
    xp[j] += h;
    xm[j] -= h;
    lin.A.col(j) = (derivative12(p, xp, o0) - derivative12(p, xm, o0)) / (2 * h);
  }
  for (int j = 0; j < 4; ++j) {
    const double h = rel_step * std::max(1.0, std::fabs(map.at_trim[j]));
    Vec4 up = map.at_trim, um = map.at_trim;
    up[j] += h;
    um[j] -= h;
    lin.B.col(j) = (derivative12(p, trim.x, map.to_rotors(up)) - derivative12(p, trim.x, map.to_rotors(um))) / (2 * h);
  }
  snap_small(&lin.A, noise_floor);
  snap_small(&lin.B, noise_floor);
  return lin;
}

Linear augment_motor_lag(const Linear& rotor, const InputMap& map, double tau_s, double rel_step) {
  Linear out;
  out.x0 = rotor.x0;
  out.u0 = map.at_trim;
  out.input_name = map.name;
  out.A = MatrixXd::Zero(16, 16);
  out.A.topLeftCorner(12, 12) = rotor.A;
  out.A.topRightCorner(12, 4) = rotor.B;
  out.A.bottomRightCorner(4, 4) = -MatrixXd::Identity(4, 4) / tau_s;
  Eigen::Matrix4d j;
  for (int k = 0; k < 4; ++k) {
    const double h = rel_step * std::max(1.0, std::fabs(map.at_trim[k]));
    Vec4 up = map.at_trim, um = map.at_trim;
    up[k] += h;
    um[k] -= h;
    const Rotors a = map.to_rotors(up), b = map.to_rotors(um);
    for (int i = 0; i < 4; ++i) j(i, k) = (a[i] - b[i]) / (2 * h);
  }
  out.B = MatrixXd::Zero(16, 4);
  out.B.bottomRows(4) = j / tau_s;
  return out;
}

Eigen::VectorXcd eigenvalues(const MatrixXd& a) {
  Eigen::EigenSolver<MatrixXd> es(a, false);
  return es.eigenvalues();
}

int controllability_rank(const MatrixXd& a, const MatrixXd& b, double tol, double* sv_ratio) {
  const int n = static_cast<int>(a.rows()), m = static_cast<int>(b.cols());
  MatrixXd c(n, n * m);
  MatrixXd block = b;
  for (int k = 0; k < n; ++k) {
    c.middleCols(k * m, m) = block;
    block = a * block;
  }
  for (int j = 0; j < c.cols(); ++j) {
    const double norm = c.col(j).norm();
    if (norm > 0) c.col(j) /= norm;
  }
  Eigen::JacobiSVD<MatrixXd> svd(c);
  const VectorXd s = svd.singularValues();
  int rank = 0;
  for (int i = 0; i < s.size(); ++i) {
    if (s[i] > tol * s[0]) ++rank;
  }
  if (sv_ratio) *sv_ratio = s[0] > 0 ? s[std::min<int>(n, s.size()) - 1] / s[0] : 0;
  return rank;
}

void c2d_zoh(const MatrixXd& a, const MatrixXd& b, double dt, MatrixXd* ad, MatrixXd* bd) {
  const int n = static_cast<int>(a.rows()), m = static_cast<int>(b.cols());
  MatrixXd big = MatrixXd::Zero(n + m, n + m);
  big.topLeftCorner(n, n) = a * dt;
  big.topRightCorner(n, m) = b * dt;
  const MatrixXd e = big.exp();
  *ad = e.topLeftCorner(n, n);
  *bd = e.topRightCorner(n, m);
}

Response linear_pulse_response(const MatrixXd& a, const MatrixXd& b, int input, double amplitude, double pulse_s,
                               double dt_s, double t_end_s) {
  VectorXd u = VectorXd::Zero(b.cols());
  u[input] = amplitude;
  return linear_pulse_response(a, b, u, pulse_s, dt_s, t_end_s);
}

Response linear_pulse_response(const MatrixXd& a, const MatrixXd& b, const VectorXd& input, double pulse_s, double dt_s,
                               double t_end_s) {
  MatrixXd ad, bd;
  c2d_zoh(a, b, dt_s, &ad, &bd);
  Response r;
  VectorXd x = VectorXd::Zero(a.rows());
  const int steps = static_cast<int>(std::lround(t_end_s / dt_s));
  const int pulse_steps = std::max(1, static_cast<int>(std::lround(pulse_s / dt_s)));
  for (int k = 0; k <= steps; ++k) {
    r.t_s.push_back(k * dt_s);
    r.x.push_back(x);
    if (k < pulse_steps) {
      x = ad * x + bd * input;
    } else {
      x = ad * x;
    }
  }
  return r;
}

Response nonlinear_pulse_response(const Params& p, const Trim& trim, const Pulses& delta_us, double pulse_s,
                                  double dt_s, double sample_s, double t_end_s) {
  Params free_air = p;
  free_air.ground_contact = false;
  Quadcopter q(free_air);
  q.reset(trim.x, trim.rotor_rad_s);
  Pulses on = trim.pulse_us;
  for (int i = 0; i < 4; ++i) on[i] += delta_us[i];
  Response r;
  const long steps = std::lround(t_end_s / dt_s);
  const long pulse_steps = std::max(1L, std::lround(pulse_s / dt_s));
  const long every = std::max(1L, std::lround(sample_s / dt_s));
  for (long k = 0; k <= steps; ++k) {
    if (k % every == 0) {
      r.t_s.push_back(q.time_s());
      const Vec12 x = q.state();
      r.x.push_back(VectorXd(x));
    }
    if (k == steps) break;
    q.set_pulses_us(k < pulse_steps ? on : trim.pulse_us);
    q.step(dt_s);
  }
  return r;
}

std::vector<std::string> state_labels() { return {"u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi"}; }

std::string format_matrix(const MatrixXd& m, const std::vector<std::string>& row_labels,
                          const std::vector<std::string>& col_labels, int width, int precision) {
  std::ostringstream out;
  // Table cells: a label or a number in `width` columns (callers pass 8..16); a longer label is
  // cut, which only narrows the printed table.
  char buf[64];
  (void)std::snprintf(buf, sizeof buf, "%8s", "");
  out << buf;
  for (int j = 0; j < m.cols(); ++j) {
    (void)std::snprintf(buf, sizeof buf, "%*s", width,
                        j < static_cast<int>(col_labels.size()) ? col_labels[j].c_str() : "");
    out << buf;
  }
  out << '\n';
  for (int i = 0; i < m.rows(); ++i) {
    (void)std::snprintf(buf, sizeof buf, "%8s", i < static_cast<int>(row_labels.size()) ? row_labels[i].c_str() : "");
    out << buf;
    for (int j = 0; j < m.cols(); ++j) {
      const double v = m(i, j);
      if (v == 0) {
        (void)std::snprintf(buf, sizeof buf, "%*s", width, "0");
      } else {
        (void)std::snprintf(buf, sizeof buf, "%*.*g", width, precision, v);
      }
      out << buf;
    }
    out << '\n';
  }
  return out.str();
}

}  // namespace model
