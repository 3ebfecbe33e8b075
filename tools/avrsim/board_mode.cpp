// SPDX-License-Identifier: BSD-3-Clause
#include "board_mode.h"

#include <avr_uart.h>
#include <fcntl.h>
#include <poll.h>
#include <sim_avr.h>
#include <sim_io.h>
#include <sim_irq.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace avrsim {
namespace {
// ATmega2560 data addresses (datasheet, register summary).
constexpr uint16_t kMcusr = 0x54;
constexpr uint16_t kUcsr0a = 0xC0, kUcsr0b = 0xC1, kUbrr0l = 0xC4, kUbrr0h = 0xC5;
constexpr uint8_t kU2x0 = 1 << 1, kRxen0 = 1 << 4;
constexpr uint8_t kPorf = 1 << 0, kExtrf = 1 << 1;
constexpr double kCpuHz = 16e6;
// The port is served every this many cycles (250 us): a byte at 115200 baud takes 87 us and
// USART0's receive FIFO holds 64, so it never runs dry while bytes are waiting.
constexpr uint64_t kSliceCycles = 4000;
constexpr size_t kMaxMcusrWrites = 256;  // the latest ones; a reboot loop must not grow memory
// Bytes from the port are read only while fewer than this wait for USART0, so a fast sender
// is held back by the pty (as by the USB link) instead of growing a queue here.
constexpr size_t kToBoardQueue = 256;
// What USART0 sent while the other end does not read is dropped beyond this, as the USB-serial
// chip of the board drops it.
constexpr size_t kFromBoardQueue = 4096;

double wall_s() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

uint32_t baud_of(speed_t s) {
  switch (s) {
    case B1200: return 1200;
    case B2400: return 2400;
    case B4800: return 4800;
    case B9600: return 9600;
    case B19200: return 19200;
    case B38400: return 38400;
    case B57600: return 57600;
    case B115200: return 115200;
    case B230400: return 230400;
    case B460800: return 460800;
    case B500000: return 500000;
    case B921600: return 921600;
    case B1000000: return 1000000;
    default: return 0;
  }
}
}  // namespace

BoardMode::~BoardMode() {
  if (link_made_) unlink(options_.link_path.c_str());
  if (master_fd_ >= 0) close(master_fd_);
}

std::unique_ptr<BoardMode> BoardMode::start(const BoardModeOptions& options, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return std::unique_ptr<BoardMode>();
  };
  std::unique_ptr<BoardMode> m(new BoardMode());
  m->options_ = options;
  m->board_ = Board::erased(error);
  if (!m->board_) return nullptr;
  if (!m->board_->load_boot_hex(options.bootloader_hex, options.boot_byte_address, error)) return nullptr;
  avr_t* avr = m->board_->avr();

  m->usart0_in_ = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
  avr_irq_t* out = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT);
  avr_irq_t* xon = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON);
  avr_irq_t* xoff = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF);
  if (!m->usart0_in_ || !out || !xon || !xoff) return fail("libsimavr's atmega2560 has no USART0");
  avr_irq_register_notify(out, &BoardMode::usart0_out, m.get());
  avr_irq_register_notify(xon, &BoardMode::usart0_xon, m.get());
  avr_irq_register_notify(xoff, &BoardMode::usart0_xoff, m.get());
  avr_register_io_write(avr, kMcusr, &BoardMode::mcusr_write, m.get());

  // A raw pty. Its master reports POLLHUP (no one on the port) only once a slave has been
  // opened and closed, so do that here, and set the line raw so nothing is echoed back to us.
  m->master_fd_ = posix_openpt(O_RDWR | O_NOCTTY);
  if (m->master_fd_ < 0 || grantpt(m->master_fd_) != 0 || unlockpt(m->master_fd_) != 0)
    return fail(std::string("cannot create a pseudo-terminal: ") + std::strerror(errno));
  char name[128];
  if (ptsname_r(m->master_fd_, name, sizeof name) != 0) return fail("ptsname failed");
  m->pty_path_ = name;
  fcntl(m->master_fd_, F_SETFL, fcntl(m->master_fd_, F_GETFL) | O_NONBLOCK);
  int slave = open(name, O_RDWR | O_NOCTTY);
  if (slave < 0) return fail("cannot open " + m->pty_path_ + ": " + std::strerror(errno));
  termios tio;
  if (tcgetattr(slave, &tio) == 0) {
    cfmakeraw(&tio);
    cfsetspeed(&tio, B115200);
    tcsetattr(slave, TCSANOW, &tio);
  }
  close(slave);

  if (!options.link_path.empty()) {
    struct stat st;
    if (lstat(options.link_path.c_str(), &st) == 0) {
      if (!S_ISLNK(st.st_mode)) return fail(options.link_path + " exists and is not a symbolic link");
      unlink(options.link_path.c_str());
    }
    if (symlink(m->pty_path_.c_str(), options.link_path.c_str()) != 0)
      return fail("cannot link " + options.link_path + ": " + std::strerror(errno));
    m->link_made_ = true;
  }
  m->reset_into_bootloader(kPorf);
  return m;
}

