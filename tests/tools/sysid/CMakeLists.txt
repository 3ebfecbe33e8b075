# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(sysid_test SOURCES sysid_test.cpp LIBS quad_sysid chirp)

# The CLI end to end: runs the quad-sysid binary on CSV files the test writes.
quad_gtest(sysid_cli_test SOURCES cli_test.cpp LIBS quad_sysid chirp)
target_compile_definitions(sysid_cli_test PRIVATE QUAD_SYSID_BIN="$<TARGET_FILE:quad-sysid>")
add_dependencies(sysid_cli_test quad-sysid)

# Prints how long a 60 s, 100 Hz log takes to go through the tool (a figure, not a pass/fail).
add_executable(sysid_bench sysid_bench.cpp)
target_compile_options(sysid_bench PRIVATE ${QUAD_WARNINGS})
target_link_libraries(sysid_bench PRIVATE quad_sysid chirp)
target_compile_definitions(sysid_bench PRIVATE QUAD_SYSID_BIN="$<TARGET_FILE:quad-sysid>")
add_dependencies(sysid_bench quad-sysid)
add_test(NAME sysid.bench COMMAND sysid_bench)

# The spread over noise seeds behind the fixed-seed tests; run by hand, not by ctest (10 s).
add_executable(sysid_seeds sysid_seeds.cpp)
target_compile_options(sysid_seeds PRIVATE ${QUAD_WARNINGS})
target_link_libraries(sysid_seeds PRIVATE quad_sysid chirp)
target_include_directories(sysid_cli_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/tools/cli_io)

# Several inputs and the state-space fit on logs of a coupled craft (mimo_synth.h).
quad_gtest(sysid_mimo_test SOURCES mimo_test.cpp LIBS quad_sysid quad_model chirp)

# Prints how long a 5 minute, 100 Hz, three-input log takes through mimo and ss (a figure).
add_executable(sysid_mimo_bench mimo_bench.cpp)
target_compile_options(sysid_mimo_bench PRIVATE ${QUAD_WARNINGS})
target_link_libraries(sysid_mimo_bench PRIVATE quad_sysid quad_model chirp)
target_compile_definitions(sysid_mimo_bench PRIVATE QUAD_SYSID_BIN="$<TARGET_FILE:quad-sysid>")
add_dependencies(sysid_mimo_bench quad-sysid)
add_test(NAME sysid.mimo_bench COMMAND sysid_mimo_bench)

# quad-sysid report on logs flown through quad-model's closed loop or a known transfer function.
quad_gtest(sysid_report_test SOURCES report_test.cpp LIBS quad_sysid quad_model_laws chirp)
target_compile_definitions(sysid_report_test PRIVATE QUAD_SYSID_BIN="$<TARGET_FILE:quad-sysid>")
target_include_directories(sysid_report_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/tools/cli_io)
add_dependencies(sysid_report_test quad-sysid)

# The main job's pipeline on the simulated board (tools/demo's steps): a blank card, the image
# flown by quad-sitl, the log off the card, quad-sysid report --check with a coarse tolerance.
# Label sitl: it needs the AVR image, and takes ~12 s of CPU (100 simulated seconds).
find_program(QUAD_MKFS_VFAT mkfs.vfat PATHS /usr/sbin /sbin)
# The image quad-sitl flies (the cache variable of tests/tools/sitl, set there too).
set(_report_elf "${CMAKE_BINARY_DIR}/../avr/firmware/quadfc.elf")
if(QUAD_AVR_IMAGE)
  set(_report_elf "${QUAD_AVR_IMAGE}")
endif()
add_test(NAME sysid.report_pipeline
         COMMAND ${CMAKE_COMMAND} -DSITL=$<TARGET_FILE:quad-sitl> -DLOG=$<TARGET_FILE:quad-log>
                 -DSYSID=$<TARGET_FILE:quad-sysid> -DELF=${_report_elf} -DMKFS=${QUAD_MKFS_VFAT}
                 -DSCENARIO=${CMAKE_CURRENT_SOURCE_DIR}/flight_roll_chirp.txt
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/report_pipeline -DAXES=roll
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/report_pipeline_check.cmake)
set_tests_properties(sysid.report_pipeline PROPERTIES LABELS sitl TIMEOUT 600)
