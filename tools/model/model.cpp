// SPDX-License-Identifier: BSD-3-Clause
#include "model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace model {
namespace {

using Coeffs = Quadcopter::Coeffs;

Coeffs make_coeffs(const Params& p) {
  Coeffs c;
  c.b = p.thrust_factor_n_s2;
  c.d = p.drag_factor_n_m_s2;
  c.arm = p.moment_arm_m();
  c.inv_m = 1.0 / p.mass_kg;
  c.g = p.gravity_m_s2;
  c.ixx = p.ixx_kg_m2;
  c.iyy = p.iyy_kg_m2;
  c.izz = p.izz_kg_m2;
  c.inv_ixx = 1.0 / p.ixx_kg_m2;
  c.inv_iyy = 1.0 / p.iyy_kg_m2;
  c.inv_izz = 1.0 / p.izz_kg_m2;
  c.jr = p.rotor_inertia_kg_m2;
  c.gyro_scale = p.gyro_residual_scale;
  c.kxy_m = p.linear_drag ? p.drag_xy_n_s_m / p.mass_kg : 0.0;
  c.kz_m = p.linear_drag ? p.drag_z_n_s_m / p.mass_kg : 0.0;
  c.krot = p.linear_drag ? p.rotational_drag_n_m_s : 0.0;
  c.inv_tau = p.motor_lag ? 1.0 / p.motor_time_constant_s : 0.0;
  c.ryz = (c.iyy - c.izz) * c.inv_ixx;
  c.rzx = (c.izz - c.ixx) * c.inv_iyy;
  c.rxy = (c.ixx - c.iyy) * c.inv_izz;
  c.krot_x = c.krot * c.inv_ixx;
  c.krot_y = c.krot * c.inv_iyy;
  c.krot_z = c.krot * c.inv_izz;
  return c;
}

using Raw = Quadcopter::Raw;

#define QUAD_INLINE inline __attribute__((always_inline))

// What the rotors do to the body, pre-divided by mass and inertia: computed once per distinct
// set of rotor speeds in an RK4 step (three, not four: the two midpoint stages share one).
struct RotorEffect {
  double thrust_m;   // U1 / m
  double roll_acc;   // U2 / Ixx
  double pitch_acc;  // U3 / Iyy
  double yaw_acc;    // U4 / Izz
  double gyro_x;     // J Or / Ixx
  double gyro_y;     // J Or / Iyy
};

QUAD_INLINE RotorEffect rotor_effect(const Coeffs& c, const double* o) {
  const double o1 = o[0] * o[0], o2 = o[1] * o[1], o3 = o[2] * o[2], o4 = o[3] * o[3];
  const double h = c.jr * c.gyro_scale * (o[0] - o[1] + o[2] - o[3]);
  RotorEffect e;
  e.thrust_m = c.b * (o1 + o2 + o3 + o4) * c.inv_m;
  e.roll_acc = c.b * c.arm * (-o1 - o2 + o3 + o4) * c.inv_ixx;
  e.pitch_acc = c.b * c.arm * (o1 - o2 - o3 + o4) * c.inv_iyy;
  e.yaw_acc = c.d * (-o1 + o2 - o3 + o4) * c.inv_izz;
  e.gyro_x = h * c.inv_ixx;
  e.gyro_y = h * c.inv_iyy;
  return e;
}

// Right-hand side of the 13 rigid-body integrator states, with the rotors' effect given. The
// integrator carries the velocity in NED axes: then gravity is a constant, the position rate is
// the velocity itself, and thrust and drag need only the body z axis in NED (the third column of
// R), which is cheaper than the body-axes form with its full R and transport terms. The body
// velocities u v w are R^T v_ned, formed when read out (it is the same ODE).
QUAD_INLINE void rigid_body_derivative(const Coeffs& c, const double* s, const RotorEffect& e, double* ds) {
  const double qw = s[Quadcopter::kRawQw], qx = s[Quadcopter::kRawQx], qy = s[Quadcopter::kRawQy],
               qz = s[Quadcopter::kRawQz];
  // Body z axis in NED: R e_z.
  const double zx = 2 * (qx * qz + qw * qy), zy = 2 * (qy * qz - qw * qx), zz = 1 - 2 * (qx * qx + qy * qy);
  const double vn = s[0], ve = s[1], vd = s[2], p = s[3], q = s[4], r = s[5];
  // Thrust along -z_body; drag -kxy v - (kz - kxy) z (z . v), i.e. R diag(kxy, kxy, kz) R^T v.
  const double along = (c.kz_m - c.kxy_m) * (zx * vn + zy * ve + zz * vd) + e.thrust_m;
  ds[0] = -c.kxy_m * vn - along * zx;
  ds[1] = -c.kxy_m * ve - along * zy;
  ds[2] = c.g - c.kxy_m * vd - along * zz;
  ds[3] = c.ryz * q * r - e.gyro_x * q + e.roll_acc - c.krot_x * p;
  ds[4] = c.rzx * p * r + e.gyro_y * p + e.pitch_acc - c.krot_y * q;
  ds[5] = c.rxy * p * q + e.yaw_acc - c.krot_z * r;
  ds[6] = vn;
  ds[7] = ve;
  ds[8] = vd;
  ds[9] = 0.5 * (-qx * p - qy * q - qz * r);
  ds[10] = 0.5 * (qw * p + qy * r - qz * q);
  ds[11] = 0.5 * (qw * q + qz * p - qx * r);
  ds[12] = 0.5 * (qw * r + qx * q - qy * p);
}

Eigen::Matrix3d rotation_of(const double* q) {
  const double qw = q[0], qx = q[1], qy = q[2], qz = q[3];
  Eigen::Matrix3d m;
  m << 1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qw * qz), 2 * (qx * qz + qw * qy), 2 * (qx * qy + qw * qz),
      1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qw * qx), 2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx),
      1 - 2 * (qx * qx + qy * qy);
  return m;
}

