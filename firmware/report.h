// SPDX-License-Identifier: BSD-3-Clause
// report.h - the once-a-second status lines on the console.
#pragma once

#include "scheduler.h"

namespace report {
// State, receiver, IMU, attitude, motors and GPS on one line.
void flight_line();
// Battery, channel 6, sensors lost, the failsafe's cause (why=) or the last disarm's (by=),
// watchdog recoveries, on one line.
void safety_line();
// Loop timing on one line, then the reasons of a refused arm request and any task that went
// over its budget since the last report, on lines of their own.
void loop_line(sched::LoopStats& loop, const sched::Scheduler& scheduler);
// The SD card log: state, rows kept and dropped, longest card busy, stack never used.
void log_line();
}  // namespace report
