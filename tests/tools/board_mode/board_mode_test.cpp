// SPDX-License-Identifier: BSD-3-Clause
// BoardMode on its own: bad set-ups are refused with a reason, and the port behaves as the Mega's
// USB serial port does (auto-reset on open, the bootloader answers at its baud and only there).
#include "board_mode.h"

#include <avr_extint.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sim_avr.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

namespace {

constexpr double kCpuHz = 16e6;

// Per process: other builds of this tree may run the same tests at the same time.
std::string scratch(const char* name) {
  return ::testing::TempDir() + "board_mode_test_" + std::to_string(getpid()) + "_" + name;
}

// stk500v2 framing: start, sequence, size (big endian), token, body, XOR of all before.
std::string stk500v2_message(uint8_t seq, const std::string& body) {
  std::string m = {'\x1B', (char)seq, (char)(body.size() >> 8), (char)body.size(), '\x0E'};
  m += body;
  char sum = 0;
  for (char c : m) sum ^= c;
  return m + sum;
}

int open_port(const std::string& path, speed_t baud) {
  int fd = open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) return fd;
  termios tio;
  tcgetattr(fd, &tio);
  cfmakeraw(&tio);
  cfsetspeed(&tio, baud);
  tcsetattr(fd, TCSANOW, &tio);
  return fd;
}

// Opens the port at `baud`, lets the bootloader start, sends CMD_SIGN_ON and collects what
// comes back within `wait_s` simulated seconds.
std::string sign_on(avrsim::BoardMode& board, speed_t baud, double wait_s) {
  int fd = open_port(board.port(), baud);
  EXPECT_GE(fd, 0);
  uint64_t c0 = board.cycles();
  board.run([&] { return board.cycles() - c0 > (uint64_t)(0.1 * kCpuHz); }, 10);
  std::string msg = stk500v2_message(1, "\x01");
  EXPECT_EQ(write(fd, msg.data(), msg.size()), (ssize_t)msg.size());
  std::string reply;
  c0 = board.cycles();
  board.run(
      [&] {
        char buf[64];
        ssize_t n = read(fd, buf, sizeof buf);
        if (n > 0) reply.append(buf, (size_t)n);
        return reply.size() >= 17 || board.cycles() - c0 > (uint64_t)(wait_s * kCpuHz);
      },
      20);
  close(fd);
  board.run([&] { return !board.port_open(); }, 5);
  return reply;
}

// simavr 1.6's reset turns strict level triggering of INT0-7 back on (a tenfold slowdown with a
// low ESC pin): the workaround must outlive every reset, the bootloader's included.
TEST(Board, LevelInterruptsStayEdgeOnlyAcrossAReset) {
  std::string error;
  auto board = avrsim::Board::erased(&error);
  ASSERT_NE(board, nullptr) << error;
  for (int n = 0; n < 8; ++n) EXPECT_EQ(avr_extint_is_strict_lvl_trig(board->avr(), n), 0) << "INT" << n;
  avr_reset(board->avr());
  avr_reset(board->avr());
  for (int n = 0; n < 8; ++n) EXPECT_EQ(avr_extint_is_strict_lvl_trig(board->avr(), n), 0) << "INT" << n;
}

TEST(BoardMode, MissingBootloaderIsRefusedWithAReason) {
  avrsim::BoardModeOptions o;
  o.bootloader_hex = "/nonexistent/boot.hex";
  std::string error;
  EXPECT_EQ(avrsim::BoardMode::start(o, &error), nullptr);
  EXPECT_NE(error.find("cannot open /nonexistent/boot.hex"), std::string::npos) << error;
}

TEST(BoardMode, ATextFileIsNotABootloader) {
  avrsim::BoardModeOptions o;
  o.bootloader_hex = scratch("not.hex");
  std::ofstream(o.bootloader_hex) << "this is not\nan Intel HEX file\n";
  std::string error;
  EXPECT_EQ(avrsim::BoardMode::start(o, &error), nullptr);
  EXPECT_NE(error.find("is not an Intel HEX image"), std::string::npos) << error;
  unlink(o.bootloader_hex.c_str());
}

