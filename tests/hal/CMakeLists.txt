# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(hal_test
  SOURCES clock_test.cpp ring_buffer_test.cpp uart_test.cpp i2c_test.cpp esc_pwm_test.cpp
          pulse_capture_test.cpp misc_test.cpp
  LIBS hal hal_common_headers)

# The watchdog marker on the simulated chip (needs the AVR compiler and simavr; skipped without).
find_program(QUAD_TEST_AVR_CXX avr-g++)
find_program(QUAD_TEST_SIMAVR simavr)
if(QUAD_TEST_AVR_CXX AND QUAD_TEST_SIMAVR)
  add_test(NAME hal.watchdog_marker_survives_a_bootloader_that_clears_mcusr
    COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/watchdog_marker
            -DAVR_CXX=${QUAD_TEST_AVR_CXX} -DSIMAVR=${QUAD_TEST_SIMAVR}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/simavr/watchdog_marker_test.cmake)
endif()