constexpr int kBody = Quadcopter::kRawO1;  // the 13 rigid-body states come first

}  // namespace

namespace {
// The ESC map with its constants folded: the model runs it every step.
QUAD_INLINE double esc_gain(const Params& p, double max_rotor_speed_rad_s) {
  return max_rotor_speed_rad_s / (p.esc_max_pulse_us - p.esc_min_pulse_us);
}
QUAD_INLINE double esc_map(const Params& p, double max_rotor_speed_rad_s, double gain, double pulse_us) {
  // Below motor start, and garbage (NaN, inf, absurd widths): a stopped motor is the safe reading.
  if (!(pulse_us >= p.motor_start_pulse_us) || !(pulse_us <= Quadcopter::kMaxFinitePulse)) return 0.0;
  return std::min(max_rotor_speed_rad_s, (pulse_us - p.esc_min_pulse_us) * gain);
}
}  // namespace

double esc_rotor_speed_rad_s(const Params& p, double pulse_us) {
  const double omax = p.max_rotor_speed_rad_s();
  return esc_map(p, omax, esc_gain(p, omax), pulse_us);
}

double esc_pulse_us(const Params& p, double rotor_speed_rad_s) {
  double s = rotor_speed_rad_s / p.max_rotor_speed_rad_s();
  s = std::min(1.0, std::max(0.0, s));
  double pulse = p.esc_min_pulse_us + s * (p.esc_max_pulse_us - p.esc_min_pulse_us);
  return pulse < p.motor_start_pulse_us ? p.esc_min_pulse_us : pulse;
}

VirtualInputs virtual_inputs(const Params& p, const Rotors& o) {
  const double b = p.thrust_factor_n_s2, a = p.moment_arm_m(), d = p.drag_factor_n_m_s2;
  const double o1 = o[0] * o[0], o2 = o[1] * o[1], o3 = o[2] * o[2], o4 = o[3] * o[3];
  VirtualInputs u;
  u.thrust_n = b * (o1 + o2 + o3 + o4);
  u.roll_n_m = a * b * (-o1 - o2 + o3 + o4);
  u.pitch_n_m = a * b * (o1 - o2 - o3 + o4);
  u.yaw_n_m = d * (-o1 + o2 - o3 + o4);
  return u;
}

bool rotor_speeds_for(const Params& p, const VirtualInputs& u, Rotors* out) {
  const double b = p.thrust_factor_n_s2, a = p.moment_arm_m(), d = p.drag_factor_n_m_s2;
  if (!(d > 0)) return false;  // yaw torque cannot be produced
  // The sign matrix of Eq. (2) has orthogonal rows of norm 2: its inverse is its transpose / 4.
  const double t = u.thrust_n / b, rl = u.roll_n_m / (a * b), pt = u.pitch_n_m / (a * b), yw = u.yaw_n_m / d;
  const double sq[4] = {
      (t - rl + pt - yw) / 4.0,
      (t - rl - pt + yw) / 4.0,
      (t + rl - pt - yw) / 4.0,
      (t + rl + pt + yw) / 4.0,
  };
  for (int i = 0; i < 4; ++i) {
    if (sq[i] < 0) return false;
    (*out)[i] = std::sqrt(sq[i]);
  }
  return true;
}

