// SPDX-License-Identifier: BSD-3-Clause
#include "avrsim.h"

#include <avr_extint.h>
#include <avr_ioport.h>
#include <avr_uart.h>
#include <sim_avr.h>
#include <sim_elf.h>
#include <sim_hex.h>
#include <sim_io.h>
#include <sim_irq.h>

#include <cstring>
#include <fstream>
#include <string>

namespace avrsim {
namespace {
constexpr uint16_t kGpior0DataAddress = 0x3E;  // I/O 0x1E

// The default sleep callback throttles to wall-clock time; the cycle counter jumps ahead
// either way, so doing nothing runs as fast as possible with exact simulated time.
void fast_sleep(avr_t*, avr_cycle_count_t) {}

// simavr's extint reset turns strict level triggering back on (avr_extint.c), so a watchdog or
// external reset would bring back the slowdown worked around in wrap(): undo it after each reset.
void (*g_extint_reset)(avr_io_t*) = nullptr;
void extint_reset_edge_only(avr_io_t* port) {
  g_extint_reset(port);
  for (uint8_t i = 0; i < 8; ++i) avr_extint_set_strict_lvl_trig(port->avr, i, 0);
}

// elf_read_firmware mallocs the image sections and the symbol table; simavr never frees them.
void free_firmware(elf_firmware_t& fw) {
  free(fw.flash);
  free(fw.eeprom);
  free(fw.fuse);
  free(fw.lockbits);
  for (uint32_t i = 0; i < fw.symbolcount; ++i) free(fw.symbol[i]);
  free(fw.symbol);
  std::memset(&fw, 0, sizeof fw);
}
}  // namespace

Board::~Board() {
  if (avr_) {
    avr_terminate(avr_);
    free(avr_);  // allocated by avr_core_allocate with malloc
  }
}

std::unique_ptr<Board> Board::load(const std::string& elf_path, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return std::unique_ptr<Board>();
  };
  std::ifstream probe(elf_path, std::ios::binary);
  if (!probe.good()) return fail("cannot open " + elf_path);
  char magic[4] = {};
  probe.read(magic, 4);
  // elf_read_firmware accepts some non-ELF files and loads garbage: check the magic first.
  if (!probe || std::memcmp(magic,
                            "\x7f"
                            "ELF",
                            4) != 0)
    return fail(elf_path + " is not an ELF file");
  unsigned char ident[20] = {};
  probe.seekg(0);
  probe.read(reinterpret_cast<char*>(ident), sizeof ident);
  if (!probe || (ident[18] | (ident[19] << 8)) != 83) return fail(elf_path + " is not an AVR image");  // EM_AVR
  elf_firmware_t fw;
  std::memset(&fw, 0, sizeof fw);
  if (elf_read_firmware(elf_path.c_str(), &fw) != 0) {
    free_firmware(fw);
    return fail(elf_path + " is not a readable AVR ELF");
  }
  avr_t* avr = avr_make_mcu_by_name(QUAD_MCU_NAME);
  if (!avr) return fail("libsimavr has no " QUAD_MCU_NAME " core");
  avr_init(avr);
  fw.frequency = F_CPU;
  avr_load_firmware(avr, &fw);  // copies what it needs
  free_firmware(fw);
  return wrap(avr);
}

std::unique_ptr<Board> Board::erased(std::string* error) {
  avr_t* avr = avr_make_mcu_by_name("atmega2560");
  if (!avr) {
    if (error) *error = "libsimavr has no atmega2560 core";
    return nullptr;
  }
  avr_init(avr);
  avr->frequency = 16000000UL;
  std::memset(avr->flash, 0xFF, avr->flashend + 1);
  // simavr treats a jump past codeend as a crash; on a real chip erased flash executes (0xFFFF
  // is a skip instruction) up into the boot section.
  avr->codeend = avr->flashend;
  return wrap(avr);
}

