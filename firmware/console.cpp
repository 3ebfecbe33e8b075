// SPDX-License-Identifier: BSD-3-Clause
#include "console.h"

#include "config.h"
#include "hal/uart.h"
#include "textfmt.h"

namespace console {
void text_P(const char* progmem_text) { hal::uart::write_P(config::kConsolePort, progmem_text); }
void text(const char* ram_text) { hal::uart::write(config::kConsolePort, ram_text); }
void u32(uint32_t value) {
  char buf[textfmt::kMaxU32Chars];
  hal::uart::write(config::kConsolePort, (const uint8_t*)buf, textfmt::format_u32(buf, value));
}
void i32(int32_t value) {
  char buf[textfmt::kMaxI32Chars];
  hal::uart::write(config::kConsolePort, (const uint8_t*)buf, textfmt::format_i32(buf, value));
}
void fixed(int32_t value, uint8_t decimals) {
  char buf[16];
  hal::uart::write(config::kConsolePort, (const uint8_t*)buf, textfmt::format_fixed(buf, value, decimals));
}
void hex8(uint8_t value) {
  char buf[2];
  hal::uart::write(config::kConsolePort, (const uint8_t*)buf, textfmt::format_hex8(buf, value));
}
void drain() { hal::uart::flush(config::kConsolePort, 50000); }
void newline() { hal::uart::write(config::kConsolePort, (const uint8_t*)"\r\n", 2); }
}  // namespace console
