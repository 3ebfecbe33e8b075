# SPDX-License-Identifier: BSD-3-Clause
# quad-sitl: host parts (scenario parser, NMEA generator, the TWI and SPI units' timing on a bare
# simulated chip), then the scenarios flown by the real image.
quad_gtest(sitl_test SOURCES sitl_test.cpp LIBS quad_sitl gps)
quad_gtest(sitl_bus_units_test SOURCES bus_units_test.cpp LIBS quad_avrsim_bus)

# The scenarios fly the image the avr preset builds, the bytes `flash` writes. The host and avr
# presets are separate build trees: by default the image is looked for next to this one
# (build/host -> build/avr). A missing image fails every scenario with a one-line reason; it is
# never skipped (.ci/run and tools/test build avr first).
set(QUAD_AVR_IMAGE "${CMAKE_BINARY_DIR}/../avr/firmware/quadfc.elf" CACHE FILEPATH
    "quadfc.elf flown by the quad-sitl scenarios in ctest")
file(GLOB _scenarios CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.txt)
foreach(_s IN LISTS _scenarios)
  get_filename_component(_name ${_s} NAME_WE)
  add_test(NAME sitl.scenario.${_name}
           COMMAND quad-sitl --elf ${QUAD_AVR_IMAGE} --quiet --json ${CMAKE_CURRENT_BINARY_DIR}/${_name}.json ${_s})
  set_tests_properties(sitl.scenario.${_name} PROPERTIES LABELS "sitl" TIMEOUT 300)
endforeach()

# Same seed, byte-identical summary and console; another seed, another run.
add_test(NAME sitl.same_seed_same_bytes
  COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:quad-sitl> -DELF=${QUAD_AVR_IMAGE}
          -DSCENARIO=${CMAKE_CURRENT_SOURCE_DIR}/scenarios/radio_loss.txt -DWORK=${CMAKE_CURRENT_BINARY_DIR}/repeat
          -P ${CMAKE_CURRENT_SOURCE_DIR}/repeat_check.cmake)
set_tests_properties(sitl.same_seed_same_bytes PROPERTIES LABELS "sitl" TIMEOUT 300)

# Bad input: one line, exit 2.
set(_cases
  "unknown_flag|--bogus"
  "missing_scenario|/nonexistent/scenario.txt"
  "bad_scenario|${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt")
foreach(_case IN LISTS _cases)
  string(REPLACE "|" ";" _parts "${_case}")
  list(GET _parts 0 _name)
  list(GET _parts 1 _arg)
  add_test(NAME sitl.bad_input.${_name}
           COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:quad-sitl> -DARG=${_arg}
                   -P ${PROJECT_SOURCE_DIR}/cmake/expect-one-line-error.cmake)
endforeach()
add_test(NAME sitl.bad_input.missing_image
  COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:quad-sitl>
          "-DARG=--elf;/nonexistent/quadfc.elf;${CMAKE_CURRENT_SOURCE_DIR}/scenarios/hover.txt"
          -P ${PROJECT_SOURCE_DIR}/cmake/expect-one-line-error.cmake)
add_test(NAME sitl.bad_input.not_an_image
  COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:quad-sitl>
          "-DARG=--elf;${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt;${CMAKE_CURRENT_SOURCE_DIR}/scenarios/hover.txt"
          -P ${PROJECT_SOURCE_DIR}/cmake/expect-one-line-error.cmake)

set_tests_properties(sitl.bad_input.missing_image sitl.bad_input.not_an_image PROPERTIES LABELS "sitl")

