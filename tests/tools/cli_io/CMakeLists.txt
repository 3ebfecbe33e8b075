# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(cli_io_test SOURCES cli_io_test.cpp LIBS quad_cli_io)

# Every quad-* tool on the bad inputs of issue 18, end to end.
quad_gtest(tools_bad_input_test SOURCES tools_bad_input_test.cpp)
add_dependencies(tools_bad_input_test quad-sysid quad-model quad-nmea quad-bench)
target_compile_definitions(tools_bad_input_test PRIVATE
  QUAD_SYSID_BIN="$<TARGET_FILE:quad-sysid>" QUAD_MODEL_BIN="$<TARGET_FILE:quad-model>"
  QUAD_NMEA_BIN="$<TARGET_FILE:quad-nmea>" QUAD_BENCH_BIN="$<TARGET_FILE:quad-bench>"
  QUAD_BENCH_IMAGE="${PROJECT_SOURCE_DIR}/build/avr/firmware/bench/quadfc-bench.elf")
target_compile_features(tools_bad_input_test PRIVATE cxx_std_17)

# Every quad-* tool says its version (the firmware's: project version + commit): quad_tool()
# (cmake/QuadHelpers.cmake) adds tools.version.<tool> for each.
