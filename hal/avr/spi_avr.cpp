// SPDX-License-Identifier: BSD-3-Clause
#include <avr/io.h>

#include "hal/spi.h"
#include "spi_divider.h"

namespace hal {
namespace spi {
namespace {
uint32_t g_clock_hz = 0;
}

void init(uint32_t clock_hz) {
  // MOSI PB2, SCK PB1 and SS PB0 outputs (SS as input would let a low level demote the master).
  DDRB |= (1 << PB0) | (1 << PB1) | (1 << PB2);
  DDRB &= (uint8_t) ~(1 << PB3);
  PORTB |= (1 << PB0);
  // Dividers 2,4,...,128 in SPR1:SPR0:SPI2X order of the datasheet's table 21-5.
  static const uint8_t kSpr[7] = {0, 0, 1, 1, 2, 2, 3};
  static const uint8_t kDouble[7] = {1, 0, 1, 0, 1, 0, 0};
  uint8_t i = detail::spi_divider_index(F_CPU, clock_hz, &g_clock_hz);
  SPCR = (uint8_t)((1 << SPE) | (1 << MSTR) | kSpr[i]);
  SPSR = kDouble[i] ? (1 << SPI2X) : 0;
}

uint32_t clock_hz() { return g_clock_hz; }

namespace {
// SPIF always rises after 8 SCK periods in master mode; the bound only guards a unit that was
// never initialised (at most 128 x 16 cycles at the slowest divider).
__attribute__((always_inline)) inline void wait_done() {
  for (uint16_t guard = 0; !(SPSR & (1 << SPIF)) && guard < 4096; ++guard) {
  }
}
}  // namespace

uint8_t transfer(uint8_t out) {
  SPDR = out;
  wait_done();
  return SPDR;
}

// The block loops start the next byte the moment the last one is in and do their bookkeeping
// while the unit shifts: ~20 cycles a byte at F_CPU/2 (16 is the wire) instead of the ~47 of a
// general loop (a 512-byte block: 0.65 ms, docs/logging.md).
void transfer(const uint8_t* out, uint8_t* in, uint16_t length) {
  if (!length) return;
  if (!out && in) {  // receive: 0xFF out
    uint8_t* const last = in + length - 1;
    SPDR = 0xFF;
    while (in != last) {
      wait_done();
      const uint8_t b = SPDR;
      SPDR = 0xFF;
      *in++ = b;
    }
    wait_done();
    *in = SPDR;
    return;
  }
  if (out && !in) {  // send: what comes back is dropped
    const uint8_t* const end = out + length;
    SPDR = *out++;
    while (out != end) {
      const uint8_t next = *out++;
      wait_done();
      SPDR = next;
    }
    wait_done();
    (void)SPDR;
    return;
  }
  for (uint16_t i = 0; i < length; ++i) {
    const uint8_t b = transfer(out ? out[i] : 0xFF);
    if (in) in[i] = b;
  }
}

}  // namespace spi
}  // namespace hal
