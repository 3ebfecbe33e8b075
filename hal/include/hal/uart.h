// SPDX-License-Identifier: BSD-3-Clause
// uart.h - USART0..3 with interrupt-driven RX and TX rings.
//
// The caller owns the ring storage (hal/ring_buffer.h) and hands it over at open(), so an unused
// port costs no RAM and each user sizes its own buffers. Nothing here blocks except flush().
#pragma once

#include <stdint.h>

#include "hal/ring_buffer.h"

namespace hal {
namespace uart {

enum class Port : uint8_t { kUsart0 = 0, kUsart1 = 1, kUsart2 = 2, kUsart3 = 3 };
constexpr uint8_t kPortCount = 4;

struct Stats {
  uint16_t rx_dropped;  // bytes lost because the RX ring was full
  uint16_t tx_dropped;  // bytes refused by write() because the TX ring was full
  uint16_t rx_overrun;  // hardware data overrun (DOR): the ISR came too late
  uint16_t rx_framing;  // framing or parity errors (byte discarded)
};

// 8N1 at `baud` (U2X on; the UBRR error is below 2.2% from 4800 to 115200 baud at 16 MHz).
// Returns false if baud is 0 or out of range for the divider, or a ring is missing.
bool open(Port port, uint32_t baud, ByteRing* rx, ByteRing* tx);
void close(Port port);

// Queues up to `length` bytes for transmission; returns how many were accepted. Never waits.
uint16_t write(Port port, const uint8_t* data, uint16_t length);
uint16_t write(Port port, const char* text);    // NUL-terminated, in RAM
uint16_t write_P(Port port, const char* text);  // NUL-terminated, in program memory (PSTR)
// Free bytes in the TX ring now (more may free up as the ISR sends): a writer that must not
// tear a frame queues it only if it fits whole.
uint8_t tx_space(Port port);
// Next received byte, or -1 if none.
int16_t read(Port port);
uint8_t available(Port port);
// Waits until the TX ring and shift register are empty, at most timeout_us. True if drained.
bool flush(Port port, uint32_t timeout_us);
Stats stats(Port port);

}  // namespace uart
}  // namespace hal
