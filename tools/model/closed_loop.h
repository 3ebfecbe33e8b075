// SPDX-License-Identifier: BSD-3-Clause
// closed_loop.h - the control loop around the model, for any control law and mixer given as
// callables (the quad-model tool binds libs/control's laws and libs/mixer; tests bind their own):
//   - fly(): the nonlinear model at model_dt with the law at loop_dt (100 Hz), ideal sensing
//     of the (sensor-delayed) state, the mixer's pulses through the actuator delay, ESC map and
//     motor lag; a torque impulse or setpoint steps as excitation;
//   - the law's linear behaviour at trim, measured from its own code: impulse probes of each
//     AttitudeState input give its Markov parameters, and the Ho-Kalman (ERA) realization of
//     those is a state-space model of the law, whatever its internals;
//   - the discrete closed loop of that with the plant (ZOH at loop_dt), and its eigenvalues;
//   - response figures (peak, settling time).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "linear.h"
#include "model.h"
#include "quad_types.h"

namespace model {

// One law instance: update(state, setpoints, dt) -> U1..U4 (normalized). A fresh instance per
// call of the factory (each with its own memory).
using LawStep = std::function<quad::VirtualCommands(const quad::AttitudeState&, const quad::Setpoints&, float)>;
using LawFactory = std::function<LawStep()>;
// A mixer: U1..U4 to the four pulses (us). The firmware's writes whole microseconds; an unrounded
// one (its motor commands) is what to differentiate through.
using MixStep = std::function<Pulses(const quad::VirtualCommands&)>;

// What the law sees: the model's output as quad::AttitudeState (ideal estimator).
quad::AttitudeState attitude_state_of(const Output& out);
constexpr int kSensed = 8;  // roll pitch yaw p q r altitude climb, in AttitudeState order
std::vector<std::string> sensed_labels();
// The sensed vector as a linear function of the 12-state x at a level hover: y = C x.
MatrixXd sensed_matrix_at_hover();

// The pulses' effect through the real mixer: U (normalized) -> pulses -> ESC map -> rotors.
// at_trim is (hover collective, 0, 0, 0), the collective found by bisection so the mixed
// pulses give the hover thrust (to the mixer's pulse resolution, if it rounds).
InputMap mixer_inputs(const Params& p, const MixStep& mix);

// B by least squares over u0 + k h_j e_j, k = -points..points: the mixer's pulses are whole
// microseconds, so a plain central difference of a small step sees the rounding; the plant is
// exactly quadratic in the pulses, which a symmetric fit cancels. Returns the 12 x 4 B.
MatrixXd input_jacobian_by_fit(const Params& p, const Trim& trim, const InputMap& map, const Vec4& h, int points);

struct LoopConfig {
  double loop_dt_s = 0.01;    // the firmware's 100 Hz
  double model_dt_s = 0.001;  // model steps per loop = loop_dt / model_dt (rounded)
};

struct Excitation {
  Vec12 initial_offset = Vec12::Zero();      // added to the trim state at t = 0 (a rate "impulse")
  quad::VirtualCommands add = {0, 0, 0, 0};  // added to the law's output ...
  double add_t0_s = 0.5;                     // ... from t0 for duration (the impulse)
  double add_duration_s = 0.0;
  quad::Setpoints step = {0, 0, 0, 0};  // added to the trim setpoints from step_t_s
  double step_t_s = -1;                 // < 0: no step
};

struct Trace {
  std::vector<double> t_s;
  std::vector<Vec12> x;
  std::vector<quad::VirtualCommands> u;  // after the excitation
  std::vector<Pulses> pulses;
};

// The closed loop from a hover trim with the law's trim setpoints (level, zero yaw rate, the
// hover collective). The law first runs `warmup` loops on the trim state (the craft was
// hovering under it before t = 0, so its memory is at trim when the excitation comes). Ground
// contact off. Records one sample per loop.
Trace fly(const Params& p, const Trim& trim, double hover_collective, const LawStep& law, const MixStep& mix,
          const Excitation& ex, double t_end_s, const LoopConfig& loop = LoopConfig(), int warmup = 10);

// ---------------------------------------------------------------- linear view of a law

struct DiscreteSystem {
  MatrixXd A, B, C, D;
  double dt_s = 0;
  Eigen::VectorXd singular_values;  // of the Hankel matrix the realization came from
};

// Markov parameters Y_0..Y_n (outputs x inputs) of a discrete system: Y_0 = D, Y_k = C A^(k-1) B.
std::vector<MatrixXd> markov_parameters(const DiscreteSystem& s, int n);

// Ho-Kalman / ERA realization from Y_0..Y_n: Hankel matrices of `rows` x `cols` blocks,
// order = number of Hankel singular values above tol * largest (at most max_order).
DiscreteSystem realize(const std::vector<MatrixXd>& markov, double dt_s, double tol = 1e-5, int max_order = 30,
                       int rows = 0, int cols = 0);

// The law's Markov parameters at trim: each AttitudeState input in turn gets +-delta at one
// sample (after `warmup` trim samples), the difference of the outputs / 2 delta is column j of
// Y_k. Outputs U1..U4.
std::vector<MatrixXd> probe_law(const LawFactory& make_law, const quad::Setpoints& trim_setpoints,
                                const quad::AttitudeState& trim_state, double loop_dt_s, int samples,
                                double delta = 1e-3, int warmup = 5);

// Plant (continuous A, B w.r.t. normalized U, sensed C) discretized with ZOH at the law's dt,
// closed with the law's realization; `delay_samples` whole loop periods between the law's
// output and the plant (actuator plus sensor delay, rounded). Returns the closed-loop matrix.
MatrixXd close_loop(const MatrixXd& a, const MatrixXd& b, const MatrixXd& c, const DiscreteSystem& law,
                    int delay_samples = 0);

// ---------------------------------------------------------------- response figures

struct ResponseFigures {
  double peak = 0;  // largest |y - final|
  double t_peak_s = 0;
  double settle_s = 0;   // from t0: last time |y - final| exceeded band * peak (or abs band)
  bool settled = false;  // |y - final| inside the band at the end of the record
  double overshoot = 0;  // for steps: (max beyond final) / |final - initial|
};
// y against t, from t0_s; band_abs > 0 uses an absolute band instead of band_rel * peak.
ResponseFigures response_figures(const std::vector<double>& t, const std::vector<double>& y, double t0_s,
                                 double final_value, double band_rel, double band_abs = 0);

}  // namespace model
