// SPDX-License-Identifier: BSD-3-Clause
// app.h - the firmware as two calls, so the same code runs on the board (main.cpp) and in a
// host test against the host HAL (tests/firmware/firmware_app_test.cpp).
#pragma once

#include <stdint.h>

#include "scheduler.h"

namespace app {

// Brings the hardware up: ESC outputs at the minimum pulse first, clock, LED, console, GPS UART,
// receiver capture, interrupts; prints the banner; initialises the flight pipeline and the task
// table; arms the watchdog and starts the loop tick.
void setup();
// One iteration of the main loop: sleeps until the tick, runs the task table, records the
// loop's timing, kicks the watchdog.
void run_iteration();

const sched::LoopStats& loop_stats();
uint32_t now_ms();  // the loop's millisecond clock (advanced per tick)
const sched::Scheduler& scheduler();

}  // namespace app
