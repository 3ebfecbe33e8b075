// SPDX-License-Identifier: BSD-3-Clause
// quad-nmea as a user runs it: a real process, its stdout, stderr and exit status.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#ifndef QUAD_NMEA_TOOL
#error "QUAD_NMEA_TOOL must name the quad-nmea binary"
#endif

namespace {

struct ToolRun {
  int status;
  std::string out;
  std::string err;
};

// Runs `quad-nmea <args>` through the shell (so tests can redirect stdin). ctest runs the test
// cases of this binary in parallel processes: every run gets its own stderr file.
ToolRun run(const std::string& args) {
  std::string err_path = ::testing::TempDir() + "quad_nmea_stderr_XXXXXX";
  const int fd = mkstemp(&err_path[0]);
  if (fd < 0) return {-1, "", "mkstemp failed"};
  close(fd);
  const std::string cmd = std::string("'") + QUAD_NMEA_TOOL + "' " + args + " 2>'" + err_path + "'";
  ToolRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {-1, "", "popen failed"};
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) r.out.append(buf, n);
  const int raw = pclose(p);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream e(err_path);
  std::stringstream es;
  es << e.rdbuf();
  r.err = es.str();
  std::remove(err_path.c_str());
  return r;
}

std::string data(const std::string& name) { return std::string(QUAD_GPS_TESTDATA) + "/" + name; }

std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> v;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) v.push_back(nlohmann::json::parse(line));
  return v;
}

int lines_of(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

TEST(QuadNmea, HelpExitsZero) {
  ToolRun r = run("--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("Usage: quad-nmea"), std::string::npos);
  EXPECT_NE(r.out.find("--strict"), std::string::npos);
}

TEST(QuadNmea, BadArgumentsGiveOneLineAndNonZero) {
  for (const char* args : {"--bogus", "a b", "--track"}) {
    ToolRun r = run(args);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_EQ(lines_of(r.err), 1) << args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("quad-nmea: ", 0), 0u) << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
}

TEST(QuadNmea, UnreadableInputGivesOneLineAndNonZero) {
  ToolRun missing = run("/nonexistent/capture.log");
  EXPECT_EQ(missing.status, 1);
  EXPECT_EQ(lines_of(missing.err), 1);
  EXPECT_NE(missing.err.find("/nonexistent/capture.log: no such NMEA stream"), std::string::npos) << missing.err;
  ToolRun dir = run("'" + std::string(QUAD_GPS_TESTDATA) + "'");
  EXPECT_EQ(dir.status, 1);
  EXPECT_EQ(lines_of(dir.err), 1);
}

// Every capture through the tool: clean counters, and the printed positions are gpsd's.
TEST(QuadNmea, CapturesMatchGpsdThroughTheTool) {
  for (const char* name : {"gpslim236.log", "bu353s4.log", "GPSmap-76S.log", "bu353-glonass.log", "tn204.log",
                           "haicom-305N.log", "nmea-fuzzy-cases.log"}) {
    ToolRun r = run("--strict '" + data(name) + "'");
    ASSERT_EQ(r.status, 0) << name << ": " << r.err;
    std::vector<nlohmann::json> out = json_lines(r.out);
    ASSERT_FALSE(out.empty());
    const nlohmann::json counters = out.back()["counters"];
    EXPECT_EQ(counters["failed_checksum"], 0) << name;
    EXPECT_EQ(counters["malformed"], 0) << name;
    EXPECT_EQ(counters["torn"], 0) << name;
    EXPECT_EQ(counters["overlong"], 0) << name;
    out.pop_back();
    // One object per GGA/RMC/GLL/GNS of the gpsd listing, in order; compare with gpsd's next TPV.
    std::ifstream chk(data(std::string(name) + ".chk"));
    size_t next = 0;
    int compared = 0;
    const nlohmann::json* current = nullptr;
    std::string last;
    for (std::string line; std::getline(chk, line);) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.size() > 6 && line[0] == '$') {
        last = line;
        const std::string type = line.substr(3, 3);
        if (type == "GGA" || type == "RMC" || type == "GLL" || type == "GNS") {
          ASSERT_LT(next, out.size()) << name << ": fewer objects than GGA/RMC/GLL/GNS sentences";
          current = &out[next++];
          EXPECT_EQ((*current)["type"], type) << last;
          EXPECT_EQ((*current)["talker"], line.substr(1, 2)) << last;
        } else {
          current = nullptr;
        }
      } else if (current && line.rfind("{\"class\":\"TPV\"", 0) == 0) {
        nlohmann::json tpv = nlohmann::json::parse(line);
        if (tpv.contains("lat")) {
          ASSERT_FALSE((*current)["lat"].is_null()) << last;
          EXPECT_NEAR((*current)["lat"].get<double>(), tpv["lat"].get<double>(), 1e-6) << last;
          EXPECT_NEAR((*current)["lon"].get<double>(), tpv["lon"].get<double>(), 1e-6) << last;
          ++compared;
        }
        if (tpv.contains("speed") && last.substr(3, 3) == "RMC") {
          EXPECT_NEAR((*current)["speed_m_s"].get<double>(), tpv["speed"].get<double>(), 1.5e-3) << last;
        }
      }
    }
    EXPECT_EQ(next, out.size()) << name << ": more objects than GGA/RMC/GLL/GNS sentences";
    EXPECT_GT(compared, 0) << name;
  }
}

