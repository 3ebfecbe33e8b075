// SPDX-License-Identifier: BSD-3-Clause
// quad-model: the quadcopter model's analysis tool. Subcommands print a human-readable report
// on stdout; --json FILE writes the same figures as JSON ("-" = stdout, instead of the text);
// --plot FILE.png draws what is better looked at than read. Errors: one line on stderr, exit 1
// (bad input, an output that cannot be written) or 2 (bad command line, an option value out of
// range); files are written all-or-nothing (docs/tools.md).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "closed_loop_cmd.h"
#include "laws.h"
#include "linear.h"
#include "model.h"
#include "paper.h"
#include "params.h"
#include "plot.h"
#include "predict_cmd.h"
#include "riccati.h"

namespace {

using namespace cli;

// ---------------------------------------------------------------- params

void cmd_params(const Common& c) {
  std::string origin;
  const Params p = load(c, &origin);
  Out o;
  o.text << "parameters: " << origin << "\n";
  json keys = json::object();
  for (const auto& kv : model::param_entries(p)) {
    // A parameter name and its value as printed by the tool (< 40 characters each).
    char line[160];
    (void)std::snprintf(line, sizeof line, "  %-24s = %s\n", kv.first.c_str(), kv.second.c_str());
    o.text << line;
    keys[kv.first] = kv.second;
  }
  const double oh = p.hover_rotor_speed_rad_s(), om = p.max_rotor_speed_rad_s();
  const double rpm = 60.0 / (2 * M_PI);
  const double hover_pulse = model::esc_pulse_us(p, oh);
  const double tw = 4 * p.max_thrust_per_motor_n / (p.mass_kg * p.gravity_m_s2);
  const double shaft_hover_w = 4 * p.drag_factor_n_m_s2 * oh * oh * oh;
  // Near hover, +-100 us on the left/right pairs.
  const double do_per_us = om / (p.esc_max_pulse_us - p.esc_min_pulse_us);
  const double roll_torque_100us = 4 * p.moment_arm_m() * 2 * p.thrust_factor_n_s2 * oh * do_per_us * 100;
  o.text << "derived:\n"
         << "  hover rotor speed        = " << fmt("%.1f", oh) << " rad/s (" << fmt("%.0f", oh * rpm) << " rpm)\n"
         << "  full-pulse rotor speed   = " << fmt("%.1f", om) << " rad/s (" << fmt("%.0f", om * rpm) << " rpm)\n"
         << "  hover pulse              = " << fmt("%.1f", hover_pulse) << " us\n"
         << "  thrust to weight         = " << fmt("%.2f", tw) << "\n"
         << "  shaft power at hover     = " << fmt("%.0f", shaft_hover_w) << " W (4 rotors)\n"
         << "  roll torque, +-100 us    = " << fmt("%.3f", roll_torque_100us)
         << " N m (left pair up, right pair down)\n";
  o.j = {{"source", origin},
         {"params", keys},
         {"derived",
          {{"hover_rotor_speed_rad_s", oh},
           {"max_rotor_speed_rad_s", om},
           {"hover_pulse_us", hover_pulse},
           {"thrust_to_weight", tw},
           {"shaft_power_hover_w", shaft_hover_w},
           {"roll_torque_per_100us_n_m", roll_torque_100us}}}};
  o.finish(c);
}

// ---------------------------------------------------------------- trim

void cmd_trim(const Common& c, double hold_s) {
  check_finite("--hold-s", hold_s);
  if (hold_s < 0 || hold_s > 3600) throw UsageError("--hold-s must be 0..3600");
  const Params p = load(c, nullptr);
  const model::Trim t = trim_or_fail(p, c.altitude_m);
  Out o;
  o.text << "hover trim at " << c.altitude_m << " m (" << t.iterations << " Newton iterations, residual "
         << fmt("%.2e", t.residual) << "):\n";
  for (int i = 0; i < 4; ++i) {
    o.text << "  motor " << i + 1 << ": " << fmt("%.2f", t.rotor_rad_s[i]) << " rad/s, pulse "
           << fmt("%.3f", t.pulse_us[i]) << " us\n";
  }
  o.text << "  U1 = " << fmt("%.4f", t.u.thrust_n) << " N (weight " << fmt("%.4f", p.mass_kg * p.gravity_m_s2)
         << " N), U2 = U3 = U4 = 0\n";
  o.j = {{"altitude_m", c.altitude_m},
         {"rotor_rad_s", t.rotor_rad_s},
         {"pulse_us", t.pulse_us},
         {"thrust_n", t.u.thrust_n},
         {"residual", t.residual}};
  if (hold_s > 0) {
    model::Quadcopter q(p);
    q.reset(t.x, t.rotor_rad_s);
    const long steps = std::lround(hold_s * 1000);
    double pos = 0, ang = 0;
    for (long k = 0; k < steps; ++k) {
      q.set_pulses_us(t.pulse_us);
      q.step(0.001);
      const model::Vec12 x = q.state();
      pos = std::max({pos, std::fabs(x[model::kX]), std::fabs(x[model::kY]), std::fabs(x[model::kZ] - t.x[model::kZ])});
      ang = std::max({ang, std::fabs(x[model::kRoll]), std::fabs(x[model::kPitch]), std::fabs(x[model::kYaw])});
    }
    o.text << "held " << hold_s << " s in the nonlinear model at 1 kHz: max position drift " << fmt("%.2e", pos)
           << " m, max angle " << fmt("%.2e", ang) << " rad\n";
    o.j["hold"] = {{"seconds", hold_s}, {"max_position_drift_m", pos}, {"max_angle_rad", ang}};
  }
  o.finish(c);
}

// ---------------------------------------------------------------- linearize

void cmd_linearize(const Common& c, const std::string& input) {
  const Params p = load(c, nullptr);
  const model::Trim t = trim_or_fail(p, c.altitude_m);
  const model::InputMap map = input_map(input, p, t);
  const model::Linear lin = model::linearize(p, t, map);
  const auto states = model::state_labels();
  std::vector<std::string> in(map.labels.begin(), map.labels.end());
  Out o;
  o.text << "linearized at hover (central differences), x = [u v w p q r x y z phi theta psi] (body z down),\n"
         << "inputs: " << map.name << " [" << map.units[0] << (map.units[1] != map.units[0] ? ", " + map.units[1] : "")
         << "]\n\nA =\n"
         << model::format_matrix(lin.A, states, states) << "\nB =\n"
         << model::format_matrix(lin.B, states, in, 12, 5) << "\neigenvalues of A:\n"
         << eig_text(model::eigenvalues(lin.A));
  o.j = {{"state", states},     {"input", in},         {"input_kind", map.name},
         {"A", to_json(lin.A)}, {"B", to_json(lin.B)}, {"eigenvalues", eig_json(model::eigenvalues(lin.A))}};
  o.finish(c);
}

// ---------------------------------------------------------------- compare with the paper

void cmd_compare(const Common& c) {
  std::string origin;
  const Params p = load(c, &origin);
  const model::Trim t = trim_or_fail(p, c.altitude_m);
  const model::Linear lin = model::linearize(p, t, model::physical_virtual_inputs(p, t));
  const MatrixXd a = model::to_paper_frame_a(lin.A), b = model::to_paper_frame_b(lin.B);
  const auto diffs = model::compare_with_paper(p, a, b);
  const auto states = model::state_labels();
  const std::vector<std::string> in = {"U1", "U2", "U3", "U4"};
  Out o;
  o.text << "Ours against the paper's printed A and B (parameters: " << origin << ")\n"
         << "Both in the paper's frame and state order: x = [u v w p q r x y z phi theta psi], body z up\n"
         << "(ours is z down: v w q r y z theta psi and U3 U4 change sign, paper.h), inputs U1 in N and\n"
         << "U2..U4 in N m of Eq. (2). The paper's printed state vector [X Y Z U V W phi theta psi P Q R]\n"
         << "does not match its own A (rows 7-12 integrate rows 1-6).\n\n"
         << "paper A =\n"
         << model::format_matrix(model::paper_printed_a(), states, states, 8, 4) << "\nours A =\n"
         << model::format_matrix(a, states, states, 8, 4) << "\npaper B =\n"
         << model::format_matrix(model::paper_printed_b(), states, in, 10, 6) << "\nours B =\n"
         << model::format_matrix(b, states, in, 10, 6) << "\n"
         << diffs.size() << " entries differ (|ours - paper| > 1e-3 max(1, |paper|)):\n";
  json list = json::array();
  for (const auto& d : diffs) {
    // Matrix and state names of the paper (a few characters) and two numbers.
    char head[128];
    (void)std::snprintf(head, sizeof head, "  %s(%s,%s): paper %g, ours %.6g\n", d.matrix.c_str(), d.row_label.c_str(),
                        d.col_label.c_str(), d.paper + 0.0, d.ours + 0.0);  // + 0.0: no "-0"
    o.text << head << "      " << d.reason << "\n";
    list.push_back({{"matrix", d.matrix},
                    {"row", d.row_label},
                    {"col", d.col_label},
                    {"paper", d.paper},
                    {"ours", d.ours},
                    {"reason", d.reason}});
  }
  o.j = {{"source", origin},     {"A_paper", to_json(model::paper_printed_a())},
         {"A_ours", to_json(a)}, {"B_paper", to_json(model::paper_printed_b())},
         {"B_ours", to_json(b)}, {"differences", list}};
  o.finish(c);
}

// ---------------------------------------------------------------- open loop

void cmd_openloop(const Common& c, double impulse_us, double impulse_s, double seconds, const std::string& plot_path) {
  check_finite("--impulse-us", impulse_us);
  check_finite("--impulse-s", impulse_s);
  check_finite("--seconds", seconds);
  if (impulse_us <= 0 || impulse_us > 400) throw UsageError("--impulse-us must be in (0, 400]");
  if (impulse_s < 0.001 || impulse_s > 1) throw UsageError("--impulse-s must be in [0.001, 1]");
  if (seconds <= 0 || seconds > 600) throw UsageError("--seconds must be in (0, 600]");
  std::string origin;
  const Params p = load(c, &origin);
  const model::Trim t = trim_or_fail(p, std::max(c.altitude_m, 1000.0));
  const model::Linear lin = model::linearize(p, t, model::pulse_inputs(p, t));
  const Eigen::VectorXcd ev = model::eigenvalues(lin.A);
  double sv = 0;
  const int rank = model::controllability_rank(lin.A, lin.B, 1e-9, &sv);
  Out o;
  o.text << "open loop at hover (parameters: " << origin << "), inputs: ESC pulses\n\neigenvalues of A:\n"
         << eig_text(ev) << "controllability rank " << rank << " of 12 (smallest/largest singular value of the "
         << "column-scaled [B AB ... A^11 B]: " << fmt("%.2e", sv) << ")\n\n";
  // Roll: left pair (3, 4) up, right pair (1, 2) down; pitch: front pair (1, 4) up, rear down.
  const model::Pulses roll_d{-impulse_us, -impulse_us, impulse_us, impulse_us};
  const model::Pulses pitch_d{impulse_us, -impulse_us, -impulse_us, impulse_us};
  struct Axis {
    const char* name;
    model::Pulses d;
    int state;
  } axes[2] = {{"roll", roll_d, model::kRoll}, {"pitch", pitch_d, model::kPitch}};
  plot::Figure fig;
  fig.title =
      "Open-loop pulse responses at hover (+-" + fmt("%g", impulse_us) + " us for " + fmt("%g", impulse_s) + " s)";
  json axes_j = json::array();
  const double deg = 180 / M_PI;
  for (const Axis& ax : axes) {
    Eigen::VectorXd u(4);
    for (int i = 0; i < 4; ++i) u[i] = ax.d[i];
    const model::Response lr = model::linear_pulse_response(lin.A, lin.B, u, impulse_s, 0.001, seconds);
    const model::Response nr = model::nonlinear_pulse_response(p, t, ax.d, impulse_s, 0.001, 0.01, seconds);
    const double lin_end = lr.x.back()[ax.state] * deg, non_end = nr.x.back()[ax.state] * deg;
    // Angle grows as rate * t: the rate after the pulse (linear) gives the smallest pulse that
    // reaches 20 deg in `seconds`.
    const double rate = lr.x.back()[ax.state == model::kRoll ? model::kP : model::kQ];
    const double per_us_s = rate / (impulse_us * impulse_s);  // rad/s per (us s) of pulse area
    const double needed = 20 / deg / seconds / per_us_s;      // us s
    double cross = -1;
    for (size_t k = 0; k < nr.t_s.size(); ++k) {
      if (std::fabs(nr.x[k][ax.state]) * deg > 20) {
        cross = nr.t_s[k];
        break;
      }
    }
    o.text << ax.name << " pulse: " << ax.name << " after " << seconds << " s = " << fmt("%.1f", lin_end)
           << " deg (linear), " << fmt("%.1f", non_end) << " deg (nonlinear); rate after the pulse "
           << fmt("%.4f", rate) << " rad/s, constant (no damping of the rates)"
           << (std::fabs(lin_end) > 90 && ax.state == model::kPitch
                   ? "; the nonlinear pitch folds back past 90 deg (ZYX Euler angles)"
                   : "")
           << "\n"
           << "  over 20 deg " << (cross >= 0 ? "after " + fmt("%.2f", cross) + " s" : std::string("not reached"))
           << " (nonlinear); the smallest pulse reaching 20 deg in " << seconds << " s: " << fmt("%.3g", needed)
           << " us s (e.g. +-" << fmt("%.2g", needed / 0.01) << " us for one 10 ms loop)\n";
    axes_j.push_back({{"axis", ax.name},
                      {"angle_end_linear_deg", lin_end},
                      {"angle_end_nonlinear_deg", non_end},
                      {"rate_after_pulse_rad_s", rate},
                      {"time_over_20deg_s", cross},
                      {"pulse_area_for_20deg_us_s", needed}});
    plot::Panel panel;
    panel.title = std::string(ax.name) + " angle";
    panel.xlabel = "t [s]";
    panel.ylabel = "deg";
    plot::Series sl, sn;
    sl.title = "linear";
    sn.title = "nonlinear";
    for (size_t k = 0; k < lr.t_s.size(); k += 10) {
      sl.x.push_back(lr.t_s[k]);
      sl.y.push_back(lr.x[k][ax.state] * deg);
    }
    for (size_t k = 0; k < nr.t_s.size(); ++k) {
      sn.x.push_back(nr.t_s[k]);
      sn.y.push_back(nr.x[k][ax.state] * deg);
    }
    panel.series = {sl, sn};
    fig.panels.push_back(panel);
  }
  const bool claim =
      axes_j[0]["angle_end_linear_deg"].get<double>() > 20 && axes_j[1]["angle_end_linear_deg"].get<double>() > 20;
  o.text << "\nverdict on the paper (\"roll and pitch angles increase over 20 degrees in 10 seconds because the "
            "roll and pitch rates do not stabilize after an impulse\"): "
         << (claim ? "reproduced" : "not reproduced with this pulse")
         << ". At hover the attitude is a pure double integrator (all 12 eigenvalues at 0 but the drag "
            "poles of u v w): a pulse leaves a constant rate, so the angle grows linearly without bound for "
            "any pulse; 20 deg in 10 s is a statement about the pulse size, not the dynamics.\n";
  o.j = {{"source", origin},
         {"eigenvalues", eig_json(ev)},
         {"controllability_rank", rank},
         {"controllability_sv_ratio", sv},
         {"impulse_us", impulse_us},
         {"impulse_s", impulse_s},
         {"seconds", seconds},
         {"axes", axes_j},
         {"paper_claim_reproduced", claim}};
  if (!plot_path.empty()) {
    std::string err;
    if (!plot::render_png(o.files.stage(plot_path), fig, &err)) throw Failure(err);
    o.text << "plot: " << plot_path << "\n";
  }
  o.finish(c);
}

// ---------------------------------------------------------------- bench

double thread_cpu_s() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

void cmd_bench(const Common& c, double seconds, int repeats) {
  check_finite("--seconds", seconds);
  if (seconds <= 0 || seconds > 36000) throw UsageError("--seconds must be in (0, 36000]");
  if (repeats < 1 || repeats > 100) throw UsageError("--repeat must be 1..100");
  std::string origin;
  const Params p = load(c, &origin);
  const model::Trim t = trim_or_fail(p, 100);
  const double dt = 0.001;
  const long steps = std::lround(seconds / dt);
  std::vector<double> factors, wall_factors;  // per CPU second of this thread, per wall second
  double checksum = 0;
  for (int r = 0; r < repeats; ++r) {
    model::Quadcopter q(p);
    q.reset(t.x, t.rotor_rad_s);
    // Slowly varying pulses, so the rotors, attitude and position all keep moving.
    model::Pulses pulses = t.pulse_us;
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = thread_cpu_s();
    for (long k = 0; k < steps; ++k) {
      const double wobble = (k & 1023) < 512 ? 2.0 : -2.0;
      pulses[0] = t.pulse_us[0] + wobble;
      pulses[2] = t.pulse_us[2] - wobble;
      q.set_pulses_us(pulses);
      q.step(dt);
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double cpu = thread_cpu_s() - cpu_start;
    checksum += q.raw()[model::Quadcopter::kRawQz];
    factors.push_back(seconds / cpu);
    wall_factors.push_back(seconds / wall);
  }
  std::sort(factors.begin(), factors.end());
  std::sort(wall_factors.begin(), wall_factors.end());
  const double median = factors[factors.size() / 2];
  const double wall_median = wall_factors[wall_factors.size() / 2];
  Out o;
  o.text << "nonlinear model, RK4 at 1 kHz (" << p.substeps << " substep" << (p.substeps > 1 ? "s" : "")
         << "), motor lag " << (p.motor_lag ? "on" : "off") << ", drag " << (p.linear_drag ? "on" : "off")
         << ", ground " << (p.ground_contact ? "on" : "off") << ": " << seconds << " simulated s x " << repeats << "\n"
         << "  " << fmt("%.0f", median) << "x faster than real time (median; best " << fmt("%.0f", factors.back())
         << "x, worst " << fmt("%.0f", factors.front()) << "x) per CPU second of one core, "
         << fmt("%.1f", 1e9 * dt / median) << " ns per step\n  (per wall-clock second: " << fmt("%.0f", wall_median)
         << "x; the difference is other load on the machine)\n  goal: 10000x on one core -> "
         << (median >= 10000 ? "met" : "NOT met") << "\n";
  o.j = {{"realtime_factor_median", median},
         {"realtime_factor_wall_median", wall_median},
         {"realtime_factor_best", factors.back()},
         {"realtime_factor_worst", factors.front()},
         {"ns_per_step", 1e9 * dt / median},
         {"simulated_s", seconds},
         {"repeats", repeats},
         {"checksum", checksum}};
  o.finish(c);
}

}  // namespace

int main(int argc, char** argv) try {
  CLI::App app{
      "quad-model: the quadcopter's 6-DOF model, hover trim, linearization against the paper, open- and "
      "closed-loop analysis, LQR gains"};
  app.set_version_flag("--version", QUAD_TOOL_VERSION);
  app.require_subcommand(1);
  Common common;
  auto add_common = [&](CLI::App* sub) {
    sub->add_option("--params", common.params,
                    "parameter file, or 'default' / 'paper-literal' for the sets in tools/model/params")
        ->capture_default_str();
    sub->add_option("--json", common.json_path, "also write the figures as JSON to this file ('-': stdout only)");
    sub->add_option("--altitude", common.altitude_m, "trim altitude above the ground, m")->capture_default_str();
  };

  auto* params = app.add_subcommand("params", "print the parameter set and derived figures");
  add_common(params);
  double hold_s = 0;
  auto* trim = app.add_subcommand("trim", "hover trim; --hold-s N flies it N s in the nonlinear model");
  add_common(trim);
  trim->add_option("--hold-s", hold_s, "seconds to hold the trim in the nonlinear model (0: don't)");
  std::string input = "pulse";
  auto* lin = app.add_subcommand("linearize", "A (12x12) and B (12x4) at hover by central differences");
  add_common(lin);
  lin->add_option("--input", input, "what B is with respect to: pulse (us), rotor (rad/s), virtual (U1 N, U2..U4 N m)")
      ->capture_default_str();
  auto* cmp =
      app.add_subcommand("compare-paper", "side by side with the paper's printed A and B, every difference and why");
  add_common(cmp);
  double impulse_us = 10, impulse_s = 0.01, seconds = 10;
  std::string plot_path;
  auto* ol = app.add_subcommand("openloop", "eigenvalues, controllability, roll and pitch pulse responses");
  add_common(ol);
  ol->add_option("--impulse-us", impulse_us, "differential pulse on the motor pairs, us")->capture_default_str();
  ol->add_option("--impulse-s", impulse_s, "its duration, s")->capture_default_str();
  ol->add_option("--seconds", seconds, "length of the response, s")->capture_default_str();
  ol->add_option("--plot", plot_path, "write the responses as PNG");
  double bench_s = 600;
  int repeats = 5;
  auto* bench = app.add_subcommand("bench", "how many times faster than real time the nonlinear model runs at 1 kHz");
  add_common(bench);
  bench->add_option("--seconds", bench_s, "simulated seconds per run")->capture_default_str();
  bench->add_option("--repeat", repeats, "runs (the median is reported)")->capture_default_str();

  cli::LqrOptions lqr_opt;
  auto add_lqr = [&](CLI::App* sub) {
    sub->add_option("--q", lqr_opt.q, "LQR state weights on roll,pitch,yaw_err,p,q,r (continuous cost)")
        ->capture_default_str();
    sub->add_option("--r", lqr_opt.r, "LQR input weights on U2,U3,U4 (normalized)")->capture_default_str();
    sub->add_flag("--continuous", lqr_opt.continuous, "continuous-time design (default: discrete at 100 Hz)");
  };
  auto* lqr = app.add_subcommand("lqr", "LQR gains for libs/control's state_feedback law, checked on the whole plant");
  add_common(lqr);
  add_lqr(lqr);
  lqr->add_option("--header", lqr_opt.header, "write the gain header (state_feedback_gains.h, format 1) here");
  cli::ClosedLoopOptions cl_opt;
  auto* cl = app.add_subcommand("closedloop",
                                "libs/control's laws on the model: poles, responses, verdict on the paper's claim");
  add_common(cl);
  add_lqr(cl);
  cl->add_option("--kick", cl_opt.kick_rad_s, "initial body-rate kick, rad/s")->capture_default_str();
  cl->add_option("--step-deg", cl_opt.step_deg, "roll setpoint step, deg")->capture_default_str();
  cl->add_option("--yaw-step-deg-s", cl_opt.yaw_step_deg_s, "yaw-rate setpoint step, deg/s")->capture_default_str();
  cl->add_option("--seconds", cl_opt.seconds, "length of each response, s")->capture_default_str();
  cl->add_option("--plot", cl_opt.plot, "write the responses of every law flown on one PNG");
  std::vector<std::string> law_choices = cli::registered_laws();
  law_choices.push_back("all");
  cl->add_option("--law", cl_opt.law,
                 "a law of libs/control/laws, or all (default: " + cli::active_law() + ", the firmware's)")
      ->check(CLI::IsMember(law_choices));

  cli::PredictOptions pr_opt;
  auto* pr = app.add_subcommand("predict",
                                "the frequency response a flight chirp should measure: the firmware's sweep "
                                "through the closed loop with the estimator, estimated as quad-sysid does");
  add_common(pr);
  pr->add_option("--law", pr_opt.law, "a law of libs/control/laws (default: " + cli::active_law() + ")")
      ->check(CLI::IsMember(cli::registered_laws()));
  pr->add_option("--axis", pr_opt.axis, "roll, pitch or yaw")
      ->check(CLI::IsMember({"roll", "pitch", "yaw"}))
      ->capture_default_str();
  pr->add_option("--w-min", pr_opt.w_min_rad_s, "sweep start, rad/s")->check(cli_io::above(0))->capture_default_str();
  pr->add_option("--w-max", pr_opt.w_max_rad_s, "sweep end, rad/s")->check(cli_io::above(0))->capture_default_str();
  pr->add_option("--sweep-s", pr_opt.sweep_s, "sweep length, s")->check(cli_io::within(5, 1000))->capture_default_str();
  pr->add_option("--amplitude", pr_opt.amplitude, "rad (roll/pitch setpoint), rad/s (yaw) or U")
      ->check(cli_io::above(0))
      ->capture_default_str();
  pr->add_flag("--virtual", pr_opt.virtual_command, "inject at U2..U4 (bare airframe) instead of the setpoint");
  pr->add_flag("--ideal", pr_opt.ideal, "the law sees the true state (no estimator)");
  pr->add_option("--compute-delay", pr_opt.compute_delay_s, "sensors read to ESC pulse, s")
      ->check(cli_io::at_least(0))
      ->capture_default_str();
  pr->add_option("--csv", pr_opt.csv, "write the flown record (the log's column names) here");

  // A word that is no subcommand: say so (CLI11 would only say one is required).
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands({})) known = known || sub->get_name() == argv[1];
    if (!known) {
      return cli_io::fail("quad-model", cli_io::kCommandLine,
                          "unknown subcommand " + cli_io::excerpt(argv[1]) + " (see --help)");
    }
  }
  int code = 0;
  if (!cli_io::parse(app, argc, argv, "quad-model", &code)) return code;
  return cli_io::run("quad-model", [&] {
    if (params->parsed()) cmd_params(common);
    else if (trim->parsed()) cmd_trim(common, hold_s);
    else if (lin->parsed()) cmd_linearize(common, input);
    else if (cmp->parsed()) cmd_compare(common);
    else if (ol->parsed()) cmd_openloop(common, impulse_us, impulse_s, seconds, plot_path);
    else if (bench->parsed()) cmd_bench(common, bench_s, repeats);
    else if (lqr->parsed()) cli::cmd_lqr(common, lqr_opt);
    else if (cl->parsed()) cli::cmd_closedloop(common, cl_opt, lqr_opt);
    else if (pr->parsed()) cli::cmd_predict(common, pr_opt);
    return 0;
  });
} catch (const std::exception& e) {  // setting up the command line: still one line, exit 1
  return cli_io::fail("quad-model", cli_io::kBadInput, e.what());
}
