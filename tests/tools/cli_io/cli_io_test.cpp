// SPDX-License-Identifier: BSD-3-Clause
// cli_io: the inputs' error messages, bounded excerpts, all-or-nothing outputs, exit codes.
#include "cli_io.h"

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace {

std::string temp_dir() {
  char tmpl[] = "/tmp/cli_io_test.XXXXXX";
  return mkdtemp(tmpl);
}

void write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

bool exists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

int entries(const std::string& dir) {
  int n = 0;
  DIR* d = opendir(dir.c_str());
  while (dirent* e = readdir(d)) n += e->d_name[0] != '.' || (e->d_name[1] && e->d_name[1] != '.');
  closedir(d);
  return n;
}

template <class F>
std::string error_of(F f, int* code = nullptr) {
  try {
    f();
  } catch (const cli_io::Error& e) {
    if (code) *code = e.code;
    return e.what();
  }
  return "";
}

TEST(CliIoInput, SaysWhatIsWrongWithTheFile) {
  const std::string d = temp_dir();
  cli_io::InputOptions o;
  o.what = "log";
  int code = 0;
  EXPECT_EQ(error_of([&] { cli_io::Input in(d + "/none.csv", o); }, &code), d + "/none.csv: no such log");
  EXPECT_EQ(code, cli_io::kBadInput);
  EXPECT_EQ(error_of([&] { cli_io::Input in(d, o); }), d + ": is a directory, not a log");
  write(d + "/empty.csv", "");
  EXPECT_EQ(error_of([&] { cli_io::Input in(d + "/empty.csv", o); }), d + "/empty.csv: the log is empty");
  write(d + "/bin.csv", std::string("\x7f"
                                    "ELF\x02\x01\x01\0\0\0",
                                    10));
  EXPECT_EQ(error_of([&] { cli_io::Input in(d + "/bin.csv", o); }),
            d + "/bin.csv: binary data (a NUL byte at offset 7), not a log");
  o.allow_binary = true;
  EXPECT_EQ(error_of([&] { cli_io::Input in(d + "/bin.csv", o); }), "");
}

TEST(CliIoInput, ReadsLinesWithNumbersAndBoundsThem) {
  const std::string d = temp_dir();
  write(d + "/a.txt", "one\r\ntwo\n\nlast");
  cli_io::Input in(d + "/a.txt");
  std::string line;
  ASSERT_TRUE(in.next_line(&line));
  EXPECT_EQ(line, "one");
  ASSERT_TRUE(in.next_line(&line));
  EXPECT_EQ(line, "two");
  ASSERT_TRUE(in.next_line(&line));
  EXPECT_EQ(line, "");
  ASSERT_TRUE(in.next_line(&line));
  EXPECT_EQ(line, "last");
  EXPECT_EQ(in.where(), d + "/a.txt:4");
  EXPECT_FALSE(in.next_line(&line));

  write(d + "/long.txt", "ok\n" + std::string(300000, 'x') + "\n");
  cli_io::InputOptions o;
  o.max_line_bytes = 1000;
  cli_io::Input lin(d + "/long.txt", o);
  ASSERT_TRUE(lin.next_line(&line));
  const std::string msg = error_of([&] { lin.next_line(&line); });
  EXPECT_NE(msg.find("long.txt:2: a line longer than"), std::string::npos) << msg;
  EXPECT_LT(msg.size(), 200u) << msg;
}

TEST(CliIoInput, RefusesAFileOverItsSizeLimit) {
  const std::string d = temp_dir();
  write(d + "/big.params", std::string(5000, 'x'));
  cli_io::InputOptions o;
  o.what = "parameter file";
  o.max_bytes = 1000;
  EXPECT_EQ(error_of([&] { cli_io::read_text_file(d + "/big.params", o); }),
            d + "/big.params: 5000 bytes is too large for a parameter file (at most 1000 bytes)");
}

TEST(CliIoMessages, ExcerptIsShortAndPrintable) {
  EXPECT_EQ(cli_io::excerpt("abc"), "'abc'");
  EXPECT_EQ(cli_io::excerpt(std::string("a\0\n", 3)), "'a\\x00\\x0a'");
  const std::string e = cli_io::excerpt(std::string(50000000, 'y'), 10);
  EXPECT_EQ(e, "'yyyyyyyyyy...' (50000000 characters)");
  EXPECT_EQ(cli_io::one_line("a\nb\tc\n"), "a b c");
  EXPECT_LE(cli_io::one_line(std::string(5000, 'z')).size(), 403u);
}

TEST(CliIoOutputs, NothingIsLeftBehindWithoutCommit) {
  const std::string d = temp_dir();
  write(d + "/old.json", "old\n");
  {
    cli_io::Outputs out;
    out.add(d + "/new.json", "{}\n");
    out.add(d + "/old.json", "new\n");
    const std::string png = out.stage(d + "/plot.png");
    EXPECT_EQ(png.substr(png.size() - 4), ".png");
    write(png, "PNG");
    // No commit: the command failed.
  }
  EXPECT_FALSE(exists(d + "/new.json"));
  EXPECT_FALSE(exists(d + "/plot.png"));
  std::ifstream old(d + "/old.json");
  std::string text;
  std::getline(old, text);
  EXPECT_EQ(text, "old");
  EXPECT_EQ(entries(d), 1) << "temporary files left in " << d;
}

TEST(CliIoOutputs, CommitPutsEveryFileInPlace) {
  const std::string d = temp_dir();
  cli_io::Outputs out;
  out.add(d + "/a.json", "{\"a\": 1}\n");
  write(out.stage(d + "/b.png"), "PNG");
  out.commit();
  std::ifstream a(d + "/a.json");
  std::string text;
  std::getline(a, text);
  EXPECT_EQ(text, "{\"a\": 1}");
  EXPECT_TRUE(exists(d + "/b.png"));
  EXPECT_EQ(entries(d), 2);
}

TEST(CliIoOutputs, AFullDiskOrAMissingDirectoryIsAnError) {
  int code = 0;
  EXPECT_EQ(error_of([] { cli_io::write_file("/dev/full", "x\n"); }, &code),
            "cannot write /dev/full: No space left on device");
  EXPECT_EQ(code, cli_io::kBadInput);
  EXPECT_EQ(error_of([] { cli_io::write_file("/nonexistent/dir/x.json", "x\n"); }),
            "cannot write /nonexistent/dir/x.json: no directory /nonexistent/dir");
  EXPECT_EQ(error_of([] { cli_io::write_file("/tmp", "x\n"); }), "cannot write /tmp: it is a directory");
  EXPECT_EQ(error_of([] { cli_io::write_file("/dev/null", "x\n"); }), "");
}

TEST(CliIoRun, MapsErrorsToExitCodes) {
  EXPECT_EQ(cli_io::run("quad-x", [] { return 0; }), 0);
  EXPECT_EQ(cli_io::run("quad-x", [] { return 3; }), 3);
  EXPECT_EQ(cli_io::run("quad-x", []() -> int { throw cli_io::BadInput("bad"); }), 1);
  EXPECT_EQ(cli_io::run("quad-x", []() -> int { throw cli_io::CommandLineError("--x must be > 0"); }), 2);
  EXPECT_EQ(cli_io::run("quad-x", []() -> int { throw std::runtime_error("other"); }), 1);
}

TEST(CliIoRun, ParseErrorsAreExitTwo) {
  CLI::App app{"t"};
  double x = 0;
  app.add_option("--x", x)->check(cli_io::at_least(0));
  int code = -1;
  for (const char* bad : {"-5", "nan", "inf", "abc"}) {
    const char* argv[] = {"t", "--x", bad};
    code = -1;
    EXPECT_FALSE(cli_io::parse(app, 3, const_cast<char**>(argv), "quad-x", &code)) << bad;
    EXPECT_EQ(code, 2) << bad;
  }
  const char* ok[] = {"t", "--x", "0"};
  EXPECT_TRUE(cli_io::parse(app, 3, const_cast<char**>(ok), "quad-x", &code));
}

}  // namespace
