# SPDX-License-Identifier: BSD-3-Clause
# libsimavr wrapper: links the Debian libsimavr (pkg-config simavr) and libelf.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SIMAVR REQUIRED IMPORTED_TARGET simavr)
find_library(QUAD_LIBELF elf REQUIRED)
quad_host_library(quad_avrsim SOURCES avrsim.cpp LIBS PkgConfig::SIMAVR ${QUAD_LIBELF})
# simavr's headers are C written for C: silence what -Wextra says about them, not about us.
target_include_directories(quad_avrsim SYSTEM PUBLIC ${SIMAVR_INCLUDE_DIRS})
# libsimavr never frees its IRQ names and notify hooks; the LSan suppression for exactly those
# sites is in avrsim.cpp. Every program that links simavr through this library gets it, also one
# that uses no symbol of avrsim.cpp (the bus-unit tests drive simavr directly).
target_link_options(quad_avrsim INTERFACE -Wl,--undefined=__lsan_default_suppressions)
# Board mode: the simulated Mega 2560 behind its real bootloader on a pty (board_mode.h).
quad_host_library(quad_board_mode SOURCES board_mode.cpp LIBS quad_avrsim)

# The TWI and SPI units with real bus timing (simavr 1.6's are taken over) and the ELF symbol
# table, for the SITL.
quad_host_library(quad_avrsim_bus SOURCES twi_unit.cpp spi_unit.cpp elf_symbols.cpp LIBS quad_avrsim hal ${QUAD_LIBELF})
target_include_directories(quad_avrsim_bus SYSTEM PUBLIC ${SIMAVR_INCLUDE_DIRS})
