// SPDX-License-Identifier: BSD-3-Clause
// bench_main.cpp - the AVR benchmark image: each case runs library code between GPIOR0 markers
// and tools/quad-bench reports the simulator's cycle count. Cases live in cases_<area>.cpp;
// inputs come from volatiles so the compiler cannot fold the work away, results go through
// bench::keep().
#include <avr/interrupt.h>

#include "bench.h"
#include "hal/clock.h"
#include "hal/ring_buffer.h"
#include "hal/uart.h"

namespace {
uint8_t g_rx_storage[8];
uint8_t g_tx_storage[128];
hal::ByteRing g_rx(g_rx_storage, sizeof g_rx_storage);
hal::ByteRing g_tx(g_tx_storage, sizeof g_tx_storage);
}  // namespace

int main() {
  hal::clock::init();
  hal::uart::open(hal::uart::Port::kUsart0, 115200, &g_rx, &g_tx);
  sei();
  bench_core_cases();
  bench_estimation_cases();
  bench_control_cases();
  bench_gps_cases();
  bench_logger_cases();
  bench_calibration_cases();
  bench::end_of_run();
  for (;;) {
  }
}
