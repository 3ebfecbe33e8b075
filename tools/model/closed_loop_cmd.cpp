// SPDX-License-Identifier: BSD-3-Clause
// quad-model closedloop and lqr: libs/control's laws on the model.
#include "closed_loop_cmd.h"

#include <cstdlib>
#include <sstream>

#include <cmath>
#include <complex>
#include <fstream>

#include "attitude_lqr.h"
#include "closed_loop.h"
#include "laws.h"
#include "plot.h"

namespace cli {
namespace {

constexpr double kDeg = 180 / M_PI;

// Everything both subcommands need: the trim, the plant through the real mixer, the delays.
struct Setup {
  Params p;
  std::string origin;
  model::Trim trim;
  model::InputMap map;    // normalized U through the mixer (unrounded pulses)
  double collective = 0;  // hover U1
  model::Linear lin;      // 12-state, B w.r.t. normalized U
  MatrixXd a, b, c;       // the plant the law closes: 12 states, or 16 with the motor lag
  int delay_samples = 0;  // actuator + sensor delay in loop periods
  double loop_dt_s = 0.01;
};

Setup make_setup(const Common& common, double loop_dt_s) {
  Setup s;
  s.p = load(common, &s.origin);
  s.loop_dt_s = loop_dt_s;
  s.trim = trim_or_fail(s.p, std::max(common.altitude_m, 100.0));
  s.map = model::mixer_inputs(s.p, mixer_unrounded());
  s.collective = s.map.at_trim[0];
  s.lin = model::linearize(s.p, s.trim, s.map);
  s.lin.B = model::input_jacobian_by_fit(s.p, s.trim, s.map, model::Vec4::Constant(1e-3), 5);
  const MatrixXd c12 = model::sensed_matrix_at_hover();
  if (s.p.motor_lag) {
    const model::Linear rotor = model::linearize(s.p, s.trim, model::rotor_speed_inputs(s.trim));
    const model::Linear aug = model::augment_motor_lag(rotor, s.map, s.p.motor_time_constant_s);
    s.a = aug.A;
    s.b = aug.B;
    s.c = MatrixXd::Zero(model::kSensed, 16);
    s.c.leftCols(12) = c12;
  } else {
    s.a = s.lin.A;
    s.b = s.lin.B;
    s.c = c12;
  }
  s.delay_samples = static_cast<int>(std::lround((s.p.actuator_delay_s + s.p.sensor_delay_s) / loop_dt_s));
  return s;
}

quad::AttitudeState trim_state(const Setup& s) {
  model::Output o;
  o.x = s.trim.x;
  return model::attitude_state_of(o);
}

// ------------------------------------------------------------------ linear closed loop

struct Mode {
  std::complex<double> z, s;
  double wn = 0, zeta = 0;
  std::string group;
};

struct LawLinear {
  model::DiscreteSystem law;
  double markov_error = 0;  // max |realized - probed| Markov parameter
  std::vector<Mode> modes;
  bool attitude_stable = true;
  double slowest_attitude_s = 0;  // time constant of the slowest attitude mode, s
};

std::string group_of(const Eigen::VectorXcd& v, int n_plant, bool lag) {
  // Share of the eigenvector in each group of plant states; a mode with almost nothing in the
  // plant is the law's own (or the delay line's).
  double att = 0, head = 0, trans = 0, total = v.squaredNorm();
  for (int i = 0; i < n_plant; ++i) {
    const double m = std::norm(v[i]);
    if (i == model::kYaw) head += m;
    else if (i == model::kU || i == model::kV || i == model::kW || i == model::kX || i == model::kY || i == model::kZ)
      trans += m;
    else att += m;  // phi theta p q r, and the rotor speeds
  }
  (void)lag;
  if (att + head + trans < 1e-9 * total) return "law";
  if (trans >= att && trans >= head) return "translation";
  if (head >= att) return "heading";
  return "attitude";
}

LawLinear analyse_law(const Setup& s, const model::LawFactory& make_law, int probe_samples) {
  LawLinear r;
  const quad::Setpoints sp = {0, 0, 0, static_cast<float>(s.collective)};
  const auto markov = model::probe_law(make_law, sp, trim_state(s), s.loop_dt_s, probe_samples);
  r.law = model::realize(markov, s.loop_dt_s, 1e-6, 40);
  const auto back = model::markov_parameters(r.law, probe_samples);
  for (int k = 0; k <= probe_samples; ++k)
    r.markov_error = std::max(r.markov_error, (back[k] - markov[k]).cwiseAbs().maxCoeff());
  const MatrixXd cl = model::close_loop(s.a, s.b, s.c, r.law, s.delay_samples);
  Eigen::EigenSolver<MatrixXd> es(cl);
  const int n_plant = static_cast<int>(s.a.rows());
  for (int i = 0; i < cl.rows(); ++i) {
    Mode m;
    m.z = es.eigenvalues()[i];
    m.s = std::abs(m.z) > 0 ? std::log(m.z) / s.loop_dt_s : std::complex<double>(-INFINITY, 0);
    m.wn = std::abs(m.s);
    m.zeta = m.wn > 0 && std::isfinite(m.wn) ? -m.s.real() / m.wn : 1;
    m.group = group_of(es.eigenvectors().col(i), n_plant, s.p.motor_lag);
    const double mag = std::abs(m.z);
    if ((m.group == "attitude" || m.group == "law") && mag >= 1 - 1e-9) r.attitude_stable = false;
    if ((m.group == "translation" || m.group == "heading") && mag > 1 + 1e-9) r.attitude_stable = false;
    if (m.group == "attitude" && mag > 1e-12 && mag < 1) {
      r.slowest_attitude_s = std::max(r.slowest_attitude_s, -s.loop_dt_s / std::log(mag));
    }
    r.modes.push_back(m);
  }
  std::sort(r.modes.begin(), r.modes.end(), [](const Mode& a, const Mode& b) { return std::abs(a.z) > std::abs(b.z); });
  return r;
}

std::string modes_text(const LawLinear& r) {
  std::ostringstream o;
  o << "    |z|      z                    s [1/s]              wn [rad/s] zeta   mode\n";
  for (const Mode& m : r.modes) {
    // Seven numbers in fixed widths and a short damping note: < 120 characters.
    char line[200];
    (void)std::snprintf(line, sizeof line, "    %.5f  %8.5f %+8.5fi   %9.3f %+9.3fi   %8.3f  %5.2f  %s\n",
                        std::abs(m.z), m.z.real(), m.z.imag() + 0.0, std::isfinite(m.s.real()) ? m.s.real() : -999.0,
                        m.s.imag() + 0.0, std::isfinite(m.wn) ? m.wn : 999.0, m.zeta, m.group.c_str());
    o << line;
  }
  return o.str();
}

json modes_json(const LawLinear& r) {
  json a = json::array();
  for (const Mode& m : r.modes) {
    a.push_back({{"z", {m.z.real(), m.z.imag()}},
                 {"s", {std::isfinite(m.s.real()) ? m.s.real() : -1e9, m.s.imag()}},
                 {"group", m.group}});
  }
  return a;
}

// ------------------------------------------------------------------ nonlinear responses

struct Flight {
  std::string name;
  model::Trace trace;
  std::vector<double> y;  // the variable judged, in deg or deg/s
  model::ResponseFigures f5, f2;
  double final_value = 0;
};

Flight fly_case(const Setup& s, const model::LawFactory& make_law, const std::string& name, const model::Excitation& ex,
                int judged_state, double final_value, double seconds) {
  Flight f;
  f.name = name;
  model::LoopConfig loop;
  loop.loop_dt_s = s.loop_dt_s;
  f.trace = model::fly(s.p, s.trim, s.collective, make_law(), mixer_as_flown(), ex, seconds, loop);
  for (const auto& x : f.trace.x) f.y.push_back(x[judged_state] * kDeg);
  f.final_value = final_value;
  f.f5 = model::response_figures(f.trace.t_s, f.y, 0, final_value, 0.05);
  f.f2 = model::response_figures(f.trace.t_s, f.y, 0, final_value, 0.02);
  return f;
}

struct LawRun {
  std::string law;   // its folder in libs/control/laws
  std::string name;  // what the report calls this run
  LawLinear linear;
  std::vector<Flight> flights;
};

LawRun run_law(const Setup& s, const std::string& law, const std::string& name, const model::LawFactory& make_law,
               double kick_rad_s, double step_deg, double yaw_step_deg_s, double seconds, int probe_samples) {
  LawRun r;
  r.law = law;
  r.name = name;
  r.linear = analyse_law(s, make_law, probe_samples);
  model::Excitation roll_kick, pitch_kick, yaw_kick, roll_step, yaw_step;
  roll_kick.initial_offset[model::kP] = kick_rad_s;
  pitch_kick.initial_offset[model::kQ] = kick_rad_s;
  yaw_kick.initial_offset[model::kR] = kick_rad_s;
  roll_step.step.roll_rad = static_cast<float>(step_deg / kDeg);
  roll_step.step_t_s = 0;
  yaw_step.step.yaw_rate_rad_s = static_cast<float>(yaw_step_deg_s / kDeg);
  yaw_step.step_t_s = 0;
  r.flights.push_back(fly_case(s, make_law, "roll after a p kick", roll_kick, model::kRoll, 0, seconds));
  r.flights.push_back(fly_case(s, make_law, "pitch after a q kick", pitch_kick, model::kPitch, 0, seconds));
  r.flights.push_back(fly_case(s, make_law, "yaw rate after an r kick", yaw_kick, model::kR, 0, seconds));
  r.flights.push_back(fly_case(s, make_law, "roll step", roll_step, model::kRoll, step_deg, seconds));
  r.flights.push_back(fly_case(s, make_law, "yaw-rate step", yaw_step, model::kR, yaw_step_deg_s, seconds));
  return r;
}

std::string settle_text(const model::ResponseFigures& f) {
  return f.settled ? fmt("%.2f s", f.settle_s) : std::string("not settled");
}

json flight_json(const Flight& f) {
  return {{"case", f.name},
          {"peak", f.f5.peak},
          {"t_peak_s", f.f5.t_peak_s},
          {"settle_5pct_s", f.f5.settled ? f.f5.settle_s : -1},
          {"settle_2pct_s", f.f2.settled ? f.f2.settle_s : -1},
          {"overshoot", f.f5.overshoot},
          {"final", f.y.back()}};
}

void print_run(std::ostringstream& o, const LawRun& r) {
  o << "\n== " << r.name << " ==\n"
    << "linear closed loop (law realized from its own code: order " << r.linear.law.A.rows() << ", Markov fit error "
    << fmt("%.1e", r.linear.markov_error) << "):\n"
    << modes_text(r.linear) << "  attitude modes " << (r.linear.attitude_stable ? "stable" : "UNSTABLE")
    << "; slowest attitude time constant " << fmt("%.3f", r.linear.slowest_attitude_s) << " s\n"
    << "nonlinear model, settling = last time beyond 5 % / 2 % of the peak deviation:\n";
  for (const Flight& f : r.flights) {
    // A law or case name (< 26 characters, padded), a unit and five numbers: < 140 characters.
    char line[240];
    (void)std::snprintf(line, sizeof line, "  %-26s peak %7.2f %-5s at %.2f s, settles %s / %s, end %.3f\n",
                        f.name.c_str(), f.f5.peak, f.name.find("rate") != std::string::npos ? "deg/s" : "deg",
                        f.f5.t_peak_s, settle_text(f.f5).c_str(), settle_text(f.f2).c_str(), f.y.back());
    o << line;
  }
}

// ------------------------------------------------------------------ LQR

Eigen::VectorXd parse_weights(const std::string& text, int n, const char* flag) {
  Eigen::VectorXd w(n);
  std::stringstream in(text);
  std::string item;
  int i = 0;
  while (std::getline(in, item, ',')) {
    if (i >= n) throw UsageError(std::string(flag) + " needs " + std::to_string(n) + " comma-separated weights");
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v)) {
      throw UsageError(std::string(flag) + ": " + cli_io::excerpt(item) + " is not a finite number");
    }
    w[i++] = v;
  }
  if (i != n) throw UsageError(std::string(flag) + " needs " + std::to_string(n) + " comma-separated weights");
  return w;
}

