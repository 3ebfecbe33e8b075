# SPDX-License-Identifier: BSD-3-Clause
# SD card flight log: SPI SD driver (SdFat-style), FAT16/FAT32 contiguous file creation, and the
# binary log (self-describing rows in 512-byte blocks) written through a ring a slice per loop.
quad_library(logger SOURCES crc.cpp sd_spi_card.cpp fat_volume.cpp flight_log.cpp log_format.cpp events.cpp
  DEPENDS hal)
