// SPDX-License-Identifier: BSD-3-Clause
// quad-sitl: the exact firmware image in simavr against the 6-DOF model, driven by a scenario
// (docs/simulator.md). Exit status: 0 every assertion held, 1 an assertion failed or the image
// crashed, 2 a command-line or scenario error.
//
//   quad-sitl tests/tools/sitl/scenarios/hover.txt
//   quad-sitl --elf build/avr/firmware/quadfc.elf --json out.json --plot flight.png hover.txt
//   quad-sitl --gdb hover.txt        (then: avr-gdb build/avr/firmware/quadfc.elf, target remote :1234)
#include <CLI/CLI.hpp>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include "board_mode.h"
#include "cli_io.h"
#include "plot.h"
#include "scenario.h"
#include "sd_card_model.h"
#include "simulation.h"
#include "spi_unit.h"

namespace {

bool write_plot(const std::string& path, const sitl::Simulation& sim, const std::string& title, std::string* error) {
  const auto& tr = sim.trace();
  if (tr.size() < 2) {
    *error = "too short a run to plot";
    return false;
  }
  plot::Figure f;
  f.title = title;
  auto series = [&](const std::string& name, auto get) {
    plot::Series s;
    s.title = name;
    for (const auto& r : tr) {
      double v = get(r);
      if (!std::isfinite(v)) continue;
      s.x.push_back(r.t_s);
      s.y.push_back(v);
    }
    return s;
  };
  auto panel = [](const std::string& panel_title, const std::string& ylabel) {
    plot::Panel p;
    p.title = panel_title;
    p.xlabel = "t (s)";
    p.ylabel = ylabel;
    return p;
  };
  plot::Panel att = panel("attitude (model truth; firmware estimate from its 1 Hz status line)", "deg");
  att.series.push_back(series("roll", [](const sitl::TraceRow& r) { return r.roll_deg; }));
  att.series.push_back(series("pitch", [](const sitl::TraceRow& r) { return r.pitch_deg; }));
  plot::Series fr = series("firmware roll", [](const sitl::TraceRow& r) { return r.fw_roll_deg; });
  fr.style = "steps";
  if (!fr.x.empty()) att.series.push_back(fr);
  plot::Panel alt = panel("altitude", "m");
  alt.series.push_back(series("altitude", [](const sitl::TraceRow& r) { return r.alt_m; }));
  plot::Panel esc = panel("ESC pulses (decoded from Timer3/Timer4)", "us");
  for (int i = 0; i < 4; ++i) {
    esc.series.push_back(
        series("motor " + std::to_string(i + 1), [i](const sitl::TraceRow& r) { return r.esc_us[i]; }));
  }
  plot::Panel rc = panel("receiver pulses (0: wire cut)", "us");
  static const char* names[7] = {"throttle", "roll", "pitch", "yaw", "ch5 script", "ch6 kill/run", "ch7 alt-hold"};
  for (int i = 0; i < 7; ++i) {
    rc.series.push_back(series(names[i], [i](const sitl::TraceRow& r) { return r.stick_us[i]; }));
  }
  f.panels = {att, alt, esc, rc};
  return plot::render_png(path, f, error);
}

volatile std::sig_atomic_t g_interrupted = 0;
void on_interrupt(int) { g_interrupted = 1; }

// Board mode: the simulated Mega 2560 behind its real bootloader on a pseudo-terminal, in real
// time, for a user to flash with the project's flash target and talk to with a terminal, until
// Ctrl-C or `seconds` (docs/simulator-board.md).
int run_board(const std::string& link, double seconds, std::FILE* console) {
  avrsim::BoardModeOptions o;
  o.link_path = link;
  o.free_run_when_closed = false;
  std::string error;
  auto board = avrsim::BoardMode::start(o, &error);
  if (!board) return cli_io::fail("quad-sitl", cli_io::kBadInput, "board mode: " + error);
  // Diagnostics on stderr: one that cannot be written has nowhere else to go.
  (void)std::fprintf(stderr,
                     "quad-sitl: a Mega 2560 (real stk500v2 bootloader) on %s; flash it with\n"
                     "  cmake --preset avr -DQUAD_FLASH_PORT=%s && cmake --build --preset avr --target flash\n"
                     "then e.g. screen %s 115200; Ctrl-C ends\n",
                     board->port().c_str(), board->port().c_str(), board->port().c_str());
  // SIGINT and SIGTERM with a plain handler cannot be refused (SIG_ERR is for invalid signals).
  (void)std::signal(SIGINT, on_interrupt);
  (void)std::signal(SIGTERM, on_interrupt);
  bool console_lost = false;
  const double timeout_s = seconds > 0 ? seconds : 1e9;
  avrsim::BoardMode::Stop stop = board->run(
      [&] {
        std::string out = board->take_usart0();
        if (console && !out.empty() &&
            (std::fwrite(out.data(), 1, out.size(), console) != out.size() || std::fflush(console) != 0)) {
          console_lost = true;
        }
        return g_interrupted != 0;
      },
      timeout_s);
  if (stop == avrsim::BoardMode::Stop::kCrashed) {
    return cli_io::fail("quad-sitl", 1, "board mode: the simulated chip crashed");
  }
  if (console_lost) return cli_io::fail("quad-sitl", 1, "cannot write the console copy");
  return 0;
}

// Blank for a value not known (NaN): no GPS fix sent yet, no valid firmware position.
std::string track_csv(const sitl::Simulation& sim) {
  std::string out = "t_s,north_m,east_m,alt_m,gps_north_m,gps_east_m,fw_north_m,fw_east_m\n";
  char b[64];
  auto put = [&](double v, const char* sep) {
    // 64 bytes hold any finite double with 3 decimals up to 1e50; positions are metres.
    if (std::isfinite(v)) {
      (void)std::snprintf(b, sizeof b, "%.3f%s", v, sep);
    } else {
      (void)std::snprintf(b, sizeof b, "%s", sep);
    }
    out += b;
  };
  for (const sitl::TraceRow& r : sim.trace()) {
    put(r.t_s, ",");
    put(r.north_m, ",");
    put(r.east_m, ",");
    put(r.alt_m, ",");
    put(r.gps_north_m, ",");
    put(r.gps_east_m, ",");
    put(r.fw_north_m, ",");
    put(r.fw_east_m, "\n");
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) try {
  CLI::App app{"Fly the firmware image in simavr against the quadcopter model, driven by a scenario"};
  app.set_version_flag("--version", QUAD_TOOL_VERSION);
  sitl::Options opt;
  opt.elf = "build/avr/firmware/quadfc.elf";
  std::string scenario_path, json_path, console_path, plot_path, sd_path, track_path;
  int seed = -1;
  double duration = 0;
  bool quiet = false, progress = false, bench = false;
  std::string board_link;
  bool board = false;
  app.add_option("scenario", scenario_path, "scenario file (docs/simulator.md); not with --board");
  app.add_flag("--board", board,
               "board mode: an erased Mega 2560 with its real bootloader on a pseudo-terminal, in real "
               "time, to flash with avrdude (the flash target) and use with a terminal");
  app.add_option("--link", board_link, "with --board: a symbolic link to the pty at this path (a fixed port name)");
  app.add_option("--elf", opt.elf, "AVR image (default " + opt.elf + ")");
  app.add_option("--json", json_path, "write the summary (timing, ISRs, stack, events, assertions) here");
  app.add_option("--console", console_path, "write the USART0 console text here ('-': stdout)");
  app.add_option("--plot", plot_path, "PNG of attitude, altitude, ESC and receiver pulses");
  app.add_option("--vcd", opt.vcd_path, "VCD trace of the ESC, receiver, SD chip-select and LED pins and TWI status");
  app.add_flag("--gdb", opt.gdb, "wait for avr-gdb on port 1234 before running");
  app.add_option("--udp", opt.udp_port, "bridge USART1 to UDP on 127.0.0.1:PORT (replies go to the last sender)")
      ->check(CLI::Range(1, 65535));
  app.add_option("--sd", sd_path,
                 "attach the SD card model on SPI (chip select pin 53), backed by this card image "
                 "(e.g. made by mkfs.vfat; the log is then taken off it with quad-log extract)");
  app.add_option("--physics-hz", opt.physics_hz, "model steps per simulated second (default 1000)")
      ->check(CLI::Range(1000.0, 100000.0));
  app.add_option("--seed", seed, "override the scenario's seed")->check(CLI::Range(0, 2147483647));
  app.add_option("--duration", duration, "override the scenario's duration (s)")->check(CLI::Range(0.001, 36000.0));
  app.add_option("--track", track_path,
                 "CSV of the position about the origin at 100 Hz: truth, the simulated GPS's report, the "
                 "firmware's estimate (m)");
  app.add_flag("--progress", progress,
               "progress on stderr: the phase, the firmware's state, the simulated time (default for runs over "
               "10 s; a line rewritten each second on a terminal, else a line per change and every 10 s)");
  app.add_flag("--quiet", quiet, "no progress lines");
  app.add_flag("--blank-eeprom", opt.blank_eeprom,
               "a new board: erased EEPROM, so arming is refused until calibrated (default: calibrated on the bench)");
  app.add_flag("--bench", bench, "print the real-time factor and the firmware's timing figures");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "quad-sitl: " << e.what() << " (see --help)\n";
    return 2;
  }
  if (board) {
    if (!scenario_path.empty()) {
      std::cerr << "quad-sitl: --board takes no scenario (see --help)\n";
      return 2;
    }
    std::FILE* f = console_path.empty()  ? nullptr
                   : console_path == "-" ? stdout
                                         : std::fopen(console_path.c_str(), "wb");
    if (!console_path.empty() && !f) return cli_io::fail("quad-sitl", 1, "cannot write " + console_path);
    const int rc = run_board(board_link, duration, f);
    if (f && f != stdout && std::fclose(f) != 0 && rc == 0)
      return cli_io::fail("quad-sitl", 1, "cannot write " + console_path);
    return rc;
  }
  if (scenario_path.empty()) {
    std::cerr << "quad-sitl: a scenario file is required (or --board; see --help)\n";
    return 2;
  }
  std::string error;
  if (!sitl::load_scenario(scenario_path, &opt.scenario, &error)) {
    std::cerr << "quad-sitl: " << error << "\n";
    return 2;
  }
  if (seed >= 0) opt.scenario.seed = (uint32_t)seed;
  if (duration > 0) opt.scenario.duration_s = duration;
  opt.progress = !quiet && (progress || opt.scenario.duration_s > 10);
  std::FILE* console_file = nullptr;
  if (console_path == "-") {
    opt.console = stdout;
  } else if (!console_path.empty()) {
    console_file = std::fopen(console_path.c_str(), "wb");
    if (!console_file) {
      std::cerr << "quad-sitl: cannot write " << console_path << "\n";
      return 2;
    }
    opt.console = console_file;
  }
  auto sim = sitl::Simulation::create(opt, &error);
  if (!sim) {
    if (error == "cannot open " + opt.elf)
      error += " (build the image: cmake --preset avr && cmake --build --preset avr)";
    std::cerr << "quad-sitl: " << error << "\n";
    if (console_file) (void)std::fclose(console_file);  // failing anyway, with the reason above
    return error.find("cannot open") == 0 || error.find("is not") != std::string::npos ? 2 : 1;
  }
  // The card is the logger's bus-level model (tools/devices), the same one the host tests use;
  // what it committed is in the image file when the run ends, as after pulling a real card.
  std::unique_ptr<devices::SdCard> card;
  std::unique_ptr<avrsim::SpiSlaveRef<devices::SdCard>> card_ref;
  if (!sd_path.empty()) {
    try {
      card = std::make_unique<devices::SdCard>(sd_path);
    } catch (const std::exception& e) {
      std::cerr << "quad-sitl: --sd " << sd_path << ": " << e.what() << "\n";
      if (console_file) (void)std::fclose(console_file);  // failing anyway, with the reason above
      return 1;
    }
    card_ref = std::make_unique<avrsim::SpiSlaveRef<devices::SdCard>>(*card);
    sim->attach_spi(card_ref.get());
  }
  const bool ran = sim->run(&error);
  // The console copy is an output: one that did not reach its file fails the run (below).
  // (Simulation writes it without checking each write: the error stays in ferror() until here.)
  bool console_lost = false;
  if (console_file) {
    console_lost = std::ferror(console_file) != 0;
    if (std::fclose(console_file) != 0) console_lost = true;
  }
  const nlohmann::json summary = sim->summary();
  // The summary and the plot are written all-or-nothing (tools/cli_io): a plot that fails leaves
  // no JSON behind either. They are written whether or not the assertions held: the figures are
  // what a failed scenario is read by.
  try {
    cli_io::Outputs outputs;
    if (!json_path.empty()) outputs.add(json_path, summary.dump(2) + "\n");
    if (!track_path.empty()) outputs.add(track_path, track_csv(*sim));
    if (!plot_path.empty() && !write_plot(outputs.stage(plot_path), *sim, opt.scenario.name, &error)) {
      throw cli_io::BadInput("plot: " + error);
    }
    outputs.commit();
  } catch (const cli_io::Error& e) {
    return cli_io::fail("quad-sitl", cli_io::kBadInput, e.what());
  }
  for (const auto& a : summary["assertions"]) {
    (void)std::fprintf(stderr, "quad-sitl: %s line %d: %s %s -> %s\n", opt.scenario.name.c_str(), a["line"].get<int>(),
                       a["kind"].get<std::string>().c_str(), a["condition"].get<std::string>().c_str(),
                       a["passed"].get<bool>()
                           ? "ok"
                           : ("FAILED (value " + (a.contains("value") ? a["value"].dump() : std::string("-")) + " at " +
                              a["t_s"].dump() + " s)")
                                 .c_str());
  }
  if (bench) {
    const double rtf = sim->simulated_seconds() / std::max(1e-9, sim->wall_seconds());
    const double rtf_cpu = sim->simulated_seconds() / std::max(1e-9, sim->cpu_seconds());
    const auto& t = summary["timing"];
    std::printf("quad-sitl bench: %.2f simulated s in %.2f wall s = %.2fx real time; %.2f CPU s = %.2fx per core\n",
                sim->simulated_seconds(), sim->wall_seconds(), rtf, sim->cpu_seconds(), rtf_cpu);
    const auto& loop = t["loop_busy_cycles"];
    if (loop["count"].get<uint64_t>() > 0) {
      std::printf("loop busy (tick to sleep): mean %.0f p99 %llu max %llu cycles of %llu; overruns %llu\n",
                  loop["mean"].get<double>(), (unsigned long long)loop["p99"].get<uint64_t>(),
                  (unsigned long long)loop["max"].get<uint64_t>(),
                  (unsigned long long)t["period_cycles"].get<uint64_t>(),
                  (unsigned long long)t["loop_overruns"].get<uint64_t>());
      const auto& w = t["worst_iteration"];
      std::printf("worst iteration: %llu cycles at %.3f s:", (unsigned long long)w["cycles"].get<uint64_t>(),
                  w["t_s"].get<double>());
      for (const auto& r : w["tasks"])
        std::printf(" %s %u", r["name"].get<std::string>().c_str(), r["us"].get<unsigned>());
      std::printf(" (us)\n");
      std::printf("tick jitter: max %llu cycles, mean %.1f\n",
                  (unsigned long long)t["tick_jitter_cycles"]["max"].get<uint64_t>(),
                  t["tick_jitter_cycles"]["mean"].get<double>());
    }
    for (const auto& task : t["tasks"]) {
      std::printf("task %-14s %3d Hz runs %7llu mean %7.1f p99 %5d max %7.1f us budget %5d us overruns %d\n",
                  task["name"].get<std::string>().c_str(), task["rate_hz"].get<int>(),
                  (unsigned long long)task["runs"].get<uint64_t>(), task["mean_us"].get<double>(),
                  task["p99_us"].get<int>(), task["max_us"].get<double>(), task["budget_us"].get<int>(),
                  task["overruns"].get<int>());
    }
    for (auto it = t["isr_cycles"].begin(); it != t["isr_cycles"].end(); ++it) {
      std::printf("isr %-14s count %8llu mean %6.1f max %5llu cycles\n", it.key().c_str(),
                  (unsigned long long)(*it)["count"].get<uint64_t>(), (*it)["mean"].get<double>(),
                  (unsigned long long)(*it)["max"].get<uint64_t>());
    }
    std::printf("stack high water %llu bytes; static %llu bytes; SRAM 8192\n",
                (unsigned long long)summary["stack"]["high_water_bytes"].get<uint64_t>(),
                (unsigned long long)summary["stack"]["static_bytes"].get<uint64_t>());
    std::printf("twi %llu bytes at %.0f Hz SCL, bus busy %llu cycles\n",
                (unsigned long long)summary["bus"]["twi"]["bytes"].get<uint64_t>(),
                summary["bus"]["twi"]["scl_hz"].get<double>(),
                (unsigned long long)summary["bus"]["twi"]["busy_cycles"].get<uint64_t>());
  }
  if (!ran) {
    std::cerr << "quad-sitl: " << error << "\n";
    return 1;
  }
  // The image file is the flight's log as a user takes it off the card: a block that did not
  // reach it is data lost, however the flight went.
  if (card && !card->image_error().empty()) {
    std::cerr << "quad-sitl: --sd " << card->image_error() << "\n";
    return 1;
  }
  if (console_lost) return cli_io::fail("quad-sitl", 1, "cannot write the console copy " + console_path);
  const int failed = sim->failed_assertions();
  if (failed) {
    std::cerr << "quad-sitl: " << opt.scenario.name << ": " << failed << " assertion(s) failed\n";
    return 1;
  }
  return 0;
} catch (const std::exception& e) {  // a failure no branch above expected: still one line, exit 1
  return cli_io::fail("quad-sitl", cli_io::kBadInput, e.what());
}
