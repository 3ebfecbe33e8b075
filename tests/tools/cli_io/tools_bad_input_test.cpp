// SPDX-License-Identifier: BSD-3-Clause
// Every quad-* tool on bad input (issue 18), run as a user runs it: a real process, its exit
// status, stderr and the files it leaves. No hang (each run is bounded by timeout(1)), no
// silent success, no partial output, short messages in the user's terms, exit codes as
// docs/tools.md documents them (1 bad input, 2 command line).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test_temp_dir.h"

namespace {

const std::string& temp_dir() { return test_tools::temp_dir("tools_bad_input_"); }

std::string temp(const std::string& name) { return temp_dir() + name; }

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

bool exists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

struct Outcome {
  int status = -1;
  std::string out, err;
};

// `tool args`, stdout to `stdout_to` (a file of its own unless given), killed after timeout_s.
Outcome run(const std::string& tool, const std::string& args, int timeout_s = 60, std::string stdout_to = "",
            const std::string& env = "") {
  static int n = 0;
  const std::string id = std::to_string(getpid()) + "_" + std::to_string(n++);
  const std::string out = temp("out_" + id), err = temp("err_" + id);
  if (stdout_to.empty()) stdout_to = out;
  const std::string cmd =
      env + "timeout " + std::to_string(timeout_s) + " '" + tool + "' " + args + " >" + stdout_to + " 2>" + err;
  const int rc = std::system(cmd.c_str());
  Outcome r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

int lines(const std::string& s) { return (int)std::count(s.begin(), s.end(), '\n'); }

// Exit `status`, exactly one short line on stderr, "<name>: ..." containing `what`.
void expect_error(const Outcome& r, int status, const std::string& name, const std::string& what) {
  EXPECT_EQ(r.status, status) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err.substr(0, 400);
  EXPECT_EQ(r.err.rfind(name + ": ", 0), 0u) << r.err.substr(0, 400);
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err.substr(0, 400);
  EXPECT_LT(r.err.size(), 300u) << r.err.substr(0, 400);
}

const std::string kSysid = QUAD_SYSID_BIN, kModel = QUAD_MODEL_BIN, kNmea = QUAD_NMEA_BIN, kBench = QUAD_BENCH_BIN;

// A log a fit accepts: 6 s at 100 Hz, a two-tone input, an output that follows it.
std::string good_log(int rows = 600, const std::string& bad_row = "") {
  std::ostringstream s;
  s << "t_s,u,y\n";
  for (int k = 0; k < rows; ++k) {
    if (k == rows / 2 && !bad_row.empty()) {
      s << bad_row << "\n";
      continue;
    }
    s << k * 0.01 << "," << std::sin(0.07 * k) + std::sin(0.9 * k) << ","
      << std::cos(0.05 * k) + 0.3 * std::sin(0.8 * k + 1) << "\n";
  }
  return s.str();
}

std::string log_path() {
  static const std::string p = [] {
    write(temp("ok.csv"), good_log());
    return temp("ok.csv");
  }();
  return p;
}

std::string validate_with(const std::string& model_json) {
  const std::string m = temp("model_" + std::to_string(std::hash<std::string>()(model_json)) + ".json");
  write(m, model_json);
  return "validate --model " + m + " --csv " + log_path() + " --input u --output y";
}

// ---------------------------------------------------------------- 1. no hang

TEST(Issue18Hang, SysidValidateRefusesOrdersAboveWhatFitWrites) {
  std::string den = "[1";
  for (int i = 0; i < 5000; ++i) den += ",1";
  den += "]";
  const Outcome r = run(kSysid, validate_with("{\"num\": [1], \"den\": " + den + ", \"delay_s\": 0}"), 20);
  expect_error(r, 1, "quad-sysid", "denominator order 5000 is above 8");
}

// ---------------------------------------------------------------- 2. no silent success

TEST(Issue18SilentSuccess, ModelParamsDirectoryIsAnError) {
  expect_error(run(kModel, "params --params " + temp_dir()), 1, "quad-model", "is a directory, not a parameter file");
}

TEST(Issue18SilentSuccess, ModelJsonToAFullDiskIsAnError) {
  expect_error(run(kModel, "trim --json /dev/full"), 1, "quad-model",
               "cannot write /dev/full: No space left on device");
  // And standard output on a full disk.
  expect_error(run(kModel, "trim", 60, "/dev/full"), 1, "quad-model", "cannot write standard output");
  const std::string gga = "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n";
  write(temp("one_fix.nmea"), gga);
  expect_error(run(kNmea, temp("one_fix.nmea"), 60, "/dev/full"), 1, "quad-nmea", "cannot write standard output");
}

TEST(Issue18SilentSuccess, BenchJsonToAFullDiskIsAnError) {
  // Needs the AVR build (cmake --preset avr && cmake --build --preset avr).
  if (!exists(QUAD_BENCH_IMAGE)) GTEST_SKIP() << "no " << QUAD_BENCH_IMAGE << ": build the AVR preset first";
  // libsimavr leaks what avr_init_irq allocates, on every run (not ours): LeakSanitizer off.
  expect_error(
      run(kBench, std::string(QUAD_BENCH_IMAGE) + " --json /dev/full", 300, "", "ASAN_OPTIONS=detect_leaks=0 "), 1,
      "quad-bench", "cannot write /dev/full: No space left on device");
}

TEST(Issue18SilentSuccess, SysidValidateRefusesAModelWhoseResponseOverflows) {
  expect_error(run(kSysid, validate_with("{\"num\": [1e308], \"den\": [1, 1], \"delay_s\": 0}")), 1, "quad-sysid",
               "the model's simulated output is not finite");
  expect_error(run(kSysid, validate_with("{\"num\": [1e308, 1], \"den\": [1, 1e308], \"delay_s\": 0}")), 1,
               "quad-sysid", "the model's simulated output is not finite");
}

TEST(Issue18SilentSuccess, SysidModelFileWithAnUnknownHoldIsAnError) {
  expect_error(run(kSysid, validate_with("{\"num\": [1], \"den\": [1, 2], \"hold\": \"square\"}")), 1, "quad-sysid",
               "unknown key 'hold'");
  expect_error(run(kSysid, validate_with("{\"num\": [1], \"den\": [1, 2], \"input_hold\": \"square\"}")), 1,
               "quad-sysid", "input_hold 'square': expected zoh or sampled");
  expect_error(run(kSysid, validate_with("{\"num\": [1], \"den\": [1, 2], \"input_hold\": 5}")), 1, "quad-sysid",
               "input_hold must be \"zoh\" or \"sampled\"");
}

// ---------------------------------------------------------------- 3. no partial output

TEST(Issue18PartialOutput, SysidFitLeavesNoJsonWhenThePlotFails) {
  const std::string json = temp("fit.json");
  std::remove(json.c_str());
  const Outcome r = run(kSysid, "fit --csv " + log_path() + " --input u --output y --num 1 --den 2 --json " + json +
                                    " --plot /nonexistent/dir/bode.png");
  expect_error(r, 1, "quad-sysid", "cannot write /nonexistent/dir/bode.png: no directory /nonexistent/dir");
  EXPECT_FALSE(exists(json));
}

TEST(Issue18PartialOutput, SysidValidateLeavesNoJsonWhenThePlotFails) {
  const std::string json = temp("validate.json");
  std::remove(json.c_str());
  const Outcome r = run(
      kSysid, validate_with("{\"num\": [1], \"den\": [1, 2]}") + " --json " + json + " --plot /nonexistent/dir/v.png");
  expect_error(r, 1, "quad-sysid", "no directory /nonexistent/dir");
  EXPECT_FALSE(exists(json));
}

TEST(Issue18PartialOutput, ModelLeavesNoJsonWhenThePlotFails) {
  const std::string json = temp("openloop.json");
  std::remove(json.c_str());
  const Outcome r = run(kModel, "openloop --seconds 1 --json " + json + " --plot /nonexistent/dir/ol.png");
  expect_error(r, 1, "quad-model", "no directory /nonexistent/dir");
  EXPECT_FALSE(exists(json));
}

TEST(Issue18PartialOutput, ModelDoesNotWriteTheGainHeaderWhenTheJsonFails) {
  const std::string header = temp("gains.h");
  write(header, "old\n");
  const Outcome r = run(kModel, "lqr --header " + header + " --json /nonexistent/dir/lqr.json");
  expect_error(r, 1, "quad-model", "no directory /nonexistent/dir");
  EXPECT_EQ(slurp(header), "old\n");
}

TEST(Issue18PartialOutput, NmeaTrackThatCannotBeWrittenIsOneLine) {
  const std::string gga = "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n";
  write(temp("fix.nmea"), gga);
  expect_error(run(kNmea, "--track /nonexistent/dir/t.png " + temp("fix.nmea")), 1, "quad-nmea",
               "no directory /nonexistent/dir");
  // The file the helper stages gnuplot's output in does not stay behind either.
  const std::string png = temp("notrack.png");
  write(temp("nofix.nmea"), "$GPGGA,,,,,,0,,,,,,,,*66\r\n");
  expect_error(run(kNmea, "--track " + png + " " + temp("nofix.nmea")), 1, "quad-nmea", "no fix");
  EXPECT_FALSE(exists(png));
}

// ---------------------------------------------------------------- 4. messages

TEST(Issue18Messages, ADirectoryAsAnInputSaysSo) {
  expect_error(run(kSysid, "fit --csv " + temp_dir() + " --input u --output y --num 1 --den 2"), 1, "quad-sysid",
               "is a directory, not a log");
  expect_error(run(kSysid, "validate --model " + temp_dir() + " --csv " + log_path() + " --input u --output y"), 1,
               "quad-sysid", "is a directory, not a model");
  expect_error(run(kNmea, temp_dir()), 1, "quad-nmea", "is a directory, not an NMEA stream");
  expect_error(run(kBench, temp_dir()), 1, "quad-bench", "is a directory, not an AVR ELF image");
  write(temp("empty.elf"), "");
  expect_error(run(kBench, temp("empty.elf")), 1, "quad-bench", "the AVR ELF image is empty");
}

TEST(Issue18Messages, AHugeLineOrABinaryFileIsQuotedShort) {
  write(temp("one_line.params"), "mass_kg " + std::string(200000, '7') + "\n");
  expect_error(run(kModel, "params --params " + temp("one_line.params")), 1, "quad-model",
               "one_line.params:1: expected 'key = value', got 'mass_kg 777");
  std::ofstream(temp("huge.params")) << std::string(50 * 1000 * 1000, 'x');
  expect_error(run(kModel, "params --params " + temp("huge.params")), 1, "quad-model",
               "is too large for a parameter file");
  // A binary file as a parameter file, the tool's own binary as a log.
  write(temp("bin.params"), std::string("\x7f"
                                        "ELF\x02\x01\x01\0\0\0\0\0\0\0\0\0\x03\0>\0\x01\0\0\0\n\xff\xfe",
                                        28));
  expect_error(run(kModel, "params --params " + temp("bin.params")), 1, "quad-model",
               "bin.params: binary data (a NUL byte at offset 7), not a parameter file");
  expect_error(run(kSysid, "fit --csv " + kModel + " --input u --output y --num 1 --den 2"), 1, "quad-sysid",
               "binary data");
  // A header of 200 000 characters: the list of columns is not echoed whole.
  write(temp("wide.csv"), "t_s," + std::string(200000, 'c') + "\n0,1\n");
  expect_error(run(kSysid, "fit --csv " + temp("wide.csv") + " --input u --output y --num 1 --den 2"), 1, "quad-sysid",
               "no input column 'u'");
}

TEST(Issue18Messages, HugeValuesInALogAreNamedNotAnEmptyBand) {
  write(temp("huge_value.csv"), good_log(600, "3,1e308,1"));
  const Outcome r = run(kSysid, "fit --csv " + temp("huge_value.csv") + " --input u --output y --num 1 --den 2");
  expect_error(r, 1, "quad-sysid", "huge_value.csv:302: input 'u' is 1e+308");
  EXPECT_EQ(r.err.find("inf"), std::string::npos) << r.err;
}

TEST(Issue18Messages, ABandOutsideTheResponseSaysWhichOptionIsOff) {
  const std::string fit = "fit --csv " + log_path() + " --input u --output y --num 1 --den 2";
  expect_error(run(kSysid, fit + " --wmin 1e308"), 1, "quad-sysid",
               "--wmin 1e+308 rad/s is above where the input has power");
  expect_error(run(kSysid, fit + " --wmax 1e-9"), 1, "quad-sysid",
               "--wmax 1e-09 rad/s is below where the input has power");
}

TEST(Issue18Messages, TheWindowIsSaidInWords) {
  write(temp("short.csv"), good_log(50));
  const Outcome whole = run(kSysid, "fit --csv " + temp("short.csv") + " --input u --output y --num 1 --den 2");
  expect_error(whole, 1, "quad-sysid", "the log holds 50 samples (0 to 0.49 s), at least 128 are needed");
  EXPECT_EQ(whole.err.find("[start, end]"), std::string::npos) << whole.err;
  const Outcome from = run(kSysid, "fit --csv " + log_path() + " --input u --output y --num 1 --den 2 --t0 5");
  expect_error(from, 1, "quad-sysid", "the window from 5 s to the end of the log holds 100 samples");
  const Outcome to = run(kSysid, "fit --csv " + log_path() + " --input u --output y --num 1 --den 2 --t1 0.5");
  expect_error(to, 1, "quad-sysid", "the window up to 0.5 s holds 51 samples");
}

// ---------------------------------------------------------------- 5. exit codes

TEST(Issue18ExitCodes, OutOfRangeOptionsAreCommandLineErrors) {
  const std::string fit = "fit --csv " + log_path() + " --input u --output y --num 1 --den 2";
  expect_error(run(kSysid, fit + " --wmin -5"), 2, "quad-sysid", "--wmin");
  expect_error(run(kSysid, fit + " --wmin 5 --wmax 2"), 2, "quad-sysid", "--wmax must be above --wmin");
  expect_error(run(kSysid, fit + " --t0 5 --t1 2"), 2, "quad-sysid", "--t1 (2) must be after --t0 (5)");
  expect_error(run(kSysid, fit + " --delay --delay-max -1"), 2, "quad-sysid", "--delay-max");
  expect_error(run(kSysid, fit + " --coherence-min 1.5"), 2, "quad-sysid", "--coherence-min");
  expect_error(run(kSysid, fit + " --hold square"), 2, "quad-sysid", "expected zoh or sampled");
  expect_error(run(kSysid, fit + " --windows -3"), 2, "quad-sysid", "--windows");
  expect_error(run(kSysid, fit + " --fix b0"), 2, "quad-sysid", "expected NAME=VALUE");
  expect_error(run(kSysid, "fit --csv " + log_path() + " --input u --output y --num 3 --den 2"), 2, "quad-sysid",
               "not realizable");
  expect_error(run(kSysid, validate_with("{\"num\": [1], \"den\": [1, 2]}") + " --trim -1"), 2, "quad-sysid", "--trim");
  expect_error(run(kSysid, validate_with("{\"num\": [1], \"den\": [1, 2]}") + " --hold foh"), 2, "quad-sysid",
               "expected zoh or sampled");

  expect_error(run(kModel, "trim --hold-s -1"), 2, "quad-model", "--hold-s");
  expect_error(run(kModel, "trim --altitude -1"), 2, "quad-model", "--altitude");
  expect_error(run(kModel, "openloop --seconds nan"), 2, "quad-model", "--seconds");
  expect_error(run(kModel, "linearize --input torque"), 2, "quad-model", "--input");
  expect_error(run(kModel, "closedloop --seconds 0"), 2, "quad-model", "--seconds");
  expect_error(run(kModel, "lqr --q 1,2"), 2, "quad-model", "--q needs 6 comma-separated weights");
  expect_error(run(kModel, "bench --repeat 0"), 2, "quad-model", "--repeat");

  expect_error(run(kBench, "--max-sim-seconds -1"), 2, "quad-bench", "--max-sim-seconds");
  expect_error(run(kNmea, "--frob"), 2, "quad-nmea", "--frob");

  // Bad files stay 1.
  expect_error(run(kSysid, "fit --csv " + temp("missing.csv") + " --input u --output y --num 1 --den 2"), 1,
               "quad-sysid", "missing.csv: no such log");
  expect_error(run(kModel, "trim --params " + temp("missing.params")), 1, "quad-model",
               "missing.params: no such parameter file");
  expect_error(run(kNmea, temp("missing.nmea")), 1, "quad-nmea", "missing.nmea: no such NMEA stream");
  expect_error(run(kBench, temp("missing.elf")), 1, "quad-bench", "missing.elf: no such AVR ELF image");
}

}  // namespace
