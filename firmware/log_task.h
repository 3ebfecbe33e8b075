// SPDX-License-Identifier: BSD-3-Clause
// log_task.h - the SD card flight log in the loop: each iteration's row (flight::status() and
// flight::telemetry()), events, GPS fixes and a status record a second into libs/logger's
// FlightLog, and one slice of SPI work.
#pragma once

#include <stdint.h>

#include "logger.h"

namespace log_task {

// Start-up, before the watchdog runs (card identification and the FAT scan block): opens
// LOGnnnnn.BIN and prints what happened on the console.
void init();
// The 100 Hz task.
void run();

const logger::FlightLog& log();
// The ring's last block (512 bytes, 4-aligned) as a disarmed field calibration's working memory,
// the log going on in the other three meanwhile; null when the card is behind (the ring full).
// give_back() once the calibration is over.
uint8_t* lend_block();
void give_back();
// Bytes of RAM the stack has never reached since power-up (measured once a second).
uint16_t stack_unused_bytes();

}  // namespace log_task
