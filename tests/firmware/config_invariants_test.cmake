# SPDX-License-Identifier: BSD-3-Clause
# cmake -DSRC=<tree> -DWORK=<scratch> -DCXX=<host compiler> -DBOARD_DEFS=<a|b|...> -P config_invariants_test.cmake
#
# The static_asserts next to the configuration (firmware/config.h) stop a build that breaks an
# invariant the safety logic relies on. For each case: config.h with one value changed, compiled
# on its own; it must fail with that invariant's message. The unchanged file must compile.
cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
file(READ ${SRC}/firmware/config.h _config)
file(GLOB _lib_dirs LIST_DIRECTORIES true ${SRC}/libs/*)
set(_includes -I${WORK} -I${SRC}/hal/include)
foreach(d ${_lib_dirs})
  if(IS_DIRECTORY ${d})
    list(APPEND _includes -I${d})
  endif()
endforeach()
file(GLOB _law_dirs LIST_DIRECTORIES true ${SRC}/libs/control/laws/*)
foreach(d ${_law_dirs})
  if(IS_DIRECTORY ${d})
    list(APPEND _includes -I${d})
  endif()
endforeach()
# The board's definitions (cmake/QuadBoard.cmake), as every target of the build gets them.
set(_defs)
string(REPLACE "|" ";" _board_defs "${BOARD_DEFS}")
foreach(_d IN LISTS _board_defs)
  list(APPEND _defs -D${_d})
endforeach()
file(WRITE ${WORK}/main.cpp "#include \"config.h\"\nint main() { return 0; }\n")

function(compile with_config out_rc out_log)
  file(WRITE ${WORK}/config.h "${with_config}")
  execute_process(COMMAND ${CXX} -std=gnu++14 -fsyntax-only ${_defs} ${_includes} ${WORK}/main.cpp
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(${out_rc} ${rc} PARENT_SCOPE)
  set(${out_log} "${out}${err}" PARENT_SCOPE)
endfunction()

compile("${_config}" rc log)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "firmware/config.h as it is does not compile on its own:\n${log}")
endif()

# value as written | broken value | words of the expected static_assert message
set(_cases
  "kRxHold_ms = 300|kRxHold_ms = 150|throttle low at link loss"
  "kThrottleFailsafe_us = 975|kThrottleFailsafe_us = 1100|below the stick range"
  "kThrottleFailsafeFrames = 3|kThrottleFailsafeFrames = 10|before the plain link timeout"
  "kKillDebounceFrames = 2|kKillDebounceFrames = 1|one corrupted frame"
  "kKillDebounceFrames = 2|kKillDebounceFrames = 5|within about 50 ms"
  "kSwitchLow_us = 1400|kSwitchLow_us = 1700|dead band"
  "kTumbleTilt_rad = 60.0f|kTumbleTilt_rad = 40.0f|full stick"
  "kRestoreGrace_ms = 250|kRestoreGrace_ms = 20|heard again"
  "kBatteryDividerRatio = 4.03f|kBatteryDividerRatio = 3.0f|below the ADC reference"
  "kBatteryCriticalCell_V = 3.3f|kBatteryCriticalCell_V = 3.6f|warning must come before"
  "kWatchdogTimeout_ms = 120|kWatchdogTimeout_ms = 60|ten loop periods"
  "kLanded_ms = 5000|kLanded_ms = 500|throttle chop"
  "define QUAD_LOOP_HZ 100|define QUAD_LOOP_HZ 300|whole number of 0.5 us ticks"
  "define QUAD_LOOP_HZ 100|define QUAD_LOOP_HZ 50|log rate must divide"
  "define QUAD_LOOP_HZ 100|define QUAD_LOOP_HZ 500|up to a 400 Hz loop"
)
set(_failed "")
foreach(c ${_cases})
  string(REPLACE "|" ";" parts "${c}")
  list(GET parts 0 from)
  list(GET parts 1 to)
  list(GET parts 2 words)
  string(FIND "${_config}" "${from}" at)
  if(at EQUAL -1)
    string(APPEND _failed "\n  '${from}' not found in config.h (test out of date)")
    continue()
  endif()
  string(REPLACE "${from}" "${to}" broken "${_config}")
  compile("${broken}" rc log)
  if(rc EQUAL 0)
    string(APPEND _failed "\n  ${to}: compiled (no static_assert caught it)")
  else()
    string(FIND "${log}" "${words}" found)
    if(found EQUAL -1)
      string(APPEND _failed "\n  ${to}: failed, but not with '${words}':\n${log}")
    endif()
  endif()
endforeach()
if(_failed)
  message(FATAL_ERROR "config invariants not enforced:${_failed}")
endif()
list(LENGTH _cases n)
message(STATUS "${n} broken configurations, each stopped by its static_assert")
