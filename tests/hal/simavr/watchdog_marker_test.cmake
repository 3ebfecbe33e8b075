# SPDX-License-Identifier: BSD-3-Clause
# cmake -DSRC=<tree> -DWORK=<scratch> -DAVR_CXX=<avr-g++> -DSIMAVR=<simavr> -P watchdog_marker_test.cmake
#
# hal/avr's watchdog on the simulated ATmega2560 with MCUSR cleared before .init3, as the Mega's
# bootloader leaves it: the first boot reads no cause, every watchdog reset after it reads
# kResetWatchdog (0x08) from the .noinit marker, retained RAM survives the reset, and WDTCSR
# holds the 120 ms interrupt-and-reset setting after each watchdog_enable.
cmake_minimum_required(VERSION 3.25)
file(MAKE_DIRECTORY ${WORK})
execute_process(COMMAND ${AVR_CXX} -mmcu=atmega2560 -Os -std=gnu++14 -DF_CPU=16000000UL -I${SRC}/hal/include
                        ${SRC}/tests/hal/simavr/watchdog_marker.cpp ${SRC}/hal/avr/system_avr.cpp -o ${WORK}/wdt.elf
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "avr-g++ failed:\n${err}")
endif()
execute_process(COMMAND timeout 3 ${SIMAVR} -m atmega2560 -f 16000000 ${WORK}/wdt.elf
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(APPEND out "${err}")  # simavr prints the UART in colour; the pattern below skips that
string(REGEX MATCHALL "cause=[0-9a-f][0-9a-f] kept=[0-9a-f][0-9a-f]" lines "${out}")
list(LENGTH lines n)
if(n LESS 4)
  message(FATAL_ERROR "expected at least 4 boots, saw ${n}:\n${out}")
endif()
# The timed sequence must land: WDIE | WDE | WDP1 | WDP0 (120 ms); a late second store leaves
# the prescaler at 16 ms (docs/simulator-board.md).
string(REGEX MATCHALL "kept=[0-9a-f][0-9a-f] wdtcsr=[0-9a-f][0-9a-f]" regs "${out}")
list(LENGTH regs nregs)
if(nregs LESS n)
  message(FATAL_ERROR "expected WDTCSR after every boot, saw ${nregs} of ${n}:\n${out}")
endif()
foreach(r IN LISTS regs)
  if(NOT r MATCHES "wdtcsr=4b$")
    message(FATAL_ERROR "WDTCSR after watchdog_enable(k120ms): '${r}' (want 4b: WDIE, WDE, WDP1, WDP0)")
  endif()
endforeach()
list(GET lines 0 first)
list(GET lines 1 second)
list(GET lines 2 third)
if(NOT first MATCHES "^cause=00 ")
  message(FATAL_ERROR "first boot: ${first} (MCUSR cleared: no cause expected)")
endif()
if(NOT second STREQUAL "cause=08 kept=ab" OR NOT third STREQUAL "cause=08 kept=cd")
  message(FATAL_ERROR "after watchdog resets: '${second}', '${third}' (want cause=08, kept=ab then cd)")
endif()
message(STATUS "${n} boots: ${first}; then ${second}, ${third}; WDTCSR 0x4b after each enable")
