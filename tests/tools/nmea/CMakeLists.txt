# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(nmea_tool_test SOURCES nmea_tool_test.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(nmea_tool_test quad-nmea)
target_compile_definitions(nmea_tool_test PRIVATE
  QUAD_NMEA_TOOL="$<TARGET_FILE:quad-nmea>"
  QUAD_GPS_TESTDATA="${PROJECT_SOURCE_DIR}/tests/gps/testdata")