model::AttitudeLqr design(const Setup& s, const LqrOptions& opt) {
  const Eigen::VectorXd q = parse_weights(opt.q, 6, "--q"), r = parse_weights(opt.r, 3, "--r");
  model::AttitudeLqr l;
  std::string err;
  if (!model::design_attitude_lqr(s.lin.A, s.lin.B, q, r, opt.continuous ? 0.0 : s.loop_dt_s, &l, &err))
    throw Failure(err);
  return l;
}

std::string lqr_source(const LqrOptions& opt) {
  return "quad-model lqr: Q=diag(" + opt.q + ") R=diag(" + opt.r + "), " +
         (opt.continuous ? std::string("continuous") : std::string("discrete at 100 Hz")) +
         ", B through libs/mixer, default model set";
}

}  // namespace

void cmd_lqr(const Common& common, const LqrOptions& opt) {
  const Setup s = make_setup(common, 0.01);
  const model::AttitudeLqr l = design(s, opt);
  const MatrixXd& k = l.riccati.K;
  Out o;
  const std::vector<std::string> st = {"roll", "pitch", "yaw_err", "p", "q", "r"}, in = {"U2", "U3", "U4"};
  o.text << "LQR for libs/control's state_feedback law (parameters: " << s.origin << ")\n"
         << "design model: [roll pitch yaw p q r] at hover, inputs U2 U3 U4 through the real mixer\n"
         << "Q = diag(" << opt.q << "), R = diag(" << opt.r << ") on the continuous cost; "
         << (opt.continuous ? "continuous (CARE)" : "discrete at 100 Hz (DARE, ZOH, Q dt, R dt)") << "\n"
         << "Riccati: " << l.riccati.iterations << " iterations, residual " << fmt("%.1e", l.riccati.residual) << "\n\n"
         << "B (design model) =\n"
         << model::format_matrix(l.b, st, in, 11, 5) << "\nK =\n"
         << model::format_matrix(k, in, st, 11, 5) << "\npoles of the design model's closed loop:\n"
         << eig_text(l.riccati.closed_loop_poles);
  // The real law with this K, on the whole plant (motor lag, delays), by its own code.
  const control::StateFeedback::Config cfg = state_feedback_config(k);
  control::StateFeedback check;
  check.init();
  const bool configured = check.configure(cfg);
  const bool self_test = configured && check.self_test();
  const LawLinear lin = analyse_law(s, state_feedback_factory(cfg), 300);
  o.text << "\nthe state_feedback law configured with K: configure " << (configured ? "ok" : "REJECTED")
         << ", self_test " << (self_test ? "passed" : "FAILED") << "\n"
         << "closed loop with the whole plant (" << s.a.rows() << " states" << (s.p.motor_lag ? ", motor lag" : "")
         << ", " << s.delay_samples << " samples of delay), the law realized from its own code (order "
         << lin.law.A.rows() << "):\n"
         << modes_text(lin) << "  attitude modes " << (lin.attitude_stable ? "stable" : "UNSTABLE") << "\n";
  json kj = to_json(k);
  o.j = {{"source", s.origin},
         {"q", opt.q},
         {"r", opt.r},
         {"continuous", opt.continuous},
         {"K", kj},
         {"design_poles", eig_json(l.riccati.closed_loop_poles)},
         {"riccati_residual", l.riccati.residual},
         {"law_configure_ok", configured},
         {"law_self_test", self_test},
         {"full_plant_modes", modes_json(lin)},
         {"attitude_stable", lin.attitude_stable}};
  if (!opt.header.empty()) {
    if (!lin.attitude_stable || !self_test)
      throw Failure("not writing " + opt.header + ": the gain does not pass the checks above");
    std::ostringstream comment;
    comment << "LQR on the hover linearization of tools/model (" << s.origin.substr(s.origin.find_last_of('/') + 1)
            << "), B through libs/mixer.\n"
            << "Q = diag(" << opt.q << ") on [roll pitch yaw_err p q r], R = diag(" << opt.r << ") on [U2 U3 U4],\n"
            << (opt.continuous ? "continuous-time design.\n"
                               : "discrete design at 100 Hz (ZOH, DARE with Q dt, R dt).\n")
            << "Regenerate: quad-model lqr --q " << opt.q << " --r " << opt.r << (opt.continuous ? " --continuous" : "")
            << " --header <this file>";
    const std::string text =
        model::state_feedback_header(k, opt.continuous ? 0.0 : s.loop_dt_s, lqr_source(opt), comment.str());
    o.files.add(opt.header, text);
    o.text << "wrote " << opt.header << "\n";
    o.j["header"] = opt.header;
  }
  o.finish(common);
}

