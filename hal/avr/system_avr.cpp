// SPDX-License-Identifier: BSD-3-Clause
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/pgmspace.h>
#include <avr/wdt.h>
#include <util/atomic.h>

#include "hal/system.h"

namespace {
// .noinit: the startup code must not zero it between .init3 and main().
uint8_t g_reset_cause __attribute__((section(".noinit")));
// Left by the watchdog interrupt just before the watchdog reset; 32 bits so that power-on
// garbage matches it once in 4 billion.
constexpr uint32_t kWatchdogMarker = 0x57444F47UL;  // "WDOG"
volatile uint32_t g_watchdog_marker __attribute__((section(".noinit")));
uint8_t g_retained[hal::system::kRetainedBytes] __attribute__((section(".noinit")));
}  // namespace

// Runs before .data/.bss are set up and before any constructor: keep the cause, clear MCUSR
// (or WDRF keeps the watchdog armed) and stop the watchdog, so a watchdog reset cannot turn into
// a reboot loop while the start-up code is still initialising.
extern "C" void quad_capture_reset_cause(void) __attribute__((naked, used, section(".init3")));
extern "C" void quad_capture_reset_cause(void) {
  uint8_t cause = MCUSR;
  if (g_watchdog_marker == kWatchdogMarker) cause |= hal::system::kResetWatchdog;
  g_watchdog_marker = 0;
  g_reset_cause = cause;
  MCUSR = 0;
  wdt_disable();
}

// The first stage of the watchdog: the loop has not kicked it for one timeout. Only the marker;
// the reset follows one timeout later.
ISR(WDT_vect) { g_watchdog_marker = kWatchdogMarker; }
// The stack paint: from the end of the static data (__heap_start; there is no heap) up to just
// below the stack pointer, which still sits at RAMEND here (.init2 set it, nothing is pushed yet).
constexpr uint8_t kStackPaint = 0xC5;
extern "C" uint8_t __heap_start;
extern "C" void quad_paint_stack(void) __attribute__((naked, used, section(".init3")));
extern "C" void quad_paint_stack(void) {
  uint8_t* p = &__heap_start;
  uint8_t* top = (uint8_t*)SP - 8;
  while (p < top) *p++ = kStackPaint;
}

namespace hal {
namespace system {

// The first call walks up from the bottom to the first overwritten byte; later calls only walk
// down from there over what the stack reached since (it only ever grows downwards), so a call
// in the loop costs a few cycles. Four painted bytes in a row end the walk down: a pushed byte
// that happens to equal the pattern does not stop it.
uint16_t stack_unused_bytes() {
  static const uint8_t* low = nullptr;  // lowest byte the stack has written
  const uint8_t* bottom = &__heap_start;
  if (!low) {
    low = bottom;
    while (low < (const uint8_t*)SP && *low == kStackPaint) ++low;
  }
  while (low - bottom >= 4 &&
         !(low[-1] == kStackPaint && low[-2] == kStackPaint && low[-3] == kStackPaint && low[-4] == kStackPaint)) {
    --low;
  }
  return (uint16_t)(low - bottom);
}

uint8_t reset_cause() { return g_reset_cause; }

void watchdog_enable(WatchdogTimeout timeout) {
  static const uint8_t kWdto[] PROGMEM = {WDTO_15MS,  WDTO_30MS,  WDTO_60MS, WDTO_120MS,
                                          WDTO_250MS, WDTO_500MS, WDTO_1S,   WDTO_2S};
  const uint8_t wdto = pgm_read_byte(&kWdto[(uint8_t)timeout & 7]);
  const uint8_t prescaler = (uint8_t)((wdto & 7) | ((wdto & 8) ? _BV(WDP3) : 0));
  const uint8_t value = (uint8_t)(_BV(WDIE) | _BV(WDE) | prescaler);
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    wdt_reset();
    // The timed sequence: WDCE and WDE, then the new value while WDCE lasts (the hardware clears
    // it four cycles after the first store). Two back-to-back stores of values already in
    // registers, as avr-libc's wdt_enable does: written in C, avr-g++ -Os put the computation of
    // `value` between the stores, the second store came too late, the WDP bits were dropped and
    // the watchdog ran at 16 ms instead of 120 ms (docs/simulator-board.md).
    __asm__ __volatile__(
        "sts %[wdtcsr], %[change]\n\t"
        "sts %[wdtcsr], %[value]\n\t"
        :
        : [wdtcsr] "n"(_SFR_MEM_ADDR(WDTCSR)), [change] "r"((uint8_t)(_BV(WDCE) | _BV(WDE))), [value] "r"(value)
        : "memory");
  }
}

void watchdog_kick() {
  wdt_reset();
  WDTCSR |= _BV(WDIE);  // WDIE may be set without the timed sequence
}

void watchdog_disable() {
  MCUSR &= (uint8_t) ~(1 << WDRF);
  wdt_disable();
}

void interrupts_enable() { sei(); }

uint8_t* retained_ram() { return g_retained; }

}  // namespace system
}  // namespace hal
