// SPDX-License-Identifier: BSD-3-Clause
// quad-sysid report end to end on logs the test makes: flight-test records flown through
// quad-model's closed loop (model::fly_script, the law and estimator the firmware flies) or
// through a known transfer function, written as the CSV quad-log csv writes (the columns the
// report reads), the binary run on them, its report.json read back.
//  - the model's own flight: every segment found, the prediction matches (it is the same model);
//  - a flight on a different craft (a slower motor, a longer delay): the report says it differs,
//    names where, and --check exits 3;
//  - a known transfer function (the paper's roll model) comes back from the fit;
//  - segmentation: chirp/doublet/mission by script_kind, every script a chirp without it;
//  - bad input: one line and the documented exit code.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "chirp.h"
#include "laws.h"
#include "predict.h"
#include "sysid.h"
#include "test_temp_dir.h"

namespace {

const std::string& dir() { return test_tools::temp_dir("sysid_report_"); }

struct Outcome {
  int status = -1;
  bool crashed = false;
  std::string out, err;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Outcome run(const std::string& args) {
  const std::string out = dir() + "stdout.txt", err = dir() + "stderr.txt";
  const int rc = std::system((std::string(QUAD_SYSID_BIN) + " " + args + " >" + out + " 2>" + err).c_str());
  Outcome r;
  r.crashed = WIFSIGNALED(rc) || (WIFEXITED(rc) && WEXITSTATUS(rc) >= 128);
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

int lines(const std::string& s) { return (int)std::count(s.begin(), s.end(), '\n'); }

// A log being assembled: records one after the other, trim between them.
struct LogBuilder {
  static constexpr double kDt = 0.01;
  std::vector<std::string> names = {
      "t_s",      "flags",     "script",  "script_axis", "script_kind", "roll_sp_rad", "pitch_sp_rad", "yaw_rate_sp",
      "roll_rad", "pitch_rad", "r_rad_s", "u2",          "u3",          "u4",          "p_rad_s",      "q_rad_s"};
  std::vector<std::vector<double>> rows;
  bool with_kind = true;
  double t = 0;

  void trim(double seconds) {
    for (long k = 0; k < std::lround(seconds / kDt); ++k)
      rows.push_back({t += kDt, 0x10, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0});
  }
  // A record of the closed loop (or any trace in the log's names) as one script segment.
  void add(const model::ScriptTrace& tr, int axis, int kind) {
    const auto& s = *tr.column("script");
    // Columns a hand-made trace may lack (the commands and rates) read 0.
    auto at = [&](const char* name, size_t k) { return tr.column(name) ? (*tr.column(name))[k] : 0.0; };
    for (size_t k = 0; k < s.size(); ++k) {
      rows.push_back({t += kDt, 0x30, s[k], (double)axis, (double)kind, (*tr.column("roll_sp_rad"))[k],
                      (*tr.column("pitch_sp_rad"))[k], (*tr.column("yaw_rate_sp"))[k], (*tr.column("roll_rad"))[k],
                      (*tr.column("pitch_rad"))[k], (*tr.column("r_rad_s"))[k], at("u2", k), at("u3", k), at("u4", k),
                      at("p_rad_s", k), at("q_rad_s", k)});
    }
  }
  void add_noise(double roll_noise, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0, roll_noise);
    for (auto& r : rows) r[8] += n(rng), r[9] += n(rng), r[10] += 10 * n(rng);
  }
  void write(const std::string& path) const {
    std::ofstream out(path);
    out << "# made by report_test\n";
    for (size_t i = 0; i < names.size(); ++i) {
      if (!with_kind && names[i] == "script_kind") continue;
      out << (i ? "," : "") << names[i];
    }
    out << "\n";
    for (const auto& r : rows) {
      for (size_t i = 0; i < r.size(); ++i) {
        if (!with_kind && names[i] == "script_kind") continue;
        out << (i ? "," : "") << r[i];
      }
      out << "\n";
    }
  }
};

std::vector<double> sweep_signal(int axis, double sweep_s, double amplitude) {
  chirp::SweepConfig c;
  c.w_min_rad_s = 0.5f;
  c.w_max_rad_s = 25.0f;
  c.sweep_s = (float)sweep_s;
  c.amplitude = (float)amplitude;
  c.axis = (chirp::Axis)axis;
  chirp::Sweep s(c);
  s.start();
  std::vector<double> v;
  do {
    v.push_back(s.update(0.01f));
  } while (s.active());
  return v;
}

std::vector<double> doublet_signal(double amplitude) {
  chirp::DoubletConfig c;
  c.amplitude = (float)amplitude;
  c.trim_hold_s = 1.0f;
  chirp::Doublet d(c);
  d.start();
  std::vector<double> v;
  do {
    v.push_back(d.update(0.01f));
  } while (d.active());
  for (int k = 0; k < 200; ++k) v.push_back(0);  // the response settles after the doublet
  return v;
}

model::ScriptTrace fly(const model::Params& p, int axis, const std::vector<double>& signal) {
  model::ScriptRun run;
  run.axis = axis;
  run.signal = signal;
  run.compute_delay_s = 0.006;  // the report's default
  model::ScriptTrace tr;
  std::string err;
  EXPECT_TRUE(
      model::fly_script(p, cli::registered_law_factory(cli::active_law())(), cli::mixer_as_flown(), run, &tr, &err))
      << err;
  return tr;
}

nlohmann::json report_json(const std::string& out_dir) {
  std::ifstream in(out_dir + "/report.json");
  return nlohmann::json::parse(in);
}

const nlohmann::json* axis_of(const nlohmann::json& j, const std::string& name) {
  for (const auto& a : j["axes"]) {
    if (a["axis"] == name) return &a;
  }
  return nullptr;
}

// The model's own flight: a roll chirp, a pitch chirp (shorter), a roll doublet, some noise.
TEST(Report, TheModelsOwnFlightMatchesItsPrediction) {
  const model::Params p;
  LogBuilder log;
  log.trim(2);
  log.add(fly(p, 0, sweep_signal(0, 60, 0.08)), 0, 1);
  log.trim(2);
  log.add(fly(p, 1, sweep_signal(1, 40, 0.08)), 1, 1);
  log.trim(2);
  log.add(fly(p, 0, doublet_signal(0.1)), 0, 2);
  log.trim(1);
  log.add_noise(0.002, 7);
  const std::string csv = dir() + "own.csv", out = dir() + "own";
  log.write(csv);
  const Outcome r = run("report --csv " + csv + " --out " + out + " --check");
  ASSERT_FALSE(r.crashed);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_EQ(r.out.substr(r.out.rfind("report: ")), "report: " + out + "/report.md\n");
  const nlohmann::json j = report_json(out);
  ASSERT_EQ(j["segments"].size(), 3u);
  EXPECT_EQ(j["segments"][0]["kind"], "chirp");
  EXPECT_EQ(j["segments"][1]["axis"], "pitch");
  EXPECT_EQ(j["segments"][2]["kind"], "doublet");
  for (const char* name : {"roll", "pitch"}) {
    SCOPED_TRACE(name);
    const nlohmann::json* a = axis_of(j, name);
    ASSERT_NE(a, nullptr);
    EXPECT_TRUE((*a)["pass"].get<bool>()) << a->dump(1);
    EXPECT_GT((*a)["coherence_mean"].get<double>(), 0.9);
    // The same model: what is left is the noise at the least coherent points of the band.
    EXPECT_LT((*a)["match"]["max_db"].get<double>(), 1.5);
    EXPECT_LT((*a)["match"]["max_deg"].get<double>(), 8.0);
    EXPECT_LT((*a)["match"]["rms_deg"].get<double>(), 3.0);
    EXPECT_GT((*a)["match"]["points"].get<int>(), 20);
  }
  // Chirps on two axes: the coupled model from U2, U3 to p, q beside the model's linearization.
  ASSERT_TRUE(j.contains("coupled_model")) << j.dump(1).substr(0, 2000);
  const nlohmann::json& cm = j["coupled_model"];
  ASSERT_TRUE(cm.contains("fit")) << cm.dump(1);
  const nlohmann::json& ps = cm["fit"]["state_space"]["parameters"];
  for (const char* n : {"L_delta_lat", "M_delta_lon"}) {
    SCOPED_TRACE(n);
    ASSERT_TRUE(ps.contains(n)) << ps.dump(1);
    const double v = ps[n]["value"].get<double>(), m = ps[n]["model"].get<double>();
    std::printf("%s identified %.2f +- %.2f, model %.2f\n", n, v, ps[n]["cr_bound"].get<double>(), m);
    // The law's commands in N m through the airframe's torque per unit: the control derivative
    // is 1 / Ixx. The structure stands for the model's 50 ms motor lag with a delay, which
    // costs gain at the top of the band: the fit reads 19-22 % low (docs/sysid.md, open).
    EXPECT_NEAR(v, m, 0.3 * m);
    EXPECT_LT(v, m);
    EXPECT_LT(ps[n]["cr_percent"].get<double>(), 20.0);
  }
  EXPECT_FALSE(ps.contains("N_delta_ped"));  // no yaw chirp: the yaw input is left out
  EXPECT_NE(slurp(out + "/report.md").find("## Coupled model (roll, pitch chirps)"), std::string::npos);
  EXPECT_NE(r.out.find("coupled model (roll, pitch chirps"), std::string::npos);
  ASSERT_EQ(j["doublets"].size(), 1u);
  EXPECT_LT(j["doublets"][0]["model"]["nrmse"].get<double>(), 0.1);
  EXPECT_LT(j["doublets"][0]["identified"]["nrmse"].get<double>(), 0.3);
  const std::string md = slurp(out + "/report.md");
  for (const char* fig : {"flight.png", "bode_roll.png", "bode_pitch.png", "doublet_roll.png"}) {
    EXPECT_NE(md.find(std::string("](") + fig + ")"), std::string::npos) << fig;
    const std::string png = slurp(out + "/" + fig);
    EXPECT_TRUE(png.size() > 2000 && png.compare(1, 3, "PNG") == 0) << fig;
  }
}

// A craft that is not the model: a slower motor (70 ms, not 50) and 20 ms more delay. The report must say
// so (the comparison can fail), near the top of the band, and --check must exit 3.
TEST(Report, AFlightOfAnotherCraftDiffersFromThePrediction) {
  model::Params other;
  other.motor_time_constant_s = 0.07;
  other.actuator_delay_s = 0.02;
  LogBuilder log;
  log.trim(2);
  log.add(fly(other, 0, sweep_signal(0, 60, 0.08)), 0, 1);
  log.trim(2);
  const std::string csv = dir() + "other.csv", out = dir() + "other";
  log.write(csv);
  const Outcome r = run("report --csv " + csv + " --out " + out + " --check --no-plots");
  ASSERT_FALSE(r.crashed);
  EXPECT_EQ(r.status, 3) << r.out << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.out.find("DIFFERS"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cause: "), std::string::npos) << r.out;
  const nlohmann::json j = report_json(out);
  const nlohmann::json* a = axis_of(j, "roll");
  ASSERT_NE(a, nullptr);
  EXPECT_FALSE((*a)["pass"].get<bool>());
  EXPECT_GT((*a)["match"]["max_deg"].get<double>(), 10.0);
  EXPECT_NE((*a)["cause"].get<std::string>().find("delay or lag"), std::string::npos) << (*a)["cause"];
  // Without --check the report is still a success: the table is the result.
  EXPECT_EQ(run("report --csv " + csv + " --out " + out + " --no-plots").status, 0);
}

// A known transfer function between the roll setpoint and the logged roll: the paper's, which the
// fit's paper-form structure must return, and which the model's closed loop is not.
TEST(Report, AKnownTransferFunctionIsIdentifiedAndDiffersFromTheModel) {
  const sysid::TransferFunction paper{{2.305, 0.0}, {1.0, 3.894, 3.967}, 0.197};
  const std::vector<double> u = sweep_signal(0, 75, 0.08);
  const std::vector<double> y = sysid::simulate(paper, u, 0.01, sysid::InputHold::kZeroOrder);
  model::ScriptTrace tr;
  tr.names = {"script", "roll_sp_rad", "pitch_sp_rad", "yaw_rate_sp", "roll_rad", "pitch_rad", "r_rad_s"};
  const std::vector<double> zero(u.size(), 0.0);
  tr.columns = {u, u, zero, zero, y, zero, zero};
  LogBuilder log;
  log.with_kind = false;  // firmware before the run-time programme: every script is a chirp
  log.trim(1);
  log.add(tr, 0, 0);
  log.trim(1);
  const std::string csv = dir() + "paper.csv", out = dir() + "paper";
  log.write(csv);
  const Outcome r = run("report --csv " + csv + " --out " + out + " --no-plots");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const nlohmann::json j = report_json(out);
  ASSERT_EQ(j["segments"].size(), 1u);
  EXPECT_EQ(j["segments"][0]["kind"], "chirp");
  const nlohmann::json* a = axis_of(j, "roll");
  ASSERT_NE(a, nullptr);
  const nlohmann::json* paper_fit = nullptr;
  for (const auto& f : (*a)["identified"]) {
    if (f["structure"].get<std::string>().find("paper") != std::string::npos) paper_fit = &f;
  }
  ASSERT_NE(paper_fit, nullptr);
  const auto num = (*paper_fit)["num"], den = (*paper_fit)["den"];
  EXPECT_NEAR(num[0].get<double>(), 2.305, 0.05 * 2.305);
  EXPECT_NEAR(den[1].get<double>(), 3.894, 0.05 * 3.894);
  EXPECT_NEAR(den[2].get<double>(), 3.967, 0.05 * 3.967);
  EXPECT_NEAR((*paper_fit)["delay_s"].get<double>(), 0.197, 0.005);
  EXPECT_LT((*paper_fit)["cost_J"].get<double>(), 5.0);
  EXPECT_FALSE((*a)["pass"].get<bool>());  // the paper's craft is not this model
}

TEST(Report, MissionSegmentsAreListedAndNotIdentified) {
  const model::Params p;
  LogBuilder log;
  log.trim(1);
  model::ScriptTrace hover = fly(p, 0, std::vector<double>(500, 0.0));
  log.add(hover, 0, 3);
  log.trim(1);
  const std::string csv = dir() + "mission.csv", out = dir() + "mission";
  log.write(csv);
  const Outcome r = run("report --csv " + csv + " --out " + out + " --no-plots");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("no chirp segment"), std::string::npos) << r.out;
  const nlohmann::json j = report_json(out);
  ASSERT_EQ(j["segments"].size(), 1u);
  EXPECT_EQ(j["segments"][0]["kind"], "mission");
  EXPECT_TRUE(j["axes"].empty());
  EXPECT_FALSE(j["pass"].get<bool>());
  EXPECT_EQ(run("report --csv " + csv + " --out " + out + " --no-plots --check").status, 3);
}

void expect_error(const std::string& args, const std::string& what, int status) {
  SCOPED_TRACE(args);
  const Outcome r = run(args);
  EXPECT_FALSE(r.crashed);
  EXPECT_EQ(r.status, status) << r.out << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
}

TEST(Report, BadInputIsOneLineAndTheDocumentedExitCode) {
  LogBuilder log;
  log.trim(3);
  const std::string quiet = dir() + "quiet.csv";
  log.write(quiet);
  expect_error("report --out " + dir() + "x", "--csv", 2);
  expect_error("report --csv " + quiet, "--out", 2);
  expect_error("report --csv " + quiet + " --out " + dir() + "x --law nosuchlaw", "not a registered law", 2);
  expect_error("report --csv " + quiet + " --out " + dir() + "x --compute-delay 0.02", "--compute-delay", 2);
  expect_error("report --csv " + quiet + " --out " + dir() + "x --max-db -1", "--max-db", 2);
  expect_error("report --csv " + dir() + "missing.csv --out " + dir() + "x", "missing.csv", 1);
  expect_error("report --csv " + quiet + " --out " + dir() + "x", "no script segment", 1);
  std::ofstream(dir() + "nocol.csv") << "t_s,roll_rad\n0,0\n0.01,0\n";
  expect_error("report --csv " + dir() + "nocol.csv --out " + dir() + "x", "no column 'flags'", 1);
  std::ofstream(dir() + "afile") << "x";
  LogBuilder one;
  one.trim(1);
  one.add(fly(model::Params(), 0, sweep_signal(0, 20, 0.08)), 0, 1);
  one.write(dir() + "one.csv");
  expect_error("report --csv " + dir() + "one.csv --out " + dir() + "afile", "not a directory", 1);
}

}  // namespace

namespace {

// quad-sysid mimo, ss and structure from the command line (issue 19's leftover): the structure
// round trip, the response matrix on two sweeps of the model's closed loop, and the errors.
TEST(MultiInputCli, StructureMimoAndSsEndToEnd) {
  const Outcome s = run("structure --json " + dir() + "hover.json");
  ASSERT_EQ(s.status, 0) << s.err;
  const nlohmann::json st = nlohmann::json::parse(slurp(dir() + "hover.json"));
  EXPECT_EQ(st["states"].size(), 5u);
  EXPECT_TRUE(st["parameters"].contains("Lp"));

  const model::Params p;
  LogBuilder log;
  log.trim(1);
  const double t0 = log.t;
  log.add(fly(p, 0, sweep_signal(0, 40, 0.08)), 0, 1);
  const double t1 = log.t;
  log.add(fly(p, 1, sweep_signal(1, 40, 0.08)), 1, 1);
  const double t2 = log.t;
  log.trim(1);
  log.add_noise(0.002, 3);
  const std::string csv = dir() + "two.csv";
  log.write(csv);
  char win[128];
  std::snprintf(win, sizeof win, " --t0 %.3f,%.3f --t1 %.3f,%.3f", t0 + 0.01, t1 + 0.01, t1, t2);
  const Outcome m = run("mimo --csv " + csv + " --inputs roll_sp_rad,pitch_sp_rad --outputs roll_rad,pitch_rad" + win +
                        " --json " + dir() + "frm.json");
  ASSERT_EQ(m.status, 0) << m.out << m.err;
  const nlohmann::json fr = nlohmann::json::parse(slurp(dir() + "frm.json"));
  EXPECT_NE(fr.dump().find("roll_rad"), std::string::npos);
  EXPECT_NE(m.out.find("roll_rad / roll_sp_rad"), std::string::npos) << m.out;

  expect_error("mimo --csv " + csv + " --inputs roll_sp_rad --outputs roll_rad --t0 1,2 --t1 3", "--t0", 2);
  expect_error("mimo --csv " + csv + " --inputs nosuch --outputs roll_rad", "nosuch", 1);
  expect_error("mimo --csv " + csv + " --inputs roll_sp_rad,roll_sp_rad --outputs roll_rad", "twice", 2);
  expect_error("ss --csv " + csv + " --model " + dir() + "missing.json", "missing.json", 1);
  std::ofstream(dir() + "bad.json") << "{\"states\": [\"p\"]";
  expect_error("ss --csv " + csv + " --model " + dir() + "bad.json", "not valid JSON", 1);
  expect_error("ss --csv " + csv + " --model " + dir() + "hover.json --inputs a,b", "--inputs names 2 columns", 2);
  expect_error("structure --params " + dir() + "nosuch.params", "nosuch.params", 1);
}

}  // namespace

namespace {

// quad-sysid track: waypoints reached in order within their radius, the one missed named.
TEST(Track, ReachedWaypointsInOrderAndTheMissedOne) {
  std::ofstream t(dir() + "track.csv");
  t << "t_s,north_m,east_m,alt_m\n";
  for (int k = 0; k <= 600; ++k) {  // north 20 m in 20 s, then east 20 m; never back south
    const double s = k * 0.1;
    t << s << "," << std::min(20.0, s) << "," << std::max(0.0, std::min(20.0, s - 30)) << ",5\n";
  }
  t.close();
  std::ofstream(dir() + "wp.csv") << "north_m,east_m,radius_m\n20,0,2\n20,20,2\n0,20,2\n";
  const std::string args = "track --track " + dir() + "track.csv --waypoints " + dir() + "wp.csv --json " + dir() +
                           "track.json --plot " + dir() + "track.png";
  const Outcome r = run(args);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(slurp(dir() + "track.json"));
  ASSERT_EQ(j["waypoints"].size(), 3u);
  EXPECT_TRUE(j["waypoints"][0]["reached"].get<bool>());
  EXPECT_NEAR(j["waypoints"][0]["reached_t_s"].get<double>(), 18.0, 0.11);
  EXPECT_TRUE(j["waypoints"][1]["reached"].get<bool>());
  EXPECT_FALSE(j["waypoints"][2]["reached"].get<bool>());
  EXPECT_NEAR(j["waypoints"][2]["closest_m"].get<double>(), 20.0, 0.01);
  EXPECT_FALSE(j["all_reached"].get<bool>());
  const std::string png = slurp(dir() + "track.png");
  EXPECT_TRUE(png.size() > 2000 && png.compare(1, 3, "PNG") == 0);
  expect_error(args + " --check", "not reached", 3);
  expect_error("track --track " + dir() + "wp.csv --waypoints " + dir() + "wp.csv", "no column 't_s'", 1);
  expect_error("track --track " + dir() + "track.csv", "--waypoints", 2);
}

}  // namespace

namespace {

// A chirp cut short (the pilot flipped channel 5 back after 0.3 s) is listed and skipped with the
// reason; the full chirp after it is still identified.
TEST(Report, ASegmentTooShortIsSkippedNotFatal) {
  const model::Params p;
  LogBuilder log;
  log.trim(1);
  const std::vector<double> sweep = sweep_signal(0, 20, 0.08);
  log.add(fly(p, 0, std::vector<double>(sweep.begin() + 300, sweep.begin() + 330)), 0, 1);
  log.trim(1);
  log.add(fly(p, 0, sweep_signal(0, 30, 0.08)), 0, 1);
  log.trim(1);
  const std::string csv = dir() + "short.csv", out = dir() + "short";
  log.write(csv);
  const Outcome r = run("report --csv " + csv + " --out " + out + " --no-plots");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("segment skipped: "), std::string::npos) << r.out;
  const nlohmann::json j = report_json(out);
  ASSERT_EQ(j["axes"].size(), 2u);
  EXPECT_FALSE(j["axes"][0]["analysed"].get<bool>());
  EXPECT_TRUE(j["axes"][1]["analysed"].get<bool>());
}

}  // namespace