TEST(BoardMode, BootloaderOutsideTheBootSectionIsRefused) {
  avrsim::BoardModeOptions o;
  o.boot_byte_address = 0x3F000;  // a 2 K-word section: the Mega's bootloader starts below it
  std::string error;
  EXPECT_EQ(avrsim::BoardMode::start(o, &error), nullptr);
  EXPECT_NE(error.find("outside the boot section"), std::string::npos) << error;
}

TEST(BoardMode, LinkOverAFileIsRefusedAndTheFileKept) {
  avrsim::BoardModeOptions o;
  o.link_path = scratch("file");
  std::ofstream(o.link_path) << "not a port";
  std::string error;
  EXPECT_EQ(avrsim::BoardMode::start(o, &error), nullptr);
  EXPECT_NE(error.find("is not a symbolic link"), std::string::npos) << error;
  struct stat st;
  EXPECT_EQ(lstat(o.link_path.c_str(), &st), 0);
  EXPECT_TRUE(S_ISREG(st.st_mode));
  unlink(o.link_path.c_str());
}

TEST(BoardMode, LinkPointsAtThePtyAndGoesWithTheBoard) {
  avrsim::BoardModeOptions o;
  o.link_path = scratch("link");
  symlink("/stale/target", o.link_path.c_str());  // a stale link from an earlier run is replaced
  std::string error;
  {
    auto board = avrsim::BoardMode::start(o, &error);
    ASSERT_NE(board, nullptr) << error;
    char target[256] = {};
    ASSERT_GT(readlink(o.link_path.c_str(), target, sizeof target - 1), 0);
    EXPECT_EQ(board->pty_path(), target);
    EXPECT_EQ(board->port(), o.link_path);
    EXPECT_EQ(board->pty_path().rfind("/dev/pts/", 0), 0u);
  }
  struct stat st;
  EXPECT_NE(lstat(o.link_path.c_str(), &st), 0);
}

TEST(BoardMode, BootloaderSignsOnAtItsBaudAfterTheAutoReset) {
  std::string error;
  auto board = avrsim::BoardMode::start(avrsim::BoardModeOptions(), &error);
  ASSERT_NE(board, nullptr) << error;
  board->run([&] { return !board->mcusr_writes().empty(); }, 5);
  ASSERT_EQ(board->mcusr_writes().size(), 1u);        // the bootloader, at power-on
  EXPECT_EQ(board->mcusr_writes()[0].before & 1, 1);  // PORF
  std::string reply = sign_on(*board, B115200, 1.0);
  // CMD_SIGN_ON, STATUS_CMD_OK, then the programmer's name.
  EXPECT_NE(reply.find(std::string("\x01\x00\x08"
                                   "AVRISP_2",
                                   11)),
            std::string::npos)
      << reply.size() << " bytes";
  EXPECT_EQ(board->stats().port_opens, 1u);
  EXPECT_EQ(board->stats().bytes_dropped_baud, 0u);
  EXPECT_EQ(board->stats().port_baud, 115200u);
  // The open reset the chip into the bootloader: it found EXTRF in MCUSR and cleared it.
  const auto& w = board->mcusr_writes();
  ASSERT_GE(w.size(), 2u);
  EXPECT_GE(w.back().pc, board->boot_byte_address());
  EXPECT_EQ(w.back().before, 0x02);
  EXPECT_FALSE(board->port_open());

  // Open again: another reset, another answer.
  reply = sign_on(*board, B115200, 1.0);
  EXPECT_NE(reply.find("AVRISP_2"), std::string::npos);
  EXPECT_EQ(board->stats().port_opens, 2u);
}

TEST(BoardMode, NoAnswerAtAWrongBaud) {
  std::string error;
  auto board = avrsim::BoardMode::start(avrsim::BoardModeOptions(), &error);
  ASSERT_NE(board, nullptr) << error;
  std::string reply = sign_on(*board, B57600, 0.5);
  EXPECT_EQ(reply, "");
  EXPECT_EQ(board->stats().bytes_dropped_baud, stk500v2_message(1, "\x01").size());
  EXPECT_EQ(board->stats().bytes_to_board, 0u);
  EXPECT_EQ(board->stats().port_baud, 57600u);
  EXPECT_EQ(board->stats().usart0_baud, 117647u);  // UBRR0 16 with U2X0: 2.1 % fast, within tolerance
}

}  // namespace
