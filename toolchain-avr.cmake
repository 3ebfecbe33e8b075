# SPDX-License-Identifier: BSD-3-Clause
# Cross toolchain for the Arduino Mega 2560 (cmake/QuadBoard.cmake) with Debian's gcc-avr 5.4 and
# avr-libc 2.0. Used by the `avr` preset; the host preset uses the native compiler.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR avr)

find_program(AVR_GCC avr-gcc REQUIRED)
find_program(AVR_GXX avr-g++ REQUIRED)
find_program(AVR_OBJCOPY avr-objcopy REQUIRED)
find_program(AVR_SIZE avr-size REQUIRED)
find_program(AVR_NM avr-nm REQUIRED)
find_program(AVR_GCC_AR avr-gcc-ar REQUIRED)
find_program(AVR_GCC_RANLIB avr-gcc-ranlib REQUIRED)
set(CMAKE_C_COMPILER ${AVR_GCC})
set(CMAKE_CXX_COMPILER ${AVR_GXX})
set(CMAKE_ASM_COMPILER ${AVR_GCC})

# The part and its clock: cmake/QuadBoard.cmake (F_CPU reaches the code as a compile definition
# from the top-level CMakeLists.txt, on both builds).
include(${CMAKE_CURRENT_LIST_DIR}/cmake/QuadBoard.cmake)

# No exceptions, no RTTI, no thread-safe statics (there are no threads, and the guard calls
# would pull in __cxa_guard_*); sections per function/object so --gc-sections drops what the
# firmware does not call.
#
# Link-time optimisation (-flto): 4.3 KB smaller image, the loop ~8 % faster (README). The
# benchmark image is built the same way, so quad-bench measures the code as it is flown. Fat
# objects keep ordinary code next to the bytecode (a link without -flto still works); archives
# go through the gcc-ar wrappers, which index the LTO symbols. -fno-tree-switch-conversion: gcc
# turns switches into lookup tables (CSWTCH) that avr-gcc places in .data, i.e. in SRAM; as
# code they cost 700 bytes of flash and save 168 bytes of RAM (measured on quadfc).
set(_quad_avr_common "-mmcu=${QUAD_MCU} -ffunction-sections -fdata-sections -flto -ffat-lto-objects -fno-tree-switch-conversion")
set(CMAKE_AR ${AVR_GCC_AR} CACHE FILEPATH "archiver with the LTO plugin")
set(CMAKE_RANLIB ${AVR_GCC_RANLIB} CACHE FILEPATH "ranlib with the LTO plugin")
set(CMAKE_C_FLAGS_INIT "${_quad_avr_common}")
set(CMAKE_CXX_FLAGS_INIT "${_quad_avr_common} -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")
set(CMAKE_ASM_FLAGS_INIT "-mmcu=${QUAD_MCU}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "-mmcu=${QUAD_MCU} -Wl,--gc-sections")
# -Os in every configuration: the image is sized and timed as built, there is no other.
foreach(_cfg _DEBUG _RELEASE _MINSIZEREL _RELWITHDEBINFO)
  set(CMAKE_C_FLAGS${_cfg}_INIT "-Os")
  set(CMAKE_CXX_FLAGS${_cfg}_INIT "-Os")
endforeach()

set(CMAKE_FIND_ROOT_PATH /usr/lib/avr)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(QUAD_TARGET_AVR ON)
