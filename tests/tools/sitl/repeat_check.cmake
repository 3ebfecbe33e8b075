# SPDX-License-Identifier: BSD-3-Clause
# cmake -DTOOL=quad-sitl -DELF=quadfc.elf -DSCENARIO=s.txt -DWORK=dir -P repeat_check.cmake
# The same scenario and seed twice must give byte-identical summaries and console text; another
# seed must change something (the sensor noise and the GPS error are seeded).
file(MAKE_DIRECTORY ${WORK})
foreach(run a b c)
  set(extra "")
  if(run STREQUAL "c")
    set(extra --seed 12345)
  endif()
  execute_process(COMMAND ${TOOL} --elf ${ELF} --quiet --json ${WORK}/${run}.json --console ${WORK}/${run}.txt ${extra} ${SCENARIO}
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "run ${run} failed (${rc}): ${err}")
  endif()
endforeach()
foreach(ext json txt)
  file(SHA256 ${WORK}/a.${ext} ha)
  file(SHA256 ${WORK}/b.${ext} hb)
  file(SHA256 ${WORK}/c.${ext} hc)
  if(NOT ha STREQUAL hb)
    message(FATAL_ERROR "same seed, different ${ext}: ${WORK}/a.${ext} vs b.${ext}")
  endif()
  if(ext STREQUAL "json" AND ha STREQUAL hc)
    message(FATAL_ERROR "another seed gave the same summary: the seed does nothing")
  endif()
endforeach()
message(STATUS "same seed: identical summary and console; another seed: a different run")
