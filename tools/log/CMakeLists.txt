# SPDX-License-Identifier: BSD-3-Clause
# quad-log: the SD card flight log (libs/logger's format) as info, CSV, plots, and the log files
# straight out of a card image (FAT16/FAT32 read here).
quad_host_library(quad_log_reader SOURCES log_reader.cpp fat_image.cpp LIBS logger)
quad_tool(quad-log SOURCES main.cpp LIBS quad_log_reader quad_plot quad_cli_io CLI11::CLI11)
