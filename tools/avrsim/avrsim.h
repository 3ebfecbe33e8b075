// SPDX-License-Identifier: BSD-3-Clause
// avrsim.h - an ATmega2560 in libsimavr (simavr 1.6), set up the way this project needs it:
// the firmware's own ELF, cycle-exact CPU, UART output captured instead of printed, simulated
// time running as fast as the host allows, and the 1.6 defects worked around
// (../shared/notes/simavr-1.6.md).
//
// Markers: firmware code writes GPIOR0 (one OUT instruction, a cycle) and the host sees the
// value with the exact cycle count. The benchmark image (firmware/bench) uses them to bracket
// the code it measures.
#pragma once

#include <stdint.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

struct avr_t;
struct avr_irq_t;

namespace avrsim {

// One contiguous run of bytes of an Intel HEX file, at its byte address.
struct HexChunk {
  uint32_t address = 0;
  std::vector<uint8_t> bytes;
};
// The chunks of an Intel HEX file (libsimavr's reader). Empty and a one-line reason in *error
// when the file cannot be read or holds no data.
std::vector<HexChunk> read_hex(const std::string& path, std::string* error);

class Board {
 public:
  ~Board();
  Board(const Board&) = delete;
  Board& operator=(const Board&) = delete;

  // Loads an ATmega2560 ELF. Null and a one-line reason in *error on failure.
  static std::unique_ptr<Board> load(const std::string& elf_path, std::string* error);
  // An ATmega2560 whose flash is erased (all 0xFF), as a new chip: for board mode, where a
  // bootloader and then the programmer fill it (board_mode.h).
  static std::unique_ptr<Board> erased(std::string* error);
  // Writes an Intel HEX image (a bootloader) into flash at its own addresses, which must lie in
  // [boot_byte_address, end of flash), and makes boot_byte_address the reset vector, as the
  // BOOTRST fuse does. Returns false and a one-line reason in *error on failure.
  bool load_boot_hex(const std::string& hex_path, uint32_t boot_byte_address, std::string* error);

  enum class Stop { kCycleLimit, kDone, kCrashed, kRequested };
  // Runs until the firmware stops (cli + sleep ends a simavr run), crashes, request_stop() is
  // called from a callback, or `max_cycles` more cycles have passed.
  Stop run(uint64_t max_cycles);
  void request_stop() { stop_requested_ = true; }

  uint64_t cycle() const;
  uint32_t f_cpu_hz() const { return F_CPU; }  // the image's clock (cmake/QuadBoard.cmake)

  // Everything the firmware sent on USART n since the last call.
  std::string take_uart_output(int port);
  // Called on every GPIOR0 write with the value and the cycle count of the write.
  void on_marker(std::function<void(uint8_t value, uint64_t cycle)> callback) { marker_ = std::move(callback); }

  avr_t* avr() { return avr_; }

  // ---- for the flight image (tools/sitl) ----
  // simavr 1.6 declares no pin-change interrupt on PORTK: gives it PCINT2 (vector 11, enable
  // PCICR bit 2, flag PCIFR bit 2 cleared by writing one, mask PCMSK2 at 0x6D). Once per Board.
  void install_pcint2();
  // Drives an input pin from outside (a receiver wire); raises pin-change interrupts as wired.
  void set_input_pin(char port, uint8_t bit, bool high);
  // simavr 1.6 times every UART byte wrongly (measured: 73,392 cycles for UBRR2 = 416 with U2X,
  // 4800 baud, where a 10-bit frame takes 33,360): sets each USART's byte time from its UBRRn,
  // U2Xn and frame format. Cheap; call it whenever the firmware may have changed a baud rate.
  void correct_uart_timing();
  // Writes an I/O register as the CPU would (through simavr's or a unit's write hook).
  void write_io(uint16_t data_address, uint8_t value);
  // Reads an I/O register as the CPU would (through a read hook, if any).
  uint8_t read_io(uint16_t data_address);

 private:
  Board() = default;
  static std::unique_ptr<Board> wrap(avr_t* avr);
  static void uart_byte(::avr_irq_t* irq, uint32_t value, void* param);
  static void gpior0_write(avr_t* avr, uint16_t addr, uint8_t value, void* param);

  avr_t* avr_ = nullptr;
  std::string uart_[4];
  std::function<void(uint8_t, uint64_t)> marker_;
  bool stop_requested_ = false;
  bool pcint2_installed_ = false;
};

}  // namespace avrsim
