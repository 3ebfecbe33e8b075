// SPDX-License-Identifier: BSD-3-Clause
// bench.h - what a benchmark case in the AVR bench image looks like (see tools/quad-bench).
#pragma once

#include <avr/io.h>
#include <avr/pgmspace.h>
#include <stdint.h>

namespace bench {

// Prints "case <name> <repetitions>" on the console and waits until it has left the UART, so
// no USART interrupt lands inside the measured span.
void announce(const char* name_P, uint16_t repetitions);
// The same with the name in three program-memory pieces (prefix, a law's name_P(), suffix).
void announce(const char* prefix_P, const char* name_P, const char* suffix_P, uint16_t repetitions);
// "sizeof <what> = <n> bytes": RAM per object, for the reader (quad-bench prints such lines).
void report_size(const char* what_P, uint16_t bytes);
void report_size(const char* prefix_P, const char* what_P, uint16_t bytes);
void end_of_run();

inline void begin() { GPIOR0 = 1; }
inline void end() { GPIOR0 = 2; }

// Keeps a value alive without costing more than the register it is in.
template <class T>
inline void keep(const T& value) {
  asm volatile("" : : "m"(value) : "memory");
}

}  // namespace bench

// One function per cases_<area>.cpp, called in order by bench_main.cpp.
void bench_core_cases();
void bench_estimation_cases();
void bench_control_cases();
void bench_gps_cases();
void bench_logger_cases();
void bench_calibration_cases();

// Runs the body (the rest of the arguments: commas inside it are fine) `reps` times between the
// markers; bench_i counts the repetitions.
#define BENCH_CASE(name, reps, ...) BENCH_CASE_NAMED(bench::announce(PSTR(name), (reps)), reps, __VA_ARGS__)
// The same, announced by the given statement (a composed name).
#define BENCH_CASE_NAMED(announcement, reps, ...)             \
  do {                                                        \
    announcement;                                             \
    bench::begin();                                           \
    for (uint16_t bench_i = 0; bench_i < (reps); ++bench_i) { \
      __VA_ARGS__;                                            \
    }                                                         \
    bench::end();                                             \
  } while (0)
