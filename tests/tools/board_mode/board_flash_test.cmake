# SPDX-License-Identifier: BSD-3-Clause
# cmake -DSRC=<tree> -DWORK=<scratch> -DDRIVER=<board_flash_driver> -DAVRDUDE=<avrdude> -DLINK=<port>
#       -DCHECK=flash|wrong_part|stuck_bit|wrong_baud -DRAM_BUDGET=<bytes> -DFLASH_BUDGET=<bytes>
#       -P board_flash_test.cmake
# Board mode end to end: a nested AVR build of this tree whose flash target points at the
# simulated board's port (LINK, a link to its pty), the real avrdude, the real bootloader.
cmake_minimum_required(VERSION 3.25)
set(_build ${WORK}/build)
set(_hex ${_build}/firmware/quadfc.hex)

set(_settings QUAD_AVRDUDE=${AVRDUDE} QUAD_FLASH_PORT=${LINK} QUAD_FLASH_PROGRAMMER=wiring
    QUAD_FLASH_BAUD=115200 QUAD_RAM_BUDGET_BYTES=${RAM_BUDGET} QUAD_FLASH_BUDGET_BYTES=${FLASH_BUDGET})
# Configure only when the tree is not configured this way already (tests/firmware shares it and
# sets its own avrdude): a configure costs seconds, the tests here run one after the other.
set(_configured FALSE)
if(EXISTS ${_build}/CMakeCache.txt)
  file(STRINGS ${_build}/CMakeCache.txt _cache REGEX "^QUAD_[A-Z_]+:[A-Z]+=")
  list(TRANSFORM _cache REPLACE "^([A-Z_]+):[A-Z]+=" "\\1=")
  set(_configured TRUE)
  foreach(_s IN LISTS _settings)
    if(NOT _s IN_LIST _cache)
      set(_configured FALSE)
    endif()
  endforeach()
endif()
if(NOT _configured)
  list(TRANSFORM _settings PREPEND -D OUTPUT_VARIABLE _defines)
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${SRC} -B ${_build} -G "Unix Makefiles"
                    -DCMAKE_TOOLCHAIN_FILE=${SRC}/toolchain-avr.cmake -DCMAKE_BUILD_TYPE=MinSizeRel ${_defines}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "nested AVR configure failed:\n${out}\n${err}")
  endif()
endif()
# The failure cases need some image and take the one there is; the flash target builds its own
# (a compile from scratch falls within the driver's timeout there).
if(NOT CHECK STREQUAL "flash" AND NOT EXISTS ${_hex})
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${_build} --target quadfc
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "nested AVR build failed:\n${out}\n${err}")
  endif()
endif()

# drive(<timeout s> <driver options...> -- <programmer command...>): runs the driver, which must
# succeed (it checks its own expectations), and leaves its output in `log`.
function(drive)
  string(TIMESTAMP t0 "%s")
  execute_process(COMMAND ${DRIVER} --link ${LINK} ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(TIMESTAMP t1 "%s")
  math(EXPR dt "${t1} - ${t0}")
  set(log "${out}\n${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "board_flash_driver failed (${rc}):\n${log}")
  endif()
  string(REPLACE ";" "," findings "${out}\n${err}")
  string(REGEX MATCHALL "(board: |avrdude[ a-z]*: [0-9]+ bytes|avrdude[ a-z]*: device sig|avrdude error|device 0x)[^\n]*"
         findings "${findings}")
  list(JOIN findings "\n  " findings)
  message(STATUS "${CHECK} (${dt} s):\n  ${findings}")
  set(log "${log}" PARENT_SCOPE)
endfunction()

function(expect regex what)
  if(NOT log MATCHES "${regex}")
    message(FATAL_ERROR "${what}: no match for '${regex}' in\n${log}")
  endif()
endfunction()

set(_avrdude ${AVRDUDE} -c wiring -P ${LINK} -D -U flash:w:${_hex}:i)
if(CHECK STREQUAL "flash")
  # What a user types, against the simulated board; then the banner, a terminal on the port
  # (which resets the board, as on the Arduino), and a watchdog reset.
  drive(--image ${_hex} --flash image --banner --terminal --watchdog --timeout 300
        -- ${CMAKE_COMMAND} --build ${_build} --target flash)
  expect("avrdude: writing [^\n]* to ${LINK}" "the flash target did not write to the board's port")
  expect("avrdude: ([0-9]+) bytes of flash verified" "avrdude did not verify the flash")
  expect("board: flash holds the image \\(([0-9]+) bytes\\)" "the simulated flash is not the image")
  expect("board: banner after the reset[^\n]*: quadfc [^\n]* reset=[a-z-]+ mcusr=0x[0-9a-f][0-9a-f]" "no banner")
  expect("board: terminal on the port: reset \\(MCUSR=0x02\\)[^\n]*: quadfc " "no banner through the port")
  expect("the bootloader \\(pc 0x3[EF][0-9A-F]+\\) found MCUSR=0x0[89A-F]" "the watchdog reset missed the bootloader")
  expect("board: banner after the watchdog reset[^\n]*: quadfc [^\n]* reset=watchdog mcusr=0x08" "no banner saying reset=watchdog after the watchdog reset")
elseif(CHECK STREQUAL "wrong_part")
  # avrdude reads the bootloader's signature and refuses: nothing is written.
  drive(--programmer fails --flash erased --timeout 30 -- ${_avrdude} -p atmega328p -b 115200)
  expect("expected signature for ATmega328P" "avrdude did not refuse the wrong part")
elseif(CHECK STREQUAL "stuck_bit")
  # A flash cell that cannot hold the image's bit: avrdude's verify must catch it. The first
  # KiB of the image (its first 64 records and the end record) keeps this to 4 pages.
  file(STRINGS ${_hex} _records NO_HEX_CONVERSION)
  list(SUBLIST _records 0 64 _records)
  list(APPEND _records ":00000001FF")
  list(JOIN _records "\n" _small)
  file(WRITE ${WORK}/quadfc-first-kib.hex "${_small}\n")
  list(TRANSFORM _avrdude REPLACE "^flash:w:.*" "flash:w:${WORK}/quadfc-first-kib.hex:i")
  drive(--image ${WORK}/quadfc-first-kib.hex --stuck-bit 0x123:3 --programmer fails --flash differs
        --timeout 60 -- ${_avrdude} -p atmega2560 -b 115200)
  expect("verification mismatch" "avrdude did not report the verify mismatch")
  expect("at addr 0x0?123 " "avrdude did not find the mismatch at the stuck cell")
  expect("board: flash differs from the image: flash byte 0x00123" "the simulated flash did not differ at the cell")
elseif(CHECK STREQUAL "wrong_baud")
  # The bootloader runs at 115200: at 57600 its receiver sees garbage and it never answers.
  # avrdude would retry for a minute; 4 s of silence is the finding.
  drive(--programmer fails --flash erased --timeout 4 -- ${_avrdude} -p atmega2560 -b 57600)
  expect("board: programmer killed" "avrdude got an answer at the wrong baud")
  expect(" 0 bytes to the board, 0 from it, [1-9][0-9]* dropped \\(port 57600 baud" "bytes passed at the wrong baud")
else()
  message(FATAL_ERROR "CHECK must be flash, wrong_part, stuck_bit or wrong_baud")
endif()
