// SPDX-License-Identifier: BSD-3-Clause
// model.h - the quadcopter's 6-DOF nonlinear model (Bresciani 2008, as the paper's Eq. (1)-(2)
// with the corrections of ../shared/paper/NOTES.md), driven by the four ESC pulses.
//
// Frames (libs/types/quad_types.h): body x forward, y right, z down; earth north, east, down.
// Positive roll = right side down, pitch = nose up, yaw = nose right. Motor 1 front right CW,
// 2 rear right CCW, 3 rear left CW, 4 front left CCW (viewed from above).
// The paper's Eq. (1) is written in a z-up body frame (+U1/m and -g cos(theta) cos(phi) on
// w-dot, +g sin(theta) on u-dot); everything here is z-down, and paper.h converts, in one place,
// only to compare matrices with the paper.
//
// The 12-state vector, in the paper's real order (its printed A integrates rows 1-6 in 7-12):
//   x = [u v w p q r x y z phi theta psi]
//   u v w: body velocity (m/s), p q r: body rates (rad/s), x y z: NED position (m, z = -altitude),
//   phi theta psi: ZYX Euler angles (rad).
// The integrator itself carries a unit quaternion instead of the Euler angles (no trigonometry
// in the right-hand side, no gimbal lock) plus the four rotor speeds when the motor lag is on.
//
// Equations (z down), T_i = b O_i^2, a = moment arm (l of Eq. (2), see params.h):
//   U1 = T1 + T2 + T3 + T4
//   U2 = a (-T1 - T2 + T3 + T4)        roll torque   (left pair up -> right side down)
//   U3 = a ( T1 - T2 - T3 + T4)        pitch torque  (front pair up -> nose up)
//   U4 = d (-O1^2 + O2^2 - O3^2 + O4^2) yaw torque   (a CW rotor's drag yaws the body left)
//   Or = s (O1 - O2 + O3 - O4)         rotor angular momentum J Or along body +z (s = 1)
//   u' = r v - q w - g sin(theta)                  - kxy u / m
//   v' = p w - r u + g cos(theta) sin(phi)         - kxy v / m
//   w' = q u - p v + g cos(theta) cos(phi) - U1/m  - kz w / m
//   p' = ((Iyy - Izz) q r - J q Or + U2 - krot p) / Ixx
//   q' = ((Izz - Ixx) p r + J p Or + U3 - krot q) / Iyy
//   r' = ((Ixx - Iyy) p q          + U4 - krot r) / Izz
//   [x y z]' = R(phi, theta, psi) [u v w];  Euler rates from p q r.
//   O_i' = (O_ss(pulse_i) - O_i) / tau   (motor lag on, integrated exactly over a step with
//                                         the command held; else O_i = O_ss(pulse_i))
// The q' gyroscopic sign is Bresciani's (+); the paper's Eq. (1) prints "-" (a further slip).
#pragma once

#include <array>
#include <deque>

#include <Eigen/Dense>

#include "params.h"
#include "quad_types.h"

namespace model {

enum StateIndex : int { kU, kV, kW, kP, kQ, kR, kX, kY, kZ, kRoll, kPitch, kYaw, kStateCount };
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Rotors = std::array<double, 4>;  // rotor speeds, rad/s, motor 1..4
using Pulses = std::array<double, 4>;  // ESC pulse widths, us, motor 1..4

// The paper's U1..U4 in physical units.
struct VirtualInputs {
  double thrust_n = 0;
  double roll_n_m = 0;
  double pitch_n_m = 0;
  double yaw_n_m = 0;
};

// Steady rotor speed for an ESC pulse (0 below motor_start_pulse_us and for garbage: NaN,
// infinite or absurd widths; clamped at full pulse).
double esc_rotor_speed_rad_s(const Params& p, double pulse_us);
// The pulse that gives a steady rotor speed (the inverse on the running range, clamped).
double esc_pulse_us(const Params& p, double rotor_speed_rad_s);

VirtualInputs virtual_inputs(const Params& p, const Rotors& rotor_rad_s);
// Rotor speeds that produce U (inverse of Eq. (2)); false if a rotor would need O^2 < 0.
bool rotor_speeds_for(const Params& p, const VirtualInputs& u, Rotors* rotor_rad_s);
double gyro_residual_rad_s(const Params& p, const Rotors& rotor_rad_s);

// The 12-state right-hand side with the rotors at the given speeds (quasi-static: the motor
// lag is not part of it). Ground contact and delays are events of Quadcopter::step(), not of
// the vector field. For analysis: linearization, trim, Jacobians.
Vec12 derivative12(const Params& p, const Vec12& x, const Rotors& rotor_rad_s);

// Body to NED rotation for ZYX Euler angles.
Eigen::Matrix3d rotation_body_to_ned(double roll_rad, double pitch_rad, double yaw_rad);

struct Output {
  double t_s = 0;
  Vec12 x = Vec12::Zero();
  // What an ideal accelerometer reads: (total force - gravity) / m in body axes, so about
  // (0, 0, -g) in hover and at rest on level ground.
  Eigen::Vector3d specific_force_body_m_s2 = Eigen::Vector3d::Zero();
  Rotors rotor_rad_s{};
  bool on_ground = false;
  double altitude_m() const { return -x[kZ]; }
};

// The nonlinear model in time. Feed pulses (or rotor-speed commands), step, read the state.
// Fixed-step classical RK4 with Params::substeps internal steps per step() call; the quaternion
// is renormalized after each step.
class Quadcopter {
 public:
  explicit Quadcopter(const Params& params = Params());

