// SPDX-License-Identifier: BSD-3-Clause
// closed_loop.h - flies a control law through the real mixer on the rigid-body test plant.
#pragma once

#include <cmath>
#include <vector>

#include "airframe.h"
#include "mixer.h"
#include "rigid_body_plant.h"

namespace closed_loop {

enum class Axis { kRoll, kPitch, kYaw };

struct Response {
  bool diverged = false;     // non-finite, or more than 1 rad / 20 rad/s off trim
  double peak = 0;           // largest |signal| after the kick
  double settle_5pct_s = 0;  // last time |signal| exceeded 5 % of the peak
  double settle_2pct_s = 0;  // ... 2 % of the peak
  double residual = 0;       // largest |signal| over the last 2 s (a limit cycle's amplitude)
  bool settled = false;      // the last 2 s of the run stayed within 5 % of the peak
  std::vector<double> t_s, signal;
};

struct Options {
  double kick_rad_s = 2.0;  // the impulse, as the body rate it adds (115 deg/s: a hard knock)
  double duration_s = 10.0;
  double loop_dt_s = 0.01;  // the firmware's 100 Hz
  int delay_loops = 0;      // computation/output latency, in loops
};

// The signal that must return to trim: roll or pitch angle, or yaw rate (yaw is rate-commanded).
inline double signal_of(const plant::RigidBody& b, Axis axis) {
  return axis == Axis::kRoll ? b.roll() : (axis == Axis::kPitch ? b.pitch() : b.r());
}

template <class Law>
Response fly_impulse(Law& law, const plant::Params& params, Axis axis, const Options& o = Options()) {
  plant::RigidBody body(params);
  mixer::Mixer mix;
  quad::Setpoints sp = {0, 0, 0, airframe::kHoverCommand};
  std::vector<quad::MotorPulses> queue;  // latency line
  body.set_pulses(mix.mix(quad::VirtualCommands{airframe::kHoverCommand, 0, 0, 0}, true));
  body.settle_motors();
  law.set_armed(true);
  law.reset();
  auto step = [&]() {
    quad::VirtualCommands u = law.update(body.state(), sp, (float)o.loop_dt_s);
    queue.push_back(mix.mix(u, true));
    if ((int)queue.size() > o.delay_loops) {
      body.set_pulses(queue.front());
      queue.erase(queue.begin());
    }
    body.advance(o.loop_dt_s);
  };
  for (int i = 0; i < 100; ++i) step();  // one second at trim
  body.kick(axis == Axis::kRoll ? o.kick_rad_s : 0, axis == Axis::kPitch ? o.kick_rad_s : 0,
            axis == Axis::kYaw ? o.kick_rad_s : 0);
  Response r;
  int n = (int)std::lround(o.duration_s / o.loop_dt_s);
  for (int k = 1; k <= n; ++k) {
    step();
    double y = signal_of(body, axis);
    double t = k * o.loop_dt_s;
    r.t_s.push_back(t);
    r.signal.push_back(y);
    bool off = !std::isfinite(y) || std::fabs(body.roll()) > 1.0 || std::fabs(body.pitch()) > 1.0 ||
               std::fabs(body.r()) > 20.0;
    if (off) {
      r.diverged = true;
      break;
    }
    r.peak = std::fmax(r.peak, std::fabs(y));
  }
  if (r.diverged) return r;
  for (size_t i = 0; i < r.signal.size(); ++i) {
    if (std::fabs(r.signal[i]) > 0.02 * r.peak) r.settle_2pct_s = r.t_s[i];
    if (std::fabs(r.signal[i]) > 0.05 * r.peak) r.settle_5pct_s = r.t_s[i];
    if (r.t_s[i] > o.duration_s - 2.0) r.residual = std::fmax(r.residual, std::fabs(r.signal[i]));
  }
  r.settled = r.settle_5pct_s < o.duration_s - 2.0;
  return r;
}

}  // namespace closed_loop
