// SPDX-License-Identifier: BSD-3-Clause
// logger.h - the SD card flight log (libs/logger): the public API.
//   sd_spi_card.h  SD card in SPI mode (init, block read/write, non-blocking CMD25 stream)
//   fat_volume.h   FAT16/FAT32: mount, create a contiguous LOGnnnnn.BIN
//   log_format.h   the block and record format (docs/logging.md)
//   flight_log.h   the writer: ring of blocks, a slice of SPI per loop iteration
//   events.h       the events found between two iterations
//   stack_paint.h  the stack's low-water mark (painted at start-up)
#pragma once

#include "events.h"
#include "fat_volume.h"
#include "flight_log.h"
#include "log_format.h"
#include "sd_spi_card.h"
