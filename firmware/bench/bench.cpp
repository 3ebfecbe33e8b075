// SPDX-License-Identifier: BSD-3-Clause
// bench.cpp - the console side of the benchmark protocol (see bench.h and tools/quad-bench).
#include <avr/interrupt.h>
#include <avr/sleep.h>

#include "bench.h"
#include "hal/progmem.h"
#include "hal/uart.h"
#include "textfmt.h"

namespace bench {
void announce(const char* name_P, uint16_t repetitions) { announce(PSTR(""), name_P, PSTR(""), repetitions); }

void announce(const char* prefix_P, const char* name_P, const char* suffix_P, uint16_t repetitions) {
  hal::uart::write_P(hal::uart::Port::kUsart0, PSTR("case "));
  hal::uart::write_P(hal::uart::Port::kUsart0, prefix_P);
  hal::uart::write_P(hal::uart::Port::kUsart0, name_P);
  hal::uart::write_P(hal::uart::Port::kUsart0, suffix_P);
  char buf[textfmt::kMaxU32Chars + 2];
  buf[0] = ' ';
  uint8_t n = (uint8_t)(1 + textfmt::format_u32(buf + 1, repetitions));
  buf[n++] = '\n';
  hal::uart::write(hal::uart::Port::kUsart0, (const uint8_t*)buf, n);
  hal::uart::flush(hal::uart::Port::kUsart0, 100000);
}

void report_size(const char* what_P, uint16_t bytes) { report_size(PSTR(""), what_P, bytes); }

void report_size(const char* prefix_P, const char* what_P, uint16_t bytes) {
  hal::uart::write_P(hal::uart::Port::kUsart0, PSTR("sizeof "));
  hal::uart::write_P(hal::uart::Port::kUsart0, prefix_P);
  hal::uart::write_P(hal::uart::Port::kUsart0, what_P);
  char buf[textfmt::kMaxU32Chars + 10];
  buf[0] = ' ';
  buf[1] = '=';
  buf[2] = ' ';
  uint8_t n = (uint8_t)(3 + textfmt::format_u32(buf + 3, bytes));
  const char kTail[] = " bytes\n";
  for (uint8_t k = 0; kTail[k]; ++k) buf[n++] = kTail[k];
  hal::uart::write(hal::uart::Port::kUsart0, (const uint8_t*)buf, n);
  hal::uart::flush(hal::uart::Port::kUsart0, 100000);
}

void end_of_run() {
  hal::uart::write_P(hal::uart::Port::kUsart0, PSTR("end\n"));
  hal::uart::flush(hal::uart::Port::kUsart0, 100000);
  cli();
  sleep_enable();
  sleep_cpu();  // cli + sleep: simavr ends the run here
}
}  // namespace bench
