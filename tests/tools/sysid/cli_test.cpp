// SPDX-License-Identifier: BSD-3-Clause
// quad-sysid end to end: synthetic flight logs written as CSV files, the binary run on them,
// its JSON read back. The paper's three models must come back within 5 % (coefficients) and
// 5 ms (delay); bad input must give one line on stderr and a non-zero exit, never a crash.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "synth.h"
#include "test_temp_dir.h"

namespace {

const std::string& temp_dir() { return test_tools::temp_dir("sysid_cli_"); }

std::string temp(const std::string& name) { return temp_dir() + name; }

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
  const std::string out = temp("stdout.txt"), err = temp("stderr.txt");
  const std::string cmd = std::string(QUAD_SYSID_BIN) + " " + args + " >" + out + " 2>" + err;
  const int rc = std::system(cmd.c_str());
  Outcome r;
  r.crashed = WIFSIGNALED(rc) || (WIFEXITED(rc) && WEXITSTATUS(rc) >= 128);
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

int lines(const std::string& s) { return (int)std::count(s.begin(), s.end(), '\n'); }

// A bad invocation: non-zero exit, no crash, exactly one line on stderr containing `what`.
void expect_one_line_error(const std::string& args, const std::string& what, int status = 1) {
  SCOPED_TRACE(args);
  const Outcome r = run(args);
  EXPECT_FALSE(r.crashed);
  EXPECT_EQ(r.status, status);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

bool is_png(const std::string& path) {
  const std::string s = slurp(path);
  return s.size() > 2000 && s.compare(1, 3, "PNG") == 0;
}

void write(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

struct PaperCase {
  const char* name;
  sysid::TransferFunction tf;
  chirp::SweepConfig sweep;
  double noise;
  const char* band;
  const char* fix;
  float doublet;
};

TEST(Cli, RecoversThePaperModelsAndValidatesThemOnDoublets) {
  const std::vector<PaperCase> cases = {
      {"roll", synth::roll(), synth::roll_pitch_sweep(), 0.005, "--wmin 0.7 --wmax 25", "--fix b0=0", 0.1f},
      {"pitch", synth::pitch(), synth::roll_pitch_sweep(), 0.005, "--wmin 0.7 --wmax 25", "--fix b0=0", 0.1f},
      {"yaw", synth::yaw(), synth::yaw_sweep(), 0.01, "--wmin 1 --wmax 40", "", 0.3f},
  };
  for (const PaperCase& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string sp = std::string(c.name) + "_sp";
    // The sweep 5 s into the log, after ground handling whose output was not logged (NaN),
    // and trim values on both signals.
    synth::Log log = synth::chirp_log(c.tf, c.sweep, c.noise, 7, 0.02, -0.01);
    synth::Log full;
    for (int k = 0; k < 500; ++k) {
      full.t.push_back(k * synth::kDt);
      full.u.push_back(0.02);
      full.y.push_back(NAN);
    }
    for (size_t k = 0; k < log.t.size(); ++k) {
      full.t.push_back(5.0 + log.t[k]);
      full.u.push_back(log.u[k]);
      full.y.push_back(log.y[k]);
    }
    const std::string csv = temp(std::string(c.name) + "_sweep.csv");
    synth::write_csv(csv, full, sp.c_str(), c.name);
    const std::string fit_json = temp(std::string(c.name) + "_fit.json");
    const std::string bode = temp(std::string(c.name) + "_bode.png");
    std::remove(bode.c_str());
    const std::string window = "--t0 5 --t1 " + std::to_string(full.t.back() + 1);
    const Outcome r =
        run("fit --csv " + csv + " --input " + sp + " --output " + c.name + " --time t_s " + window +
            " --num 1 --den 2 --delay " + c.fix + " " + c.band + " --json " + fit_json + " --plot " + bode);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    EXPECT_NE(r.out.find("cost J = "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("T(s) = "), std::string::npos) << r.out;
    const nlohmann::json j = read_json(fit_json);
    const std::vector<double> num = j.at("num"), den = j.at("den");
    ASSERT_EQ(num.size(), 2u);
    ASSERT_EQ(den.size(), 3u);
    for (size_t i = 0; i < 2; ++i) {
      if (c.tf.num[i] == 0) {
        EXPECT_EQ(num[i], 0.0);
      } else {
        EXPECT_NEAR(num[i] / c.tf.num[i], 1.0, 0.05) << "num[" << i << "]";
      }
    }
    EXPECT_EQ(den[0], 1.0);
    for (size_t i = 1; i < 3; ++i) EXPECT_NEAR(den[i] / c.tf.den[i], 1.0, 0.05) << "den[" << i << "]";
    EXPECT_NEAR(j.at("delay_s").get<double>(), c.tf.delay_s, 0.005);
    EXPECT_GT(j.at("coherence_mean").get<double>(), 0.8);
    EXPECT_LE(j.at("cost_J").get<double>(), 50.0);
    const size_t n = j.at("frequencies_rad_s").size();
    EXPECT_GT(n, 50u);
    EXPECT_EQ(j.at("magnitude_db").size(), n);
    EXPECT_EQ(j.at("phase_deg").size(), n);
    EXPECT_EQ(j.at("coherence").size(), n);
    EXPECT_EQ(j.at("input_hold"), "zoh");
    EXPECT_TRUE(is_png(bode));

    // A doublet flown separately, with its own trim.
    const synth::Log d = synth::doublet_log(c.tf, c.doublet, 1.0f, 8.0, c.noise, 8, 0.03, 0.02);
    const std::string dcsv = temp(std::string(c.name) + "_doublet.csv");
    synth::write_csv(dcsv, d, sp.c_str(), c.name);
    const std::string vjson = temp(std::string(c.name) + "_validate.json");
    const std::string vpng = temp(std::string(c.name) + "_validate.png");
    const Outcome v = run("validate --model " + fit_json + " --csv " + dcsv + " --input " + sp + " --output " + c.name +
                          " --json " + vjson + " --plot " + vpng);
    ASSERT_EQ(v.status, 0) << v.err;
    EXPECT_NE(v.out.find("Theil U"), std::string::npos) << v.out;
    const nlohmann::json m = read_json(vjson);
    EXPECT_LT(m.at("theil").get<double>(), 0.15);
    EXPECT_LT(m.at("nrmse").get<double>(), 0.3);
    EXPECT_LT(m.at("peak_error").get<double>(), 5 * c.noise);
    EXPECT_NEAR(m.at("rms_error").get<double>(), c.noise, 0.2 * c.noise);
    EXPECT_TRUE(is_png(vpng));
  }
}

TEST(Cli, NoiseOnlyInputIsRefusedWithTheResponseStillWritten) {
  synth::Log log = synth::chirp_log(synth::roll(), synth::roll_pitch_sweep(), 0.0, 1);
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 0.005);
  for (double& y : log.y) y = n(rng);
  const std::string csv = temp("noise.csv"), json = temp("noise.json"), png = temp("noise.png");
  synth::write_csv(csv, log);
  const Outcome r = run("fit --csv " + csv + " --input u --output y --num 1 --den 2 --delay --fix b0=0 --json " + json +
                        " --plot " + png);
  EXPECT_FALSE(r.crashed);
  EXPECT_EQ(r.status, 3);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("fit refused"), std::string::npos) << r.err;
  const nlohmann::json j = read_json(json);
  EXPECT_TRUE(j.at("refused").get<bool>());
  EXPECT_LT(j.at("coherence_mean").get<double>(), 0.3);
  EXPECT_GT(j.at("frequencies_rad_s").size(), 50u);
  EXPECT_TRUE(is_png(png));
  // A refused fit cannot be validated.
  expect_one_line_error("validate --model " + json + " --csv " + csv + " --input u --output y", "refused");
}

TEST(Cli, JitteredLogIsResampledAndSaysSo) {
  synth::Log log = synth::chirp_log(synth::pitch(), synth::roll_pitch_sweep(), 0.005, 3);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> late(0.0, 0.003);
  for (size_t k = 1; k + 1 < log.t.size(); k += 2) log.t[k] += late(rng);  // late log stamps
  const std::string csv = temp("jitter.csv"), json = temp("jitter.json");
  synth::write_csv(csv, log);
  const Outcome r = run("fit --csv " + csv +
                        " --input u --output y --num 1 --den 2 --delay --fix b0=0 --wmin 0.7 --wmax 25 "
                        "--json " +
                        json);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("resampled"), std::string::npos) << r.out;
  const nlohmann::json j = read_json(json);
  EXPECT_NEAR(j.at("delay_s").get<double>(), 0.2, 0.01);
}

TEST(Cli, BadInputGivesOneLineAndANonZeroExit) {
  std::ostringstream good;
  good << "t_s,u,y,flat\n";
  for (int k = 0; k < 400; ++k) good << k * 0.01 << "," << std::sin(0.07 * k) << "," << std::cos(0.05 * k) << ",1\n";
  const std::string ok = temp("ok.csv");
  write(ok, good.str());
  const std::string args = " --input u --output y --num 1 --den 2";

  expect_one_line_error("", "A subcommand is required", 2);
  expect_one_line_error("fit --csv " + ok + args + " --bogus", "--bogus", 2);
  expect_one_line_error("fit --csv " + ok + " --input u --output y --num 1", "--den is required", 2);
  expect_one_line_error("fit --csv " + ok + args + " --num x", "--num", 2);
  expect_one_line_error("fit --csv " + temp("missing.csv") + args, "no such log");
  expect_one_line_error("fit --csv " + ok + " --input roll --output y --num 1 --den 2", "no input column 'roll'");
  expect_one_line_error("fit --csv " + ok + " --input u --output pitch --num 1 --den 2", "no output column 'pitch'");
  expect_one_line_error("fit --csv " + ok + args + " --time clock", "no time column 'clock'");
  expect_one_line_error("fit --csv " + ok + args + " --t0 10 --t1 20", "holds no samples");
  expect_one_line_error("fit --csv " + ok + args + " --t0 1 --t1 1.5", "holds 51 samples, at least 128");
  expect_one_line_error("fit --csv " + ok + " --input flat --output y --num 1 --den 2", "input 'flat' is constant");
  expect_one_line_error("fit --csv " + ok + " --input u --output y --num 3 --den 2", "not realizable", 2);
  expect_one_line_error("fit --csv " + ok + args + " --fix b0", "expected NAME=VALUE", 2);
  expect_one_line_error("fit --csv " + ok + args + " --fix q1=2", "no such parameter", 2);
  expect_one_line_error("fit --csv " + ok + args + " --fix b0=zero", "is not a number", 2);
  expect_one_line_error("fit --csv " + ok + args + " --hold square", "expected zoh or sampled", 2);
  expect_one_line_error("fit --csv " + ok + args + " --windows 50", "longer than the 4 s record");
  expect_one_line_error("fit --csv " + ok + args + " --wmin 5 --wmax 2", "--wmax must be above", 2);

  std::ostringstream nan_csv;
  nan_csv << "t_s,u,y\n0,1,2\n0.01,2,nan\n";
  for (int k = 2; k < 300; ++k) nan_csv << k * 0.01 << "," << k % 7 << "," << k % 5 << "\n";
  write(temp("nan.csv"), nan_csv.str());
  expect_one_line_error("fit --csv " + temp("nan.csv") + args, "nan.csv:3: output 'y' is NaN");

  std::ostringstream back;
  back << "t_s,u,y\n";
  for (int k = 0; k < 300; ++k) back << (k == 150 ? 1.0 : k * 0.01) << "," << k % 7 << "," << k % 5 << "\n";
  write(temp("back.csv"), back.str());
  expect_one_line_error("fit --csv " + temp("back.csv") + args, "time does not increase");

  std::ostringstream gap;
  gap << "t_s,u,y\n";
  for (int k = 0; k < 300; ++k) gap << (k < 150 ? k * 0.01 : k * 0.01 + 0.5) << "," << k % 7 << "," << k % 5 << "\n";
  write(temp("gap.csv"), gap.str());
  expect_one_line_error("fit --csv " + temp("gap.csv") + args, "a gap of 0.51 s");

  write(temp("empty.csv"), "");
  expect_one_line_error("fit --csv " + temp("empty.csv") + args, "the log is empty");

  write(temp("bad.json"), "{ not json");
  expect_one_line_error("validate --model " + temp("bad.json") + " --csv " + ok + " --input u --output y",
                        "not valid JSON");
  write(temp("model.json"), "{\"num\": [1], \"den\": [2, 1], \"delay_s\": 0}");
  expect_one_line_error("validate --model " + temp("model.json") + " --csv " + ok + " --input u --output y", "monic");
  expect_one_line_error("validate --model " + temp("nothing.json") + " --csv " + ok + " --input u --output y",
                        "no such model");

  const Outcome help = run("fit --help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("--delay"), std::string::npos) << help.out;
}

}  // namespace
