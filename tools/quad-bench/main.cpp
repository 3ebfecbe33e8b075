// SPDX-License-Identifier: BSD-3-Clause
// quad-bench: runs the AVR benchmark image (firmware/bench) in simavr and prints the cycles each
// case took, counted by the simulator between the image's GPIOR0 markers; with --float-calls
// also how often each float-library routine was called per repetition (on the AVR every float
// operation is such a call, so that is the code's float-operation count).
//
// Protocol (firmware/bench/bench.h): the image prints "case <name> <repetitions>\n" on USART0,
// writes GPIOR0 = 1, runs the case `repetitions` times, writes GPIOR0 = 2; "end\n" and a
// cli + sleep finish the run. Other console lines ("sizeof ...") are printed as they come.
#include <sim_avr.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "avrsim.h"
#include "cli_io.h"
#include "elf_symbols.h"

namespace {

const char* const kFloatRoutines[] = {
    "__addsf3",    "__subsf3",      "__mulsf3", "__divsf3", "__cmpsf2",   "__ltsf2",   "__lesf2",
    "__gtsf2",     "__gesf2",       "__eqsf2",  "__nesf2",  "__unordsf2", "__fixsfsi", "__fixunssfsi",
    "__floatsisf", "__floatunsisf", "expf",     "exp",      "sinf",       "sin",       "cosf",
    "cos",         "sqrtf",         "sqrt",     "atan2f",   "atan2",      "atanf",     "atan",
    "powf",        "pow",           "logf",     "log",      "fabsf",      "fabs",      "isfinite"};
constexpr int kSpl = 0x5D, kSph = 0x5E;  // data-space addresses of the stack pointer

// Entry byte address -> routine name(s) (aliases at one address joined by '/'), from the
// image's symbol table.
bool read_float_routines(const std::string& path, std::map<uint32_t, std::string>* out, std::string* error) {
  std::map<std::string, avrsim::ElfSymbol> symbols;
  if (!avrsim::read_elf_symbols(path, &symbols, error)) return false;
  for (const char* f : kFloatRoutines) {
    auto it = symbols.find(f);
    if (it == symbols.end() || it->second.value >= 0x800000) continue;  // 0x800000 and up: data
    std::string& entry = (*out)[it->second.value];
    entry += (entry.empty() ? "" : "/") + std::string(f);
  }
  return true;
}

struct Case {
  std::string name;
  uint32_t repetitions = 0;
};
struct Span {
  uint64_t cycles = 0;
  std::map<std::string, uint64_t> calls;
};

}  // namespace