double gyro_residual_rad_s(const Params& p, const Rotors& o) {
  return p.gyro_residual_scale * (o[0] - o[1] + o[2] - o[3]);
}

Eigen::Matrix3d rotation_body_to_ned(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch), cy = std::cos(yaw),
               sy = std::sin(yaw);
  Eigen::Matrix3d r;
  r << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr, sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
      -sp, cp * sr, cp * cr;
  return r;
}

Vec12 derivative12(const Params& params, const Vec12& x, const Rotors& rotor_rad_s) {
  // The integrator's own right-hand side, transformed to the Euler-angle, body-velocity form:
  // v_body = R^T v_ned, so v_body' = R^T v_ned' - omega x v_body; Euler rates from p q r.
  const Coeffs c = make_coeffs(params);
  const double roll = x[kRoll], pitch = x[kPitch];
  const Eigen::Vector4d q = quaternion_from_euler(roll, pitch, x[kYaw]);
  const Eigen::Matrix3d rot = rotation_of(q.data());
  const Eigen::Vector3d vb(x[kU], x[kV], x[kW]), w(x[kP], x[kQ], x[kR]);
  const Eigen::Vector3d vn = rot * vb;
  double s[kBody];
  for (int i = 0; i < 3; ++i) s[i] = vn[i];
  for (int i = 3; i < 9; ++i) s[i] = x[i];
  for (int i = 0; i < 4; ++i) s[Quadcopter::kRawQw + i] = q[i];
  double ds[kBody];
  rigid_body_derivative(c, s, rotor_effect(c, rotor_rad_s.data()), ds);
  const Eigen::Vector3d vb_dot = rot.transpose() * Eigen::Vector3d(ds[0], ds[1], ds[2]) - w.cross(vb);
  Vec12 dx;
  for (int i = 0; i < 3; ++i) dx[i] = vb_dot[i];
  for (int i = 3; i < 9; ++i) dx[i] = ds[i];
  const double p = x[kP], qr = x[kQ], r = x[kR];
  const double sr = std::sin(roll), cr = std::cos(roll), tp = std::tan(pitch), cp = std::cos(pitch);
  dx[kRoll] = p + tp * (qr * sr + r * cr);
  dx[kPitch] = qr * cr - r * sr;
  dx[kYaw] = (qr * sr + r * cr) / cp;
  return dx;
}

Eigen::Vector4d quaternion_from_euler(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll / 2), sr = std::sin(roll / 2), cp = std::cos(pitch / 2), sp = std::sin(pitch / 2),
               cy = std::cos(yaw / 2), sy = std::sin(yaw / 2);
  return Eigen::Vector4d(cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                         cr * cp * sy - sr * sp * cy);
}

Eigen::Vector3d euler_from_quaternion(const Eigen::Vector4d& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double roll = std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
  const double sp = std::min(1.0, std::max(-1.0, 2 * (w * y - z * x)));
  const double pitch = std::asin(sp);
  const double yaw = std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
  return Eigen::Vector3d(roll, pitch, yaw);
}

Quadcopter::Quadcopter(const Params& params)
    : params_(params),
      c_(make_coeffs(params)),
      max_rotor_speed_rad_s_(params.max_rotor_speed_rad_s()),
      esc_gain_(esc_gain(params, params.max_rotor_speed_rad_s())) {
  std::string why;
  if (!validate(params_, &why)) throw std::invalid_argument("model parameters: " + why);
  reset_on_ground();
}

void Quadcopter::reset(const Vec12& x, const Rotors& rotor_rad_s) {
  const Eigen::Vector4d q = quaternion_from_euler(x[kRoll], x[kPitch], x[kYaw]);
  const Eigen::Vector3d vn = rotation_of(q.data()) * Eigen::Vector3d(x[kU], x[kV], x[kW]);
  for (int i = 0; i < 3; ++i) s_[kRawVn + i] = vn[i];
  for (int i = 3; i < 9; ++i) s_[i] = x[i];
  for (int i = 0; i < 4; ++i) s_[kRawQw + i] = q[i];
  for (int i = 0; i < 4; ++i) s_[kRawO1 + i] = rotor_rad_s[i];
  cmd_now_ = rotor_rad_s;
  t_s_ = 0;
  touchdown_speed_m_s_ = 0;
  on_ground_ = params_.ground_contact && x[kZ] >= 0;
  if (on_ground_) hold_on_ground();
  pending_.clear();
  history_.clear();
  if (params_.sensor_delay_s > 0) history_.push_back(Snapshot{t_s_, s_, cmd_now_, on_ground_});
}

