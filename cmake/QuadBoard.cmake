# SPDX-License-Identifier: BSD-3-Clause
# The board, in one place: the Arduino Mega 2560 (ATmega2560 datasheet: 256 KiB flash, 8 KiB
# internal SRAM, 4 KiB EEPROM; the Mega's 16 MHz crystal). Read by toolchain-avr.cmake (the
# -mmcu flag) and by the top-level CMakeLists.txt, which hands every value to the code of both
# builds as a compile definition (hal/include/hal/board.h) and to the size gate.
set(QUAD_MCU atmega2560 CACHE STRING "AVR part passed to -mmcu")
set(QUAD_F_CPU 16000000 CACHE STRING "CPU clock in Hz")
set(QUAD_FLASH_BYTES 262144)
set(QUAD_SRAM_BYTES 8192)
set(QUAD_EEPROM_BYTES 4096)
# An old cache may hold the C literal "16000000UL".
string(REGEX REPLACE "[uUlL]+$" "" QUAD_F_CPU_HZ "${QUAD_F_CPU}")
if(NOT QUAD_F_CPU_HZ MATCHES "^[1-9][0-9]*$")
  message(FATAL_ERROR "QUAD_F_CPU=${QUAD_F_CPU} is not a clock in Hz")
endif()

# The image's budgets (the AVR size gate, and the tests that build the image as a user does).
# Flash: code stays below the 128 KiB word-address boundary. avr-gcc itself would cope (it calls
# every pointer with EICALL and the linker adds stubs), but the Mega's stk500v2 bootloader does
# not: it sits at 0x3E000, its start-up code sets EIND = 1 (0x3E31E: ldi r16,1; out EIND,r16 in
# stk500boot_v2_mega2560.hex), and after a watchdog reset (WDRF, 0x3E614) it starts the
# application with an EICALL through a null pointer (0x3E620), which lands on byte 0x20000.
# Below 128 KiB that is erased flash, which runs up into the bootloader again and the second
# pass starts the application; an image past 128 KiB has code there and crashes
# (board_mode.flash, the real bootloader in simavr, measured with a 138,100-byte image: the chip
# stopped in the TWI ISR at 0x2009C, 252 ms after the loop stopped). So the budget is the chip's
# usable space for this board.
set(QUAD_FLASH_BUDGET_DEFAULT 131072)
# Static RAM: all but 1.25 KiB of the SRAM; the SD log's 2 KiB ring is the largest part. The
# 1,280 bytes left hold the stack: its measured high-water (stack-unused on the console and in the
# log's STATUS records, and quad-sitl's figure: 803 bytes with calibration, telemetry and the
# height path) plus a margin of about 60 %. It was 2 KiB (a 1 KiB margin) until the calibration,
# telemetry, height and loop-budget work of Dec 2026 took the image to 6.7 KB; winning that back
# (the calibration's working sums sharing the log ring while disarmed, tables into flash) is open.
math(EXPR QUAD_RAM_BUDGET_DEFAULT "${QUAD_SRAM_BYTES} - 1280")
