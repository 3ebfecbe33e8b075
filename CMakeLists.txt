# SPDX-License-Identifier: BSD-3-Clause
cmake_minimum_required(VERSION 3.25)
project(quadfc VERSION 0.1.0 DESCRIPTION "Arduino Mega 2560 quadcopter testbed" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 14)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS ON)   # gnu++14: avr-g++ 5.4 goes no further (see README)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(QuadHelpers)
include(QuadBoard)
# The board's clock and memory sizes, for the code of both builds (hal/include/hal/board.h).
add_compile_definitions(F_CPU=${QUAD_F_CPU_HZ}UL QUAD_MCU_NAME="${QUAD_MCU}" QUAD_FLASH_BYTES=${QUAD_FLASH_BYTES}UL
                        QUAD_SRAM_BYTES=${QUAD_SRAM_BYTES}U QUAD_EEPROM_BYTES=${QUAD_EEPROM_BYTES}U)

if(QUAD_TARGET_AVR)
  message(STATUS "quadfc: AVR cross build (${QUAD_MCU} @ ${QUAD_F_CPU_HZ} Hz)")
else()
  message(STATUS "quadfc: host build (libraries, tests, tools)")
  option(QUAD_SANITIZE "Build host code with AddressSanitizer and UBSan" OFF)
  if(QUAD_SANITIZE)
    add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
    add_link_options(-fsanitize=address,undefined)
  endif()
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # Host tools lean on well-kept libraries (all from Debian, see tools/install-deps).
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(CLI11 REQUIRED)
  find_program(QUAD_GNUPLOT gnuplot REQUIRED)
endif()

quad_version(QUAD_VERSION_STRING)

# The HAL first: everything else touches hardware only through it.
add_subdirectory(hal)

# Every library folder with a CMakeLists.txt is part of both builds; adding a library is adding
# a folder, nothing here changes.
quad_add_subdirectories(libs)

add_subdirectory(firmware)
if(NOT QUAD_TARGET_AVR)
  quad_add_subdirectories(tests)
  quad_add_subdirectories(tools)
endif()