void Quadcopter::reset_on_ground() { reset(Vec12::Zero(), Rotors{}); }

void Quadcopter::set_pulses_us(const Pulses& pulse_us) {
  Rotors cmd;
  for (int i = 0; i < 4; ++i) cmd[i] = esc_map(params_, max_rotor_speed_rad_s_, esc_gain_, pulse_us[i]);
  apply_command(cmd);
}

void Quadcopter::set_pulses(const quad::MotorPulses& pulses) {
  Pulses p;
  for (int i = 0; i < 4; ++i) p[i] = pulses.pulse_us[i];
  set_pulses_us(p);
}

void Quadcopter::set_rotor_speed_commands(const Rotors& rotor_rad_s) {
  Rotors cmd;
  for (int i = 0; i < 4; ++i) {
    double o = rotor_rad_s[i];
    cmd[i] = std::isfinite(o) ? std::max(0.0, o) : 0.0;
  }
  apply_command(cmd);
}

void Quadcopter::apply_command(const Rotors& cmd) {
  if (params_.actuator_delay_s > 0) {
    pending_.push_back(Command{t_s_, cmd});
  } else {
    cmd_now_ = cmd;
  }
}

void Quadcopter::rk4(double h, const Rotors& cmd) {
  // Rotor speeds at the stage times t, t + h/2, t + h. With the motor lag on they follow the
  // first-order lag exactly (a constant command over the step); the rigid body is RK4.
  double o0[4], om[4], o1[4];
  if (params_.motor_lag) {
    if (h != lag_h_) {
      lag_h_ = h;
      lag_half_ = std::exp(-0.5 * h * c_.inv_tau);
    }
    const double half = lag_half_, full = lag_half_ * lag_half_;
    for (int i = 0; i < 4; ++i) {
      const double c = cmd[i], e = s_[kRawO1 + i] - c;
      o0[i] = s_[kRawO1 + i];
      om[i] = c + e * half;
      o1[i] = c + e * full;
    }
  } else {
    for (int i = 0; i < 4; ++i) o0[i] = om[i] = o1[i] = cmd[i];
  }
  const RotorEffect e0 = rotor_effect(c_, o0), em = rotor_effect(c_, om), e1 = rotor_effect(c_, o1);
  double k1[kBody], k2[kBody], k3[kBody], k4[kBody], tmp[kBody];
  const double* s = s_.data();
  // Nothing depends on the position (states 6..8), so the stages skip it.
  tmp[6] = tmp[7] = tmp[8] = 0;
  rigid_body_derivative(c_, s, e0, k1);
#pragma GCC unroll 16
  for (int i = 0; i < kBody; ++i) {
    if (i < 6 || i > 8) tmp[i] = s[i] + 0.5 * h * k1[i];
  }
  rigid_body_derivative(c_, tmp, em, k2);
#pragma GCC unroll 16
  for (int i = 0; i < kBody; ++i) {
    if (i < 6 || i > 8) tmp[i] = s[i] + 0.5 * h * k2[i];
  }
  rigid_body_derivative(c_, tmp, em, k3);
#pragma GCC unroll 16
  for (int i = 0; i < kBody; ++i) {
    if (i < 6 || i > 8) tmp[i] = s[i] + h * k3[i];
  }
  rigid_body_derivative(c_, tmp, e1, k4);
  const double h6 = h / 6.0;
#pragma GCC unroll 16
  for (int i = 0; i < kBody; ++i) s_[i] += h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
  for (int i = 0; i < 4; ++i) s_[kRawO1 + i] = o1[i];
}

void Quadcopter::hold_on_ground() {
  // Resting on level legs: no motion, level, heading kept.
  const Eigen::Vector4d q(s_[kRawQw], s_[kRawQx], s_[kRawQy], s_[kRawQz]);
  const double yaw = euler_from_quaternion(q)[2];
  for (int i = kRawVn; i <= kRawR; ++i) s_[i] = 0;
  s_[kRawZ] = 0;
  s_[kRawQw] = std::cos(yaw / 2);
  s_[kRawQx] = 0;
  s_[kRawQy] = 0;
  s_[kRawQz] = std::sin(yaw / 2);
}