bool Board::load_boot_hex(const std::string& hex_path, uint32_t boot_byte_address, std::string* error) {
  if (boot_byte_address > avr_->flashend) {
    if (error) *error = "boot address past the end of flash";
    return false;
  }
  std::vector<HexChunk> chunks = read_hex(hex_path, error);
  if (chunks.empty()) return false;
  for (const HexChunk& c : chunks) {
    if (c.address < boot_byte_address || (uint64_t)c.address + c.bytes.size() > (uint64_t)avr_->flashend + 1) {
      if (error) *error = hex_path + " has data outside the boot section";
      return false;
    }
  }
  for (const HexChunk& c : chunks) std::memcpy(avr_->flash + c.address, c.bytes.data(), c.bytes.size());
  avr_->reset_pc = boot_byte_address;
  avr_->pc = boot_byte_address;
  return true;
}

std::vector<HexChunk> read_hex(const std::string& path, std::string* error) {
  std::vector<HexChunk> out;
  if (!std::ifstream(path).good()) {
    if (error) *error = "cannot open " + path;
    return out;
  }
  ihex_chunk_p chunks = nullptr;
  int count = read_ihex_chunks(path.c_str(), &chunks);
  for (int i = 0; i < count; ++i) {
    HexChunk c;
    c.address = chunks[i].baseaddr;
    c.bytes.assign(chunks[i].data, chunks[i].data + chunks[i].size);
    if (!c.bytes.empty()) out.push_back(std::move(c));
  }
  if (chunks) {
    free_ihex_chunks(chunks);  // frees the chunks' data, not the array
    free(chunks);
  }
  if (out.empty() && error) *error = path + " is not an Intel HEX image";
  return out;
}

std::unique_ptr<Board> Board::wrap(avr_t* avr) {
  avr->sleep = fast_sleep;
  std::unique_ptr<Board> b(new Board());
  b->avr_ = avr;
  for (int n = 0; n < 4; ++n) {
    char name = (char)('0' + n);
    uint32_t flags = 0;
    avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS(name), &flags);
    flags &= ~(uint32_t)(AVR_UART_FLAG_STDIO | AVR_UART_FLAG_POLL_SLEEP);
    avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS(name), &flags);
    avr_irq_t* out = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ(name), UART_IRQ_OUTPUT);
    if (out) avr_irq_register_notify(out, &Board::uart_byte, &b->uart_[n]);
  }
  // simavr polls a low level on INT0-7 pins every cycle even when EIMSK masks it (ESC pin 3 is
  // PE5 = INT5, low between pulses): a tenfold slowdown. Edge-only semantics avoid it.
  for (uint8_t i = 0; i < 8; ++i) avr_extint_set_strict_lvl_trig(avr, i, 0);
  for (avr_io_t* port = avr->io_port; port; port = port->next) {
    if (port->kind && std::strcmp(port->kind, "extint") == 0 && port->reset != extint_reset_edge_only) {
      g_extint_reset = port->reset;
      port->reset = extint_reset_edge_only;
    }
  }
  avr_register_io_write(avr, kGpior0DataAddress, &Board::gpior0_write, b.get());
  return b;
}

void Board::uart_byte(avr_irq_t*, uint32_t value, void* param) {
  static_cast<std::string*>(param)->push_back((char)value);
}

void Board::gpior0_write(avr_t* avr, uint16_t addr, uint8_t value, void* param) {
  avr->data[addr] = value;  // a registered write hook must store the value itself
  Board* b = static_cast<Board*>(param);
  if (b->marker_) b->marker_(value, avr->cycle);
}

Board::Stop Board::run(uint64_t max_cycles) {
  stop_requested_ = false;
  const uint64_t limit = avr_->cycle + max_cycles;
  for (;;) {
    int state = avr_run(avr_);
    if (state == cpu_Done) return Stop::kDone;
    if (state == cpu_Crashed) return Stop::kCrashed;
    if (stop_requested_) return Stop::kRequested;
    if (avr_->cycle >= limit) return Stop::kCycleLimit;
  }
}

uint64_t Board::cycle() const { return avr_->cycle; }

std::string Board::take_uart_output(int port) {
  std::string out;
  if (port >= 0 && port < 4) out.swap(uart_[port]);
  return out;
}

