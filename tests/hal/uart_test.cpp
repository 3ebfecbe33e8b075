// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include "fake_hal.h"
#include "hal/progmem.h"
#include "hal/uart.h"
#include "uart_baud.h"

namespace {
using hal::uart::Port;

class UartTest : public ::testing::Test {
 protected:
  void SetUp() override {
    hal::fake::reset();
    ASSERT_TRUE(hal::uart::open(Port::kUsart2, 4800, &rx_, &tx_));
  }
  uint8_t rx_storage_[16];
  uint8_t tx_storage_[8];
  hal::ByteRing rx_{rx_storage_, 16};
  hal::ByteRing tx_{tx_storage_, 8};
};

TEST(UartBaud, DividersForTheBaudRatesInUse) {
  uint16_t ubrr = 0;
  ASSERT_TRUE(hal::detail::ubrr_u2x(16000000UL, 115200, ubrr));
  EXPECT_EQ(ubrr, 16);  // 117647 baud, +2.1%: what the Arduino bootloader uses
  ASSERT_TRUE(hal::detail::ubrr_u2x(16000000UL, 4800, ubrr));
  EXPECT_EQ(ubrr, 416);  // the EM-406a GPS
  ASSERT_TRUE(hal::detail::ubrr_u2x(16000000UL, 57600, ubrr));
  EXPECT_EQ(ubrr, 34);
}

TEST(UartBaud, RejectsRatesTheDividerCannotMake) {
  uint16_t ubrr = 0;
  EXPECT_FALSE(hal::detail::ubrr_u2x(16000000UL, 0, ubrr));
  EXPECT_FALSE(hal::detail::ubrr_u2x(16000000UL, 300, ubrr));      // divider > 12 bits
  EXPECT_FALSE(hal::detail::ubrr_u2x(16000000UL, 1500000, ubrr));  // 1.33 or 2 Mbaud only
  EXPECT_FALSE(hal::detail::ubrr_u2x(16000000UL, 5000000, ubrr));
}

TEST_F(UartTest, OpenRejectsBadArguments) {
  EXPECT_FALSE(hal::uart::open(Port::kUsart1, 0, &rx_, &tx_));
  EXPECT_FALSE(hal::uart::open(Port::kUsart1, 9600, nullptr, &tx_));
  EXPECT_FALSE(hal::uart::open((Port)7, 9600, &rx_, &tx_));
}

TEST_F(UartTest, ReceivedBytesComeOutInOrder) {
  hal::fake::uart_receive(2, "$GP");
  EXPECT_EQ(hal::uart::available(Port::kUsart2), 3);
  EXPECT_EQ(hal::uart::read(Port::kUsart2), '$');
  EXPECT_EQ(hal::uart::read(Port::kUsart2), 'G');
  EXPECT_EQ(hal::uart::read(Port::kUsart2), 'P');
  EXPECT_EQ(hal::uart::read(Port::kUsart2), -1);
}

TEST_F(UartTest, RxOverflowIsCountedAndNeverOverwrites) {
  hal::fake::uart_receive(2, "0123456789abcdefXYZ");  // 19 bytes into a 16-byte ring
  EXPECT_EQ(hal::uart::stats(Port::kUsart2).rx_dropped, 3);
  std::string got;
  for (int c; (c = hal::uart::read(Port::kUsart2)) >= 0;) got.push_back((char)c);
  EXPECT_EQ(got, "0123456789abcdef");
}

TEST_F(UartTest, WriteGoesOutOnTheWire) {
  EXPECT_EQ(hal::uart::write(Port::kUsart2, "hello"), 5);
  EXPECT_EQ(hal::fake::uart_take_output(2), "hello");
  EXPECT_EQ(hal::uart::write_P(Port::kUsart2, PSTR("flash")), 5);
  EXPECT_EQ(hal::fake::uart_take_output(2), "flash");
}

TEST_F(UartTest, FullTxRingRefusesAndCountsInsteadOfBlocking) {
  hal::fake::uart_pause_tx(2, true);
  EXPECT_EQ(hal::uart::write(Port::kUsart2, "0123456789"), 8);
  EXPECT_EQ(hal::uart::stats(Port::kUsart2).tx_dropped, 2);  // every byte not accepted
  EXPECT_FALSE(hal::uart::flush(Port::kUsart2, 1000));
  hal::fake::uart_pause_tx(2, false);
  EXPECT_EQ(hal::fake::uart_take_output(2), "01234567");
  EXPECT_TRUE(hal::uart::flush(Port::kUsart2, 1000));
}

TEST_F(UartTest, TxSpaceTellsWhatAWholeFrameNeeds) {
  hal::fake::uart_pause_tx(2, true);
  EXPECT_EQ(hal::uart::tx_space(Port::kUsart2), 8);
  EXPECT_EQ(hal::uart::write(Port::kUsart2, "abc"), 3);
  EXPECT_EQ(hal::uart::tx_space(Port::kUsart2), 5);
  hal::fake::uart_pause_tx(2, false);
  EXPECT_EQ(hal::fake::uart_take_output(2), "abc");
  EXPECT_EQ(hal::uart::tx_space(Port::kUsart2), 8);
  EXPECT_EQ(hal::uart::tx_space(Port::kUsart3), 0);  // never opened
}

TEST_F(UartTest, ClosedPortReadsNothingAndWritesNothing) {
  hal::uart::close(Port::kUsart2);
  hal::fake::uart_receive(2, "x");
  EXPECT_EQ(hal::uart::read(Port::kUsart2), -1);
  EXPECT_EQ(hal::uart::write(Port::kUsart2, "x"), 0);
  EXPECT_EQ(hal::uart::read(Port::kUsart3), -1);  // never opened
}

TEST_F(UartTest, HardwareErrorsAreReported) {
  hal::fake::uart_inject_errors(2, 2, 1);
  hal::uart::Stats s = hal::uart::stats(Port::kUsart2);
  EXPECT_EQ(s.rx_overrun, 2);
  EXPECT_EQ(s.rx_framing, 1);
}

}  // namespace