  const Params& params() const { return params_; }

  // The craft at x (Euler form) with the rotors spinning at rotor_rad_s; time 0, delay lines
  // filled with the matching pulses, on_ground if ground contact is on and z >= 0.
  void reset(const Vec12& x, const Rotors& rotor_rad_s);
  // At rest on level ground at the origin, heading north, rotors stopped, pulses at esc_min.
  void reset_on_ground();

  // The ESC pulses from now on (through the actuator delay, the ESC map and the motor lag).
  void set_pulses_us(const Pulses& pulse_us);
  void set_pulses(const quad::MotorPulses& pulses);
  // Rotor speed commands, bypassing the ESC map (the paper's model takes rotor speeds).
  void set_rotor_speed_commands(const Rotors& rotor_rad_s);

  // Advances by dt_s (> 0).
  void step(double dt_s);

  double time_s() const { return t_s_; }
  bool on_ground() const { return on_ground_; }
  // Descent speed at the last touchdown (m/s, 0 if none yet): a crash is the caller's verdict.
  double last_touchdown_speed_m_s() const { return touchdown_speed_m_s_; }

  Output output() const;         // now
  Output sensed_output() const;  // as it was sensor_delay_s ago (the latest step at or before)
  Vec12 state() const;           // output().x, cheaper

  // Raw integrator state, for tests and the simulator's own checks: NED velocity, body rates,
  // NED position, quaternion (body to NED), rotor speeds.
  enum RawIndex : int {
    kRawVn,
    kRawVe,
    kRawVd,
    kRawP,
    kRawQ,
    kRawR,
    kRawX,
    kRawY,
    kRawZ,
    kRawQw,
    kRawQx,
    kRawQy,
    kRawQz,
    kRawO1,
    kRawO2,
    kRawO3,
    kRawO4,
    kRawCount
  };
  using Raw = std::array<double, kRawCount>;
  const Raw& raw() const { return s_; }
  static Vec12 state_of(const Raw& raw);

  // Pulses above this (or NaN) are garbage: the motor reads as stopped.
  static constexpr double kMaxFinitePulse = 1e9;

  struct Coeffs {  // precomputed from Params; public so the free functions share it
    double b, d, arm, inv_m, g, ixx, iyy, izz, inv_ixx, inv_iyy, inv_izz, jr, gyro_scale;
    double kxy_m, kz_m, krot;
    double inv_tau;
    double ryz, rzx, rxy;           // (Iyy - Izz) / Ixx, (Izz - Ixx) / Iyy, (Ixx - Iyy) / Izz
    double krot_x, krot_y, krot_z;  // krot / I
  };

 private:
  struct Command {
    double t_s;
    Rotors rotor_cmd_rad_s;  // after the ESC map
  };
  struct Snapshot {
    double t_s;
    Raw s;
    Rotors cmd;
    bool on_ground;
  };

  void apply_command(const Rotors& cmd);
  void rk4(double h, const Rotors& cmd);
  void hold_on_ground();
  void record_history();
  Output make_output(const Snapshot& snap) const;

  Params params_;
  Coeffs c_;
  double max_rotor_speed_rad_s_;
  double esc_gain_;  // rad/s per us of pulse above esc_min
  Raw s_{};
  double t_s_ = 0;
  bool on_ground_ = false;
  double touchdown_speed_m_s_ = 0;
  Rotors cmd_now_{};                  // the command the rotors see now
  double lag_h_ = -1, lag_half_ = 0;  // cached exp(-h / (2 tau)) for the last step size
  std::deque<Command> pending_;       // actuator delay line
  std::deque<Snapshot> history_;      // sensor delay line
};

// Quaternion (w, x, y, z; body to NED) from ZYX Euler angles and back.
Eigen::Vector4d quaternion_from_euler(double roll_rad, double pitch_rad, double yaw_rad);
Eigen::Vector3d euler_from_quaternion(const Eigen::Vector4d& q);

}  // namespace model
