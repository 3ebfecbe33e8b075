// SPDX-License-Identifier: BSD-3-Clause
// An AVR image for the watchdog check (watchdog_marker_test.cmake): prints the reset cause and a
// retained-RAM byte, flips that byte, enables the watchdog, prints WDTCSR, then hangs so the watchdog fires (interrupt, then reset).
// .init1 clears MCUSR as the Mega's stk500v2 bootloader does, so only hal/avr's .noinit marker
// can tell the watchdog reset.
#include <avr/io.h>

#include "hal/system.h"

extern "C" void stand_in_bootloader(void) __attribute__((naked, used, section(".init1")));
extern "C" void stand_in_bootloader(void) { MCUSR = 0; }

namespace {
void put(char c) {
  while (!(UCSR0A & _BV(UDRE0))) {
  }
  UDR0 = c;
}
void text(const char* s) {
  while (*s) put(*s++);
}
void hex(uint8_t v) {
  const char* h = "0123456789abcdef";
  put(h[v >> 4]);
  put(h[v & 15]);
}
}  // namespace

int main() {
  UBRR0 = 8;
  UCSR0B = _BV(TXEN0);
  uint8_t* kept = hal::system::retained_ram();
  text("cause=");
  hex(hal::system::reset_cause());
  text(" kept=");
  hex(kept[0]);
  kept[0] = (uint8_t)(kept[0] == 0xAB ? 0xCD : 0xAB);
  hal::system::interrupts_enable();
  hal::system::watchdog_enable(hal::system::WatchdogTimeout::k120ms);
  // What the chip took from the timed sequence: WDIE, WDE and the 120 ms prescaler.
  text(" wdtcsr=");
  hex(WDTCSR);
  text("\n");
  for (;;) {
  }
}
