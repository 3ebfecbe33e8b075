// SPDX-License-Identifier: BSD-3-Clause
// console.h - small text output helpers on the console UART (non-blocking; what does not fit
// the TX ring is dropped and counted by the HAL).
#pragma once

#include <stdint.h>

namespace console {
void text_P(const char* progmem_text);
void text(const char* ram_text);
void u32(uint32_t value);
void i32(int32_t value);
void fixed(int32_t value, uint8_t decimals);  // value / 10^decimals
void hex8(uint8_t value);
void newline();
// Start-up only (never in the loop): waits, at most 50 ms, until everything queued has left, so
// long start-up messages are not cut off by the 128-byte ring.
void drain();
}  // namespace console
