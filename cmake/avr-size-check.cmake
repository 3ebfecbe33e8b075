# SPDX-License-Identifier: BSD-3-Clause
# Reads the section sizes of the firmware ELF, prints the flash and static-RAM figures, writes
# them to REPORT, and fails over budget or when the heap allocator got linked in.
# Inputs: ELF AVR_SIZE AVR_NM FLASH_BUDGET RAM_BUDGET SRAM_BYTES (the part's, cmake/QuadBoard.cmake) REPORT
execute_process(COMMAND ${AVR_SIZE} -A ${ELF} OUTPUT_VARIABLE _out RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "avr-size failed on ${ELF}")
endif()
foreach(_sec text data bss noinit)
  set(_${_sec} 0)
  if(_out MATCHES "\n\\.${_sec}[ \t]+([0-9]+)")
    set(_${_sec} ${CMAKE_MATCH_1})
  endif()
endforeach()
math(EXPR _flash "${_text} + ${_data}")
math(EXPR _ram "${_data} + ${_bss} + ${_noinit}")
math(EXPR _flash_pct "${_flash} * 100 / ${FLASH_BUDGET}")
math(EXPR _ram_pct "${_ram} * 100 / ${RAM_BUDGET}")
math(EXPR _stack "${SRAM_BYTES} - ${_ram}")
set(_report "quadfc size: flash ${_flash} bytes (.text ${_text} + .data ${_data}) = ${_flash_pct}% of the ${FLASH_BUDGET}-byte budget; static RAM ${_ram} bytes (.data ${_data} + .bss ${_bss} + .noinit ${_noinit}) = ${_ram_pct}% of the ${RAM_BUDGET}-byte budget, leaving ${_stack} of ${SRAM_BYTES} bytes for the stack")
message(STATUS "${_report}")
file(WRITE ${REPORT} "flash_bytes=${_flash}\nram_bytes=${_ram}\ntext=${_text}\ndata=${_data}\nbss=${_bss}\nnoinit=${_noinit}\n")

execute_process(COMMAND ${AVR_NM} ${ELF} OUTPUT_VARIABLE _syms)
# A failed check removes the ELF so the next build links (and fails) again instead of finding
# an "up to date" image that is over budget.
if(_syms MATCHES "[ \t](malloc|free|realloc|calloc|__brkval)\n")
  file(REMOVE ${ELF})
  message(FATAL_ERROR "quadfc: the heap allocator (${CMAKE_MATCH_1}) is linked in; target code must not use the heap")
endif()
if(_flash GREATER FLASH_BUDGET)
  file(REMOVE ${ELF})
  message(FATAL_ERROR "quadfc: flash ${_flash} bytes exceeds the budget of ${FLASH_BUDGET}")
endif()
if(_ram GREATER RAM_BUDGET)
  file(REMOVE ${ELF})
  message(FATAL_ERROR "quadfc: static RAM ${_ram} bytes exceeds the budget of ${RAM_BUDGET}")
endif()
