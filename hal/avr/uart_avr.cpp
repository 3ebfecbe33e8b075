// SPDX-License-Identifier: BSD-3-Clause
// USART0..3, interrupt driven. Register blocks are identical and evenly laid out, so one inline
// body serves all four ports and each ISR compiles to straight-line code for its own port.
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/pgmspace.h>
#include <util/atomic.h>

#include "hal/clock.h"
#include "hal/uart.h"
#include "uart_baud.h"

namespace hal {
namespace uart {
namespace {

// UCSRnA addresses; UCSRnB +1, UCSRnC +2, UBRRnL +4, UBRRnH +5, UDRn +6.
constexpr uint16_t kBase[kPortCount] = {0xC0, 0xC8, 0xD0, 0x130};

struct PortState {
  ByteRing* rx;
  ByteRing* tx;
  volatile uint16_t rx_overrun;
  volatile uint16_t rx_framing;
};
PortState g_port[kPortCount];

inline volatile uint8_t& r(uint8_t n, uint8_t offset) { return *(volatile uint8_t*)(kBase[n] + offset); }
enum : uint8_t { kA = 0, kB = 1, kC = 2, kBrrL = 4, kBrrH = 5, kUdr = 6 };

__attribute__((always_inline)) inline void rx_isr(uint8_t n) {
  uint8_t status = r(n, kA);
  uint8_t byte = r(n, kUdr);  // reading UDR clears the RX flag whatever happens next
  PortState& p = g_port[n];
  if (status & ((1 << FE0) | (1 << UPE0))) {
    p.rx_framing = (uint16_t)(p.rx_framing + 1);
    return;
  }
  if (status & (1 << DOR0)) p.rx_overrun = (uint16_t)(p.rx_overrun + 1);
  if (p.rx) p.rx->push(byte);
}

__attribute__((always_inline)) inline void udre_isr(uint8_t n) {
  uint8_t byte;
  PortState& p = g_port[n];
  if (p.tx && p.tx->pop(byte)) {
    r(n, kA) = (uint8_t)((r(n, kA) & (1 << U2X0)) | (1 << TXC0));  // clear TXC for flush()
    r(n, kUdr) = byte;
  } else {
    r(n, kB) &= (uint8_t) ~(1 << UDRIE0);
  }
}

inline bool valid(Port port) { return (uint8_t)port < kPortCount; }

}  // namespace
}  // namespace uart
}  // namespace hal

ISR(USART0_RX_vect) { hal::uart::rx_isr(0); }
ISR(USART1_RX_vect) { hal::uart::rx_isr(1); }
ISR(USART2_RX_vect) { hal::uart::rx_isr(2); }
ISR(USART3_RX_vect) { hal::uart::rx_isr(3); }
ISR(USART0_UDRE_vect) { hal::uart::udre_isr(0); }
ISR(USART1_UDRE_vect) { hal::uart::udre_isr(1); }
ISR(USART2_UDRE_vect) { hal::uart::udre_isr(2); }
ISR(USART3_UDRE_vect) { hal::uart::udre_isr(3); }

namespace hal {
namespace uart {

bool open(Port port, uint32_t baud, ByteRing* rx, ByteRing* tx) {
  uint16_t ubrr;
  if (!valid(port) || !rx || !tx || !detail::ubrr_u2x(F_CPU, baud, ubrr)) return false;
  uint8_t n = (uint8_t)port;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    r(n, kB) = 0;
    g_port[n].rx = rx;
    g_port[n].tx = tx;
    g_port[n].rx_overrun = 0;
    g_port[n].rx_framing = 0;
    r(n, kBrrH) = (uint8_t)(ubrr >> 8);
    r(n, kBrrL) = (uint8_t)ubrr;
    r(n, kA) = (1 << U2X0) | (1 << TXC0);
    r(n, kC) = (1 << UCSZ01) | (1 << UCSZ00);  // 8N1
    r(n, kB) = (1 << RXEN0) | (1 << TXEN0) | (1 << RXCIE0);
  }
  return true;
}

void close(Port port) {
  if (!valid(port)) return;
  uint8_t n = (uint8_t)port;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    r(n, kB) = 0;
    g_port[n].rx = nullptr;
    g_port[n].tx = nullptr;
  }
}

uint16_t write(Port port, const uint8_t* data, uint16_t length) {
  if (!valid(port) || !g_port[(uint8_t)port].tx) return 0;
  uint8_t n = (uint8_t)port;
  ByteRing* tx = g_port[n].tx;
  uint16_t i = 0;
  while (i < length && tx->push(data[i])) ++i;
  if (i + 1 < length) tx->add_dropped((uint16_t)(length - i - 1));  // push counted the first
  if (i) {
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { r(n, kB) |= (1 << UDRIE0); }
  }
  return i;
}

int16_t read(Port port) {
  uint8_t byte;
  if (!valid(port) || !g_port[(uint8_t)port].rx || !g_port[(uint8_t)port].rx->pop(byte)) return -1;
  return byte;
}

uint8_t tx_space(Port port) {
  // One byte read: the ISR only ever frees space, so a stale value errs on the safe side.
  return (valid(port) && g_port[(uint8_t)port].tx) ? g_port[(uint8_t)port].tx->free_space() : 0;
}

uint8_t available(Port port) {
  return (valid(port) && g_port[(uint8_t)port].rx) ? g_port[(uint8_t)port].rx->size() : 0;
}

bool flush(Port port, uint32_t timeout_us) {
  if (!valid(port) || !g_port[(uint8_t)port].tx) return false;
  uint8_t n = (uint8_t)port;
  uint32_t start = clock::now_ticks();
  for (;;) {
    bool idle = g_port[n].tx->empty() && !(r(n, kB) & (1 << UDRIE0)) && (r(n, kA) & (1 << TXC0));
    if (idle) return true;
    if (clock::now_ticks() - start >= timeout_us * clock::kTicksPerUs) return false;
  }
}

Stats stats(Port port) {
  Stats s = {};
  if (!valid(port)) return s;
  const PortState& p = g_port[(uint8_t)port];
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    s.rx_dropped = p.rx ? p.rx->dropped() : 0;
    s.tx_dropped = p.tx ? p.tx->dropped() : 0;
    s.rx_overrun = p.rx_overrun;
    s.rx_framing = p.rx_framing;
  }
  return s;
}

}  // namespace uart
}  // namespace hal
