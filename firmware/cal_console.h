// SPDX-License-Identifier: BSD-3-Clause
// cal_console.h - what the field calibration says on the console (USART0): the EEPROM at start-
// up, each procedure's progress and results (calibration::Event), and "cal show".
#pragma once

#include "calibration.h"
#include "storage.h"

namespace cal_console {
// Start-up: "calibration: loaded level esc" or "calibration: eeprom bad-crc, defaults".
void loaded(storage::Status status, const calibration::Calibration& c);
// One event, with the figures of a finished procedure.
void event(const calibration::Event& e, const calibration::Figures& f, const calibration::Calibration& c);
void show(const calibration::Calibration& c);
void unknown_command();
}  // namespace cal_console
