# SPDX-License-Identifier: BSD-3-Clause
# cmake -DTOOL=quad-sitl -DELF=quadfc.elf -DSCENARIO=s.txt -P must_fail_check.cmake
# The scenario's assertions are false on purpose: quad-sitl must run it to the end and report
# them (exit 1, "assertion(s) failed"), not crash or refuse it.
execute_process(COMMAND ${TOOL} --elf ${ELF} --quiet ${SCENARIO} RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 1 OR NOT err MATCHES "assertion\\(s\\) failed" OR err MATCHES "Sanitizer")
  message(FATAL_ERROR "want exit 1 with failed assertions, got ${rc}:\n${err}")
endif()
message(STATUS "failed as it must: ${err}")