// Errors (cli_io, docs/tools.md): one line "quad-bench: ..." and exit 1 (image unreadable or not
// an AVR image, the run failed, --json not writable) or 2 (command line).
int main(int argc, char** argv) try {
  CLI::App app{"Run the AVR benchmark image in simavr and print cycle counts per case"};
  app.set_version_flag("--version", QUAD_TOOL_VERSION);
  std::string elf = "build/avr/firmware/bench/quadfc-bench.elf";
  std::string json_path;
  double max_seconds = 60.0;
  bool float_calls = false;
  app.add_option("elf", elf, "benchmark image (default " + elf + ")");
  app.add_option("--json", json_path, "also write the results as JSON to this file");
  app.add_flag("--float-calls", float_calls,
               "also count float-library calls per repetition (steps every instruction: slower)");
  app.add_option("--max-sim-seconds", max_seconds, "give up after this much simulated time")->check(cli_io::above(0));
  int code = 0;
  if (!cli_io::parse(app, argc, argv, "quad-bench", &code)) return code;

  cli_io::InputOptions image;
  image.what = "AVR ELF image";
  image.allow_binary = true;
  { cli_io::Input check(elf, image); }  // missing, a directory, empty: said here, in those words
  std::string error;
  auto board = avrsim::Board::load(elf, &error);
  if (!board) {
    throw cli_io::BadInput(error);
  }
  std::map<uint32_t, std::string> routines;
  if (float_calls && !read_float_routines(elf, &routines, &error)) {
    throw cli_io::BadInput(error);
  }

  // Spans arrive from the marker hook, names from the console lines; they pair up in order.
  std::vector<Span> spans;
  std::vector<Case> cases;
  Span current;
  std::string protocol_error, text;
  uint64_t begin_cycle = 0;
  bool in_case = false, ended = false;
  board->on_marker([&](uint8_t value, uint64_t cycle) {
    if (value == 1) {
      current = Span();
      begin_cycle = cycle;
      in_case = true;
    } else if (value == 2 && in_case) {
      in_case = false;
      current.cycles = cycle - begin_cycle - 1;  // minus the end marker's own OUT
      spans.push_back(current);
    }
  });
  auto drain_console = [&]() {
    text += board->take_uart_output(0);
    size_t nl;
    while ((nl = text.find('\n')) != std::string::npos) {
      std::string line = text.substr(0, nl);
      text.erase(0, nl + 1);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      std::istringstream in(line);
      std::string word;
      in >> word;
      if (word == "case") {
        Case c;
        in >> c.name >> c.repetitions;
        if (c.name.empty() || c.repetitions == 0) protocol_error = "malformed case line: " + line;
        cases.push_back(c);
      } else if (word == "end") {
        ended = true;
      } else if (!line.empty()) {
        std::printf("%s\n", line.c_str());
      }
    }
  };

  const uint64_t limit = (uint64_t)(max_seconds * board->f_cpu_hz());
  const uint64_t start = board->cycle();
  avrsim::Board::Stop stop = avrsim::Board::Stop::kCycleLimit;
  if (!float_calls) {
    while (!ended && stop == avrsim::Board::Stop::kCycleLimit && board->cycle() - start < limit) {
      stop = board->run(std::min<uint64_t>(limit - (board->cycle() - start), board->f_cpu_hz()));
      drain_console();
    }
  } else {
    // One instruction at a time: a call is the PC landing on a routine's entry with the stack
    // grown by a 3-byte return address (a tail jump between routines is not a call).
    avr_t* avr = board->avr();
    auto sp = [avr]() { return (unsigned)avr->data[kSpl] | ((unsigned)avr->data[kSph] << 8); };
    uint32_t steps = 0;
    while (!ended && stop == avrsim::Board::Stop::kCycleLimit && board->cycle() - start < limit) {
      unsigned sp_before = sp();
      stop = board->run(1);
      if (in_case && sp() + 3 == sp_before) {
        auto it = routines.find(avr->pc);
        if (it != routines.end()) current.calls[it->second]++;
      }
      if (++steps % 4096 == 0 || stop != avrsim::Board::Stop::kCycleLimit) drain_console();
    }
  }
  drain_console();

  if (!protocol_error.empty()) {
    throw cli_io::BadInput(protocol_error);
  }
  if (stop == avrsim::Board::Stop::kCrashed) {
    throw cli_io::BadInput("the image crashed in simavr after " + std::to_string(board->cycle()) + " cycles");
  }
  if (!ended) {
    std::ostringstream why;
    why << "no 'end' from the image within " << max_seconds << " simulated s";
    throw cli_io::BadInput(why.str());
  }
  if (cases.size() != spans.size() || cases.empty()) {
    throw cli_io::BadInput(std::to_string(cases.size()) + " case lines but " + std::to_string(spans.size()) +
                           " marker pairs");
  }

  nlohmann::json out = nlohmann::json::array();
  std::printf("%-36s %6s %12s %10s %9s%s\n", "case", "reps", "cycles", "cyc/rep", "us/rep",
              float_calls ? "   float-library calls per repetition" : "");
  for (size_t i = 0; i < cases.size(); ++i) {
    const double reps = cases[i].repetitions;
    const double per = spans[i].cycles / reps;
    std::string calls;
    nlohmann::json calls_json = nlohmann::json::object();
    for (const auto& kv : spans[i].calls) {
      // A call's name (a benchmark case name, < 40 characters) and a count.
      char buf[96];
      (void)std::snprintf(buf, sizeof buf, "%s%s %.1f", calls.empty() ? "" : ", ", kv.first.c_str(), kv.second / reps);
      calls += buf;
      calls_json[kv.first] = kv.second / reps;
    }
    std::printf("%-36s %6u %12llu %10.0f %9.1f%s%s\n", cases[i].name.c_str(), cases[i].repetitions,
                (unsigned long long)spans[i].cycles, per, per / 16.0, float_calls ? "   " : "",
                float_calls ? (calls.empty() ? "-" : calls.c_str()) : "");
    nlohmann::json row = {{"case", cases[i].name},
                          {"repetitions", cases[i].repetitions},
                          {"cycles", spans[i].cycles},
                          {"cycles_per_repetition", per},
                          {"us_per_repetition", per / 16.0}};
    if (float_calls) row["float_calls_per_repetition"] = calls_json;
    out.push_back(row);
  }
  if (!json_path.empty()) cli_io::write_file(json_path, out.dump(2) + "\n");
  cli_io::check_stdout();
  return 0;
} catch (const cli_io::Error& e) {
  return cli_io::fail("quad-bench", e.code, e.what());
} catch (const std::exception& e) {
  return cli_io::fail("quad-bench", cli_io::kBadInput, e.what());
}
