# SPDX-License-Identifier: BSD-3-Clause
# quad-sitl writes its summary and plot all-or-nothing (tools/cli_io): a plot that cannot be
# written fails the run (exit 1, the reason on stderr) and leaves no summary behind.
# Inputs: TOOL ELF SCENARIO WORK
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
execute_process(COMMAND ${TOOL} --elf ${ELF} --quiet --json ${WORK}/summary.json --plot /nonexistent/dir/flight.png
                        ${SCENARIO} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 1)
  message(FATAL_ERROR "want exit 1 when the plot cannot be written, got ${rc}:\n${err}")
endif()
if(NOT err MATCHES "quad-sitl: cannot write /nonexistent/dir/flight.png")
  message(FATAL_ERROR "no reason on stderr:\n${err}")
endif()
if(EXISTS ${WORK}/summary.json)
  message(FATAL_ERROR "the summary was left behind although the command failed")
endif()
