// SPDX-License-Identifier: BSD-3-Clause
#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

#include "edge_ring.h"
#include "hal/pulse_capture.h"
#include "hal_avr_internal.h"

namespace {
hal::detail::EdgeRing g_edges;
hal::detail::PulseDecoder g_decoder;  // the reader's: pulse_capture::read() feeds it

struct IrqLock {
  using Guard = hal::detail::IrqGuard;
  static uint32_t overflows() { return hal::detail::g_timer5_overflows; }
  static uint8_t levels() { return (uint8_t)(PINK & hal::pulse_capture::kChannelMask); }
};
}  // namespace

// Timestamp first (TCNT5, then TOV5, as clock_compose.h wants), then store; decoding is the
// reader's (edge_ring.h).
ISR(PCINT2_vect) {
  const uint16_t tcnt = TCNT5;
  const uint8_t levels = (uint8_t)((PINK & hal::pulse_capture::kChannelMask) |
                                   ((TIFR5 & (1 << TOV5)) ? hal::detail::EdgeRing::kTovPending : 0));
  g_edges.push(tcnt, (uint16_t)hal::detail::g_timer5_overflows, levels);
}

namespace hal {
namespace pulse_capture {

void init() {
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    DDRK &= (uint8_t)~hal::pulse_capture::kChannelMask;
    PORTK |= hal::pulse_capture::kChannelMask;
    g_edges.reset();
    g_decoder.reset((uint8_t)(PINK & hal::pulse_capture::kChannelMask));
    PCMSK2 = hal::pulse_capture::kChannelMask;
    PCIFR = (1 << PCIF2);
    PCICR |= (1 << PCIE2);
  }
}

void read(Snapshot& out) {
  hal::detail::drain<IrqLock>(g_edges, g_decoder);
  out = g_decoder.snapshot();
}

}  // namespace pulse_capture
}  // namespace hal