TEST(QuadNmea, ReadsStandardInputAndPrintsVtgGsaWithAll) {
  ToolRun plain = run("< '" + data("gpslim236.log") + "'");
  ToolRun dash = run("- < '" + data("gpslim236.log") + "'");
  ToolRun all = run("--all < '" + data("gpslim236.log") + "'");
  EXPECT_EQ(plain.status, 0);
  EXPECT_EQ(plain.out, dash.out);
  int vtg = 0, gsa = 0;
  for (const nlohmann::json& j : json_lines(all.out)) {
    if (j.contains("type") && j["type"] == "VTG") ++vtg;
    if (j.contains("type") && j["type"] == "GSA") ++gsa;
  }
  EXPECT_EQ(vtg, 20);  // as many as the log has (grep -c GPVTG)
  EXPECT_EQ(gsa, 4);
  ToolRun quiet = run("--counters-only '" + data("gpslim236.log") + "'");
  EXPECT_EQ(lines_of(quiet.out), 1);
  EXPECT_EQ(json_lines(quiet.out)[0]["counters"]["passed_checksum"], 76);
}

TEST(QuadNmea, CorruptStreamIsCountedAndStrictFailsIt) {
  const std::string path = ::testing::TempDir() + "quad_nmea_corrupt_" + std::to_string(getpid()) + ".log";
  {
    std::ofstream f(path, std::ios::binary);
    f << "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*46\r\n";  // bad checksum
    f << "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n";  // good
    f << "$GPRMC,1235";                                                            // torn
    f << std::string("\x00\xff\x80 random bytes \x01\x02", 20);
  }
  ToolRun lax = run("'" + path + "'");
  EXPECT_EQ(lax.status, 0);
  std::vector<nlohmann::json> out = json_lines(lax.out);
  ASSERT_EQ(out.size(), 2u);  // one GGA, then the counters
  EXPECT_NEAR(out[0]["lat"].get<double>(), 48.0 + 7.038 / 60.0, 1e-7);
  EXPECT_EQ(out[1]["counters"]["failed_checksum"], 1);
  EXPECT_EQ(out[1]["counters"]["passed_checksum"], 1);
  EXPECT_EQ(out[1]["counters"]["torn"], 1);
  ToolRun strict = run("--strict '" + path + "'");
  EXPECT_EQ(strict.status, 3);
  EXPECT_EQ(strict.out, lax.out);
  std::remove(path.c_str());
}

