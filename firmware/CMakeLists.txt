# SPDX-License-Identifier: BSD-3-Clause
# The firmware. On the AVR: the image quadfc.elf, .hex, .map and a size report that fails the
# build over budget, the flash target, and the benchmark image. On the host: the same bring-up,
# loop and wiring as a library (firmware_app) over the host HAL, for the end-to-end tests.
set(QUAD_FIRMWARE_LIBS hal scheduler textfmt quad_types receiver safety battery stick_mapping altitude
    imu attitude filters control mixer chirp programme gps nav airframe logger telemetry storage calibration)
set(QUAD_FIRMWARE_SOURCES app.cpp cal_console.cpp console.cpp flight.cpp log_task.cpp report.cpp telemetry_task.cpp)

if(NOT QUAD_TARGET_AVR)
  add_library(firmware_app STATIC ${QUAD_FIRMWARE_SOURCES})
  target_include_directories(firmware_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(firmware_app PRIVATE QUAD_VERSION="${QUAD_VERSION_STRING}")
  target_compile_options(firmware_app PRIVATE ${QUAD_TARGET_WARNINGS})
  target_link_libraries(firmware_app PUBLIC ${QUAD_FIRMWARE_LIBS})
  return()
endif()

set(QUAD_FLASH_BUDGET_BYTES ${QUAD_FLASH_BUDGET_DEFAULT} CACHE STRING "Build fails when .text + .data exceeds this")
# The budgets are defined with the board (cmake/QuadBoard.cmake), which says why.
set(QUAD_RAM_BUDGET_BYTES ${QUAD_RAM_BUDGET_DEFAULT} CACHE STRING "Build fails when .data + .bss exceeds this")

# The loop rate (firmware/config.h derives everything rate-dependent from it). quadfc.elf is built
# at QUAD_LOOP_HZ; quadfc-200hz.elf and quadfc-400hz.elf are the same sources at those rates, for
# the simulator's scenarios (tests/tools/sitl) and for users who want to try them.
set(QUAD_LOOP_HZ 100 CACHE STRING "Main loop rate of quadfc.elf in Hz (divides 1,000,000 and 2,000,000; 31..400)")
function(quad_firmware_image target loop_hz)
  add_executable(${target} main.cpp ${QUAD_FIRMWARE_SOURCES})
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${target} SUFFIX .elf)
  target_compile_definitions(${target} PRIVATE QUAD_VERSION="${QUAD_VERSION_STRING}" QUAD_LOOP_HZ=${loop_hz})
  target_compile_options(${target} PRIVATE ${QUAD_TARGET_WARNINGS})
  target_link_libraries(${target} PRIVATE ${QUAD_FIRMWARE_LIBS})
  # -flto -Os at the link: the whole image optimised across libraries (toolchain-avr.cmake).
  target_link_options(${target} PRIVATE -flto -Os -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${target}.map -Wl,--cref)
  set(elf ${CMAKE_CURRENT_BINARY_DIR}/${target}.elf)
  set(hex ${CMAKE_CURRENT_BINARY_DIR}/${target}.hex)
  # quadfc's report keeps its name (tools/test, tools/demo and the README read it).
  set(report ${CMAKE_CURRENT_BINARY_DIR}/${target}-size-report.txt)
  if(target STREQUAL "quadfc")
    set(report ${CMAKE_CURRENT_BINARY_DIR}/size-report.txt)
  endif()
  add_custom_command(TARGET ${target} POST_BUILD
    COMMAND ${AVR_OBJCOPY} -O ihex -R .eeprom -R .fuse -R .lock -R .signature ${elf} ${hex}
    COMMAND ${CMAKE_COMMAND} -DELF=${elf} -DAVR_SIZE=${AVR_SIZE} -DAVR_NM=${AVR_NM}
            -DFLASH_BUDGET=${QUAD_FLASH_BUDGET_BYTES} -DRAM_BUDGET=${QUAD_RAM_BUDGET_BYTES} -DSRAM_BYTES=${QUAD_SRAM_BYTES}
            -DREPORT=${report}
            -P ${PROJECT_SOURCE_DIR}/cmake/avr-size-check.cmake
    BYPRODUCTS ${hex} ${CMAKE_CURRENT_BINARY_DIR}/${target}.map ${report}
    COMMENT "${target}: hex image and size budget check"
    VERBATIM)
endfunction()
quad_firmware_image(quadfc ${QUAD_LOOP_HZ})
quad_firmware_image(quadfc-200hz 200)
quad_firmware_image(quadfc-400hz 400)
set(QUAD_ELF ${CMAKE_CURRENT_BINARY_DIR}/quadfc.elf)
set(QUAD_HEX ${CMAKE_CURRENT_BINARY_DIR}/quadfc.hex)

# Flashing as a user does it with the Arduino bootloader (stk500v2 over USB serial):
#   cmake --build --preset avr --target flash            (QUAD_FLASH_PORT defaults to /dev/ttyACM0)
find_program(QUAD_AVRDUDE avrdude DOC "avrdude used by the flash target")
set(QUAD_FLASH_PORT /dev/ttyACM0 CACHE STRING "Serial port of the Mega's bootloader")
set(QUAD_FLASH_PROGRAMMER wiring CACHE STRING "avrdude programmer id (wiring = Mega 2560 stk500v2)")
set(QUAD_FLASH_BAUD 115200 CACHE STRING "Bootloader baud rate")
if(NOT QUAD_AVRDUDE)
  set(QUAD_AVRDUDE avrdude)
endif()
add_custom_target(flash
  COMMAND ${QUAD_AVRDUDE} -p ${QUAD_MCU} -c ${QUAD_FLASH_PROGRAMMER} -P ${QUAD_FLASH_PORT}
          -b ${QUAD_FLASH_BAUD} -D -U flash:w:${QUAD_HEX}:i
  DEPENDS quadfc
  COMMENT "avrdude: writing ${QUAD_HEX} to ${QUAD_FLASH_PORT}"
  USES_TERMINAL VERBATIM)
add_subdirectory(bench)