void Quadcopter::step(double dt_s) {
  if (!(dt_s > 0) || !std::isfinite(dt_s)) return;
  // The command that has reached the ESCs by the start of this step.
  while (!pending_.empty() && pending_.front().t_s <= t_s_ - params_.actuator_delay_s + 1e-12) {
    cmd_now_ = pending_.front().rotor_cmd_rad_s;
    pending_.pop_front();
  }
  const Rotors& cmd = cmd_now_;
  if (!params_.motor_lag) {
    for (int i = 0; i < 4; ++i) s_[kRawO1 + i] = cmd[i];
  }
  // Ground contact: the craft rests (level, still, where it is) until the rotors out-thrust its
  // weight; meanwhile only the rotors move.
  if (on_ground_) {
    const double* o = &s_[kRawO1];
    const double thrust = c_.b * (o[0] * o[0] + o[1] * o[1] + o[2] * o[2] + o[3] * o[3]);
    if (thrust > params_.mass_kg * c_.g) {
      on_ground_ = false;
    } else {
      if (params_.motor_lag) {
        const double decay = std::exp(-dt_s * c_.inv_tau);
        for (int i = 0; i < 4; ++i) s_[kRawO1 + i] = cmd[i] + (s_[kRawO1 + i] - cmd[i]) * decay;
      }
      t_s_ += dt_s;
      record_history();
      return;
    }
  }
  const double h = dt_s / params_.substeps;
  for (int k = 0; k < params_.substeps; ++k) rk4(h, cmd);
  // Renormalize: |q| drifts by O(h^5) per step, so one Newton step of 1/sqrt(n2) from 1 is
  // exact to O(h^10) and needs neither a square root nor a division.
  const double n2 =
      s_[kRawQw] * s_[kRawQw] + s_[kRawQx] * s_[kRawQx] + s_[kRawQy] * s_[kRawQy] + s_[kRawQz] * s_[kRawQz];
  const double inv_n = 1.5 - 0.5 * n2;
  for (int i = kRawQw; i <= kRawQz; ++i) s_[i] *= inv_n;
  t_s_ += dt_s;
  if (params_.ground_contact && s_[kRawZ] >= 0) {
    touchdown_speed_m_s_ = std::max(0.0, s_[kRawVd]);
    on_ground_ = true;
    hold_on_ground();
  }
  record_history();
}

void Quadcopter::record_history() {
  if (params_.sensor_delay_s > 0) {
    history_.push_back(Snapshot{t_s_, s_, cmd_now_, on_ground_});
    // Keep one snapshot at or before t - delay; drop the older ones.
    while (history_.size() > 1 && history_[1].t_s <= t_s_ - params_.sensor_delay_s + 1e-12) {
      history_.pop_front();
    }
  }
}

Output Quadcopter::make_output(const Snapshot& snap) const {
  Output out;
  out.t_s = snap.t_s;
  const Raw& s = snap.s;
  out.x = state_of(s);
  for (int i = 0; i < 4; ++i) out.rotor_rad_s[i] = params_.motor_lag ? s[kRawO1 + i] : snap.cmd[i];
  out.on_ground = snap.on_ground;
  const Eigen::Matrix3d rot = rotation_of(&s[kRawQw]);
  if (snap.on_ground) {
    // The ground carries what the rotors do not: the reading is minus gravity.
    out.specific_force_body_m_s2 = -rot.transpose() * Eigen::Vector3d(0, 0, c_.g);
  } else {
    // (thrust + drag) / m, in body axes: the NED acceleration minus gravity, rotated.
    double ds[kBody];
    rigid_body_derivative(c_, s.data(), rotor_effect(c_, out.rotor_rad_s.data()), ds);
    out.specific_force_body_m_s2 = rot.transpose() * Eigen::Vector3d(ds[0], ds[1], ds[2] - c_.g);
  }
  return out;
}

Vec12 Quadcopter::state_of(const Raw& s) {
  Vec12 x;
  const Eigen::Matrix3d rot = rotation_of(&s[kRawQw]);
  const Eigen::Vector3d vb = rot.transpose() * Eigen::Vector3d(s[kRawVn], s[kRawVe], s[kRawVd]);
  for (int i = 0; i < 3; ++i) x[i] = vb[i];
  for (int i = 3; i < 9; ++i) x[i] = s[i];
  const Eigen::Vector3d e = euler_from_quaternion(Eigen::Vector4d(s[kRawQw], s[kRawQx], s[kRawQy], s[kRawQz]));
  x[kRoll] = e[0];
  x[kPitch] = e[1];
  x[kYaw] = e[2];
  return x;
}

Output Quadcopter::output() const { return make_output(Snapshot{t_s_, s_, cmd_now_, on_ground_}); }

Output Quadcopter::sensed_output() const {
  if (params_.sensor_delay_s > 0 && !history_.empty()) return make_output(history_.front());
  return output();
}

Vec12 Quadcopter::state() const { return state_of(s_); }

}  // namespace model
