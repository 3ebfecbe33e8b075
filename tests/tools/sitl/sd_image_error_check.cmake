# SPDX-License-Identifier: BSD-3-Clause
# cmake -DSITL=quad-sitl -DELF=quadfc.elf -DSCENARIO=s.txt -DMKFS=mkfs.vfat -DWORK=dir -P sd_image_error_check.cmake
# The host cannot store what the simulated card wrote (a full disk; here a file-size limit of
# 64 KiB, below the log file's blocks on a 24 MiB FAT16 image, so writes there fail with EFBIG):
# quad-sitl must say which block of which image it lost and exit 1, not end "passed" with a
# truncated log.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
set(img ${WORK}/card.img)
execute_process(COMMAND truncate -s 24M ${img} RESULT_VARIABLE rc)
execute_process(COMMAND ${MKFS} -F 16 -n QUADFC ${img} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "mkfs.vfat failed: ${out}")
endif()
# bash's ulimit -f counts KiB; SIGXFSZ ignored (kept across exec) so the write fails with EFBIG.
execute_process(COMMAND bash -c "ulimit -f 64 && trap '' XFSZ && exec \"$@\"" limit
                        ${SITL} --elf ${ELF} --quiet --sd ${img} ${SCENARIO}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 1 OR NOT err MATCHES "quad-sitl: --sd cannot write block [0-9]+ of [^\n]*card\\.img: File too large\n"
   OR err MATCHES "Sanitizer")
  message(FATAL_ERROR "want exit 1 naming the lost block, got ${rc}:\n${out}\n${err}")
endif()
message(STATUS "failed as it must: ${err}")