void BoardMode::usart0_out(avr_irq_t*, uint32_t value, void* param) {
  BoardMode* m = static_cast<BoardMode*>(param);
  // With no one listening, or the listener not reading, the byte is lost.
  if (m->port_open_ && m->from_board_.size() < kFromBoardQueue) m->from_board_.push_back((char)value);
}

void BoardMode::usart0_xon(avr_irq_t*, uint32_t, void* param) { static_cast<BoardMode*>(param)->xoff_ = false; }
void BoardMode::usart0_xoff(avr_irq_t*, uint32_t, void* param) { static_cast<BoardMode*>(param)->xoff_ = true; }

void BoardMode::mcusr_write(avr_t* avr, uint16_t addr, uint8_t value, void* param) {
  BoardMode* m = static_cast<BoardMode*>(param);
  McusrWrite w;
  uint64_t c = avr->cycle;
  w.cycle = m->cycles_ + (c >= m->last_avr_cycle_ ? c - m->last_avr_cycle_ : c);
  w.pc = avr->pc;
  w.before = avr->data[addr];
  w.value = value;
  if (m->mcusr_writes_.size() >= kMaxMcusrWrites) m->mcusr_writes_.erase(m->mcusr_writes_.begin());
  m->mcusr_writes_.push_back(w);
  avr->data[addr] = value;  // a registered write hook must store the value itself
}

void BoardMode::count_cycles() {
  uint64_t c = board_->cycle();
  cycles_ += c >= last_avr_cycle_ ? c - last_avr_cycle_ : c;  // newer simavr restarts its count at a reset
  last_avr_cycle_ = c;
}

void BoardMode::anchor() {
  anchor_cycles_ = cycles_;
  anchor_wall_s_ = wall_s();
}

void BoardMode::reset_into_bootloader(uint8_t cause_flags) {
  count_cycles();
  avr_t* avr = board_->avr();
  avr_reset(avr);  // to reset_pc, the bootloader
  last_avr_cycle_ = board_->cycle();
  avr->data[kMcusr] |= cause_flags;
  xoff_ = false;
  anchor();
}

bool BoardMode::bauds_match() {
  const uint8_t* d = board_->avr()->data;
  uint32_t ubrr = d[kUbrr0l] | ((uint32_t)(d[kUbrr0h] & 0x0F) << 8);
  double usart = kCpuHz / (((d[kUcsr0a] & kU2x0) ? 8.0 : 16.0) * (ubrr + 1));
  stats_.usart0_baud = (uint32_t)std::lround(usart);
  termios tio;
  stats_.port_baud = tcgetattr(master_fd_, &tio) == 0 ? baud_of(cfgetospeed(&tio)) : 0;
  return stats_.port_baud != 0 && std::fabs(usart - stats_.port_baud) <= options_.baud_tolerance * stats_.port_baud;
}