# Scenarios whose assertions are false on purpose: quad-sitl must exit 1 on them.
file(GLOB _must_fail CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/must_fail/*.txt)
foreach(_s IN LISTS _must_fail)
  get_filename_component(_name ${_s} NAME_WE)
  add_test(NAME sitl.must_fail.${_name}
           COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:quad-sitl> -DELF=${QUAD_AVR_IMAGE} -DSCENARIO=${_s}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/must_fail_check.cmake)
  set_tests_properties(sitl.must_fail.${_name} PROPERTIES LABELS "sitl" TIMEOUT 300)
endforeach()

# The SD log end to end on the simulated board: card model on SPI, log off the FAT image, rows.
find_program(QUAD_MKFS_VFAT_SITL mkfs.vfat PATHS /usr/sbin /sbin REQUIRED)
find_program(QUAD_FSCK_VFAT_SITL fsck.vfat PATHS /usr/sbin /sbin REQUIRED)
foreach(_fat 16 32)
  add_test(NAME sitl.sd_log_fat${_fat}
    COMMAND ${CMAKE_COMMAND} -DSITL=$<TARGET_FILE:quad-sitl> -DLOG=$<TARGET_FILE:quad-log> -DELF=${QUAD_AVR_IMAGE}
            -DSCENARIO=${CMAKE_CURRENT_SOURCE_DIR}/sd_hover.txt -DMKFS=${QUAD_MKFS_VFAT_SITL}
            -DFSCK=${QUAD_FSCK_VFAT_SITL} -DFAT=${_fat} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/sd_fat${_fat} -DMIN_ROWS=800
            -P ${CMAKE_CURRENT_SOURCE_DIR}/sd_flight_check.cmake)
  set_tests_properties(sitl.sd_log_fat${_fat} PROPERTIES LABELS "sitl" TIMEOUT 300)
endforeach()

# The loop budget (issue 14): the whole-loop benchmark flight with the card, gated on the loop's
# worst, 99th-percentile and mean iteration and the tick jitter (loop_budget.txt says which).
add_test(NAME sitl.loop_budget
  COMMAND ${CMAKE_COMMAND} -DSITL=$<TARGET_FILE:quad-sitl> -DLOG=$<TARGET_FILE:quad-log> -DELF=${QUAD_AVR_IMAGE}
          -DSCENARIO=${CMAKE_CURRENT_SOURCE_DIR}/loop_budget.txt -DMKFS=${QUAD_MKFS_VFAT_SITL}
          -DFSCK=${QUAD_FSCK_VFAT_SITL} -DFAT=16 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/loop_budget -DMIN_ROWS=3000
          -P ${CMAKE_CURRENT_SOURCE_DIR}/sd_flight_check.cmake)
set_tests_properties(sitl.loop_budget PROPERTIES LABELS "sitl" TIMEOUT 600)

# The demo flight's short versions (issue 13; the full ones, demo_flight.txt and demo_mission.txt,
# are benchmarks): a programme item flown from channel 5 and its segment found in the log off the
# card. name|min rows|script_kind|script_axis|min segment s|peak |script| range.
#   demo_roll: the roll chirp, 10 % of the 45 deg stick limit (config::kExcitationFraction).
#   demo_mission_start: five flicks skip to the mission item, which starts (no excitation).
foreach(_case "demo_roll|5000|1|0|29|0.075|0.082" "demo_mission_start|3500|3|0|11|0|0")
  string(REPLACE "|" ";" _p "${_case}")
  list(GET _p 0 _name)
  list(GET _p 1 _rows)
  list(GET _p 2 _kind)
  list(GET _p 3 _axis)
  list(GET _p 4 _len)
  list(GET _p 5 _amin)
  list(GET _p 6 _amax)
  add_test(NAME sitl.${_name}
    COMMAND ${CMAKE_COMMAND} -DSITL=$<TARGET_FILE:quad-sitl> -DLOG=$<TARGET_FILE:quad-log> -DELF=${QUAD_AVR_IMAGE}
            -DSCENARIO=${CMAKE_CURRENT_SOURCE_DIR}/${_name}.txt -DMKFS=${QUAD_MKFS_VFAT_SITL}
            -DFSCK=${QUAD_FSCK_VFAT_SITL} -DFAT=16 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/${_name} -DMIN_ROWS=${_rows}
            -DSEGMENT_KIND=${_kind} -DSEGMENT_AXIS=${_axis} -DMIN_SEGMENT_S=${_len} -DMIN_AMPLITUDE=${_amin}
            -DMAX_AMPLITUDE=${_amax} -P ${CMAKE_CURRENT_SOURCE_DIR}/sd_flight_check.cmake)
  set_tests_properties(sitl.${_name} PROPERTIES LABELS "sitl" TIMEOUT 300)
endforeach()

# Outputs all-or-nothing, as every quad-* tool (issue 18).
add_test(NAME sitl.partial_output
  COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:quad-sitl> -DELF=${QUAD_AVR_IMAGE}
          -DSCENARIO=${CMAKE_CURRENT_SOURCE_DIR}/scenarios/disarmed.txt -DWORK=${CMAKE_CURRENT_BINARY_DIR}/partial
          -P ${CMAKE_CURRENT_SOURCE_DIR}/partial_output_check.cmake)
set_tests_properties(sitl.partial_output PROPERTIES LABELS "sitl" TIMEOUT 300)

# A card image the host cannot write (EFBIG past a file-size limit): exit 1 naming the block.
add_test(NAME sitl.sd_image_write_error
  COMMAND ${CMAKE_COMMAND} -DSITL=$<TARGET_FILE:quad-sitl> -DELF=${QUAD_AVR_IMAGE}
          -DSCENARIO=${CMAKE_CURRENT_SOURCE_DIR}/scenarios/disarmed.txt -DMKFS=${QUAD_MKFS_VFAT_SITL}
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/sd_image_error -P ${CMAKE_CURRENT_SOURCE_DIR}/sd_image_error_check.cmake)
set_tests_properties(sitl.sd_image_write_error PROPERTIES LABELS "sitl" TIMEOUT 300)
