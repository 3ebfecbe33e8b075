// SPDX-License-Identifier: BSD-3-Clause
#include "predict.h"

#include <algorithm>
#include <cmath>

#include "attitude.h"
#include "linear.h"

namespace model {
namespace {

quad::ImuSample imu_sample(const Output& o) {
  quad::ImuSample s{};
  const auto& f = o.specific_force_body_m_s2;
  s.accel_m_s2 = {(float)f[0], (float)f[1], (float)f[2]};
  s.gyro_rad_s = {(float)o.x[kP], (float)o.x[kQ], (float)o.x[kR]};
  s.healthy = quad::kSensorAccel | quad::kSensorGyro;  // no compass: yaw from the gyro alone
  return s;
}

}  // namespace

const std::vector<double>* ScriptTrace::column(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return &columns[i];
  }
  return nullptr;
}

bool fly_script(const Params& params, const LawStep& law, const MixStep& mix, const ScriptRun& run, ScriptTrace* out,
                std::string* error, const LoopConfig& loop) {
  if (run.axis < 0 || run.axis > 2) {
    *error = "script axis must be 0 (roll), 1 (pitch) or 2 (yaw)";
    return false;
  }
  Params p = params;
  p.ground_contact = false;
  Trim trim;
  if (!hover_trim(p, 100.0, &trim, error)) return false;
  const double collective = mixer_inputs(p, mix).at_trim[0];
  Quadcopter quad(p);
  quad.reset(trim.x, trim.rotor_rad_s);
  const int sub = std::max(1, (int)std::lround(loop.loop_dt_s / loop.model_dt_s));
  const double h = loop.loop_dt_s / sub;
  const int late = std::min(sub, std::max(0, (int)std::lround(run.compute_delay_s / h)));
  const float dt = (float)loop.loop_dt_s;

  attitude::Estimator est;
  est.configure(attitude::Estimator::Config());
  est.reset(imu_sample(quad.sensed_output()));
  if (run.gps_aided) est.set_earth_acceleration(0.0f, 0.0f, true);
  const quad::Setpoints trim_sp = {0, 0, 0, (float)collective};

  out->names = {"t_s",       "script",  "roll_sp_rad",   "pitch_sp_rad",  "yaw_rate_sp", "roll_rad",
                "pitch_rad", "yaw_rad", "p_rad_s",       "q_rad_s",       "r_rad_s",     "u2",
                "u3",        "u4",      "true_roll_rad", "true_pitch_rad"};
  out->columns.assign(out->names.size(), {});
  for (auto& c : out->columns) c.reserve(run.signal.size());
  const long lead = std::lround(run.lead_in_s / loop.loop_dt_s);
  Pulses held = mix(quad::VirtualCommands{(float)collective, 0, 0, 0});
  for (long k = -lead; k < (long)run.signal.size(); ++k) {
    const double s = k >= 0 ? run.signal[k] : 0.0;
    const Output o = quad.sensed_output();
    quad::AttitudeState st;
    if (run.estimator) {
      est.update(imu_sample(o), quad::kSensorAccel | quad::kSensorGyro, dt);
      st = est.state();
    } else {
      st = attitude_state_of(o);
    }
    quad::Setpoints sp = trim_sp;
    if (!run.virtual_command) {
      if (run.axis == 0) sp.roll_rad += (float)s;
      if (run.axis == 1) sp.pitch_rad += (float)s;
      if (run.axis == 2) sp.yaw_rate_rad_s += (float)s;
    }
    quad::VirtualCommands u = law(st, sp, dt);
    if (run.virtual_command) {
      if (run.axis == 0) u.roll += (float)s;
      if (run.axis == 1) u.pitch += (float)s;
      if (run.axis == 2) u.yaw += (float)s;
    }
    const Pulses pulses = mix(u);
    const Vec12 x = quad.state();
    if (std::fabs(x[kRoll]) > 1.05 || std::fabs(x[kPitch]) > 1.05) {
      *error = "the closed loop diverged (|roll| or |pitch| > 60 deg) " + std::to_string((k + lead) * loop.loop_dt_s) +
               " s into the run";
      return false;
    }
    if (k >= 0) {
      const double row[] = {k * loop.loop_dt_s,
                            s,
                            sp.roll_rad,
                            sp.pitch_rad,
                            sp.yaw_rate_rad_s,
                            st.roll_rad,
                            st.pitch_rad,
                            st.yaw_rad,
                            st.roll_rate_rad_s,
                            st.pitch_rate_rad_s,
                            st.yaw_rate_rad_s,
                            u.roll,
                            u.pitch,
                            u.yaw,
                            x[kRoll],
                            x[kPitch]};
      for (size_t c = 0; c < out->names.size(); ++c) out->columns[c].push_back(row[c]);
    }
    // The pulses of this iteration reach the ESCs compute_delay_s after the sensors were read.
    quad.set_pulses_us(held);
    for (int i = 0; i < late; ++i) quad.step(h);
    quad.set_pulses_us(pulses);
    for (int i = late; i < sub; ++i) quad.step(h);
    held = pulses;
  }
  return true;
}

}  // namespace model