void cmd_closedloop(const Common& common, const ClosedLoopOptions& opt, const LqrOptions& lqr) {
  check_finite("--kick", opt.kick_rad_s);
  check_finite("--step-deg", opt.step_deg);
  check_finite("--yaw-step-deg-s", opt.yaw_step_deg_s);
  check_finite("--seconds", opt.seconds);
  if (opt.seconds <= 0 || opt.seconds > 60) throw UsageError("--seconds must be in (0, 60]");
  if (std::fabs(opt.kick_rad_s) > 10) throw UsageError("--kick must be within +-10 rad/s");
  if (std::fabs(opt.step_deg) > 40) throw UsageError("--step-deg must be within +-40");
  if (std::fabs(opt.yaw_step_deg_s) > 130) throw UsageError("--yaw-step-deg-s must be within +-130");
  // Which laws: one registered folder (default: the one the firmware is built with) or all.
  std::vector<std::string> laws;
  const std::string chosen = opt.law.empty() ? active_law() : opt.law;
  if (chosen == "all") {
    laws = registered_laws();
  } else {
    if (!registered_law_factory(chosen)) throw UsageError("--law: no law '" + chosen + "' in libs/control/laws");
    laws.push_back(chosen);
  }
  const Setup s = make_setup(common, 0.01);
  std::vector<LawRun> runs;
  for (const std::string& law : laws) {
    runs.push_back(run_law(s, law, law + " (its own defaults, as the firmware flies it)", registered_law_factory(law),
                           opt.kick_rad_s, opt.step_deg, opt.yaw_step_deg_s, opt.seconds, 300));
    if (law == "state_feedback") {
      // The same law with the K the LQR designs now from --q/--r (the shipped K is the default's).
      const model::AttitudeLqr l = design(s, lqr);
      runs.push_back(run_law(s, law, "state_feedback, LQR K designed now (" + lqr.q + " / " + lqr.r + ")",
                             state_feedback_factory(state_feedback_config(l.riccati.K)), opt.kick_rad_s, opt.step_deg,
                             opt.yaw_step_deg_s, opt.seconds, 300));
    }
  }
  Out o;
  o.text << "closed loop on the nonlinear model (parameters: " << s.origin << "), 100 Hz law, model at 1 kHz,\n"
         << "libs/mixer's whole-microsecond pulses, ideal sensing; kick = +" << opt.kick_rad_s
         << " rad/s on one body rate at t = 0, steps of " << opt.step_deg << " deg roll and " << opt.yaw_step_deg_s
         << " deg/s yaw rate. Plant: " << s.a.rows() << " states" << (s.p.motor_lag ? " (motor lag)" : "") << ", delay "
         << s.delay_samples << " samples.\n"
         << "Mode groups: attitude (phi theta p q r and rotor speeds), heading (psi), translation (u v w x y z: no "
            "position loop, as in the paper), law (the law's own states).\n";
  json runs_j = json::array();
  for (const LawRun& r : runs) {
    print_run(o.text, r);
    json fl = json::array();
    for (const Flight& f : r.flights) fl.push_back(flight_json(f));
    runs_j.push_back({{"law", r.name},
                      {"folder", r.law},
                      {"realized_order", r.linear.law.A.rows()},
                      {"markov_error", r.linear.markov_error},
                      {"attitude_stable", r.linear.attitude_stable},
                      {"slowest_attitude_s", r.linear.slowest_attitude_s},
                      {"modes", modes_json(r.linear)},
                      {"flights", fl}});
  }
  o.j = {{"source", s.origin}, {"kick_rad_s", opt.kick_rad_s}, {"runs", runs_j}};
  // The paper: "roll, pitch, and yaw responses are stable and return back to the trim value at
  // zero within a second" (impulse responses with its PID gains): judged when its cascade flew.
  const LawRun* pid = nullptr;
  for (const LawRun& r : runs) {
    if (r.law == "cascade_pid" && !pid) pid = &r;
  }
  if (pid) {
    const double roll5 = pid->flights[0].f5.settled ? pid->flights[0].f5.settle_s : INFINITY;
    const double pitch5 = pid->flights[1].f5.settled ? pid->flights[1].f5.settle_s : INFINITY;
    const double yaw5 = pid->flights[2].f5.settled ? pid->flights[2].f5.settle_s : INFINITY;
    double yaw_angle_peak = 0;
    for (const auto& x : pid->flights[2].trace.x)
      yaw_angle_peak = std::max(yaw_angle_peak, std::fabs(x[model::kYaw]) * kDeg);
    const double yaw_angle_end = pid->flights[2].trace.x.back()[model::kYaw] * kDeg;
    const bool within = pid->linear.attitude_stable && roll5 <= 1.2 && pitch5 <= 1.2 && yaw5 <= 1.2;
    o.text << "\nverdict on the paper's claim (roll, pitch and yaw return to trim within about 1 s, its PID gains): "
           << (within ? "holds" : "does not hold")
           << " on this model: after the kicks roll and pitch are within 5 % of "
           << "their peak after " << fmt("%.2f", roll5) << " s and " << fmt("%.2f", pitch5) << " s, the yaw rate after "
           << fmt("%.2f", yaw5) << " s. The yaw angle swings to " << fmt("%.1f", yaw_angle_peak) << " deg and is "
           << fmt("%.2f", yaw_angle_end)
           << " deg at the end: the yaw PI's integral of the rate error is the heading "
              "change, so it restores the heading after a rate disturbance, but nothing holds a heading disturbed by "
              "itself (the neutral 'heading' mode at z = 1 above; there is no heading loop).\n";
    o.j["paper_claim"] = {{"holds", within},
                          {"roll_settle_5pct_s", roll5},
                          {"pitch_settle_5pct_s", pitch5},
                          {"yaw_rate_settle_5pct_s", yaw5},
                          {"yaw_angle_peak_deg", yaw_angle_peak},
                          {"yaw_angle_end_deg", yaw_angle_end}};
  }
  if (!opt.plot.empty()) {
    plot::Figure fig;
    fig.title = "Closed loop on the nonlinear model, libs/control's laws";
    const char* panels[4] = {"roll after a +", "pitch after a +", "yaw rate after a +", "roll step"};
    const char* units[4] = {"deg", "deg", "deg/s", "deg"};
    const int cases[4] = {0, 1, 2, 3};
    for (int pnl = 0; pnl < 4; ++pnl) {
      plot::Panel panel;
      panel.title = pnl < 3 ? std::string(panels[pnl]) + fmt("%g", opt.kick_rad_s) + " rad/s kick"
                            : std::string("roll step of ") + fmt("%g", opt.step_deg) + " deg";
      panel.xlabel = "t [s]";
      panel.ylabel = units[pnl];
      for (const LawRun& r : runs) {
        plot::Series ser;
        ser.title = r.name.substr(0, r.name.find(" ("));
        const Flight& f = r.flights[cases[pnl]];
        ser.x = f.trace.t_s;
        ser.y = f.y;
        panel.series.push_back(ser);
      }
      fig.panels.push_back(panel);
    }
    std::string err;
    if (!plot::render_png(o.files.stage(opt.plot), fig, &err)) throw Failure(err);
    o.text << "plot: " << opt.plot << "\n";
  }
  o.finish(common);
}

}  // namespace cli