void BoardMode::service_port() {
  pollfd p = {master_fd_,
              (short)((to_board_.size() < kToBoardQueue ? POLLIN : 0) | (from_board_.empty() ? 0 : POLLOUT)), 0};
  if (poll(&p, 1, 0) < 0) return;
  bool open_now = !(p.revents & POLLHUP);
  if (open_now != port_open_) {
    port_open_ = open_now;
    to_board_.clear();
    from_board_.clear();
    // Opening the port resets the board (the Arduino's DTR auto-reset), so the bootloader is
    // listening when the programmer starts talking.
    if (open_now) {
      ++stats_.port_opens;
      reset_into_bootloader(kExtrf);
      // Bytes already sent wait in the pty until the bootloader has set up USART0 (a slice is
      // ample): the programmer's first message may come before the open was seen here.
      return;
    }
    anchor();
  }
  if (!port_open_) return;
  bool traffic = (p.revents & POLLIN) || !from_board_.empty();
  bool match = traffic && bauds_match();
  if (p.revents & POLLIN) {
    char buf[512];
    ssize_t n = read(master_fd_, buf, sizeof buf);
    for (ssize_t i = 0; i < n; ++i) {
      if (match) {
        to_board_.push_back(buf[i]);
      } else {
        ++stats_.bytes_dropped_baud;
      }
    }
  }
  avr_t* avr = board_->avr();
  size_t fed = 0;
  while (fed < to_board_.size() && !xoff_) {
    if (!(avr->data[kUcsr0b] & kRxen0)) {  // receiver off: the bytes are lost, as on the chip
      fed = to_board_.size();
      break;
    }
    avr_raise_irq(usart0_in_, (uint8_t)to_board_[fed++]);
    ++stats_.bytes_to_board;
  }
  if (fed) {
    to_board_.erase(0, fed);
    anchor();
  }
  if (!from_board_.empty()) {
    if (!match) {
      stats_.bytes_dropped_baud += from_board_.size();
      from_board_.clear();
      return;
    }
    ssize_t n = write(master_fd_, from_board_.data(), from_board_.size());
    if (n > 0) {
      stats_.bytes_from_board += (uint64_t)n;
      from_board_.erase(0, (size_t)n);
    }
  }
}

void BoardMode::pace() {
  if (!port_open_ && options_.free_run_when_closed) return;
  double ahead = (double)(cycles_ - anchor_cycles_) / kCpuHz - (wall_s() - anchor_wall_s_) - options_.pacing_slack_s;
  if (ahead <= 0) return;
  double wait = std::min(ahead, 0.005);
  timespec ts = {0, (long)(wait * 1e9)};
  double before = wall_s();
  if (port_open_) {
    pollfd p = {master_fd_, POLLIN, 0};
    ppoll(&p, 1, &ts, nullptr);  // a byte from the port ends the wait
  } else {
    nanosleep(&ts, nullptr);
  }
  stats_.paced_wait_s += wall_s() - before;
}

BoardMode::Stop BoardMode::run(const std::function<bool()>& until, double wall_timeout_s) {
  const double deadline = wall_s() + wall_timeout_s;
  for (;;) {
    Board::Stop s = board_->run(kSliceCycles);
    count_cycles();
    if (s == Board::Stop::kCrashed || s == Board::Stop::kDone) return Stop::kCrashed;
    service_port();
    pace();
    if (until && until()) return Stop::kCondition;
    if (wall_s() > deadline) return Stop::kDeadline;
  }
}

bool BoardMode::wait_for_open(const std::function<bool()>& until, double wall_timeout_s) {
  const double deadline = wall_s() + wall_timeout_s;
  for (;;) {
    pollfd p = {master_fd_, POLLIN, 0};
    if (poll(&p, 1, 0) == 1 && !(p.revents & POLLHUP)) {
      service_port();  // sees the open: the auto-reset
      return true;
    }
    if ((until && until()) || wall_s() > deadline) return false;
    timespec ts = {0, 2000000};  // the master cannot be waited on while no one holds the port
    nanosleep(&ts, nullptr);
  }
}

const uint8_t* BoardMode::flash() const { return board_->avr()->flash; }
uint32_t BoardMode::flash_bytes() const { return board_->avr()->flashend + 1; }

std::string BoardMode::compare_flash(const std::string& hex_path, uint32_t* image_bytes) const {
  if (image_bytes) *image_bytes = 0;
  std::string why;
  std::vector<HexChunk> chunks = read_hex(hex_path, &why);
  uint32_t bytes = 0;
  for (const HexChunk& c : chunks) {
    if ((uint64_t)c.address + c.bytes.size() > flash_bytes()) return hex_path + " does not fit the flash";
    for (size_t k = 0; k < c.bytes.size() && why.empty(); ++k) {
      uint8_t have = flash()[c.address + k];
      if (have != c.bytes[k]) {
        // Three hex figures in a fixed text: 50 characters.
        char line[96];
        (void)std::snprintf(line, sizeof line, "flash byte 0x%05X is 0x%02X, the image has 0x%02X",
                            (unsigned)(c.address + k), have, c.bytes[k]);
        why = line;
      }
    }
    bytes += (uint32_t)c.bytes.size();
  }
  if (image_bytes) *image_bytes = bytes;
  return why;
}

}  // namespace avrsim
