#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

#include "hal/pulse_capture.h"
#include "hal_avr_internal.h"
#include "pulse_decoder.h"

namespace {
hal::detail::PulseDecoder g_decoder;
}

// Timestamp first (the edge is as old as the ISR latency already), then store.
ISR(PCINT2_vect) {
  uint32_t now = hal::detail::now_ticks_irqs_off();
  g_decoder.on_edge((uint8_t)(PINK & hal::pulse_capture::kChannelMask), now);
}

namespace hal {
namespace pulse_capture {

void init() {
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    DDRK &= (uint8_t)~hal::pulse_capture::kChannelMask;
    PORTK |= hal::pulse_capture::kChannelMask;
    g_decoder.reset((uint8_t)(PINK & hal::pulse_capture::kChannelMask));
    PCMSK2 = hal::pulse_capture::kChannelMask;
    PCIFR = (1 << PCIF2);
    PCICR |= (1 << PCIE2);
  }
}

void read(Snapshot& out) {
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { out = g_decoder.snapshot(); }
}

}  // namespace pulse_capture
}  // namespace hal