namespace {
constexpr uint16_t kPcicr = 0x68, kPcifr = 0x3B, kPcmsk2 = 0x6D;

// PCIFR flags are cleared by writing one (the core's plain store would set them instead).
// A flag cleared while its interrupt is pending also withdraws the request.
void pcifr_write(avr_t* avr, uint16_t addr, uint8_t v, void* param) {
  avr->data[addr] = (uint8_t)(avr->data[addr] & ~v);
  avr_int_vector_t* pcint2 = static_cast<avr_int_vector_t*>(param);
  if ((v & (1 << 2)) && pcint2->pending) avr_clear_interrupt(avr, pcint2);
}
}  // namespace

void Board::install_pcint2() {
  if (pcint2_installed_) return;
  for (avr_io_t* io = avr_->io_port; io; io = io->next) {
    if (!io->kind || std::string(io->kind) != "port") continue;
    avr_ioport_t* p = reinterpret_cast<avr_ioport_t*>(io);  // avr_io_t is its first member
    if (p->name != 'K') continue;
    p->r_pcint = kPcmsk2;
    p->pcint.vector = 11;  // PCINT2_vect
    p->pcint.enable.reg = kPcicr;
    p->pcint.enable.bit = 2;
    p->pcint.enable.mask = 1;
    p->pcint.raised.reg = kPcifr;
    p->pcint.raised.bit = 2;
    p->pcint.raised.mask = 1;
    p->pcint.raise_sticky = 0;
    avr_register_vector(avr_, &p->pcint);
    auto& hook = avr_->io[AVR_DATA_TO_IO(kPcifr)].w;  // replaced, not chained: one rule per bit
    hook.c = pcifr_write;
    hook.param = &p->pcint;
    pcint2_installed_ = true;
    return;
  }
}

void Board::correct_uart_timing() {
  for (avr_io_t* io = avr_->io_port; io; io = io->next) {
    if (!io->kind || std::string(io->kind) != "uart") continue;
    avr_uart_t* u = reinterpret_cast<avr_uart_t*>(io);
    const uint8_t a = avr_->data[u->r_ucsra], b = avr_->data[u->r_ucsrb], c = avr_->data[u->r_ucsrc];
    const uint32_t ubrr = avr_->data[u->r_ucsra + 4] | ((avr_->data[u->r_ucsra + 5] & 0x0F) << 8);  // UBRRnL/H
    const uint32_t ucsz = ((c >> 1) & 3) | ((b & (1 << 2)) ? 4 : 0);
    const uint32_t data_bits = ucsz == 7 ? 9 : 5 + (ucsz & 3);
    const uint32_t frame = 1 + data_bits + (((c >> 4) & 3) ? 1 : 0) + ((c & (1 << 3)) ? 2 : 1);
    u->cycles_per_byte = (avr_cycle_count_t)frame * (ubrr + 1) * ((a & (1 << 1)) ? 8 : 16);
  }
}

void Board::set_input_pin(char port, uint8_t bit, bool high) {
  avr_irq_t* irq = avr_io_getirq(avr_, AVR_IOCTL_IOPORT_GETIRQ(port), bit);
  if (irq) avr_raise_irq(irq, high ? 1 : 0);
}

void Board::write_io(uint16_t a, uint8_t v) {
  auto& io = avr_->io[AVR_DATA_TO_IO(a)];
  if (io.w.c) {
    io.w.c(avr_, a, v, io.w.param);
  } else {
    avr_->data[a] = v;
  }
}

uint8_t Board::read_io(uint16_t a) {
  auto& io = avr_->io[AVR_DATA_TO_IO(a)];
  return io.r.c ? io.r.c(avr_, a, io.r.param) : avr_->data[a];
}

}  // namespace avrsim

// libsimavr 1.6 never frees what avr_init_irq and avr_irq_register_notify allocate (avr_terminate
// leaves the IRQ names, pools and hooks), so every program that makes a core reports them under
// LeakSanitizer (host-asan preset). Those are its leaks, not ours: suppressed by frame name.
extern "C" __attribute__((used)) const char* __lsan_default_suppressions() {
  return "leak:avr_init_irq\nleak:avr_irq_register_notify\n";
}