// Every rejection by its reason, so a user can tell a bad wire (checksum, torn) from a receiver
// that speaks another dialect (syntax, unsupported). The sentences are from the captures in
// tests/gps/testdata (TN-204's Garmin $PGRMZ, GPSlim236's GSV) and the classic GGA example.
TEST(QuadNmea, CountsEveryRejectionByReason) {
  const std::string path = ::testing::TempDir() + "quad_nmea_reasons_" + std::to_string(getpid()) + ".log";
  {
    std::ofstream f(path, std::ios::binary);
    f << "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n";  // parsed
    f << "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*46\r\n";  // checksum
    f << "$GPGGA,123519,48O7.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*38\r\n";  // syntax: letter O
    f << "$GPGGA,123519,4807.038,N," << std::string(120, '0') << "\r\n";           // overlong
    f << "$GPRMC,1235";                                                            // torn by the next '$'
    f << "$PGRMZ,162,f,3*1E\r\n";                                                  // other talker
    f << "$GPGSV,3,3,11,04,14,040,,24,02,020,,20,00,342,*4D\r\n";                  // type not parsed
    f << "$GPGLL,4916.45,N,12311.12,W,225444,A,A*5C\r\n";                          // parsed (gpsd's example)
  }
  ToolRun r = run("'" + path + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  std::vector<nlohmann::json> out = json_lines(r.out);
  ASSERT_EQ(out.size(), 3u);  // GGA, GLL, counters
  EXPECT_EQ(out[1]["type"], "GLL");
  EXPECT_EQ(out[1]["fix"], true);
  const nlohmann::json rejected = out[2]["counters"]["rejected"];
  EXPECT_EQ(rejected["checksum"], 1);
  EXPECT_EQ(rejected["syntax"], 1);
  EXPECT_EQ(rejected["overlong"], 1);
  EXPECT_EQ(rejected["torn"], 1);
  EXPECT_EQ(rejected["unsupported_talker"], 1);
  EXPECT_EQ(rejected["unsupported_type"], 1);
  EXPECT_EQ(out[2]["counters"]["passed_checksum"], 5);
  EXPECT_EQ(run("--strict '" + path + "'").status, 3);
  std::remove(path.c_str());
}

TEST(QuadNmea, RandomBytesNeverCrashIt) {
  const std::string path = ::testing::TempDir() + "quad_nmea_random_" + std::to_string(getpid()) + ".bin";
  {
    std::ofstream f(path, std::ios::binary);
    uint32_t x = 12345;
    for (int i = 0; i < 200000; ++i) {
      x = x * 1664525u + 1013904223u;
      const char c = (char)(x >> 24);
      f.put((x & 0x300) == 0 ? '$' : ((x & 0x3000) == 0 ? ',' : c));
    }
  }
  ToolRun r = run("'" + path + "'");
  EXPECT_EQ(r.status, 0);
  std::vector<nlohmann::json> out = json_lines(r.out);
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(out.back()["counters"]["chars"], 200000);
  EXPECT_EQ(out.back()["counters"]["with_fix"], 0);
  std::remove(path.c_str());
}

TEST(QuadNmea, TrackPlot) {
  const std::string png = ::testing::TempDir() + "quad_nmea_track_" + std::to_string(getpid()) + ".png";
  std::remove(png.c_str());
  ToolRun r = run("--counters-only --track '" + png + "' '" + data("haicom-305N.log") + "'");
  EXPECT_EQ(r.status, 0) << r.err;
  std::ifstream f(png, std::ios::binary);
  char magic[8] = {};
  f.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  ToolRun none = run("--track '" + png + "' /dev/null");
  EXPECT_EQ(none.status, 1);
  EXPECT_EQ(lines_of(none.err), 1);
  std::remove(png.c_str());
}

}  // namespace
