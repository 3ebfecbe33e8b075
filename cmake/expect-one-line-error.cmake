# SPDX-License-Identifier: BSD-3-Clause
# cmake -DTOOL=<exe> -DARG=<argument> [-DNAME=<tool name>] -P expect-one-line-error.cmake
# Runs TOOL with ARG and checks what a bad input must give: a non-zero exit and exactly one line
# on stderr, starting "<name>: ", and no crash (a signal shows as a non-numeric result).
if(NOT NAME)
  get_filename_component(NAME ${TOOL} NAME)
endif()
execute_process(COMMAND ${TOOL} ${ARG} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc MATCHES "^[0-9]+$")
  message(FATAL_ERROR "${TOOL} ${ARG}: crashed (${rc})")
endif()
if(rc EQUAL 0)
  message(FATAL_ERROR "${TOOL} ${ARG}: exit 0 on bad input")
endif()
string(STRIP "${err}" err)
string(FIND "${err}" "\n" newline)
if(NOT newline EQUAL -1 OR NOT err MATCHES "^${NAME}: ")
  message(FATAL_ERROR "${TOOL} ${ARG}: want one line '${NAME}: ...', got:\n${err}")
endif()
message(STATUS "rc ${rc}: ${err}")
