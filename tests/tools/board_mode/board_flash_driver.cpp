// SPDX-License-Identifier: BSD-3-Clause
// board_flash_driver - test driver for board mode (not a user tool): runs the simulated Mega 2560
// behind its real bootloader on a pty, runs a programmer command (the flash target, or avrdude
// itself) against it, then checks what a user would check on a real board. Prints one
// "board: ..." line per finding and exits 1 when an expectation fails (2: bad command line).
//
//   board_flash_driver --link PATH [--image HEX] [--programmer ok|fails] [--flash image|erased|differs]
//                      [--banner] [--terminal] [--watchdog] [--stuck-bit ADDR:BIT] [--timeout S]
//                      -- COMMAND ARGS...
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <sim_avr.h>
#include <sys/wait.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "board_mode.h"
#include "config.h"

namespace {

constexpr double kCpuHz = 16e6;
constexpr uint16_t kTimsk5 = 0x73;  // data address
constexpr uint8_t kOcie5a = 1 << 1;
constexpr uint8_t kExtrf = 1 << 1;
constexpr uint8_t kWdrf = 1 << 3;

// The firmware's watchdog as the chip runs it: WatchdogTimeout's index is the WDP value, the
// time-out 2K << WDP cycles of the 128 kHz watchdog oscillator (ATmega2560 datasheet, WDTCSR),
// i.e. 128 ms for the nominal 120 ms. Interrupt-and-reset mode: the first time-out only raises
// the interrupt (which writes the reset record's marker), the reset comes one time-out later.
constexpr double kWatchdogTimeout_s = (double)(2048UL << (uint8_t)config::kWatchdog) / 128000.0;
constexpr double kLoopPeriod_s = 1.0 / config::kLoopHz;

double wall_s() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

// The programmer command, in its own process group so that a timeout stops all of it
// (cmake, make, avrdude).
struct Programmer {
  pid_t pid = -1;
  int status = 0;
  bool done = false;
  bool killed = false;
  bool poll() {
    if (!done && waitpid(pid, &status, WNOHANG) == pid) done = true;
    return done;
  }
  void kill_all() {
    if (poll()) return;
    killed = true;
    kill(-pid, SIGTERM);
    for (int i = 0; i < 100 && !poll(); ++i) usleep(20000);
    if (!done) {
      kill(-pid, SIGKILL);
      waitpid(pid, &status, 0);
      done = true;
    }
  }
  int exit_code() const { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }
};

pid_t spawn(const std::vector<std::string>& argv) {
  std::fflush(stdout);
  std::fflush(stderr);
  pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    std::fprintf(stderr, "board: cannot run %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  if (pid > 0) setpgid(pid, pid);
  return pid;
}

// USART0 read as a console: the text the application printed since it last started. Whenever
// the application's start-up code writes MCUSR (from below the boot section) what came before is
// dropped: the bootloader's replies carry flash contents, the banner's text included.
struct Console {
  explicit Console(avrsim::BoardMode& b) : board(b) {}
  avrsim::BoardMode& board;
  std::string text;
  bool started = false;  // the application started since the last forget()
  size_t mcusr_seen = 0;
  void forget() {
    update();
    text.clear();
    started = false;
  }
  void update() {
    const auto& w = board.mcusr_writes();
    std::string more = board.take_usart0();
    if (w.size() < mcusr_seen) mcusr_seen = 0;  // the record keeps only the latest writes
    for (; mcusr_seen < w.size(); ++mcusr_seen) {
      if (w[mcusr_seen].pc < board.boot_byte_address()) {
        text.clear();
        more.clear();  // within one service slice of the start: the bootloader's
        started = true;
      }
    }
    text += more;
  }
  // The complete banner line, if the application printed one since it started.
  bool banner(std::string* line) const {
    if (!started) return false;
    size_t at = text.find("quadfc ");
    size_t end = at == std::string::npos ? at : text.find('\n', at);
    if (end == std::string::npos) return false;
    *line = text.substr(at, end - at);
    while (!line->empty() && line->back() == '\r') line->pop_back();
    return true;
  }
};

void print_console(const std::string& text) {
  std::string line;
  for (char c : text) {
    if (c == '\n') {
      if (!line.empty()) std::printf("console: %s\n", line.c_str());
      line.clear();
    } else if (c >= 32 && c < 127) {
      line.push_back(c);
    }
  }
  if (!line.empty()) std::printf("console: %s\n", line.c_str());
}

// The image byte at `addr`, or -1 when the image does not cover it.
int image_byte(const std::string& hex, uint32_t addr) {
  for (const avrsim::HexChunk& c : avrsim::read_hex(hex, nullptr))
    if (addr >= c.address && addr - c.address < c.bytes.size()) return c.bytes[addr - c.address];
  return -1;
}

const avrsim::McusrWrite* find_write(const avrsim::BoardMode& b, size_t from, bool in_boot, uint8_t before_mask) {
  const auto& w = b.mcusr_writes();
  for (size_t i = from; i < w.size(); ++i) {
    bool boot = w[i].pc >= b.boot_byte_address();
    if (boot == in_boot && (w[i].before & before_mask) == before_mask) return &w[i];
  }
  return nullptr;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"board mode test driver: a programmer command against the simulated Mega 2560"};
  std::string link, image, programmer = "ok", flash_expect, stuck;
  bool want_banner = false, terminal = false, watchdog = false;
  double timeout_s = 60;
  std::vector<std::string> command;
  app.add_option("--link", link, "symbolic link to the board's pty (the programmer's port)")->required();
  app.add_option("--image", image, "Intel HEX image the flash is compared with");
  app.add_option("--programmer", programmer, "how the programmer command must end")
      ->check(CLI::IsMember({"ok", "fails"}));
  app.add_option("--flash", flash_expect, "what the flash must hold afterwards (image and differs need --image)")
      ->check(CLI::IsMember({"image", "erased", "differs"}));
  app.add_flag("--banner", want_banner, "the application must print its banner after the programmer left");
  app.add_flag("--terminal", terminal,
               "then open the port as a terminal at 115200 baud: the banner must come through it");
  app.add_flag("--watchdog", watchdog, "then stop the loop's tick and check the watchdog reset through the bootloader");
  app.add_option("--stuck-bit", stuck, "ADDR:BIT, a flash cell stuck at the complement of the image's bit");
  app.add_option("--timeout", timeout_s, "wall-clock seconds for each phase; a programmer still running is killed")
      ->check(CLI::Range(0.1, 600.0));
  app.add_option("command", command, "programmer command (after --)")->required();
  app.positionals_at_end();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if ((flash_expect == "image" || flash_expect == "differs" || !stuck.empty()) && image.empty()) {
    std::fprintf(stderr, "board_flash_driver: --flash %s and --stuck-bit need --image\n", flash_expect.c_str());
    return 2;
  }
  long stuck_addr = -1;
  int stuck_bit = 0, stuck_value = 0;
  if (!stuck.empty()) {
    int have = -1;
    if (std::sscanf(stuck.c_str(), "%li:%d", &stuck_addr, &stuck_bit) == 2 && stuck_addr >= 0 &&
        stuck_addr < (long)avrsim::kMega2560BootByteAddress && stuck_bit >= 0 && stuck_bit <= 7)
      have = image_byte(image, (uint32_t)stuck_addr);
    if (have < 0) {
      std::fprintf(stderr,
                   "board_flash_driver: --stuck-bit needs ADDR:BIT (0-7) with ADDR inside the image and below the boot "
                   "section\n");
      return 2;
    }
    stuck_value = ((have >> stuck_bit) & 1) ^ 1;
  }

  avrsim::BoardModeOptions options;
  options.link_path = link;
  std::string error;
  auto board = avrsim::BoardMode::start(options, &error);
  if (!board) {
    std::fprintf(stderr, "board_flash_driver: %s (the bootloader is Debian's arduino-core-avr: tools/install-deps)\n",
                 error.c_str());
    return 1;
  }
  std::printf("board: pty %s linked at %s\n", board->pty_path().c_str(), link.c_str());
  uint8_t* flash = board->board().avr()->flash;
  auto apply_stuck_bit = [&] {
    if (stuck_addr < 0) return;
    uint8_t m = (uint8_t)(1 << stuck_bit);
    flash[stuck_addr] = (uint8_t)(stuck_value ? flash[stuck_addr] | m : flash[stuck_addr] & ~m);
  };
  apply_stuck_bit();

  int failures = 0;
  auto fail = [&](const std::string& why) {
    std::printf("board: FAIL %s\n", why.c_str());
    ++failures;
  };
  Console console(*board);
  using Stop = avrsim::BoardMode::Stop;

  // Phase 1: the programmer.
  Programmer prog;
  prog.pid = spawn(command);
  if (prog.pid < 0) {
    std::fprintf(stderr, "board_flash_driver: fork failed\n");
    return 1;
  }
  const double t0 = wall_s();
  board->wait_for_open([&] { return prog.poll(); }, timeout_s);
  board->set_free_run_when_closed(false);  // real time while the programmer is about
  Stop stop = board->run(
      [&] {
        apply_stuck_bit();
        console.update();
        return prog.poll();
      },
      std::max(0.0, timeout_s - (wall_s() - t0)));
  prog.kill_all();
  board->set_free_run_when_closed(true);
  const double t1 = wall_s();
  const auto& st = board->stats();
  if (prog.killed) {
    std::printf("board: programmer killed after %.1f s wall, %.2f s simulated\n", t1 - t0,
                (double)board->cycles() / kCpuHz);
  } else {
    std::printf("board: programmer exit status %d after %.2f s wall, %.2f s simulated\n", prog.exit_code(), t1 - t0,
                (double)board->cycles() / kCpuHz);
  }
  std::printf(
      "board: port opened %u times; %llu bytes to the board, %llu from it, %llu dropped"
      " (port %u baud, USART0 %u baud); %.2f s wall spent pacing\n",
      st.port_opens, (unsigned long long)st.bytes_to_board, (unsigned long long)st.bytes_from_board,
      (unsigned long long)st.bytes_dropped_baud, st.port_baud, st.usart0_baud, st.paced_wait_s);
  if (stop == Stop::kCrashed) fail("the simulated chip crashed");
  bool prog_ok = !prog.killed && prog.exit_code() == 0;
  if (programmer == "ok" && !prog_ok) fail("the programmer failed");
  if (programmer == "fails" && prog_ok) fail("the programmer succeeded");

  if (!image.empty()) {
    uint32_t bytes = 0;
    std::string diff = board->compare_flash(image, &bytes);
    if (diff.empty() && bytes) {
      std::printf("board: flash holds the image (%u bytes)\n", bytes);
    } else {
      std::printf("board: flash differs from the image: %s\n", diff.empty() ? "the image is empty" : diff.c_str());
    }
    if (flash_expect == "image" && (!diff.empty() || !bytes)) fail("flash does not hold the image");
    if (flash_expect == "differs" && diff.empty()) fail("flash holds the image");
  }
  if (flash_expect == "erased") {
    uint32_t written = 0;
    for (uint32_t a = 0; a < board->boot_byte_address(); ++a) written += flash[a] != 0xFF;
    std::printf("board: %u bytes of the application section are not erased\n", written);
    if (written) fail("the application section was written");
  }

  // Phase 2: the application starts (the bootloader jumps to it on leaving programming mode).
  std::string banner;
  if (want_banner || terminal || watchdog) {
    const double w0 = wall_s();
    const uint64_t c0 = board->cycles();
    stop = board->run(
        [&] {
          console.update();
          return console.banner(&banner);
        },
        timeout_s);
    if (stop != Stop::kCondition) {
      fail("no banner on USART0 after the programmer left");
      print_console(console.text);
      return 1;
    }
    const avrsim::McusrWrite* app_start = find_write(*board, 0, false, 0);
    std::printf("board: banner after the reset, %.0f ms simulated, %.2f s wall: %s\n",
                (double)(board->cycles() - c0) / kCpuHz * 1e3, wall_s() - w0, banner.c_str());
    if (app_start) std::printf("board: the application's start-up code found MCUSR=0x%02X\n", app_start->before);
  }

  // Phase 3: a terminal on the port (screen PORT 115200) resets the board as the Arduino does;
  // the bootloader waits for a programmer, gives up, and the banner comes through the port.
  if (terminal) {
    int fd = open(link.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    termios tio;
    if (fd < 0 || tcgetattr(fd, &tio) != 0) {
      fail("cannot open the port as a terminal");
    } else {
      cfmakeraw(&tio);
      cfsetspeed(&tio, B115200);
      tcsetattr(fd, TCSANOW, &tio);
      size_t writes_before = board->mcusr_writes().size();
      std::string seen;
      const double w0 = wall_s();
      const uint64_t c0 = board->cycles();
      stop = board->run(
          [&] {
            char buf[256];
            ssize_t n = read(fd, buf, sizeof buf);
            if (n > 0) seen.append(buf, (size_t)n);
            size_t at = seen.find("quadfc ");
            return at != std::string::npos && seen.find('\n', at) != std::string::npos;
          },
          timeout_s);
      close(fd);
      const avrsim::McusrWrite* boot = find_write(*board, writes_before, true, 0);
      if (!boot || !(boot->before & kExtrf)) fail("opening the port did not reset the board into the bootloader");
      if (stop != Stop::kCondition) {
        fail("no banner through the port");
      } else {
        size_t at = seen.find("quadfc ");
        std::string line = seen.substr(at, seen.find('\n', at) - at);
        while (!line.empty() && line.back() == '\r') line.pop_back();
        std::printf(
            "board: terminal on the port: reset (MCUSR=0x%02X), banner %.2f s simulated, %.2f s wall after "
            "the open: %s\n",
            boot ? boot->before : 0, (double)(board->cycles() - c0) / kCpuHz, wall_s() - w0, line.c_str());
      }
      board->run([&] { return !board->port_open(); }, timeout_s);
    }
  }

  // Phase 4: the loop runs and kicks the watchdog; with its tick stopped, the watchdog resets the
  // chip into the bootloader, which clears MCUSR and starts the application again.
  if (watchdog) {
    size_t writes_before = board->mcusr_writes().size();
    const uint64_t c0 = board->cycles();
    board->run(
        [&] {
          console.update();
          return board->cycles() - c0 >= (uint64_t)(1.5 * kCpuHz);
        },
        timeout_s);
    print_console(console.text);
    if (find_write(*board, writes_before, true, 0)) {
      fail("the chip reset on its own within 1.5 s of the banner (is the loop kicking the watchdog?)");
    } else {
      std::printf("board: no reset in 1.5 s simulated with the loop running\n");
    }
    writes_before = board->mcusr_writes().size();
    board->board().avr()->data[kTimsk5] &= (uint8_t)~kOcie5a;  // the loop's wait_tick never returns
    const uint64_t c_mask = board->cycles();
    const double w0 = wall_s();
    const avrsim::McusrWrite* boot = nullptr;
    const avrsim::McusrWrite* restart = nullptr;
    banner.clear();
    console.forget();
    stop = board->run(
        [&] {
          console.update();
          boot = find_write(*board, writes_before, true, kWdrf);
          restart = boot ? find_write(*board, (size_t)(boot - board->mcusr_writes().data()) + 1, false, 0) : nullptr;
          return restart && console.banner(&banner);
        },
        timeout_s);
    if (stop != avrsim::BoardMode::Stop::kCondition)
      std::printf("board: the watchdog phase ended %s after %.1f ms simulated, pc 0x%05X\n",
                  stop == avrsim::BoardMode::Stop::kCrashed ? "with the simulated chip stopped (crashed)"
                                                            : "at its wall-clock deadline",
                  (double)(board->cycles() - c_mask) / kCpuHz * 1e3, (unsigned)board->board().avr()->pc);
    if (!boot) {
      fail("no watchdog reset through the bootloader (no MCUSR write with WDRF from the boot section)");
    } else {
      // The last kick came at most one loop period before the mask (or, mid-iteration, up to one
      // after it): the reset is due two time-outs after that kick.
      const double ms = (double)(boot->cycle - c_mask) / kCpuHz * 1e3;
      const double earliest_ms = (2 * kWatchdogTimeout_s - kLoopPeriod_s) * 1e3;
      const double latest_ms = (2 * kWatchdogTimeout_s + kLoopPeriod_s) * 1e3;
      std::printf(
          "board: watchdog reset %.1f ms simulated after the tick stopped (expected %.1f-%.1f ms: two %.0f ms "
          "time-outs, interrupt then reset, after the last kick; config %u ms); the bootloader (pc 0x%05X) "
          "found MCUSR=0x%02X and cleared it\n",
          ms, earliest_ms, latest_ms, kWatchdogTimeout_s * 1e3, (unsigned)config::kWatchdogTimeout_ms, boot->pc,
          boot->before);
      if (ms < earliest_ms || ms > latest_ms)
        fail("the reset did not come two watchdog time-outs (interrupt, then reset) after the last kick");
    }
    if (!restart || banner.empty()) {
      fail("the application did not start again after the watchdog reset");
    } else {
      std::printf("board: the application restarted; its start-up code found MCUSR=0x%02X\n", restart->before);
      std::printf("board: banner after the watchdog reset (%.2f s wall): %s\n", wall_s() - w0, banner.c_str());
      if (restart->before != 0) fail("MCUSR was not cleared by the bootloader before the application ran");
      // The bootloader hid WDRF; only the marker the watchdog interrupt left can tell the cause.
      if (banner.find(" reset=watchdog ") == std::string::npos)
        fail("the banner after the watchdog reset does not say reset=watchdog");
    }
  }
  return failures ? 1 : 0;
}
