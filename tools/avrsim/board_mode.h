// SPDX-License-Identifier: BSD-3-Clause
// board_mode.h - the simulated Arduino Mega 2560 as a user's board on a serial port, so that
// "flash it with avrdude" works with no board: Debian's real stk500v2 bootloader in the boot
// section (reset vector there, as the BOOTRST fuse sets it), USART0 on a pseudo-terminal, the
// Arduino auto-reset when the port is opened, and a port that passes bytes only at the baud
// USART0 is set to. docs/simulator-board.md describes it; ../shared/notes/simavr-1.6.md has the
// facts it rests on.
#pragma once

#include <stdint.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "avrsim.h"

namespace avrsim {

// arduino-core-avr's bootloader for the Mega 2560 (boards.txt: protocol wiring, 115200 baud).
constexpr const char* kMega2560BootloaderHex =
    "/usr/share/arduino/hardware/arduino/avr/bootloaders/stk500v2/stk500boot_v2_mega2560.hex";
// High fuse 0xD8: a 4 K-word boot section, so the reset vector is byte 0x3E000 and an
// application may use the 253,952 bytes below it.
constexpr uint32_t kMega2560BootByteAddress = 0x3E000;

struct BoardModeOptions {
  std::string bootloader_hex = kMega2560BootloaderHex;
  uint32_t boot_byte_address = kMega2560BootByteAddress;
  // When set, a symbolic link to the pty made here (an existing link is replaced, any other
  // file is refused) and removed again, so a fixed port name (QUAD_FLASH_PORT) reaches the board.
  std::string link_path;
  // A byte passes only when the baud set on the port and USART0's (UBRR0, U2X0) differ by at
  // most this fraction; otherwise it is dropped, as a receiver at the wrong rate garbles it.
  double baud_tolerance = 0.05;
  // Simulated time never runs more than this ahead of wall time since the last byte the board
  // received (or its last reset) while the port is open: the bootloader's timeouts and a terminal
  // see real time, while a reply to a command is computed at full speed.
  double pacing_slack_s = 0.05;
  // With nobody on the port, run as fast as the host allows (tests) or in real time (a user).
  bool free_run_when_closed = true;
};

// A write to MCUSR, with what it held before: the bootloader reads and clears it first thing,
// so one of these from the boot section is the proof that a reset went through the bootloader.
struct McusrWrite {
  uint64_t cycle = 0;  // BoardMode::cycles() at the write
  uint32_t pc = 0;     // byte address of the writing instruction
  uint8_t before = 0;  // MCUSR as the writing code found it (PORF 1, EXTRF 2, BORF 4, WDRF 8)
  uint8_t value = 0;
};

struct BoardModeStats {
  uint32_t port_opens = 0;          // each one an auto-reset into the bootloader
  uint64_t bytes_to_board = 0;      // delivered to USART0's receiver
  uint64_t bytes_from_board = 0;    // passed to the port
  uint64_t bytes_dropped_baud = 0;  // either way, for a baud mismatch
  uint32_t port_baud = 0;           // baud set on the port at the last byte (0: not a standard one)
  uint32_t usart0_baud = 0;         // baud USART0 was set to at the last byte
  double paced_wait_s = 0;          // wall time spent holding simulated time back to real time
};

class BoardMode {
 public:
  ~BoardMode();
  BoardMode(const BoardMode&) = delete;
  BoardMode& operator=(const BoardMode&) = delete;

  // An erased ATmega2560 at 16 MHz with the bootloader, powered on (PORF) and running it, and
  // the pty it listens on. Null and a one-line reason in *error on failure.
  static std::unique_ptr<BoardMode> start(const BoardModeOptions& options, std::string* error);

  // The port a programmer or a terminal opens (/dev/pts/N; link_path when one was asked for).
  const std::string& pty_path() const { return pty_path_; }
  const std::string& port() const { return options_.link_path.empty() ? pty_path_ : options_.link_path; }
  bool port_open() const { return port_open_; }
  // BoardModeOptions::free_run_when_closed, changed while running (e.g. real time while a
  // programmer is starting, so the idle board does not take a core from it).
  void set_free_run_when_closed(bool free_run) { options_.free_run_when_closed = free_run; }

  enum class Stop { kCondition, kDeadline, kCrashed };
  // Runs the chip and serves the port until `until` returns true (checked at least every 250 us
  // of simulated time and every few ms of wall time), `wall_timeout_s` seconds have passed, or
  // the chip crashes.
  Stop run(const std::function<bool()>& until, double wall_timeout_s);

  // Waits without simulating until someone opens the port (which resets the chip, as every
  // open does), `until` returns true or the timeout passes; true when the port was opened. For
  // a board idling in its bootloader while a programmer starts: what it ran before the reset
  // would not matter, and the host's cores are left to the programmer's build.
  bool wait_for_open(const std::function<bool()>& until, double wall_timeout_s);

  // Everything the chip sent on USART0 since the last call, whether or not the port was open.
  std::string take_usart0() { return board_->take_uart_output(0); }
  // Simulated cycles since power-on, counting across resets.
  uint64_t cycles() const { return cycles_; }
  const std::vector<McusrWrite>& mcusr_writes() const { return mcusr_writes_; }
  const BoardModeStats& stats() const { return stats_; }
  uint32_t boot_byte_address() const { return options_.boot_byte_address; }

  // The flash, all 256 KiB.
  const uint8_t* flash() const;
  uint32_t flash_bytes() const;
  // Compares the flash with an Intel HEX image. Empty when every byte of the image is in flash;
  // otherwise a one-line reason (the first differing address, or why the file is unusable).
  std::string compare_flash(const std::string& hex_path, uint32_t* image_bytes) const;

  Board& board() { return *board_; }

 private:
  BoardMode() = default;
  static void usart0_out(struct avr_irq_t* irq, uint32_t value, void* param);
  static void usart0_xon(struct avr_irq_t* irq, uint32_t value, void* param);
  static void usart0_xoff(struct avr_irq_t* irq, uint32_t value, void* param);
  static void mcusr_write(struct avr_t* avr, uint16_t addr, uint8_t value, void* param);
  void reset_into_bootloader(uint8_t cause_flags);
  void service_port();
  void pace();
  void anchor();
  bool bauds_match();
  void count_cycles();

  BoardModeOptions options_;
  std::unique_ptr<Board> board_;
  int master_fd_ = -1;
  std::string pty_path_;
  bool link_made_ = false;
  bool port_open_ = false;
  bool xoff_ = false;
  std::string to_board_;    // read from the port, not yet taken by USART0
  std::string from_board_;  // sent by USART0, not yet written to the port
  struct avr_irq_t* usart0_in_ = nullptr;
  uint64_t cycles_ = 0;
  uint64_t last_avr_cycle_ = 0;
  uint64_t anchor_cycles_ = 0;
  double anchor_wall_s_ = 0;
  std::vector<McusrWrite> mcusr_writes_;
  BoardModeStats stats_;
};

}  // namespace avrsim
