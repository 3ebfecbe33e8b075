# SPDX-License-Identifier: BSD-3-Clause
# quad-bench on bad input: missing file, a text file, a host (non-AVR) ELF, an unknown flag.
set(_cases
  "missing_file|/nonexistent/image.elf"
  "not_elf|${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt"
  "not_avr|$<TARGET_FILE:quad-bench>"
  "unknown_flag|--bogus")
foreach(_case IN LISTS _cases)
  string(REPLACE "|" ";" _parts "${_case}")
  list(GET _parts 0 _name)
  list(GET _parts 1 _arg)
  add_test(NAME quad_bench.bad_input.${_name}
           COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:quad-bench> -DARG=${_arg}
                   -P ${PROJECT_SOURCE_DIR}/cmake/expect-one-line-error.cmake)
endforeach()
