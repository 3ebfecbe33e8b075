// SPDX-License-Identifier: BSD-3-Clause
// system.h - reset cause, watchdog and interrupt control.
//
// The AVR watchdog stays enabled after a watchdog reset (WDRF overrides WDE), and the stock Mega
// bootloader then reboots forever. hal/avr therefore copies MCUSR, clears it and disables the
// watchdog in .init3, before any constructor runs; reset_cause() returns that copy.
//
// Through the Mega 2560's stk500v2 bootloader MCUSR always reads 0 (it clears it; notes,
// simavr-1.6.md). So the watchdog runs in interrupt-and-reset mode: the first timeout runs the
// watchdog interrupt, which leaves a marker in RAM the start-up code does not clear (.noinit),
// and the second resets. .init3 turns the marker into kResetWatchdog in reset_cause(). A hang
// with interrupts off resets without the marker (reset_cause() then says nothing).
#pragma once

#include <stdint.h>

namespace hal {
namespace system {

// Bits as in MCUSR.
enum ResetCause : uint8_t {
  kResetPowerOn = 1u << 0,
  kResetExternal = 1u << 1,
  kResetBrownOut = 1u << 2,
  kResetWatchdog = 1u << 3,
  kResetJtag = 1u << 4,
};

uint8_t reset_cause();
// A short name of the most significant cause ("watchdog", "brown-out", ...; "none" if 0), as a
// string in program memory (see hal/progmem.h).
const char* reset_cause_name(uint8_t cause);

enum class WatchdogTimeout : uint8_t { k15ms, k30ms, k60ms, k120ms, k250ms, k500ms, k1s, k2s };
// Interrupt and reset mode: the interrupt after `timeout`, the reset after twice that.
void watchdog_enable(WatchdogTimeout timeout);
// Restarts the timeout (and re-arms the interrupt stage, which the hardware clears when it runs).
void watchdog_kick();
void watchdog_disable();

void interrupts_enable();

// RAM that survives a watchdog, brown-out or external reset (.noinit: the start-up code does not
// clear it) and holds garbage after a power-on. For the firmware's reset record.
constexpr uint8_t kRetainedBytes = 32;
uint8_t* retained_ram();
// Stack high-water: the start-up code paints the free RAM between the static data and the
// stack with a pattern (.init3); this counts the painted bytes never overwritten since, i.e.
// the RAM the stack has never reached. Walks the untouched bytes: about 6 cycles each. The host
// has no such RAM: 0.
uint16_t stack_unused_bytes();

}  // namespace system
}  // namespace hal
