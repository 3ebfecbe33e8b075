# SPDX-License-Identifier: BSD-3-Clause
# Board mode: the project's flash target and the real avrdude against the simulated Mega 2560
# behind its real bootloader (tools/avrsim/board_mode.h, docs/simulator-board.md).
add_executable(board_flash_driver board_flash_driver.cpp)
target_compile_features(board_flash_driver PRIVATE cxx_std_17)
target_compile_options(board_flash_driver PRIVATE ${QUAD_WARNINGS})
# firmware_app for config.h only: the check expects the reset from the firmware's own watchdog
# time-out and loop rate.
target_link_libraries(board_flash_driver PRIVATE quad_board_mode firmware_app CLI11::CLI11)

# The nested AVR build is the one tests/firmware uses (one compile of the image for all of them):
# the same tree, the same lock.
find_program(QUAD_HOST_AVRDUDE avrdude DOC "avrdude for the board-mode flash tests (tools/install-deps)")
if(NOT QUAD_HOST_AVRDUDE)
  set(QUAD_HOST_AVRDUDE avrdude)  # the tests then fail saying it is missing
endif()
foreach(_check flash wrong_part stuck_bit wrong_baud)
  add_test(NAME board_mode.${_check}
    COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_BINARY_DIR}/tests/firmware/nested
            -DDRIVER=$<TARGET_FILE:board_flash_driver> -DAVRDUDE=${QUAD_HOST_AVRDUDE}
            -DLINK=${CMAKE_CURRENT_BINARY_DIR}/board-tty -DCHECK=${_check}
            -DRAM_BUDGET=${QUAD_RAM_BUDGET_DEFAULT} -DFLASH_BUDGET=${QUAD_FLASH_BUDGET_DEFAULT}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/board_flash_test.cmake)
  set_tests_properties(board_mode.${_check} PROPERTIES RESOURCE_LOCK nested_avr_build TIMEOUT 600 LABELS nested)
endforeach()

quad_gtest(board_mode_test SOURCES board_mode_test.cpp LIBS quad_board_mode)
