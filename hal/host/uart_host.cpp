// SPDX-License-Identifier: BSD-3-Clause
#include <string>

#include "fake_hal.h"
#include "hal/clock.h"
#include "hal/progmem.h"
#include "hal/uart.h"
#include "host_internal.h"
#include "uart_baud.h"

namespace hal {
namespace {

struct FakePort {
  ByteRing* rx = nullptr;
  ByteRing* tx = nullptr;
  bool paused = false;
  uint16_t overrun = 0;
  uint16_t framing = 0;
  std::string wire;  // bytes that left the TX pin
};
FakePort g_ports[uart::kPortCount];

FakePort* port_of(uint8_t n) { return n < uart::kPortCount ? &g_ports[n] : nullptr; }

void drain(FakePort& p) {
  uint8_t b;
  while (!p.paused && p.tx && p.tx->pop(b)) p.wire.push_back((char)b);
}

}  // namespace

namespace fake {
void uart_receive(uint8_t port, const std::string& bytes) {
  FakePort* p = port_of(port);
  if (!p || !p->rx) return;
  for (char c : bytes) p->rx->push((uint8_t)c);
}
std::string uart_take_output(uint8_t port) {
  FakePort* p = port_of(port);
  if (!p) return {};
  std::string out;
  out.swap(p->wire);
  return out;
}
void uart_pause_tx(uint8_t port, bool paused) {
  if (FakePort* p = port_of(port)) {
    p->paused = paused;
    drain(*p);
  }
}
void uart_inject_errors(uint8_t port, uint16_t overruns, uint16_t framing) {
  if (FakePort* p = port_of(port)) {
    p->overrun = (uint16_t)(p->overrun + overruns);
    p->framing = (uint16_t)(p->framing + framing);
  }
}
namespace detail {
void reset_uart() {
  for (FakePort& p : g_ports) p = FakePort();
}
}  // namespace detail
}  // namespace fake

namespace uart {

bool open(Port port, uint32_t baud, ByteRing* rx, ByteRing* tx) {
  uint16_t ubrr;
  FakePort* p = port_of((uint8_t)port);
  if (!p || !rx || !tx || !detail::ubrr_u2x(board::kCpuHz, baud, ubrr)) return false;
  *p = FakePort();
  p->rx = rx;
  p->tx = tx;
  return true;
}

void close(Port port) {
  if (FakePort* p = port_of((uint8_t)port)) {
    p->rx = nullptr;
    p->tx = nullptr;
  }
}

uint16_t write(Port port, const uint8_t* data, uint16_t length) {
  FakePort* p = port_of((uint8_t)port);
  if (!p || !p->tx) return 0;
  uint16_t i = 0;
  while (i < length) {
    if (!p->tx->push(data[i])) {
      if (i + 1 < length) p->tx->add_dropped((uint16_t)(length - i - 1));  // push counted one
      break;
    }
    ++i;
    drain(*p);  // the host "wire" is infinitely fast unless paused
  }
  return i;
}

int16_t read(Port port) {
  FakePort* p = port_of((uint8_t)port);
  uint8_t b;
  if (!p || !p->rx || !p->rx->pop(b)) return -1;
  return b;
}

uint8_t tx_space(Port port) {
  FakePort* p = port_of((uint8_t)port);
  return (p && p->tx) ? p->tx->free_space() : 0;
}

uint8_t available(Port port) {
  FakePort* p = port_of((uint8_t)port);
  return (p && p->rx) ? p->rx->size() : 0;
}

bool flush(Port port, uint32_t timeout_us) {
  FakePort* p = port_of((uint8_t)port);
  if (!p || !p->tx) return false;
  drain(*p);
  if (p->tx->empty()) return true;
  clock::delay_us(timeout_us);  // a paused wire never drains: the timeout elapses
  return false;
}

Stats stats(Port port) {
  Stats s = {};
  FakePort* p = port_of((uint8_t)port);
  if (!p) return s;
  s.rx_dropped = p->rx ? p->rx->dropped() : 0;
  s.tx_dropped = p->tx ? p->tx->dropped() : 0;
  s.rx_overrun = p->overrun;
  s.rx_framing = p->framing;
  return s;
}

}  // namespace uart
}  // namespace hal
