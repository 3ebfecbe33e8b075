# SPDX-License-Identifier: BSD-3-Clause
# cmake -DSRC=<tree> -DWORK=<scratch> [-DLAUNCHER=ccache] -P new_law_test.cmake
#
# The done-when of "a control law plugs into every tool": a law added as libs/control/README.md
# says (the three files of its worked example, read out of that README, and -DQUAD_CONTROL_LAW)
# flies in the firmware's host test, the conformance and closed-loop tests, `quad-model
# closedloop --law`, and the AVR firmware and cycle benchmark, with no other edit. Done in a
# scratch copy of the tree; only the targets it needs are built (nested host and AVR builds).
cmake_minimum_required(VERSION 3.25)
set(_tree ${WORK}/tree)
set(_law_dir ${_tree}/libs/control/laws/my_law)

# ---- the tree, copied (timestamps kept, so a rerun recompiles only what changed) -----------
file(MAKE_DIRECTORY ${_tree})
foreach(_item CMakeLists.txt CMakePresets.json toolchain-avr.cmake cmake hal libs firmware tests tools)
  file(COPY ${SRC}/${_item} DESTINATION ${_tree})
endforeach()
# A law folder left over from an earlier edit of the README must not linger.
file(REMOVE_RECURSE ${_law_dir})

# ---- the worked example, exactly as the README prints it -------------------------------------
file(READ ${SRC}/libs/control/README.md _readme)
function(example_file name out_var)
  set(_marker "`libs/control/laws/my_law/${name}`\n```")
  string(FIND "${_readme}" "${_marker}" _at)
  if(_at EQUAL -1)
    message(FATAL_ERROR "libs/control/README.md has no code block for libs/control/laws/my_law/${name}")
  endif()
  string(SUBSTRING "${_readme}" ${_at} -1 _rest)
  string(FIND "${_rest}" "\n" _eol)              # end of the file-name line
  string(SUBSTRING "${_rest}" ${_eol} -1 _rest)
  string(SUBSTRING "${_rest}" 1 -1 _rest)
  string(FIND "${_rest}" "\n" _eol)              # end of the ```lang line
  math(EXPR _eol "${_eol} + 1")
  string(SUBSTRING "${_rest}" ${_eol} -1 _rest)
  string(FIND "${_rest}" "```" _end)
  string(SUBSTRING "${_rest}" 0 ${_end} _body)
  set(${out_var} "${_body}" PARENT_SCOPE)
endfunction()
foreach(_f CMakeLists.txt my_law.h my_law.cpp)
  example_file(${_f} _body)
  file(WRITE ${WORK}/example/${_f} "${_body}")
  configure_file(${WORK}/example/${_f} ${_law_dir}/${_f} COPYONLY)
endforeach()

# ---- helpers ---------------------------------------------------------------------------------
set(_launch)
if(LAUNCHER)
  set(_launch -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER} -DCMAKE_C_COMPILER_LAUNCHER=${LAUNCHER})
endif()
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(_out "${out}${err}" PARENT_SCOPE)
endfunction()
function(expect text what)
  string(FIND "${_out}" "${text}" _at)
  if(_at EQUAL -1)
    message(FATAL_ERROR "${what}: no '${text}' in its output:\n${_out}")
  endif()
endfunction()

# ---- host: the firmware test, the law tests, quad-model, quad-bench ---------------------------
set(_host ${_tree}/build/host)
run("host configure" ${CMAKE_COMMAND} -S ${_tree} -B ${_host} -G "Unix Makefiles" -DCMAKE_BUILD_TYPE=RelWithDebInfo
    -DQUAD_CONTROL_LAW=my_law ${_launch})
expect("quadfc: control law my_law" "host configure")
run("host build" ${CMAKE_COMMAND} --build ${_host} -j2 --target firmware_app_test control_law_conformance_test
    closed_loop_test quad-model quad-bench)

# The firmware under test flies my_law (control::ActiveLaw); its boot test checks the law's
# self-test line on the console, the others arm it and fly it on the chip models.
run("firmware host test" ${_host}/tests/firmware/firmware_app_test)
expect("[  PASSED  ]" "firmware host test")
file(STRINGS ${_host}/libs/control/generated/control_active_law.h _active REGEX "typedef")
if(NOT _active MATCHES "control::MyLaw ActiveLaw")
  message(FATAL_ERROR "the firmware's control::ActiveLaw is not MyLaw: ${_active}")
endif()

run("conformance test" ${_host}/tests/control/control_law_conformance_test)
expect("TypeParam = control::MyLaw" "conformance test")
string(REGEX MATCH "\\[  FAILED  \\]" _failed "${_out}")
if(_failed)
  message(FATAL_ERROR "conformance test failed:\n${_out}")
endif()

run("closed-loop test" ${_host}/tests/control/closed_loop_test --gtest_filter=EveryLaw/*)
expect("my_law, its defaults, table inertias" "closed-loop test")
expect("my_law: 10 deg roll step" "closed-loop test")

run("quad-model closedloop (default law)" ${_host}/bin/quad-model closedloop --seconds 1)
expect("== my_law (its own defaults" "quad-model closedloop")
run("quad-model closedloop --law my_law" ${_host}/bin/quad-model closedloop --law my_law --seconds 1)
expect("attitude modes stable" "quad-model closedloop --law my_law")

# ---- AVR: the firmware image within its gates, and the cycle benchmark ------------------------
set(_avr ${_tree}/build/avr)
run("AVR configure" ${CMAKE_COMMAND} -S ${_tree} -B ${_avr} -G "Unix Makefiles"
    -DCMAKE_TOOLCHAIN_FILE=${_tree}/toolchain-avr.cmake -DCMAKE_BUILD_TYPE=MinSizeRel -DQUAD_CONTROL_LAW=my_law ${_launch})
run("AVR build" ${CMAKE_COMMAND} --build ${_avr} -j2 --target quadfc quadfc-bench)
expect("quadfc size: flash" "AVR build")
run("quad-bench" ${_host}/bin/quad-bench ${_avr}/firmware/bench/quadfc-bench.elf)
expect("control.my_law_update" "quad-bench")
expect("sizeof control law my_law" "quad-bench")
message(STATUS "my_law, added as libs/control/README.md says, flew in every consumer")
